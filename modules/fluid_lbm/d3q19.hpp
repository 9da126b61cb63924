// hemoscale — modules/fluid_lbm/d3q19.hpp
/// \file
/// \brief The D3Q19 lattice (eqn:lb2 weights) and the per-node collision with Guo forcing.
///
/// Directions 1..9 and 10..18 are opposite pairs: e[i+9] = -e[i]. Collision code is written as
/// straight-line code over the 19 directions (fold over an index sequence), because GCC 12 leaves
/// a plain loop over directions scalar (see docs/performance.md).
#pragma once
#include <Kokkos_Core.hpp>

#include <utility>

namespace hemoscale::fluid_lbm {

constexpr int Q = 19;
constexpr int cx[Q] = {0, 1, 0, 0, 1, 1, 1, 1, 0, 0, -1, 0, 0, -1, -1, -1, -1, 0, 0};
constexpr int cy[Q] = {0, 0, 1, 0, 1, -1, 0, 0, 1, 1, 0, -1, 0, -1, 1, 0, 0, -1, -1};
constexpr int cz[Q] = {0, 0, 0, 1, 0, 0, 1, -1, 1, -1, 0, 0, -1, 0, 0, -1, 1, -1, 1};
constexpr double w[Q] = {1.0 / 3,  1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36, 1.0 / 36, 1.0 / 36,
                         1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36,
                         1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
KOKKOS_INLINE_FUNCTION constexpr int opposite(int i) { return i == 0 ? 0 : (i <= 9 ? i + 9 : i - 9); }

/// Call f(std::integral_constant<int, i>) for i = 0..18 as straight-line code.
template <class F, int... I>
KOKKOS_FORCEINLINE_FUNCTION void unroll_impl(F&& f, std::integer_sequence<int, I...>)
{
    (f(std::integral_constant<int, I>{}), ...);
}
template <class F>
KOKKOS_FORCEINLINE_FUNCTION void for_each_q(F&& f)
{
    unroll_impl(f, std::make_integer_sequence<int, Q>{});
}

/// Relaxation parameters of one collision operator.
struct Collision {
    double omega = 1.0;        ///< 1/tau (BGK)
    double force_factor = 0.5; ///< Guo's (1 - omega/2)
};

/// Density and half-force velocity u = (sum f e + F/2)/rho (the Guo-consistent velocity).
KOKKOS_FORCEINLINE_FUNCTION void moments(const double (&f)[Q], double fx, double fy, double fz, double& rho,
                                         double& ux, double& uy, double& uz)
{
    double r = 0, jx = 0, jy = 0, jz = 0;
    for_each_q([&](auto qc) {
        constexpr int q = decltype(qc)::value;
        r += f[q];
        if constexpr (cx[q] != 0) jx += cx[q] * f[q];
        if constexpr (cy[q] != 0) jy += cy[q] * f[q];
        if constexpr (cz[q] != 0) jz += cz[q] * f[q];
    });
    rho = r;
    const double inv = 1.0 / r;
    ux = (jx + 0.5 * fx) * inv;
    uy = (jy + 0.5 * fy) * inv;
    uz = (jz + 0.5 * fz) * inv;
}

/// BGK collision with Guo's forcing term (Guo, Zheng & Shi 2002), in place on f (eqn:lb1, eqn:lb2):
/// f_i <- f_i - omega (f_i - f_i^eq) + (1 - omega/2) w_i [3 (e_i - u) + 9 (e_i . u) e_i] . F
KOKKOS_FORCEINLINE_FUNCTION void collide_bgk(double (&f)[Q], double fx, double fy, double fz, const Collision& c)
{
    double rho, ux, uy, uz;
    moments(f, fx, fy, fz, rho, ux, uy, uz);
    const double usq = 1.5 * (ux * ux + uy * uy + uz * uz);
    const double uF = ux * fx + uy * fy + uz * fz;
    for_each_q([&](auto qc) {
        constexpr int q = decltype(qc)::value;
        constexpr double ex = cx[q], ey = cy[q], ez = cz[q];
        const double eu = ex * ux + ey * uy + ez * uz;
        const double eF = ex * fx + ey * fy + ez * fz;
        const double feq = w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - usq);
        const double src = c.force_factor * w[q] * (3.0 * (eF - uF) + 9.0 * eu * eF);
        f[q] += c.omega * (feq - f[q]) + src;
    });
}

/// Equilibrium (eqn:lb2) for initialisation.
KOKKOS_INLINE_FUNCTION double equilibrium(int q, double rho, double ux, double uy, double uz)
{
    const double eu = cx[q] * ux + cy[q] * uy + cz[q] * uz;
    return w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * (ux * ux + uy * uy + uz * uz));
}

} // namespace hemoscale::fluid_lbm

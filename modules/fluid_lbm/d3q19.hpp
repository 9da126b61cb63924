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

/// Relaxation rates of the two-relaxation-time operator; BGK is the case omega_minus = omega_plus.
/// Guo's forcing term is split into its symmetric part (weighted by 1 - omega_plus/2) and its
/// antisymmetric part (weighted by 1 - omega_minus/2), so that TRT keeps Guo's second-order force.
struct Collision {
    double omega_plus = 1.0;   ///< 1/tau: sets the viscosity nu = (1/omega_plus - 1/2)/3
    double omega_minus = 1.0;  ///< from the magic parameter Lambda = (1/w+ - 1/2)(1/w- - 1/2)
    static Collision bgk(double tau) { return {1.0 / tau, 1.0 / tau}; }
    static Collision trt(double tau, double lambda) { return {1.0 / tau, 1.0 / (lambda / (tau - 0.5) + 0.5)}; }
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

/// Call f(integral_constant<int, q>) for the 9 pair heads q = 1..9 (partner q + 9 = opposite).
template <class F>
KOKKOS_FORCEINLINE_FUNCTION void for_each_pair(F&& f)
{
    unroll_impl(f, std::integer_sequence<int, 1, 2, 3, 4, 5, 6, 7, 8, 9>{});
}

/// TRT collision with Guo forcing, in place (eqn:lb1, eqn:lb2 equilibrium). For a pair (i, -i):
///   f+ = (f_i + f_-i)/2,  f- = (f_i - f_-i)/2,  feq+ = w rho (1 + 9/2 (e.u)^2 - 3/2 u.u),  feq- = 3 w rho e.u
///   S+ = w [9 (e.u)(e.F) - 3 u.F],  S- = 3 w e.F          (Guo's source, split by parity)
///   f_+-i <- f_+-i - w+ (f+ - feq+) -+ w- (f- - feq-) + (1 - w+/2) S+ +- (1 - w-/2) S-
KOKKOS_FORCEINLINE_FUNCTION void collide(double (&f)[Q], double fx, double fy, double fz, const Collision& c)
{
    double rho, ux, uy, uz;
    moments(f, fx, fy, fz, rho, ux, uy, uz);
    const double usq = 1.5 * (ux * ux + uy * uy + uz * uz);
    const double uF = ux * fx + uy * fy + uz * fz;
    const double wp = c.omega_plus, wm = c.omega_minus;
    const double sp = 1.0 - 0.5 * wp, sm = 1.0 - 0.5 * wm;
    f[0] += wp * (w[0] * rho * (1.0 - usq) - f[0]) - sp * w[0] * 3.0 * uF;
    for_each_pair([&](auto qc) {
        constexpr int q = decltype(qc)::value;
        constexpr int o = q + 9;
        constexpr double ex = cx[q], ey = cy[q], ez = cz[q];
        const double eu = ex * ux + ey * uy + ez * uz;
        const double eF = ex * fx + ey * fy + ez * fz;
        const double fp = 0.5 * (f[q] + f[o]), fm = 0.5 * (f[q] - f[o]);
        const double eqp = w[q] * rho * (1.0 + 4.5 * eu * eu - usq), eqm = 3.0 * w[q] * rho * eu;
        const double srcp = sp * w[q] * (9.0 * eu * eF - 3.0 * uF), srcm = sm * 3.0 * w[q] * eF;
        const double dp = wp * (eqp - fp) + srcp, dm = wm * (eqm - fm) + srcm;
        f[q] += dp + dm;
        f[o] += dp - dm;
    });
}

/// Equilibrium (eqn:lb2) for initialisation.
KOKKOS_INLINE_FUNCTION double equilibrium(int q, double rho, double ux, double uy, double uz)
{
    const double eu = cx[q] * ux + cy[q] * uy + cz[q] * uz;
    return w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * (ux * ux + uy * uy + uz * uz));
}

} // namespace hemoscale::fluid_lbm

// hemoscale — modules/fluid_lbm/d3q19.hpp
/// \file
/// \brief The per-node D3Q19 collision with Guo forcing (the velocity set and eqn:lb2 weights come
/// from core/seams.hpp).
///
/// Directions 1..9 and 10..18 are opposite pairs: e[i+9] = -e[i]. Collision code is written as
/// straight-line code over the 19 directions (fold over an index sequence), because GCC 12 leaves
/// a plain loop over directions scalar (see docs/performance.md).
#pragma once
#include "core/seams.hpp"

#include <Kokkos_Core.hpp>

#include <utility>

namespace hemoscale::fluid_lbm {

// The velocity set is core's (core/seams.hpp), shared with couplers that build lattice links.
using d3q19::Q;
using d3q19::cx;
using d3q19::cy;
using d3q19::cz;
using d3q19::w;
using d3q19::opposite;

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

/// The rates at a node whose viscosity is `ratio` times the base one (a viscosity field,
/// core/seams.hpp NodeViscosity): nu_n = ratio nu, i.e. tau_n = 1/2 + ratio (tau - 1/2); TRT
/// (lambda > 0) keeps the magic parameter Lambda, so omega_minus follows from it; BGK (lambda = 0)
/// has omega_minus = omega_plus. ratio == 1 gives Collision::bgk(tau) or ::trt(tau, lambda) bitwise.
KOKKOS_INLINE_FUNCTION double scaled_tau(double tau, double ratio)
{
    return ratio == 1.0 ? tau : 0.5 + ratio * (tau - 0.5);
}
KOKKOS_INLINE_FUNCTION Collision scaled_collision(double tau, double lambda, double ratio)
{
    const double t = scaled_tau(tau, ratio);
    const double wp = 1.0 / t;
    return {wp, lambda > 0.0 ? 1.0 / (lambda / (t - 0.5) + 0.5) : wp};
}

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

/// TRT collision with Guo forcing, in place (eqn:lb1; eqn:lb2 equilibrium). For a pair (i, -i) with
/// s = f_i + f_-i and d = f_i - f_-i:
///   feq+ = w rho (1 + 9/2 (e.u)^2 - 3/2 u.u),  feq- = 3 w rho e.u        (the parts of eqn:lb2)
///   S+ = w [9 (e.u)(e.F) - 3 u.F],  S- = 3 w e.F                         (Guo's source, split by parity)
///   f_+-i <- (1 - w+)/2 s +- (1 - w-)/2 d + [w+ feq+ + (1 - w+/2) S+] +- [w- feq- + (1 - w-/2) S-]
/// The brackets are w [K0 + e.u (K1 e.u + K2 e.F)] and w e.V with per-node K0, K1, K2, V, and rho, j
/// come from the pair sums s and differences d: about 220 flops per node instead of 350.
KOKKOS_FORCEINLINE_FUNCTION void collide(double (&f)[Q], double fx, double fy, double fz, const Collision& c)
{
    double sum[10], dif[10];
    for_each_pair([&](auto qc) {
        constexpr int q = decltype(qc)::value;
        sum[q] = f[q] + f[q + 9];
        dif[q] = f[q] - f[q + 9];
    });
    double rho = f[0], jx = 0, jy = 0, jz = 0;
    for_each_pair([&](auto qc) {
        constexpr int q = decltype(qc)::value;
        rho += sum[q];
        if constexpr (cx[q] > 0) jx += dif[q];
        if constexpr (cx[q] < 0) jx -= dif[q];
        if constexpr (cy[q] > 0) jy += dif[q];
        if constexpr (cy[q] < 0) jy -= dif[q];
        if constexpr (cz[q] > 0) jz += dif[q];
        if constexpr (cz[q] < 0) jz -= dif[q];
    });
    const double inv = 1.0 / rho;
    const double ux = (jx + 0.5 * fx) * inv, uy = (jy + 0.5 * fy) * inv, uz = (jz + 0.5 * fz) * inv;
    const double wp = c.omega_plus, wm = c.omega_minus;
    const double sp = 1.0 - 0.5 * wp, sm = 1.0 - 0.5 * wm;
    const double usq = ux * ux + uy * uy + uz * uz, uF = ux * fx + uy * fy + uz * fz;
    const double K0 = wp * rho * (1.0 - 1.5 * usq) - 3.0 * sp * uF;
    const double K1 = 4.5 * wp * rho, K2 = 9.0 * sp;
    const double vx = 3.0 * (wm * rho * ux + sm * fx), vy = 3.0 * (wm * rho * uy + sm * fy),
                 vz = 3.0 * (wm * rho * uz + sm * fz);
    const double a = 0.5 * (1.0 - wp), b = 0.5 * (1.0 - wm);
    f[0] = (1.0 - wp) * f[0] + w[0] * K0;
    for_each_pair([&](auto qc) {
        constexpr int q = decltype(qc)::value;
        constexpr double ex = cx[q], ey = cy[q], ez = cz[q];
        const double eu = ex * ux + ey * uy + ez * uz;
        const double eF = ex * fx + ey * fy + ez * fz;
        const double ev = ex * vx + ey * vy + ez * vz;
        const double X = K0 + eu * (K1 * eu + K2 * eF);
        const double as = a * sum[q], bd = b * dif[q];
        f[q] = as + bd + w[q] * (X + ev);
        f[q + 9] = as - bd + w[q] * (X - ev);
    });
}

/// Equilibrium (eqn:lb2) for initialisation.
KOKKOS_INLINE_FUNCTION double equilibrium(int q, double rho, double ux, double uy, double uz)
{
    const double eu = cx[q] * ux + cy[q] * uy + cz[q] * uz;
    return w[q] * rho * (1.0 + 3.0 * eu + 4.5 * eu * eu - 1.5 * (ux * ux + uy * uy + uz * uz));
}

} // namespace hemoscale::fluid_lbm

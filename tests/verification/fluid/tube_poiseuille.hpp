// hemoscale — tests/verification/fluid/tube_poiseuille.hpp
/// \file
/// \brief Steady tube Poiseuille flow at N nodes across under diffusive scaling (TRT Lambda = 3/16,
/// tau = 1, u_max ~ 1/N), staircase or interpolated (Bouzidi) wall: L2 velocity error against
/// u_max (1 - r^2/R^2) on the true circle and flow-rate error. Shared by test_tube_convergence and
/// test_tube_convergence_80.
#pragma once
#include "lbm_harness.hpp"

#include "modules/fluid_lbm/d3q19.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace hemoscale::test {

using namespace hemoscale::fluid_lbm;

struct TubeError {
    double l2, flow;
};

inline TubeError tube_error(long N, bool bouzidi)
{
    const Domain d = Domain::make(Shape::Tube, 1.0, 1, N, N);
    AALattice lat(d, 1.0);
    if (bouzidi) lat.set_wall_links(tube_wall_links(d, lat));
    const double tau = 1.0, nu = (tau - 0.5) / 3.0, R = 0.5 * N;
    const double umax = 0.02 * 10.0 / N;          // diffusive scaling: Ma ~ 1/N
    const double F = 4.0 * nu * umax / (R * R);   // u = F (R^2 - r^2)/(4 nu)
    const Collision c = Collision::trt(tau, 3.0 / 16.0);
    // Slowest mode exp(-5.78 nu t / R^2) (first zero of J0 squared): decay to 1e-7 of u_max, under
    // 1/400 of the smallest L2 error measured (4.6e-5, Bouzidi at 80 nodes).
    long steps = long(16.2 * R * R / (5.78 * nu));
    steps += steps % 2;
    for (long s = 0; s < steps; ++s) lat.step(c, {F, 0, 0}, {});
    const auto m = macro(lat, {F, 0, 0});
    double e2 = 0, a2 = 0, q = 0;
    const auto n = d.nodes();
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j) {
            if (lat.solid(0, j, k)) continue;
            const auto p = d.position(0, j, k);
            const double r2 = p[1] * p[1] + p[2] * p[2];
            const double exact = umax * (1.0 - r2 / (R * R));
            e2 += (m.ux(0, j, k) - exact) * (m.ux(0, j, k) - exact);
            a2 += exact * exact;
            q += m.ux(0, j, k);
        }
    const double q_exact = pi * R * R * umax / 2.0; // flow rate of the parabola through the true circle
    return {std::sqrt(e2 / a2), std::abs(q / q_exact - 1.0)};
}


/// Spread max/min of e(N) (N/N0)^p: the error's constant against an order-p envelope. Over a range
/// N_max/N_min = r, a spread below s bounds the order between any two resolutions to p +- ln s/ln(N2/N1).
inline double envelope_spread(const std::vector<double>& N, const std::vector<double>& e, double p)
{
    double lo = 1e300, hi = 0;
    for (std::size_t i = 0; i < N.size(); ++i) {
        const double c = e[i] * std::pow(N[i] / N[0], p);
        lo = std::min(lo, c);
        hi = std::max(hi, c);
    }
    return hi / lo;
}

} // namespace hemoscale::test

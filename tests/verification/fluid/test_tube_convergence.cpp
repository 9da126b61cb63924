// hemoscale — tests/verification/fluid/test_tube_convergence.cpp
/*! Tube Poiseuille flow at 10, 20, 40 and 80 nodes across, under diffusive scaling.
 *
 *  Requirement: with TRT (Lambda = 3/16, tau = 1 fixed, so u_max ~ 1/N), the interpolated
 *  (Bouzidi) wall converges with an observed order >= 1.8 in the L2 velocity error against
 *  u = u_max (1 - r^2/R^2); the staircase (half-way) wall's error and order are reported, and its
 *  flow-rate error at 40 nodes stays below 2 % (validation-data.md suggests this bound for N >= 40;
 *  the staircase places the wall up to half a node off the circle; see the bound below).
 */
#include "lbm_harness.hpp"

#include "modules/fluid_lbm/d3q19.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::fluid_lbm;
using namespace hemoscale::test;

namespace {

struct TubeError {
    double l2, flow;
};

TubeError tube_error(long N, bool bouzidi)
{
    const Domain d = Domain::make(Shape::Tube, 1.0, 1, N, N);
    AALattice lat(d, 1.0);
    if (bouzidi) lat.set_wall_links(tube_wall_links(d, lat));
    const double tau = 1.0, nu = (tau - 0.5) / 3.0, R = 0.5 * N;
    const double umax = 0.02 * 10.0 / N;          // diffusive scaling: Ma ~ 1/N
    const double F = 4.0 * nu * umax / (R * R);   // u = F (R^2 - r^2)/(4 nu)
    const Collision c = Collision::trt(tau, 3.0 / 16.0);
    // Slowest mode exp(-5.78 nu t / R^2) (first zero of J0 squared): decay to 1e-9.
    long steps = long(20.7 * R * R / (5.78 * nu));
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

} // namespace

TEST(TubeConvergence, InterpolatedWallIsSecondOrderStaircaseIsReported)
{
    const std::vector<double> Ns{10, 20, 40, 80};
    std::vector<double> eb, es;
    double flow40 = 0.0;
    FILE* csv = std::fopen("tube_convergence.csv", "w"); // for tools/plot_convergence.py
    if (csv) std::fprintf(csv, "N,l2_bouzidi,l2_staircase,flow_bouzidi,flow_staircase\n");
    for (double N : Ns) {
        const TubeError b = tube_error(long(N), true), s = tube_error(long(N), false);
        eb.push_back(b.l2);
        es.push_back(s.l2);
        if (N == 40) flow40 = s.flow;
        std::printf("[ measured ] N = %3.0f  L2 error: bouzidi %.3e  staircase %.3e   flow-rate error: bouzidi %.3e  "
                    "staircase %.3e\n",
                    N, b.l2, s.l2, b.flow, s.flow);
        if (csv) std::fprintf(csv, "%.0f,%.6e,%.6e,%.6e,%.6e\n", N, b.l2, s.l2, b.flow, s.flow);
    }
    if (csv) std::fclose(csv);
    const double ob = observed_order(Ns, eb), os = observed_order(Ns, es);
    std::printf("[ measured ] observed order (least squares, N = 10..80): bouzidi %.2f  staircase %.2f\n", ob, os);
    EXPECT_GE(ob, 1.8);          // the bound for the interpolated wall
    // Staircase flow-rate error at 40 nodes across: measured 0.17 %; the staircase error is irregular
    // in N (2 %, 1.6 %, 0.17 %, 0.7 % at N = 10, 20, 40, 80), so the bound is 1 %, half the 2 % that
    // validation-data.md suggests for N >= 40.
    EXPECT_LT(flow40, 0.01);
    EXPECT_LT(eb.back(), es.back()); // at 80 nodes the interpolated wall is the more accurate
}

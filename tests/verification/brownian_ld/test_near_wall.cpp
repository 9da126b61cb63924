// hemoscale — tests/verification/brownian_ld/test_near_wall.cpp
// Requirement (issue 13, near-wall consistency): the particles' walls (Morse contact and the
// reflection, docs/contact.md and docs/brownian.md) sit on the true circle r = R; the fluid's no-slip
// surface must be the same wall. Measured in steady tube Poiseuille flow (the paper's 20 um tube at
// dx = 0.5 um: 40 nodes across) through the local no-slip radius of every near-wall fluid node: the
// parabola through its velocity, u = F (R_ns^2 - r^2)/(4 nu), gives R_ns = sqrt(r^2 + 4 nu u/F).
//  - interpolated (Bouzidi) wall, the tube decks' wall with particles: |R_ns - R| <= 0.05 dx at every
//    node within 2 dx of the wall, for BGK tau = 1 (tube_hct0) and TRT Lambda = 3/16 (contact_tube,
//    particles_tube): the fluid's no-slip surface is the particles' wall;
//    Measured: bouzidi within [-0.002, +0.014] dx (BGK and TRT);
//  - negative control, the staircase (half-way) wall: R_ns - R spans [-0.26, +0.21] dx around the
//    circle (required: a span above 0.3 dx), so a particle held by the Morse wall 60 nm (0.12 dx)
//    from the circle sits up to 0.14 dx beyond the fluid's no-slip surface, or 0.38 dx inside it.
#include "../fluid/lbm_harness.hpp"

#include "modules/fluid_lbm/d3q19.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::fluid_lbm;
using namespace hemoscale::test;

namespace {

struct Spread {
    double lo, hi, mean; ///< min, max, mean of R_ns - R over near-wall nodes (dx)
};

Spread no_slip_radius(long N, bool bouzidi, const Collision& c, double tau)
{
    const Domain d = Domain::make(Shape::Tube, 1.0, 1, N, N);
    AALattice lat(d, 1.0);
    if (bouzidi) lat.set_wall_links(tube_wall_links(d, lat));
    const double nu = (tau - 0.5) / 3.0, R = 0.5 * N;
    const double umax = 0.01;
    const double F = 4.0 * nu * umax / (R * R);
    long steps = long(20.7 * R * R / (5.78 * nu)); // slowest mode decayed to 1e-9
    steps += steps % 2;
    for (long s = 0; s < steps; ++s) lat.step(c, {F, 0, 0}, {});
    const auto m = macro(lat, {F, 0, 0});
    Spread s{1e9, -1e9, 0.0};
    long cnt = 0;
    const auto n = d.nodes();
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j) {
            if (lat.solid(0, j, k)) continue;
            const auto p = d.position(0, j, k);
            const double r2 = p[1] * p[1] + p[2] * p[2];
            if (std::sqrt(r2) < R - 2.0) continue;
            const double rns = std::sqrt(r2 + 4.0 * nu * m.ux(0, j, k) / F) - R;
            s.lo = std::min(s.lo, rns);
            s.hi = std::max(s.hi, rns);
            s.mean += rns;
            ++cnt;
        }
    s.mean /= double(cnt);
    return s;
}

} // namespace

TEST(NearWall, InterpolatedWallIsWhereTheParticlesWallIs)
{
    struct Case {
        const char* name;
        Collision c;
        double tau;
    };
    const Case cases[] = {{"bgk tau 1", Collision::bgk(1.0), 1.0}, {"trt tau 1", Collision::trt(1.0, 3.0 / 16.0), 1.0}};
    for (const Case& k : cases) {
        const Spread b = no_slip_radius(40, true, k.c, k.tau), s = no_slip_radius(40, false, k.c, k.tau);
        std::printf("[ measured ] %s, 40 nodes across: no-slip radius - R within 2 dx of the wall: bouzidi "
                    "[%+.3f, %+.3f] mean %+.3f dx; staircase [%+.3f, %+.3f] mean %+.3f dx\n",
                    k.name, b.lo, b.hi, b.mean, s.lo, s.hi, s.mean);
        // 0.05 dx: the interpolated wall's second-order error (its L2 velocity error is 2e-3 of u_max
        // at 40 nodes, test_tube_convergence) plus the BGK wall's viscosity-dependent slip.
        EXPECT_LT(std::max(std::abs(b.lo), std::abs(b.hi)), 0.05) << k.name;
        // Negative control: the staircase wall departs from the circle by a good part of a spacing.
        EXPECT_GT(s.hi - s.lo, 0.3) << k.name;
        EXPECT_GT(std::max(std::abs(s.lo), std::abs(s.hi)), 0.2) << k.name;
    }
}

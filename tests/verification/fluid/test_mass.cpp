// hemoscale — tests/verification/fluid/test_mass.cpp
/*! Mass conservation over long runs.
 *
 *  Requirement: with periodic boundaries and half-way bounce-back walls (resting or moving) the total
 *  mass is conserved to round-off; the interpolated (Bouzidi) wall, which is not conservative, has
 *  its drift measured and bounded.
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
constexpr long steps = 20000;
// Round-off bound: the collision conserves mass algebraically; in floating point sum(w_q feq_q)
// differs from rho by an ulp or so, with a bias that repeats every step, so the drift grows about
// linearly, ~1e-16 per step. 1e-15 per step (a few ulps) over the run separates round-off from any
// real leak (a lost population at a wall leaks >= 1e-6 per step).
constexpr double roundoff = 1e-15 * steps;
} // namespace

TEST(Mass, ConservedToRoundOffInAPeriodicBoxWithFlow)
{
    const Domain d = Domain::make(Shape::Box, 1.0, 16, 16, 16);
    AALattice lat(d, 1.0);
    // A sheared initial state plus a uniform body force (momentum grows, mass must not change).
    for (long k = 0; k < 16; ++k)
        for (long j = 0; j < 16; ++j)
            for (long i = 0; i < 16; ++i) {
                double f[Q];
                for (int q = 0; q < Q; ++q)
                    f[q] = equilibrium(q, 1.0 + 0.01 * std::sin(0.4 * i), 0.02 * std::sin(2 * pi * j / 16), 0.01, 0.0);
                lat.set_populations(i, j, k, f);
            }
    const double m0 = total_mass(lat);
    for (long s = 0; s < steps; ++s) lat.step(Collision::bgk(0.7), {1e-6, 0, 0}, {});
    const double drift = std::abs(total_mass(lat) / m0 - 1.0);
    std::printf("[ measured ] periodic box, %ld steps: relative mass change %.2e\n", steps, drift);
    EXPECT_LT(drift, roundoff);
}

TEST(Mass, ConservedToRoundOffWithHalfwayWallsResting)
{
    const Domain d = Domain::make(Shape::Tube, 1.0, 4, 20, 20);
    AALattice lat(d, 1.0);
    const double m0 = total_mass(lat);
    for (long s = 0; s < steps; ++s) lat.step(Collision::trt(0.9, 3.0 / 16.0), {1e-5, 0, 0}, {});
    const double drift = std::abs(total_mass(lat) / m0 - 1.0);
    std::printf("[ measured ] staircase tube, %ld steps: relative mass change %.2e\n", steps, drift);
    EXPECT_LT(drift, roundoff);
}

TEST(Mass, ConservedToRoundOffWithMovingWalls)
{
    const Domain d = Domain::make(Shape::Channel, 1.0, 4, 4, 16);
    AALattice lat(d, 1.0);
    lat.set_wall_velocity([](long, long j, long) { return std::array<double, 3>{j >= 17 ? 0.02 : -0.01, 0.0, 0.0}; });
    const double m0 = total_mass(lat);
    for (long s = 0; s < steps; ++s) lat.step(Collision::bgk(0.8), {0, 0, 0}, {});
    const double drift = std::abs(total_mass(lat) / m0 - 1.0);
    std::printf("[ measured ] Couette channel, %ld steps: relative mass change %.2e\n", steps, drift);
    EXPECT_LT(drift, roundoff); // tangential wall motion adds no mass: the e_x of the cut links cancel
}

TEST(Mass, InterpolatedWallDriftIsMeasuredAndCorrected)
{
    // Bouzidi's interpolation is not conservative. Measured without the correction, then with the
    // local correction (the node's rest population takes back what the interpolation added).
    double drift[2] = {0, 0};
    for (int corrected = 0; corrected < 2; ++corrected) {
        const Domain d = Domain::make(Shape::Tube, 1.0, 4, 20, 20);
        AALattice lat(d, 1.0);
        lat.set_wall_links(tube_wall_links(d, lat), corrected == 1);
        const double F = 4.0 * (0.4 / 3.0) * 0.02 / 100.0; // u_max = 0.02 at tau = 0.9
        const double m0 = total_mass(lat);
        for (long s = 0; s < steps; ++s) lat.step(Collision::trt(0.9, 3.0 / 16.0), {F, 0, 0}, {});
        drift[corrected] = total_mass(lat) / m0 - 1.0;
    }
    std::printf("[ measured ] Bouzidi tube (20 across, u_max 0.02), %ld steps: mass change %.3e uncorrected, "
                "%.3e corrected\n",
                steps, drift[0], drift[1]);
    // Uncorrected it leaks steadily (measured -2.9e-4 here, ~1.5e-8 per step at steady state: 15 %
    // over a 1e7-step paper case), which is why the correction is on by default.
    EXPECT_GT(std::abs(drift[0]), 1e-5);
    EXPECT_LT(std::abs(drift[1]), roundoff);
}

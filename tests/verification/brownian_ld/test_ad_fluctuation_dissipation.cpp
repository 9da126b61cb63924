// hemoscale — tests/verification/brownian_ld/test_ad_fluctuation_dissipation.cpp
// Requirement (issue 13): in ONE two-way run of Brownian particles pulled by a constant force, the
// drift mobility and the diffusivity both have their Stokes-Einstein values (within 2 %), so the
// Einstein relation D = kT * mobility holds; on several seeds; the uncorrected coupling fails the
// mobility half (negative control). Overdamped (the paper's integrator), correction: auto (the default).
//
// Scene: 1000 particles of 100 nm in a periodic 16^3 box (dx = 0.5 um), TRT tau = 1.8 (the decks'
// Lambda = 3/16; 2.6x fewer steps than tau = 1 for the same time), pulled along x with F = 4 kT/dx
// (cell Peclet number 4): half of them (module `up`) along +x, half (`down`) along -x, each with its
// own two-way coupler, so the net force is zero, the mean fluid stays at rest and the particles drift
// through a fluid they keep stirring (the force is spread, the flow interpolated: the coupling is
// exercised, unlike free particles, which spread nothing). Mobility = (drift_up - drift_down)/(2F).
//  - mobility = <x(t) - x(0)>/(F t) over 8000 steps, against Stokes in the periodic box,
//    (1/zeta)(1 - 2.837297 zeta/(6 pi eta L)) (Hasimoto's image term, -1.8 % here; the lattice sum of
//    ahlrichs_dunweg.cpp confirms it to 0.05 % of the fluid part at L = 16). Standard error
//    sqrt(2 D/(N t))/v = 0.33 %, so 2 % is 6 sigma.
//  - diffusivity from the transverse (y, z) mean-square displacement over windows of 10 steps,
//    against D_B = kT/zeta. Transverse, because along x the drift itself varies with the sub-grid
//    position (+-8 %) and disperses the particles; short windows, because the pulled suspension's
//    collective flow (a random sum of the other particles' Stokeslets, ~0.4 v here) adds a
//    ballistic u^2 t^2 that grows with the window: at 10 steps it is below 0.3 % (printed: the
//    ratio at 10 and 100 steps). 1.6e6 window samples: standard error 0.1 %.
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

using namespace hemoscale;

namespace {

struct Result {
    double mobility; ///< drift / (F mu_SE(L))
    double diffusivity; ///< transverse MSD / (4 t D_B), windows of 10 steps
    double diffusivity_100; ///< same, windows of 100 steps (information: the collective flow's share)
    double mean_fluid;  ///< |<u_x>| / v_SE: the balance keeps the fluid at rest
    bool corrected;
};

Result run(long seed, const char* correction)
{
    Registry reg;
    register_all(reg);
    const long N = 500, L = 16, steps = 8000, window = 10; // N per module: 1000 particles
    // T = 3.1e5 K: at 310 K a 100 nm particle diffuses 1.4e-6 dx^2 per step (Schmidt number 3e5) and
    // no affordable run measures its drift to 0.3 %. The fluid does not see T (no fluctuating
    // stress), so raising it only speeds the particles up: D = 1.4e-3 dx^2/step, Schmidt number 300,
    // still far in the regime where the fluid is steady on the particle's time scale.
    const double dx = 0.5e-6, kT = 1.380649e-23 * 3.1e5, F = 4.0 * kT / dx; // Pe_cell = F dx/kT = 4
    char text[2048];
    std::snprintf(text, sizeof text, R"(
scene: {name: fdt}
domain: {shape: box, length: 8 um, width: 8 um, height: 8 um, dx: 0.5 um}
physics: {temperature: 310000 K}
time: {steps: %ld}
modules:
  up: {type: brownian_ld, count: %ld, diameter: 100 nm, seed: %ld, external_force: [%.17g, 0, 0],
       hydrodynamics: {correction: %s}}
  down: {type: brownian_ld, count: %ld, diameter: 100 nm, seed: %ld, external_force: [%.17g, 0, 0],
         hydrodynamics: {correction: %s}}
  couple_up: {type: particle_fluid, particles: up, fluid: fluid}
  couple_down: {type: particle_fluid, particles: down, fluid: fluid}
  fluid: {type: fluid_lbm, collision: trt, tau: 1.8}
output: {snapshots: 0, series: 0, checkpoints: 0}
)",
                  steps, N, seed, F * 1e12, correction, N, seed + 1000, -F * 1e12, correction);
    Deck deck = Deck::from_string(text, "fdt.yaml");
    RunOptions o;
    o.progress = false;
    o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_fdt").string();
    Simulation sim(deck, reg, MPI_COMM_WORLD, o);
    sim.setup();
    brownian_ld::BrownianLD* mods[2] = {dynamic_cast<brownian_ld::BrownianLD*>(sim.scheduler().find("up")),
                                        dynamic_cast<brownian_ld::BrownianLD*>(sim.scheduler().find("down"))};
    const double dt = sim.units().dt();
    const double zeta = mods[0]->zeta_si(), eta = 1.2e-3, D = mods[0]->diffusivity_si();
    const double mu_se = (1.0 / zeta) * (1.0 - 2.837297 * zeta / (6.0 * pi * eta * L * dx));
    std::vector<double> x0[2], prev[2], prev100[2];
    for (int m = 0; m < 2; ++m) x0[m] = prev[m] = prev100[m] = mods[m]->unwrapped_si();
    double s10 = 0.0, s100 = 0.0;
    long n10 = 0, n100 = 0;
    auto add = [&](const std::vector<double>& x, const std::vector<double>& p, double& s, long& n) {
        for (long i = 0; i < N; ++i)
            for (int d = 1; d < 3; ++d) {
                const double dd = x[3 * i + d] - p[3 * i + d];
                s += dd * dd;
                ++n;
            }
    };
    for (long k = 1; k * window <= steps; ++k) {
        sim.advance(window);
        for (int m = 0; m < 2; ++m) {
            const auto x = mods[m]->unwrapped_si();
            add(x, prev[m], s10, n10);
            prev[m] = x;
            if (k % 10 == 0) {
                add(x, prev100[m], s100, n100);
                prev100[m] = x;
            }
        }
    }
    const double t = steps * dt;
    double drift[2] = {0, 0}, umean = 0.0;
    for (int m = 0; m < 2; ++m) {
        for (long i = 0; i < N; ++i) {
            drift[m] += prev[m][3 * i] - x0[m][3 * i];
            umean += mods[m]->fields().u(i, 0);
        }
        drift[m] /= double(N) * t;
    }
    umean = umean / (2 * N) * dx / dt; // the fluid's mean velocity at the particles, m/s
    return {0.5 * (drift[0] - drift[1]) / (F * mu_se), s10 / n10 / (2.0 * window * dt) / D,
            s100 / n100 / (2.0 * 10 * window * dt) / D, std::abs(umean) / (F * mu_se), mods[0]->corrected()};
}

} // namespace

// Measured (3 seeds, 8000 steps each; the whole binary 43 s on 2 idle cores): mobility/mu_SE = 0.9964,
// 1.0071, 1.0110; D/D_B = 1.0000, 1.0001, 0.9998. The mobility scatter (0.6 %) is about twice the
// 0.33 % standard error estimated above (the particles' collective stirring correlates their drifts),
// still a factor 2 inside the 2 % bound. Uncorrected (negative control, seed 1): 1.1306.
TEST(AhlrichsDunwegFDT, OneTwoWayRunHasStokesEinsteinMobilityAndDiffusivity)
{
    for (long seed : {1L, 2L, 3L}) {
        const Result r = run(seed, "auto");
        std::printf("[ measured ] seed %ld, corrected (default): mobility/mu_SE = %.4f, D(10 steps)/D_B = %.4f, "
                    "D(100 steps)/D_B = %.4f, fluid at the particles %.4f v\n",
                    seed, r.mobility, r.diffusivity, r.diffusivity_100, r.mean_fluid);
        EXPECT_TRUE(r.corrected) << "the default must correct a two-way 100 nm particle at dx = 0.5 um";
        EXPECT_NEAR(r.mobility, 1.0, 0.02) << "seed " << seed;    // the issue's 2 % (6 sigma, see above)
        EXPECT_NEAR(r.diffusivity, 1.0, 0.02) << "seed " << seed; // 2 % (20 sigma; bias < 0.3 %)
    }
}

TEST(AhlrichsDunwegFDT, UncorrectedCouplingFailsTheMobilityHalf)
{
    // Negative control: without the correction the drift mobility is 1/zeta + 1/(g eta dx): +13 %
    // (g = 14.29), while the diffusivity stays D_B: fluctuation-dissipation broken.
    const Result r = run(1, "none");
    std::printf("[ measured ] seed 1, uncorrected: mobility/mu_SE = %.4f, D(10 steps)/D_B = %.4f\n", r.mobility,
                r.diffusivity);
    EXPECT_FALSE(r.corrected);
    EXPECT_GT(r.mobility, 1.08);
    EXPECT_NEAR(r.diffusivity, 1.0, 0.02);
}

// hemoscale — tests/verification/brownian_ld/test_ahlrichs_dunweg.cpp
// Requirement (issue 13): the Ahlrichs-Duenweg g of the coupling is derived, not measured and reused.
// modules/brownian_ld/ahlrichs_dunweg.cpp computes the fluid's self-mobility at a trilinear point
// force by a lattice sum: the steady linearised D3Q19 TRT update with Guo forcing solved mode by mode
// in Fourier space (it shares no code with the fluid solver but the velocity set). This test pulls
// one particle two-way through a time-stepped fluid in periodic boxes and asserts
//  (a) eta mu_f(L) from the solver = the lattice sum at the same L, for BGK and TRT over the tau the
//      decks use (1.0; BGK 0.8 of the bitwise box deck; 1.8, the TRT time-step choice of docs/units.md),
//      at the cell-average (Gauss) position and on a node;
//  (b) the measured g (Hasimoto's image term 2.837297/(6 pi L) added to eta mu_f(L), the L^-3 rest
//      eliminated from L = 8 and 12) = the predicted infinite-lattice g within 0.2 %, for the decks' fluids;
//  (c) the deck gets the g of its collision: the module's g equals the lattice sum for its Lambda;
//  (d) negative control: BGK tau = 1's g (13.56) would fail (b) for the TRT fluid (g = 14.29).
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/ahlrichs_dunweg.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

using namespace hemoscale;

namespace {

constexpr double gauss_offset = 0.5 - 0.28867513459481287; // 1/2 - 1/(2 sqrt 3): the cell average
constexpr double hasimoto = 2.837297;

struct Fluid {
    const char* collision;
    double tau;
    double omega_minus() const
    {
        return std::string(collision) == "trt" ? 1.0 / (0.1875 / (tau - 0.5) + 0.5) : 1.0 / tau;
    }
    double lambda() const { return (tau - 0.5) * (1.0 / omega_minus() - 0.5); }
};

struct Measured {
    double eta_mu; ///< eta (u(x_p) - <u>)/F, lattice units
    double g;      ///< the module's g (correction: auto, two-way)
};

/// One pulled particle (noise off, 100 nm, uncorrected) at node (L/2) + offset (1, 1, 1) in a periodic box of
/// side L, steady after 4 L^2 / (6 nu) steps (slowest mode decayed to exp(-26)). The mean flow (k = 0,
/// no part of the self-mobility) grows under the net force; it is subtracted from the same velocity
/// field the coupler interpolated (the fluid's half-force velocity of the last step, with its node force).
Measured pulled(const Fluid& fl, long L, double offset, bool corrected = false)
{
    Registry reg;
    register_all(reg);
    const double um = 0.5 * L / 2.0 + 0.5 * offset;
    const double nu = (fl.tau - 0.5) / 3.0;
    const long steps = long(std::ceil(4.0 * L * L / (6.0 * nu)));
    char text[2048];
    std::snprintf(text, sizeof text, R"(
scene: {name: ad}
domain: {shape: box, length: %g um, width: %g um, height: %g um, dx: 0.5 um}
time: {steps: %ld}
modules:
  particles: {type: brownian_ld, count: 1, diameter: 100 nm, noise: false, external_force: [1e-6, 0, 0],
              placement: {region: point, point: [%.17g, %.17g, %.17g]},
              hydrodynamics: {correction: %s}}
  coupling: {type: particle_fluid}
  fluid: {type: fluid_lbm, collision: %s, tau: %g}
output: {snapshots: 0, series: 0, checkpoints: 0}
)",
                  0.5 * L, 0.5 * L, 0.5 * L, steps, um, um, um, corrected ? "auto" : "none", fl.collision, fl.tau);
    Deck deck = Deck::from_string(text, "ad.yaml");
    RunOptions o;
    o.progress = false;
    o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_ad").string();
    Simulation sim(deck, reg, MPI_COMM_WORLD, o);
    sim.setup();
    auto* ld = dynamic_cast<brownian_ld::BrownianLD*>(sim.scheduler().find("particles"));
    auto* fluid = dynamic_cast<fluid_lbm::FluidLBM*>(sim.scheduler().find("fluid"));
    const double F = sim.units().to_lattice(1e-18, dim::force);
    // u(x_p) - <u> from the velocity field the coupler interpolated (the fluid's half-force velocity
    // of the last step). Averaged over the last two steps: the point force also drives the lattice's
    // staggered mode (k = (pi, pi, pi)), which alternates sign every step around the steady value
    // (an O(eta/V) offset of either sign otherwise: 1e-3 of eta mu_f at L = 8); the lattice sum
    // gives that mode's mean.
    auto relative = [&] {
        fluid->update_macroscopic(); // every node (the coupler's step refreshed only its stencils)
        const auto& ff = fluid->fields();
        const long nodes = ff.layout.nodes();
        double mom = 0.0, mass = 0.0;
        for (long c = 0; c < nodes; ++c) {
            mom += ff.rho(c) * ff.u(c, 0);
            mass += ff.rho(c);
        }
        return std::make_pair(ld->fields().u(0, 0) - mom / mass, mass / nodes);
    };
    sim.advance(sim.total_steps() - 1);
    const auto a = relative();
    sim.advance(1);
    const auto b = relative();
    const double eta = nu * 0.5 * (a.second + b.second);
    return {eta * 0.5 * (a.first + b.first) / F, ld->g()};
}

} // namespace

TEST(AhlrichsDunweg, SolverSelfMobilityEqualsTheLatticeSum)
{
    const Fluid fluids[] = {{"bgk", 0.8}, {"bgk", 1.0}, {"bgk", 1.8}, {"trt", 1.0}, {"trt", 1.8}};
    for (const Fluid& fl : fluids) {
        const double wp = 1.0 / fl.tau, wm = fl.omega_minus();
        const double g_pred = brownian_ld::ahlrichs_dunweg_g(fl.lambda());
        // L = 8 for all; L = 12 too for the decks' fluids (BGK tau = 1, TRT), to extrapolate g.
        const bool deck_fluid = fl.tau == 1.0 || std::string(fl.collision) == "trt";
        double h[2] = {0, 0};
        for (long L : {8L, 12L}) {
            if (L == 12 && !deck_fluid) continue;
            const double sum = brownian_ld::lattice_self_mobility(wp, wm, L);
            const double solver = pulled(fl, L, gauss_offset).eta_mu;
            h[L == 12] = solver + hasimoto / (6.0 * pi * L); // 1/g + O(L^-3)
            std::printf("[ measured ] %s tau %.1f (Lambda %.4f) L = %ld: eta mu_f solver %.7f, lattice sum %.7f "
                        "(%+.1e)\n",
                        fl.collision, fl.tau, fl.lambda(), L, solver, sum, solver / sum - 1.0);
            // 1e-4: the steady state is reached to exp(-26), F = 1e-6 pN keeps the O(u^2) terms of
            // the equilibrium at ~1e-12, the staggered mode is averaged out; measured <= 2e-5. Any
            // modelling difference (another source term, the velocity without F/2, another stencil,
            // another Lambda) is >= 1e-2.
            EXPECT_NEAR(solver / sum, 1.0, 1e-4) << fl.collision << " tau " << fl.tau << " L " << L;
        }
        if (!deck_fluid) continue;
        // The measured g: Hasimoto's image term added at L = 8 and 12, the L^-3 remainder eliminated.
        const double g_meas = (1728.0 - 512.0) / (1728.0 * h[1] - 512.0 * h[0]);
        std::printf("[ measured ] %s tau %.1f: g measured (L = 8, 12 extrapolated) %.4f, predicted %.4f (%+.3f %%)\n",
                    fl.collision, fl.tau, g_meas, g_pred, 100.0 * (g_meas / g_pred - 1.0));
        // 0.2 %: the residual of the two-box extrapolation (the lattice sum's own L = 8, 12 estimate is
        // within 0.05 % of its L = 32, 48 one; the higher powers of 1/L make the rest).
        EXPECT_NEAR(g_meas / g_pred, 1.0, 0.002) << fl.collision << " tau " << fl.tau;
        if (std::string(fl.collision) == "trt") {
            // Negative control: the BGK tau = 1 g used before for every deck is 5 % off for TRT.
            EXPECT_GT(std::abs(g_meas / brownian_ld::ahlrichs_dunweg_g(0.25) - 1.0), 0.02);
        }
    }
}

TEST(AhlrichsDunweg, OnANodeTooAndTheLatticeSumDependsOnLambdaOnly)
{
    // The sub-grid position matters (g = 7.03 on a node, 18.24 at a centre for BGK tau = 1): the
    // lattice sum must match the solver at a node as well, not only on average.
    const Fluid fl{"bgk", 1.0};
    const double solver = pulled(fl, 8, 0.0).eta_mu;
    const double sum = brownian_ld::lattice_self_mobility(1.0, 1.0, 8, 0.0);
    std::printf("[ measured ] bgk tau 1 on a node, L = 8: eta mu_f solver %.6f, lattice sum %.6f (%+.1e)\n", solver,
                sum, solver / sum - 1.0);
    EXPECT_NEAR(solver / sum, 1.0, 1e-4);
    // TRT at fixed Lambda: the steady Stokes solution scaled by nu is the same for every tau.
    const double a = brownian_ld::lattice_self_mobility(1.0 / 0.8, 1.0 / (0.1875 / 0.3 + 0.5), 12);
    const double b = brownian_ld::lattice_self_mobility(1.0 / 1.8, 1.0 / (0.1875 / 1.3 + 0.5), 12);
    EXPECT_NEAR(a / b, 1.0, 1e-10);
}

TEST(AhlrichsDunweg, TheDeckUsesTheGOfItsCollision)
{
    // correction: auto, two-way: the module takes g from the coupled fluid's Lambda.
    for (const Fluid& fl : {Fluid{"bgk", 1.0}, Fluid{"trt", 1.8}, Fluid{"bgk", 1.8}}) {
        const Measured m = pulled(fl, 4, 0.0, true);
        const double g = brownian_ld::ahlrichs_dunweg_g(fl.lambda());
        std::printf("[ measured ] %s tau %.1f: module g %.4f, lattice sum %.4f\n", fl.collision, fl.tau, m.g, g);
        EXPECT_NEAR(m.g / g, 1.0, 1e-9); // Lambda from (tau - 1/2)^2 or from omega-: last-bit differences
    }
    EXPECT_NEAR(brownian_ld::ahlrichs_dunweg_g(0.25), 13.558, 1e-3);   // BGK tau = 1 (docs/brownian.md)
    EXPECT_NEAR(brownian_ld::ahlrichs_dunweg_g(0.1875), 14.290, 1e-3); // TRT, Lambda = 3/16
}

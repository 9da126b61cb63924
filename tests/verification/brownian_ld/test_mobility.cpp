// hemoscale — tests/verification/brownian_ld/test_mobility.cpp
// Requirement (issue 6, first step of the Ahlrichs-Duenweg study): in two-way coupling a pulled
// particle drags the fluid, so its drift mobility is 1/zeta + mu_f with mu_f = u(x_p) - <u> per unit
// force. In a periodic box of side L (lattice units) the point force's self-mobility follows
// Hasimoto, eta mu_f(L) = 1/g - 2.837/(6 pi L): the test measures mu_f for L = 8..16 at a node and at
// a cell centre, checks the 1/L slope against Hasimoto's, and prints the extrapolated g
// (validation-data.md §5 quotes g ~ 25 for Ahlrichs & Duenweg's scheme, unconfirmed).
#include "core/deck.hpp"
#include "coupling/particle_fluid/particle_fluid.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>

using namespace hemoscale;

namespace {

/// One pulled particle (noise off) in a periodic box of side L (lattice units) at node coordinates
/// (p, p, p) + offset: eta (u(x_p) - <u>) / F (the fluid's self-mobility) and, for the particle,
/// zeta (v_p - <u>) / F (its drift relative to the mean fluid in units of F/zeta).
struct Pulled {
    double fluid, drift;
};

Pulled pulled(long L, double offset, const std::string& extra = "", const std::string& dp = "100 nm")
{
    Registry reg;
    register_all(reg);
    const double um = 0.5 * L / 2.0 + 0.5 * offset; // the node L/2 (0.5 um spacing), plus the offset
    char text[2048];
    std::snprintf(text, sizeof text, R"(
scene: {name: mobility}
domain: {shape: box, length: %g um, width: %g um, height: %g um, dx: 0.5 um}
time: {steps: %ld}
modules:
  particles: {type: brownian_ld, count: 1, diameter: %s, noise: false, external_force: [1e-6, 0, 0],
              placement: {region: point, point: [%.17g, %.17g, %.17g]} %s}
  coupling: {type: particle_fluid}
  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0}
output: {snapshots: 0, series: 0, checkpoints: 0}
)",
                  0.5 * L, 0.5 * L, 0.5 * L, 8 * L * L, dp.c_str(), um, um, um, extra.c_str());
    Deck deck = Deck::from_string(text, "mobility.yaml");
    RunOptions o;
    o.progress = false;
    o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_mobility").string();
    Simulation sim(deck, reg, MPI_COMM_WORLD, o);
    sim.setup();
    auto* ld = dynamic_cast<brownian_ld::BrownianLD*>(sim.scheduler().find("particles"));
    // 8 L^2 steps: the slowest mode decays as exp(-4 pi^2 nu t / L^2) = exp(-53).
    const auto x0 = ld->unwrapped_si();
    sim.advance(sim.total_steps() - 1);
    const auto x1 = ld->unwrapped_si();
    sim.advance(1);
    const auto x2 = ld->unwrapped_si();
    auto* fluid = dynamic_cast<fluid_lbm::FluidLBM*>(sim.scheduler().find("fluid"));
    fluid->update_macroscopic();
    const auto& ff = fluid->fields();
    const long nodes = ff.layout.nodes();
    double mom = 0.0, mass = 0.0;
    for (long c = 0; c < nodes; ++c) {
        mom += ff.rho(c) * ff.u(c, 0);
        mass += ff.rho(c);
    }
    const double F = sim.units().to_lattice(1e-18, dim::force), eta = (1.0 - 0.5) / 3.0 * mass / nodes;
    const double zeta = sim.units().to_lattice(ld->zeta_si(), {0, 1, -1, 0});
    // The particle's velocity over the last step (lattice units: dx per step), from its displacement.
    const double vp = (x2[0] - x1[0]) / 0.5e-6;
    (void)x0;
    return {eta * (ld->fields().u(0, 0) - mom / mass) / F, zeta * (vp - mom / mass) / F};
}

double fluid_mobility(long L, double offset) { return pulled(L, offset).fluid; }

/// Least squares of m = A + B/L.
std::pair<double, double> fit_inverse_L(const long* Ls, const double* m, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
        const double x = 1.0 / Ls[i];
        sx += x; sy += m[i]; sxx += x * x; sxy += x * m[i];
    }
    const double B = (n * sxy - sx * sy) / (n * sxx - sx * sx), A = (sy - B * sx) / n;
    return {A, B};
}

// The point force's self-mobility mu_f(X) = sum_ij w_i(X) G_ij w_j(X) is, inside a cell, a polynomial
// of degree <= 2 in each coordinate (two trilinear weights), so the 2-point Gauss rule per axis gives
// its exact cell average, and the 8 Gauss points (1/2 +- 1/(2 sqrt 3) per axis) are images of one
// another under the lattice's reflections: the position average is mu_f at one Gauss point.
constexpr double gauss_offset = 0.5 - 0.28867513459481287; // 1/2 - 1/(2 sqrt 3)

} // namespace

TEST(Mobility, PulledParticleDragsTheFluidAsHasimotoSays)
{
    const long Ls[] = {8, 10, 12, 16};
    for (double off : {0.0, 0.5, gauss_offset}) {
        double m[4];
        for (int i = 0; i < 4; ++i) m[i] = fluid_mobility(Ls[i], off);
        // Least squares of m = A + B/L.
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (int i = 0; i < 4; ++i) {
            const double x = 1.0 / Ls[i];
            sx += x; sy += m[i]; sxx += x * x; sxy += x * m[i];
        }
        const double B = (4 * sxy - sx * sy) / (4 * sxx - sx * sx), A = (sy - B * sx) / 4;
        const double hasimoto = -2.837 / (6.0 * pi);
        std::printf("[ measured ] offset %.4f dx: eta mu_f(L=8,10,12,16) = %.5f %.5f %.5f %.5f; 1/L slope %.4f "
                    "(Hasimoto %.4f); g = 1/A = %.2f\n",
                    off, m[0], m[1], m[2], m[3], B, hasimoto, 1.0 / A);
        // 10 %: finite-size terms beyond 1/L (O(L^-3)) and the regularised force at L = 8.
        EXPECT_NEAR(B / hasimoto, 1.0, 0.10) << "offset " << off;
        EXPECT_GT(A, 0.0);
    }
}

TEST(Mobility, CorrectedPulledParticleDriftsAtFOverZeta)
{
    // Requirement (issue 6): with the Ahlrichs-Duenweg correction the pulled particle's velocity is
    // within 2 % of F/zeta, two-way, for both integrators. Its drift relative to the mean fluid in a
    // box of side L is F (1/zeta_in + mu_f(L)); extrapolated to 1/L -> 0 it is F/zeta exactly when
    // the deck's g equals the fluid's. mu_f depends on the sub-grid position (g = 7 at a node, 18 at
    // a cell centre: with the cell-average g = 13.6 a single 200 nm particle at a node drifts
    // 1 + 3.77 (1/7.04 - 1/13.6) = 1.26 F/zeta, at a centre 0.93 F/zeta, from the g values of the test above), so the requirement holds for the position average (an ensemble of
    // particles uniformly in a cell), evaluated exactly at the Gauss point (see gauss_offset).
    // Negative control (by hand, docs/brownian.md): with g = 10.4 instead of the measured 13.6 the
    // extrapolated drift was 0.915, outside the band.
    // 200 nm at dx = 0.5 um: zeta/(eta dx) = 3.8, so 2 % on the drift pins 1/g to 0.005 (g to 5 %).
    const long Ls[] = {8, 12, 16};
    for (const char* integ : {"overdamped", "inertial"}) {
        const std::string extra = std::string(", integrator: ") + integ + ", hydrodynamics: {correction: ahlrichs_dunweg}";
        double d[3];
        for (int i = 0; i < 3; ++i) d[i] = pulled(Ls[i], gauss_offset, extra, "200 nm").drift;
        const auto [A, B] = fit_inverse_L(Ls, d, 3);
        std::printf("[ measured ] %s, corrected, cell average: zeta v/F at L = 8, 12, 16: %.4f %.4f %.4f -> %.4f at 1/L = 0\n",
                    integ, d[0], d[1], d[2], A);
        EXPECT_NEAR(A, 1.0, 0.02) << integ; // the issue's 2 %
    }
}

TEST(Mobility, CorrectedFreeParticlesDiffuseAtStokesEinstein)
{
    // Requirement (issue 6): with the correction the free particle's diffusivity is within 3 % of
    // D_B, two-way. Inertial only: a free overdamped particle spreads nothing, so the fluid stays at
    // rest and the run would test nothing of the coupling; the overdamped corrected branch is tested
    // with pulled particles, drift and diffusion in one run, in test_ad_fluctuation_dissipation.cpp. The noise is set for that (overdamped: amplitude from zeta;
    // inertial: temperature kT zeta_in/zeta in the OU step at friction zeta_in). 1e4 particles:
    // the standard error of MSD/(6t) is sqrt(2/(3N)) = 0.8 %, so 3 % is 3.7 sigma. The inertial
    // MSD is 6 D [t - (1 - e^{-gamma t})/gamma], with 1/gamma = m/zeta_in far below one step here.
    for (const char* integ : {"inertial"}) {
        Registry reg;
        register_all(reg);
        const std::string text = std::string(R"(
scene: {name: free}
domain: {shape: box, length: 8 um, width: 8 um, height: 8 um, dx: 0.5 um}
time: {steps: 50}
modules:
  particles: {type: brownian_ld, count: 10000, diameter: 200 nm, integrator: )") + integ + R"(,
              hydrodynamics: {correction: ahlrichs_dunweg}}
  coupling: {type: particle_fluid}
  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0}
output: {snapshots: 0, series: 0, checkpoints: 0}
)";
        Deck deck = Deck::from_string(text, "free.yaml");
        RunOptions o;
        o.progress = false;
        o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_free").string();
        Simulation sim(deck, reg, MPI_COMM_WORLD, o);
        sim.setup();
        auto* ld = dynamic_cast<brownian_ld::BrownianLD*>(sim.scheduler().find("particles"));
        sim.advance(sim.total_steps());
        ASSERT_TRUE(ld->corrected());
        ASSERT_GT(ld->input_zeta_si(), 1.3 * ld->zeta_si()) << "the correction must raise the input friction";
        const auto x = ld->unwrapped_si(), x0 = ld->initial_si();
        double msd = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i) msd += (x[i] - x0[i]) * (x[i] - x0[i]);
        msd /= double(ld->count());
        const double t = sim.total_steps() * sim.units().dt();
        const double ratio = msd / (6.0 * t) / ld->diffusivity_si();
        std::printf("[ measured ] %s, corrected, two-way: MSD/(6t)/D_B = %.4f (zeta_in/zeta = %.3f)\n", integ, ratio,
                    ld->input_zeta_si() / ld->zeta_si());
        EXPECT_NEAR(ratio, 1.0, 0.03) << integ;
    }
}

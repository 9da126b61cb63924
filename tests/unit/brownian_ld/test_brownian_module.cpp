// hemoscale — tests/unit/brownian_ld/test_brownian_module.cpp
// Requirements (issue 6): counter-based random numbers depend only on (seed, id, step, sub-step,
// purpose); the exact OU coefficients match their closed form on both sides of the series switch;
// seeding stays inside 2r/d_v <= fraction; bad decks stop with the key; hard cases (10 nm at 310 K,
// 2.5 um released touching the wall) never leave the domain, never end in the wall, never NaN;
// a checkpoint restarts bitwise.
#include "core/checkpoint.hpp"
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

using namespace hemoscale;
using namespace hemoscale::brownian_ld;

namespace {

struct LdRun {
    Registry reg;
    std::unique_ptr<Deck> deck;
    std::unique_ptr<Simulation> sim;
    BrownianLD* ld = nullptr;
    explicit LdRun(const std::string& text, const std::string& out = "hemoscale_ld_unit")
    {
        register_all(reg);
        deck = std::make_unique<Deck>(Deck::from_string(text, "ld.yaml"));
        RunOptions o;
        o.progress = false;
        o.out_dir = (std::filesystem::temp_directory_path() / out).string();
        sim = std::make_unique<Simulation>(*deck, reg, MPI_COMM_WORLD, o);
        sim->setup();
        ld = dynamic_cast<BrownianLD*>(sim->scheduler().find("particles"));
    }
};

std::string tube_deck(const std::string& particles, const std::string& dt, long steps)
{
    return "scene: {name: ld}\n"
           "domain: {shape: tube, diameter: 10 um, length: 10 um, dx: 0.5 um}\n"
           "time: {steps: " + std::to_string(steps) + ", dt: " + dt + "}\n"
           "modules:\n  particles: {type: brownian_ld, " + particles + "}\n"
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

} // namespace

TEST(BrownianModule, PhiloxDependsOnlyOnItsKey)
{
    double a[4], b[4], c[4];
    uniforms4(7, 12, 3, 0, Purpose::Noise, a);
    uniforms4(7, 12, 3, 0, Purpose::Noise, b);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(a[i], b[i]);
    uniforms4(7, 13, 3, 0, Purpose::Noise, c); // another particle
    EXPECT_NE(a[0], c[0]);
    uniforms4(7, 12, 3, 1, Purpose::Noise, c); // another sub-step
    EXPECT_NE(a[0], c[0]);
    uniforms4(7, 12, 3, 0, Purpose::Seed, c); // another purpose
    EXPECT_NE(a[0], c[0]);
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(a[i] > 0.0 && a[i] < 1.0);
}

TEST(BrownianModule, OrnsteinUhlenbeckCoefficients)
{
    // Closed form in long double against the series / double form, around the switch y = 1e-2.
    for (double y : {1e-4, 5e-3, 0.0099, 0.0101, 0.3, 5.0, 50.0}) {
        const OUCoefficients c = ou_coefficients(2.0, y / 2.0);
        const long double Y = y, E = std::exp(-Y);
        const long double sxx = (2 * Y - 3 + 4 * E - E * E) / 4.0L;
        // Long-double closed form is good to ~1e-19/y^3 relative: 1e-6 at y = 1e-4 (the series' own error
        // there is 1e-13), 1e-10 elsewhere.
        const double tol = y < 1e-3 ? 1e-6 : 1e-10;
        EXPECT_NEAR(c.s_xx / double(sxx), 1.0, tol) << "y = " << y;
        EXPECT_NEAR(c.s_vv, double(1 - E * E), 1e-15);
        EXPECT_NEAR(c.s_xv, double((1 - E) * (1 - E) / 2.0L), 1e-15);
        EXPECT_GE(c.s_xx * c.s_vv - c.s_xv * c.s_xv, 0.0) << "covariance must be positive semi-definite";
    }
}

TEST(BrownianModule, SeedingStaysInsideTheFraction)
{
    LdRun r(tube_deck("count: 5000, diameter: 100 nm, placement: {region: uniform, radius_fraction: 0.6}", "1e-4 s", 1));
    const auto x = r.ld->unwrapped_si();
    double rmax = 0.0, mean_r2 = 0.0;
    const auto o = r.sim->domain().origin();
    for (long i = 0; i < r.ld->count(); ++i) {
        const double y = x[3 * i + 1] + o[1], z = x[3 * i + 2] + o[2], rr = std::hypot(y, z);
        rmax = std::max(rmax, rr);
        mean_r2 += rr * rr / r.ld->count();
    }
    EXPECT_LE(rmax, 0.6 * 5e-6 * (1 + 1e-12));
    // Uniform in the disc: <r^2> = rmax^2/2; 5000 samples give a 1.1 % standard error, 5 % is 4.5 sigma.
    EXPECT_NEAR(mean_r2 / (0.5 * 9e-12), 1.0, 0.05);
}

TEST(BrownianModule, BadDecksNameTheKey)
{
    auto msg = [](const std::string& text) {
        try {
            LdRun r(text);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(msg(tube_deck("count: 10, diameter: 12 um", "1e-4 s", 1)).find("does not fit"), std::string::npos);
    EXPECT_NE(msg(tube_deck("count: 10, diameter: 2.5 um, placement: {radius_fraction: 0.9}", "1e-4 s", 1))
                  .find("would overlap the wall"),
              std::string::npos);
    EXPECT_NE(msg(tube_deck("count: 10, placement: {region: point}", "1e-4 s", 1)).find("needs placement.point"),
              std::string::npos);
    EXPECT_NE(msg(tube_deck("count: 10, placement: {region: point, point: [0, 4.99, 0]}", "1e-4 s", 1))
                  .find("overlaps the wall"),
              std::string::npos);
    EXPECT_NE(msg(tube_deck("count: 10, diameter: -1 nm", "1e-4 s", 1)).find("diameter"), std::string::npos);
}

TEST(BrownianModule, HardCasesStayInTheFluid)
{
    // 10 nm at 310 K, dt = 1e-4 s: a Brownian step sqrt(2 D dt) = 87 nm per axis, many per wall hit.
    {
        LdRun r(tube_deck("count: 4000, diameter: 10 nm, placement: {radius_fraction: 0.99}", "1e-4 s", 500));
        r.sim->advance(500);
        const auto [clear, nan] = r.ld->wall_clearance();
        EXPECT_EQ(nan, 0);
        EXPECT_GE(clear, -1e-12 * 0.5e-6); // the centre is never closer than d_p/2 to the wall (round-off)
    }
    // 2.5 um released touching the wall (file), pushed into it by an external force.
    const std::string csv = (std::filesystem::temp_directory_path() / "hemoscale_ld_touching.csv").string();
    {
        std::ofstream f(csv);
        f.precision(17);
        f << "x_um, y_um, z_um\n";
        for (int i = 0; i < 64; ++i) {
            const double th = 2 * pi * i / 64.0, rr = 5.0 - 1.25;
            f << 0.15 * i << ", " << rr * std::cos(th) << ", " << rr * std::sin(th) << "\n";
        }
    }
    LdRun r(tube_deck("diameter: 2.5 um, placement: {region: file, file: " + csv + "}, external_force: [0, 0.05, 0]",
                      "1e-2 s", 300));
    EXPECT_EQ(r.ld->count(), 64);
    r.sim->advance(300);
    const auto [clear, nan] = r.ld->wall_clearance();
    EXPECT_EQ(nan, 0);
    EXPECT_GE(clear, -1e-12 * 0.5e-6);
    const auto x = r.ld->fields().x;
    for (long i = 0; i < r.ld->count(); ++i) {
        EXPECT_GE(x(i, 0), 0.0);
        EXPECT_LT(x(i, 0), double(r.sim->domain().nodes()[0])); // wrapped into the periodic length
    }
}

TEST(BrownianModule, CheckpointRestartsBitwise)
{
    const std::string deck = tube_deck("count: 300, diameter: 50 nm, integrator: inertial", "1e-8 s", 40);
    std::uint64_t straight = 0;
    std::string ckpt;
    {
        LdRun r(deck, "hemoscale_ld_ckpt_a");
        r.sim->advance(20);
        ckpt = r.sim->write_checkpoint();
        r.sim->advance(20);
        straight = r.ld->state_hash();
    }
    LdRun r(deck, "hemoscale_ld_ckpt_b");
    r.sim->restart(ckpt);
    EXPECT_EQ(r.sim->steps_done(), 20);
    r.sim->advance(20);
    EXPECT_EQ(r.ld->state_hash(), straight);
}

TEST(BrownianModule, AhlrichsDuenwegCorrectionOnlyWhereItExists)
{
    // 1/zeta_in = 1/zeta - 1/(g eta dx) needs zeta < g eta dx, i.e. d_p < g dx/(3 pi) = 0.72 um at
    // dx = 0.5 um and g = 13.6 (given in the deck: no fluid here): 200 nm is corrected (zeta_in/zeta =
    // 1/(1 - 3 pi 0.4/13.6) = 1.384), 1 um is not (it runs uncorrected, with the warning; the friction
    // stays zeta). The choice is made at the first step (g may need the coupled fluid).
    LdRun small(tube_deck("count: 4, diameter: 200 nm, hydrodynamics: {correction: ahlrichs_dunweg, g: 13.6}", "1e-4 s", 1));
    small.sim->advance(1);
    EXPECT_TRUE(small.ld->corrected());
    EXPECT_NEAR(small.ld->input_zeta_si() / small.ld->zeta_si(), 1.0 / (1.0 - 3.0 * M_PI * 0.4 / 13.6), 1e-12);
    LdRun big(tube_deck("count: 4, diameter: 1 um, hydrodynamics: {correction: ahlrichs_dunweg, g: 13.6}", "1e-4 s", 1));
    big.sim->advance(1);
    EXPECT_FALSE(big.ld->corrected());
    EXPECT_EQ(big.ld->input_zeta_si(), big.ld->zeta_si());
    // auto (the default) without a two-way coupler: nothing to correct.
    LdRun off(tube_deck("count: 4, diameter: 200 nm", "1e-4 s", 1));
    off.sim->advance(1);
    EXPECT_FALSE(off.ld->corrected());
    EXPECT_EQ(off.ld->input_zeta_si(), off.ld->zeta_si());
    // Asked for without a coupler or a g: a clear error, not a silent guess.
    EXPECT_THROW(
        {
            LdRun bad(tube_deck("count: 4, diameter: 200 nm, hydrodynamics: {correction: ahlrichs_dunweg}", "1e-4 s", 1));
            bad.sim->advance(1);
        },
        Error);
}

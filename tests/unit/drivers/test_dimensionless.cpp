// hemoscale — tests/unit/drivers/test_dimensionless.cpp
// Requirement (issue 13, docs/units.md): the paper's dimensionless numbers Ca = mu gamma_w a_RBC / G,
// Pe = 3 pi mu gamma_w d_p a_RBC^2 / kT, d_v* = a_RBC / d_v, d_p* = d_p / a_RBC (a_RBC = 2.9 um,
// the paper's effective hydrodynamic radius) are computed from the deck and reported by `info` and
// in the output attributes; checked against hand values for the paper's 20 um case.
#include "core/deck.hpp"
#include "core/module.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "tests/support/scene.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

using namespace hemoscale;

namespace {

// The paper's 20 um case (its Setup: 1000 1/s, 1.2 cP, 310 K, 100 nm particles).
std::string deck(const std::string& extra)
{
    return "scene: {name: dimensionless}\n"
           "domain: {shape: tube, diameter: 20 um, length: 10 um, dx: 0.5 um}\n"
           "physics: {temperature: 310 K, viscosity: 1.2 cP}\n"
           "time: {steps: 10}\n"
           "modules:\n"
           "  fluid: {type: fluid_lbm, drive: {wall_shear_rate: 1000 1/s}}\n"
           "  particles: {type: brownian_ld, count: 10, diameter: 100 nm}\n" +
           extra + "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

Report report_of(const std::string& text)
{
    // Not set up: the numbers come from the deck and the modules' parameters alone.
    return test_support::SceneRun(text, "hemoscale_dimensionless", false, "dimensionless.yaml").sim->report();
}

double value(const Report& r, const std::string& name)
{
    const auto* it = r.find("dimensionless", name);
    EXPECT_NE(it, nullptr) << "dimensionless." << name << " not reported";
    return it ? it->value : -1.0;
}

} // namespace

TEST(Dimensionless, PaperTwentyMicronCaseWithoutCells)
{
    const Report r = report_of(deck(""));
    // Ca = 1.2e-3 Pa s * 1000 1/s * 2.9e-6 m / 6.3e-6 N/m = 3.48e-6 / 6.3e-6 = 0.55238 (the paper's
    // Ca_G = 0.55); G is the paper's 6.3 uN/m because the scene has no cells. Tolerance 1e-4
    // relative: the inputs are exact decimals, only rounding differs.
    EXPECT_NEAR(value(r, "Ca"), 0.552381, 0.552381 * 1e-4);
    EXPECT_DOUBLE_EQ(value(r, "G"), 6.3e-6);
    // d_v* = a_RBC / d_v = 2.9 / 20 = 0.145 (the paper's range 0.07-0.29; 20 um is its middle case).
    EXPECT_NEAR(value(r, "dv_star"), 0.145, 1e-12);
    // d_p* = d_p / a_RBC = 0.1 / 2.9 = 0.034483 (the paper's range 0.003-0.86).
    EXPECT_NEAR(value(r, "dp_star"), 0.0344828, 1e-6);
    // Pe = 3 pi mu gamma_w d_p a^2 / kT
    //    = 3 * 3.14159 * 1.2e-3 * 1000 * 1e-7 * (2.9e-6)^2 / (1.380649e-23 * 310)
    //    = 9.51149e-18 / 4.28001e-21 = 2222.30; tolerance 1e-4 relative (hand arithmetic to 6 digits).
    EXPECT_NEAR(value(r, "Pe"), 2222.30, 2222.30 * 1e-4);
}

TEST(Dimensionless, ShearModulusIsTheCellsWhenThereAreCells)
{
    // Negative control for the source of G: cells of 4.2 uN/m give Ca = 3.48e-6 / 4.2e-6 = 0.82857,
    // not the paper's 0.552; the other numbers do not depend on G.
    const Report r = report_of(deck("  cells: {type: membrane_sl, shear_modulus: 4.2 uN/m}\n"));
    EXPECT_NEAR(value(r, "Ca"), 0.828571, 0.828571 * 1e-4);
    EXPECT_DOUBLE_EQ(value(r, "G"), 4.2e-6);
    EXPECT_NEAR(value(r, "dv_star"), 0.145, 1e-12);
}

TEST(Dimensionless, LeftOutWithoutParticlesOrWithoutDrive)
{
    // No particles: no d_p, so no Pe and no d_p*; Ca and d_v* stay.
    const std::string no_particles =
        "scene: {name: d}\ndomain: {shape: tube, diameter: 20 um, length: 10 um, dx: 0.5 um}\ntime: {steps: 10}\n"
        "modules:\n  fluid: {type: fluid_lbm, drive: {wall_shear_rate: 1000 1/s}}\noutput: {snapshots: 0}\n";
    const Report a = report_of(no_particles);
    EXPECT_NE(a.find("dimensionless", "Ca"), nullptr);
    EXPECT_EQ(a.find("dimensionless", "Pe"), nullptr);
    EXPECT_EQ(a.find("dimensionless", "dp_star"), nullptr);
    // A box without a drive has no wall shear rate: nothing is reported rather than a zero Ca.
    const std::string box = "scene: {name: d}\ndomain: {shape: box, length: 4 um, height: 4 um, width: 4 um, dx: 0.5 um}\n"
                            "time: {steps: 10}\nmodules:\n  fluid: {type: fluid_lbm}\noutput: {snapshots: 0}\n";
    EXPECT_EQ(report_of(box).find("dimensionless", "Ca"), nullptr);
}

TEST(Dimensionless, FormulaAgainstHandValues)
{
    DimensionlessInput in;
    in.viscosity = 1.2e-3;
    in.wall_shear_rate = 1000;
    in.kT = 1.380649e-23 * 310;
    in.particle = 1e-7;
    in.vessel = 40e-6;
    const Dimensionless d = dimensionless_numbers(in);
    EXPECT_NEAR(d.ca, 0.552381, 1e-5);        // as above
    EXPECT_NEAR(d.dv_star, 2.9 / 40.0, 1e-12); // the paper's 40 um case: 0.0725 ("0.073")
    EXPECT_NEAR(d.pe, 2222.30, 0.23);
}

namespace {

/// The number `hemoscale info` prints on its line "  dimensionless Ca <value> ...", or -1.
double printed(const std::string& info, const std::string& name)
{
    std::istringstream in(info);
    for (std::string line; std::getline(in, line);) {
        std::istringstream w(line);
        std::string group, key;
        double v = 0;
        if (w >> group >> key >> v && group == "dimensionless" && key == name) return v;
    }
    ADD_FAILURE() << "info prints no dimensionless " << name << ":\n" << info;
    return -1.0;
}

/// `hemoscale info` of inputs/capsule_shear.yaml with `sets` applied (as --set), or of `text`.
std::string info_of(const std::vector<std::string>& sets, const std::string& text = "")
{
    Registry reg;
    register_all(reg);
    Deck deck = text.empty() ? Deck::load(std::string(HEMOSCALE_SOURCE_DIR) + "/inputs/capsule_shear.yaml")
                             : Deck::from_string(text, "rbc_shear.yaml");
    for (const auto& s : sets) deck.set(s);
    RunOptions o;
    o.progress = false;
    Simulation sim(deck, reg, MPI_COMM_WORLD, o);
    return sim.info(false);
}

} // namespace

TEST(Dimensionless, CapsuleInShearBetweenMovingWalls)
{
    // Requirement (issue 14): for a channel sheared by moving walls the shear rate is
    // (U_top - U_bottom)/H and, for a spherical capsule, a is its radius. By hand from
    // inputs/capsule_shear.yaml: mu = 1.2e-3 Pa s (physics default 1.2 cP), U = +-0.08 m/s,
    // H = 16 um: gamma = 0.16 / 16e-6 = 1e4 1/s; a = mesh.radius = 3 um; G_s = 720 uN/m:
    // Ca = 1.2e-3 * 1e4 * 3e-6 / 720e-6 = 0.05. Tolerance 1e-5 relative: info prints 6 digits.
    const double mu = 1.2e-3, gamma = (0.08 - (-0.08)) / 16e-6, a = 3e-6, gs = 720e-6;
    const std::string info = info_of({});
    EXPECT_NEAR(printed(info, "Ca"), mu * gamma * a / gs, 0.05 * 1e-5) << info;
    EXPECT_NEAR(printed(info, "shear_rate"), gamma, gamma * 1e-5);
    EXPECT_NEAR(printed(info, "a_RBC"), a, a * 1e-5);
    EXPECT_NE(info.find("shear_rate_source: Couette, moving walls (U_top - U_bottom)/H"), std::string::npos) << info;
    EXPECT_NE(info.find("a_source: sphere radius of membrane cells"), std::string::npos) << info;

    // Negative controls. One wall still (U_top = 0.08, U_bottom = 0): gamma = 5e3 1/s, Ca = 0.025,
    // which the larger wall speed over the half height (2U/H = 1e4) would not give.
    EXPECT_NEAR(printed(info_of({"modules.fluid.walls.bottom_velocity=0 m/s"}), "Ca"), mu * 5e3 * a / gs, 0.025 * 1e-5);
    // Red blood cells instead of the sphere: the paper's a_RBC = 2.9 um, Ca = 0.0483333.
    const std::string rbc = info_of(
        {}, "scene: {name: rbc_shear}\n"
            "domain: {shape: channel, length: 16 um, height: 16 um, width: 16 um, dx: 0.5 um}\n"
            "time: {steps: 10}\n"
            "modules:\n"
            "  fluid: {type: fluid_lbm, walls: {top_velocity: 0.08 m/s, bottom_velocity: -0.08 m/s}}\n"
            "  cells: {type: membrane_sl, cells: {centres: [8, 0, 8]}, shear_modulus: 720 uN/m}\n"
            "output: {snapshots: 0, series: 0, checkpoints: 0}\n");
    EXPECT_NEAR(printed(rbc, "Ca"), mu * gamma * 2.9e-6 / gs, 0.0483333 * 1e-5) << rbc;
    EXPECT_NE(rbc.find("a_source: paper (a_RBC = 2.9 um)"), std::string::npos) << rbc;
    // A larger sphere, radius 4 um: Ca = 0.0666667 (a is the deck's radius, not a constant).
    EXPECT_NEAR(printed(info_of({"modules.cells.mesh.radius=4 um"}), "Ca"), mu * gamma * 4e-6 / gs, 0.0666667 * 1e-5);
}

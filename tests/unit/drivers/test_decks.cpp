// hemoscale — tests/unit/drivers/test_decks.cpp
// Requirement: malformed or out-of-range decks stop with a message naming the file, the line and
// the key, and saying what is wrong; the default scene's derived numbers equal hand-computed values.
#include "core/deck.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

using namespace hemoscale;

namespace {

const char* base_deck = R"(scene:
  name: t
domain:
  shape: tube
  diameter: 20 um
  length: 10 um
  dx: 0.5 um
time:
  steps: 10
modules:
  fluid:
    type: fluid_lbm
    tau: 1.0
    drive:
      wall_shear_rate: 1000 1/s
output:
  snapshots: 0
)";

/// Replace the first line containing `from` by `to` (or append `to` when from is empty).
std::string edit(const std::string& from, const std::string& to)
{
    std::string d = base_deck;
    if (from.empty()) return d + to + "\n";
    const auto p = d.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    const auto e = d.find('\n', p);
    return d.substr(0, p) + to + d.substr(e);
}

int line_of(const std::string& text, const std::string& what)
{
    std::istringstream in(text);
    std::string l;
    for (int n = 1; std::getline(in, l); ++n)
        if (l.find(what) != std::string::npos) return n;
    return 0;
}

std::string error_of(const std::string& text)
{
    Registry reg;
    register_all(reg);
    try {
        Deck deck = Deck::from_string(text, "bad.yaml");
        Simulation sim(deck, reg, MPI_COMM_WORLD);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

#define EXPECT_MESSAGE(msg, fragment) EXPECT_NE((msg).find(fragment), std::string::npos) << "message: " << (msg)

} // namespace

TEST(Decks, BaseDeckIsValid) { EXPECT_EQ(error_of(base_deck), ""); }

TEST(Decks, UnknownKeySuggestsTheNearestValidKey)
{
    const auto d = edit("    tau: 1.0", "    taus: 1.0");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "taus")));
    EXPECT_MESSAGE(m, "taus");
    EXPECT_MESSAGE(m, "did you mean 'tau'");
}

TEST(Decks, MissingRequiredKeyIsNamed)
{
    const auto m = error_of(edit("  shape: tube", ""));
    EXPECT_MESSAGE(m, "bad.yaml:");
    EXPECT_MESSAGE(m, "shape");
    EXPECT_MESSAGE(m, "missing");
}

TEST(Decks, WrongTypeIsRefusedAtItsLine)
{
    const auto d = edit("    tau: 1.0", "    tau: fast");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "tau: fast")));
    EXPECT_MESSAGE(m, "tau");
    EXPECT_MESSAGE(m, "fast");
}

TEST(Decks, TauAtOrBelowOneHalfIsRefusedWithTheFormula)
{
    const auto d = edit("    tau: 1.0", "    tau: 0.5");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "tau: 0.5")));
    EXPECT_MESSAGE(m, "0.5");
    EXPECT_MESSAGE(m, "nu = (tau - 1/2)/3");
}

TEST(Decks, MachAboveZeroPointThreeIsRefused)
{
    // Physical Re, 1e6 1/s: u_max = 5 m/s, dt = 3.56e-8 s, Ma = sqrt(3) u dt/dx = 0.62.
    const auto d = std::regex_replace(edit("      wall_shear_rate: 1000 1/s", "      wall_shear_rate: 1e6 1/s"),
                           std::regex("    tau: 1.0"), "    tau: 1.0\n    reynolds_mode: physical");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "tau: 1.0")));
    EXPECT_MESSAGE(m, "Mach");
    EXPECT_MESSAGE(m, "exceeds 0.3");
}

TEST(Decks, MachAboveZeroPointOneIsWarnedNotRefused)
{
    // 2e5 1/s at physical Re: u_max = 1 m/s, Ma = 0.123.
    const auto d = std::regex_replace(edit("      wall_shear_rate: 1000 1/s", "      wall_shear_rate: 2e5 1/s"),
                                      std::regex("    tau: 1.0"), "    tau: 1.0\n    reynolds_mode: physical");
    testing::internal::CaptureStderr();
    const auto m = error_of(d);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(m, "");
    EXPECT_MESSAGE(err, "Mach number");
    EXPECT_MESSAGE(err, "above 0.1");
}

TEST(Decks, UnknownModuleTypeListsKnownTypes)
{
    const auto d = edit("    type: fluid_lbm", "    type: fluid_lbn");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "fluid_lbn")));
    EXPECT_MESSAGE(m, "did you mean 'fluid_lbm'");
    EXPECT_MESSAGE(m, "known types");
}

TEST(Decks, UnknownSectionSuggestsTheNearestOne)
{
    const auto d = edit("output:", "outptu:");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "outptu")));
    EXPECT_MESSAGE(m, "did you mean 'output'");
}

TEST(Decks, WrongDimensionIsRefused)
{
    const auto d = edit("time:", "physics:\n  viscosity: 1.2 m\ntime:");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "viscosity")));
    EXPECT_MESSAGE(m, "viscosity");
    EXPECT_MESSAGE(m, "length");
}

TEST(Decks, AModuleViscosityIsRefusedWithTheLineOfEachValueAndTheFix)
{
    // The plasma has one viscosity, physics.viscosity; a module key of it (older decks) is refused.
    const auto d = edit("time:", "physics:\n  viscosity: 1.3 cP\ntime:");
    const auto d2 = std::regex_replace(d, std::regex("    tau: 1.0\n"), "    tau: 1.0\n    viscosity: 1.2 cP\n");
    const auto m = error_of(d2);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d2, "    viscosity")) + ": key 'modules.fluid.viscosity'");
    EXPECT_MESSAGE(m, "given at bad.yaml:" + std::to_string(line_of(d2, "  viscosity: 1.3")));
    EXPECT_MESSAGE(m, "physics.viscosity");
    EXPECT_MESSAGE(m, "move this value there");
}

TEST(Decks, UnknownChoiceListsTheChoices)
{
    const auto d = edit("    tau: 1.0", "    tau: 1.0\n    collision: mrt");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "collision")));
    EXPECT_MESSAGE(m, "mrt");
    EXPECT_MESSAGE(m, "bgk");
}

TEST(Decks, TwoDrivesAtOnceAreRefused)
{
    const auto d = edit("      wall_shear_rate: 1000 1/s", "      wall_shear_rate: 1000 1/s\n      pressure_gradient: 1 Pa/m");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "wall_shear_rate");
    EXPECT_MESSAGE(m, "pressure_gradient");
}

TEST(Decks, TimeNeedsOneOfDurationStrainSteps)
{
    const auto m = error_of(edit("  steps: 10", "  dt: 1 us"));
    EXPECT_MESSAGE(m, "duration");
    EXPECT_MESSAGE(m, "strain");
    EXPECT_MESSAGE(m, "steps");
}

TEST(Decks, NegativeDiameterIsOutOfRange)
{
    const auto d = edit("  diameter: 20 um", "  diameter: -20 um");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:" + std::to_string(line_of(d, "diameter")));
    EXPECT_MESSAGE(m, "diameter");
    EXPECT_MESSAGE(m, "positive");
}

TEST(Decks, DriveInAPeriodicBoxIsRefused)
{
    const auto d = edit("  diameter: 20 um", "  height: 10 um\n  width: 10 um");
    const auto m = error_of(std::regex_replace(d, std::regex("shape: tube"), "shape: box"));
    EXPECT_MESSAGE(m, "no walls");
}

TEST(Decks, YamlSyntaxErrorGivesTheLine)
{
    const auto d = edit("    tau: 1.0", "    tau: [1.0");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "bad.yaml:");
}

TEST(Decks, DomainBelowTwoLatticeSpacingsIsRefused)
{
    const auto m = error_of(edit("  diameter: 20 um", "  diameter: 0.6 um"));
    EXPECT_MESSAGE(m, "diameter");
    EXPECT_MESSAGE(m, "at least 2");
}

TEST(Decks, StrainWithoutAShearRateIsRefused)
{
    auto d = std::regex_replace(base_deck, std::regex("      wall_shear_rate: 1000 1/s\n"), "");
    d = std::regex_replace(d, std::regex("    drive:\n"), "");
    d = std::regex_replace(d, std::regex("  steps: 10"), "  strain: 10");
    const auto m = error_of(d);
    EXPECT_MESSAGE(m, "strain");
    EXPECT_MESSAGE(m, "wall shear rate");
}

TEST(Decks, SetOverrideWinsAndIsReportedAsSuch)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::from_string(base_deck, "bad.yaml");
    deck.set("modules.fluid.tau=0.4");
    try {
        Simulation sim(deck, reg, MPI_COMM_WORLD);
        FAIL() << "tau = 0.4 from --set was accepted";
    } catch (const Error& e) {
        EXPECT_MESSAGE(std::string(e.what()), "--set");
    }
}

// Derived numbers of the default scene, by hand (docs/units.md):
//   u_max = gamma_w d/4 = 5 mm/s; Re_phys = 1025 * 0.005 * 20e-6 / 1.2e-3 = 0.0854167;
//   relaxed to Re = 0.5: rho_sim = 0.5 mu/(u_max d) = 6000 kg/m^3;
//   dt = (tau - 1/2)/3 dx^2 rho_sim/mu = (1/6)(0.25e-12)(6000)/(1.2e-3) = 2.083333e-7 s;
//   G = 2 mu gamma_w / R = 2.4e5 Pa/m; Ma = sqrt(3) u_max dt/dx = 3.6084e-3.
TEST(Decks, DefaultSceneDerivedNumbersMatchHandComputedValues)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::load(std::string(HEMOSCALE_SOURCE_DIR) + "/inputs/default.yaml");
    Simulation sim(deck, reg, MPI_COMM_WORLD);
    const Report r = sim.report();
    auto val = [&](const char* m, const char* n) {
        const auto* it = r.find(m, n);
        EXPECT_NE(it, nullptr) << m << "." << n;
        return it ? it->value : std::nan("");
    };
    EXPECT_NEAR(val("fluid", "reynolds_physical"), 1025 * 0.005 * 20e-6 / 1.2e-3, 1e-12);
    EXPECT_NEAR(val("fluid", "density_simulated"), 6000.0, 1e-9);
    EXPECT_NEAR(val("scene", "dt") / 2.0833333333333333e-7, 1.0, 1e-12);
    EXPECT_NEAR(val("fluid", "pressure_gradient"), 2.4e5, 1e-6);
    EXPECT_NEAR(val("fluid", "mach"), std::sqrt(3.0) * 0.005 * 2.0833333333333333e-7 / 0.5e-6, 1e-15);
    EXPECT_NEAR(val("fluid", "u_max"), 0.005, 1e-15);
    EXPECT_EQ(sim.domain().nodes()[1], 42); // 40 nodes across + one solid layer each side
    EXPECT_EQ(sim.total_steps(), 4800);     // 1 ms / dt
    EXPECT_NEAR(sim.units().to_lattice(1.2e-3 / 6000.0, dim::kinematic_viscosity), 1.0 / 6.0, 1e-14);
}

// hemoscale — tests/verification/fluid_membrane/test_rbc_tube.cpp
/*! One red blood cell in a 10 um tube (inputs/rbc_tube10.yaml as it is, 6000 steps), coupled by the paper's
 *  link bounce-back (issue 14). The disc starts across the flow on the axis; in narrow tubes a cell
 *  takes a parachute shape (Skalak & Branemark 1969) and travels faster than the mean flow
 *  (Secomb et al. 1986: cell velocity / mean velocity about 1.1-1.5 in single file [M, from
 *  memory; validation-data.md section 7]).
 *  Asserted after the deck's 5 ms (docs/fluid-membrane.md, "A cell in a 10 um tube"):
 *  1. the centre of the disc moves ahead of its rim (the cup of a parachute opens backwards);
 *  2. the cell is faster than the mean flow, slower than the centreline (2 U_mean in Poiseuille);
 *  3. area and volume within 2 % and 1 % (the constraints hold while the cell folds).
 *  Control for 1: the same cell 20 times stiffer (shear and bending; Ca = 0.028 instead of 0.55)
 *  folds about half as far (measured 0.98 against 1.87 um): the fold is set by the viscous
 *  stresses against the membrane's elasticity (in this tight tube even the stiff cell bends
 *  under the pressure drop across it, so the control is a ratio, not a flat disc).
 */
#include "tube_cell.hpp"
#include "core/deck.hpp"
#include "core/error.hpp"
#include "coupling/fluid_membrane/fluid_membrane.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace hemoscale;

using namespace hemoscale::test_tube;

namespace {
/// The deck's cell as it is, run once per process (two tests read it).
const TubeCell& deck_cell()
{
    static const TubeCell c = run(1.0);
    return c;
}
} // namespace

TEST(RbcTube, DiscFoldsIntoAParachuteAndOutrunsTheMeanFlow)
{
    const TubeCell& soft = deck_cell();
    // Parachute: the disc's centre moves ahead of its rim by more than 1 um (a quarter of the
    // cell's radius; measured 1.87 um); at the start both are at the same x (a disc across the flow).
    EXPECT_GT(soft.cup, 1.0);
    // Faster than the mean flow (Secomb 1986: 1.1-1.5; measured 1.40) and slower than the
    // centreline (2 U_mean in Poiseuille flow).
    EXPECT_GT(soft.ratio, 1.1);
    EXPECT_LT(soft.ratio, 2.0);
    // The area and volume constraints hold (the link bounce-back's slow area creep of soft
    // membranes, docs/fluid-membrane.md, is measured 1.3 % by 5 ms; volume 0.3 %).
    EXPECT_LT(soft.area_error, 0.02);
    EXPECT_LT(soft.volume_error, 0.01);

    const TubeCell stiff = run(20.0);
    // Control: 20 times stiffer folds less, by more than a third (measured: by half). A model in
    // which the membrane's elasticity did not set the shape would give the same fold.
    EXPECT_LT(stiff.cup, soft.cup / 1.5);
}

// The membrane's update_interval (issue 17, "membrane update interval ... as some peers do"): the
// positions published to the coupler every 10 steps, so the link search and the inside flags run
// 600 times in the 6000 steps instead of 6000; the vertices and the wall velocities still move every
// step (docs/fluid-membrane.md, "Membrane update interval").
TEST(RbcTube, PositionsPublishedEveryTenStepsKeepTheParachuteAndItsSpeed)
{
    const TubeCell& every = deck_cell();
    const TubeCell ten = run(1.0, {"modules.cells.update_interval=10"});
    // The interval acts: one search per 10 steps (6000 / 10), against one per step.
    EXPECT_EQ(every.link_searches, 6000.0);
    EXPECT_EQ(ten.link_searches, 600.0);
    // The velocity ratio within 0.3 % of every step's (measured -0.02 %: the published positions
    // lag by at most 0.045 dx): a tenth of the ratio's own spatial error (1.392 at dx 0.5 and 0.4
    // against 1.372 at 0.33 um, docs/accuracy-cost.md).
    EXPECT_NEAR(ten.ratio / every.ratio, 1.0, 0.003);
    // The same fold within 5 % (the cup's depth sets the shape: the stiff control folds half as far).
    EXPECT_NEAR(ten.cup / every.cup, 1.0, 0.05);
    EXPECT_LT(ten.area_error, 0.02);
    EXPECT_LT(ten.volume_error, 0.01);
    // Control of the lag bound: published every 400 steps a vertex moves more than 0.5 dx between
    // two publications (measured 0.41 dx at 100): the run stops with the reason, not a silent lag.
    try {
        run(1.0, {"modules.cells.update_interval=400"});
        ADD_FAILURE() << "an interval lagging the published positions by more than 0.5 dx ran";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("lattice spacings between two publications"), std::string::npos) << e.what();
    }
}

// Opt-in (about 3 min on an idle core, 11 min on a loaded one; not in CI):
//   build/tests/test_rbc_tube --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_Volume*'
// Issue 14: "cell volume drifts less than 1 % over 1e5 steps; the mass inside each cell is tracked
// and its drift stated". The deck's cell for 1e5 steps (83 ms, the parachute travels ~130 um).
TEST(RbcTube, DISABLED_VolumeAndInsideMassOver1e5Steps)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::load(std::string(HEMOSCALE_SOURCE_DIR) + "/inputs/rbc_tube10.yaml");
    deck.set("output.snapshots=0");
    deck.set("output.series=0");
    Simulation sim(deck, reg, MPI_COMM_WORLD);
    sim.setup();
    auto* fluid = dynamic_cast<fluid_lbm::FluidLBM*>(sim.scheduler().find("fluid"));
    auto* cells = dynamic_cast<membrane_sl::MembraneSL*>(sim.scheduler().find("cells"));
    auto* coupler = dynamic_cast<coupling::FluidMembrane*>(sim.scheduler().find("coupling"));
    auto fluid_mass = [&] {
        std::vector<std::pair<std::string, double>> v;
        std::vector<std::string> u;
        fluid->diagnostics(v, u);
        for (const auto& [n, x] : v)
            if (n == "fluid.mass") return x;
        return 0.0;
    };
    const double m0 = fluid_mass();
    double vol_max = 0.0, area_max = 0.0, inside_max = 0.0;
    for (int chunk = 1; chunk <= 20; ++chunk) {
        sim.advance(5000);
        const auto [ea, ev] = cells->area_volume_errors();
        fluid->update_macroscopic();
        const double inside = coupler->inside_mass()[0] / double(coupler->inside_nodes()[0]) - 1.0;
        vol_max = std::max(vol_max, std::abs(ev));
        area_max = std::max(area_max, std::abs(ea));
        inside_max = std::max(inside_max, std::abs(inside));
        std::printf("[ measured ] step %d: volume error %.5f, area error %.5f, inside density - 1 = %.3e, fluid mass "
                    "drift %.3e\n", chunk * 5000, ev, ea, inside, fluid_mass() / m0 - 1.0);
    }
    // The bound (the penalty k_v holds the volume; measured 0.33 % at most, 0.13 % at the end).
    EXPECT_LT(vol_max, 0.01);
    EXPECT_LT(area_max, 0.02);
    // the links keep the fluid's mass (a link and its reverse share u_w): round-off, ~1e-16 per node
    // and step, measured -5.6e-12 over 1e5 steps (+2.4e-4 before the shared two-sheet velocity)
    EXPECT_LT(std::abs(fluid_mass() / m0 - 1.0), 1e-9);
    std::printf("[ measured ] over 1e5 steps: volume error max %.4f, area error max %.4f, |inside density - 1| max "
                "%.3e, fluid mass drift %.3e\n", vol_max, area_max, inside_max, fluid_mass() / m0 - 1.0);
}

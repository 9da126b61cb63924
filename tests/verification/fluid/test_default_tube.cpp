// hemoscale — tests/verification/fluid/test_default_tube.cpp
// Requirement: the default scene (body-force-driven plasma in a 20 um tube, staircase half-way
// walls, 40 nodes across) reaches the analytic Poiseuille flow rate Q = pi G R^4 / (8 mu) within
// 5 % (the foundation's bound; the Fluid verification tests tighten it), with mass conserved.
#include "core/deck.hpp"
#include "coupling/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace hemoscale;

TEST(DefaultTube, ReachesThePoiseuilleFlowRate)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::load(std::string(HEMOSCALE_SOURCE_DIR) + "/inputs/default.yaml");
    Simulation sim(deck, reg, MPI_COMM_WORLD);
    sim.setup();
    auto* fluid = dynamic_cast<fluid_lbm::FluidLBM*>(sim.scheduler().find("fluid"));
    ASSERT_NE(fluid, nullptr);
    std::vector<std::pair<std::string, double>> v0, v1;
    std::vector<std::string> u;
    fluid->diagnostics(v0, u);
    sim.advance(sim.total_steps());
    fluid->diagnostics(v1, u);
    const double q = fluid->flow_rate(), qa = fluid->analytic_flow_rate();
    ASSERT_GT(qa, 0.0);
    // 5 %: the bound for the staircase tube; the measured error is printed for docs.
    EXPECT_LT(std::abs(q / qa - 1.0), 0.05) << "Q = " << q << ", analytic " << qa;
    std::printf("[ measured ] default tube: Q/Q_analytic - 1 = %.3e\n", q / qa - 1.0);
    // Mass (entry 2 of the diagnostics): conserved to round-off over 4800 steps.
    ASSERT_EQ(v0[2].first, "fluid.mass");
    EXPECT_NEAR(v1[2].second / v0[2].second, 1.0, 1e-11);
}

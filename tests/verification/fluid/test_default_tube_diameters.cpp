// hemoscale — tests/verification/fluid/test_default_tube_diameters.cpp
// Requirement: the default scene (inputs/default.yaml, staircase half-way walls, dx = 0.5 um) at
// 15 and 25 um (30 and 50 nodes across) reaches Q = pi G R^4/(8 mu) within 2 % (validation-data.md's
// suggested staircase bound: the staircase wall sits up to half a node off the circle, and Q ~ R^4
// turns a mean radius offset of 0.075 node at R = 15 nodes into 2 %). The 20 um default (40 nodes,
// test_default_tube, -0.044 %) is the staircase's best resolution: its flow-rate error is irregular
// in N (2, 1.6, 0.17, 0.7 % at 10, 20, 40, 80 nodes, test_tube_convergence), so it is judged here at
// two other points. Measured +1.03 % (15 um) and +0.40 % (25 um). About 65 s on one loaded thread.
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hemoscale;

// The default scene at two other diameters (same dx = 0.5 um: 30 and 50 nodes across). Under the
// relaxed Reynolds number rho_sim ~ 1/d^2 and dt ~ 1/d^2, so the deck's 1 ms is again about 1.7
// viscous times R^2 rho_sim/mu at any diameter (steps ~ d^2).
TEST(DefaultTube, OtherDiametersWithinTheStaircaseBound)
{
    for (const char* dia : {"15 um", "25 um"}) {
        Registry reg;
        register_all(reg);
        Deck deck = Deck::load(std::string(HEMOSCALE_SOURCE_DIR) + "/inputs/default.yaml");
        deck.set(std::string("domain.diameter=") + dia);
        deck.set("output.snapshots=0");
        Simulation sim(deck, reg, MPI_COMM_WORLD);
        sim.setup();
        auto* fluid = dynamic_cast<fluid_lbm::FluidLBM*>(sim.scheduler().find("fluid"));
        ASSERT_NE(fluid, nullptr);
        sim.advance(sim.total_steps());
        const double q = fluid->flow_rate(), qa = fluid->analytic_flow_rate();
        std::printf("[ measured ] default tube at %s (%ld steps): Q/Q_analytic - 1 = %.3e\n", dia, sim.total_steps(),
                    q / qa - 1.0);
        EXPECT_LT(std::abs(q / qa - 1.0), 0.02) << dia; // validation-data.md's staircase bound (header)
    }
}

// hemoscale — tests/verification/fluid/test_default_tube.cpp
// Requirement: the default scene (body-force-driven plasma in a 20 um tube, staircase half-way
// walls, 40 nodes across) reaches the analytic Poiseuille flow rate Q = pi G R^4 / (8 mu) within
// 0.1 % (the README's figure, 0.044 % measured, with a margin of 2: the staircase error at a fixed
// N is deterministic, the margin covers the undecayed transient, 5e-5 of Q after 1.7 viscous times,
// and compiler round-off), with mass conserved. 40 nodes is the staircase's best resolution (its
// flow-rate error is irregular in N: 2, 1.6, 0.17, 0.7 % at 10, 20, 40, 80 nodes, test_tube_convergence),
// so the same scene at 15 and 25 um is test_default_tube_diameters.
#include "core/deck.hpp"
#include "core/output.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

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
    // 0.1 %: the README's 0.05 % claim (measured -0.044 %) with the margin stated in the header.
    EXPECT_LT(std::abs(q / qa - 1.0), 1e-3) << "Q = " << q << ", analytic " << qa;
    std::printf("[ measured ] default tube: Q/Q_analytic - 1 = %.3e\n", q / qa - 1.0);
    // Mass (entry 2 of the diagnostics): conserved to round-off over 4800 steps.
    ASSERT_EQ(v0[2].first, "fluid.mass");
    EXPECT_NEAR(v1[2].second / v0[2].second, 1.0, 1e-11);

    // The radial profile written with the fields (CSV beside the HDF5): axial velocity within 1 % of
    // u_max of Poiseuille's in every bin but the one at the wall (the staircase wall sits up to half
    // a node off the circle), shear rate within 2 % of gamma_w r/R inside r < 0.8 R.
    const std::string dir = (std::filesystem::temp_directory_path() / "hemoscale_default_tube").string();
    {
        OutputWriter out(MPI_COMM_WORLD, dir, "fields");
        out.begin(sim.steps_done(), 0.0);
        fluid->write_output(out, StepInfo{sim.steps_done(), 0.0, 0.0, 0, 1});
        out.end();
    }
    std::ifstream csv(dir + "/radial_" + [&] {
        char b[16];
        std::snprintf(b, sizeof b, "%09ld", sim.steps_done());
        return std::string(b);
    }() + ".csv");
    ASSERT_TRUE(csv.good());
    std::string line;
    std::getline(csv, line);
    const double umax = 0.005, R = 10e-6;
    int rows = 0;
    std::vector<std::vector<double>> t;
    while (std::getline(csv, line)) {
        std::vector<double> v;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) v.push_back(std::stod(c));
        t.push_back(v);
    }
    for (std::size_t b = 0; b + 1 < t.size(); ++b, ++rows) {
        EXPECT_NEAR(t[b][1], t[b][2], 0.01 * umax) << "bin " << b;
        if (t[b][3] < 0.8 * R && t[b][5] > 100.0) {
            EXPECT_NEAR(t[b][4] / t[b][5], 1.0, 0.02) << "bin " << b;
        }
    }
    EXPECT_GE(rows, 15);
}

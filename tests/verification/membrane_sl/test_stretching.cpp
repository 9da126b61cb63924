// hemoscale — tests/verification/membrane_sl/test_stretching.cpp
/*! Optical-tweezers stretching of the paper's 613-vertex RBC against Mills et al. 2004
 *  (validation-data.md section 1a; tests/data/mills2004_stretching.csv).
 *
 *  Set-up: no fluid; the module's own dynamics (symplectic Euler, eqn:sl2) with a vertex drag of
 *  3e-12 N s/m, chosen only to reach each equilibrium quickly (about critical damping of the
 *  cell-scale modes; the equilibrium does not depend on it), dt = 0.9 x the stable step with
 *  stability_safety 0.9 (the quasi-static continuation barely excites the stiffest modes, so the
 *  default margin of 0.5 is not needed; the module still sub-steps as links stiffen). Load: the
 *  total force F on each side, shared equally by the 2 % most extreme vertices along x on each side
 *  (12 of 613 per side, Fedosov 2010's epsilon = 0.02; a cap about 2 um across, like the beads'
 *  contact). Diameters: D_A the extent along x, D_T the extent along y (the disc plane), of the
 *  equilibrium at each tabulated force, reached by continuation in increasing F.
 *
 *  Requirements: D_A and D_T inside the experimental band at every tabulated force, and within
 *  10 % of the mean for F <= 100 pN. The band columns of the data are an inference about an
 *  unlabelled file (error-bar ends, about +-1 SD; see the CSV's header): the band check inherits
 *  that reading. Writes the computed curve to membrane_stretching.csv (or $HEMOSCALE_MEMBRANE_CSV)
 *  for tools/plot_stretching.py.
 */
#include "core/deck.hpp"
#include "core/log.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "drivers/experiments/stretching.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {

struct Row {
    double F, dT, dA, dT_lo, dT_hi, dA_lo, dA_hi;
};

std::vector<Row> mills()
{
    std::ifstream in(std::string(HEMOSCALE_TEST_DATA) + "/mills2004_stretching.csv");
    EXPECT_TRUE(in.good()) << "tests/data/mills2004_stretching.csv";
    std::vector<Row> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || line[0] == 'f') continue;
        Row r;
        char c;
        std::istringstream s(line);
        s >> r.F >> c >> r.dT >> c >> r.dA >> c >> r.dT_lo >> c >> r.dT_hi >> c >> r.dA_lo >> c >> r.dA_hi;
        rows.push_back(r);
    }
    return rows;
}

} // namespace

TEST(MembraneStretching, Mills2004OpticalTweezers)
{
    const auto data = mills();
    ASSERT_EQ(data.size(), 13u);
    Deck d = Deck::from_string("scene: {name: stretching}\n"
                               "domain: {shape: box, length: 24 um, height: 12 um, width: 12 um, dx: 0.5 um}\n"
                               "time: {dt: 1e-7 s, steps: 1}\n"
                               "modules:\n  rbc:\n    type: membrane_sl\n    mesh: {vertices: 613}\n"
                               "    drag: 3e-12 N*s/m\n    load: {fraction: 0.02}\n    stability_safety: 0.9\n    write_meshes: false\n"
                               "output: {snapshots: 0, series: 0}\n");
    Registry reg;
    register_all(reg);
    Simulation sim(d, reg, MPI_COMM_WORLD);
    sim.setup();
    auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
    ASSERT_NE(m, nullptr);
    std::vector<double> forces;
    for (const auto& r : data) forces.push_back(r.F * 1e-12);
    const auto t0 = std::chrono::steady_clock::now();
    const auto curve = stretch_curve(*m, forces, 0.9 * m->dt_bound());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[ measured ] loaded vertices per side: %zu of %d; wall %.1f s\n", m->loaded_vertices().size() / 2,
                m->cells().nv, wall);
    const char* out = std::getenv("HEMOSCALE_MEMBRANE_CSV");
    write_stretch_csv(curve, out ? out : "membrane_stretching.csv",
                      "hemoscale membrane_sl, 613 vertices, 2 % per side, test_stretching (computed)");
    for (std::size_t i = 0; i < data.size(); ++i) {
        const Row& r = data[i];
        const StretchPoint& p = curve[i];
        const double da = p.axial * 1e6, dt = p.transverse * 1e6;
        std::printf("[ measured ] F = %7.3f pN: D_A = %6.3f um (Mills %6.3f, %+5.1f %%), D_T = %5.3f um (Mills %5.3f, "
                    "%+5.1f %%), steps %ld, inner sub-steps %d, volume error %.1e\n",
                    r.F, da, r.dA, 100 * (da / r.dA - 1), dt, r.dT, 100 * (dt / r.dT - 1), p.steps, p.inner_substeps,
                    p.volume_error);
        EXPECT_TRUE(p.converged) << "F = " << r.F;
        // Inside the experimental band (error-bar ends; column reading inferred, see above).
        EXPECT_GE(da, r.dA_lo) << "F = " << r.F;
        EXPECT_LE(da, r.dA_hi) << "F = " << r.F;
        EXPECT_GE(dt, r.dT_lo) << "F = " << r.F;
        EXPECT_LE(dt, r.dT_hi) << "F = " << r.F;
        // Within 10 % of the mean for F <= 100 pN (validation-data.md section 1, test suggestion).
        if (r.F <= 100.0) {
            EXPECT_LT(std::abs(da / r.dA - 1), 0.10) << "F = " << r.F;
            EXPECT_LT(std::abs(dt / r.dT - 1), 0.10) << "F = " << r.F;
        }
        EXPECT_EQ(p.inverted, 0);
        EXPECT_LT(p.volume_error, 0.01);
    }
}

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
 *  10 % of the mean for F <= 100 pN; and, since per-point checks cannot see a systematic offset
 *  (D_A sits 4-8.6 % above the mean at every force), the mean signed deviation of D_A and of D_T
 *  over all twelve loaded forces, over F <= 100 pN and over the three control forces of
 *  test_stretching_modulus within +-8 % (reason at kMillsMeanDeviationBound, tests/support/mills2004.hpp;
 *  measured +5.4 % / +3.2 %, +5.4 % / +5.3 %, +4.5 % / +6.2 %). A shear modulus 20 % softer or
 *  stiffer fails it (test_stretching_modulus, the negative controls). The band columns of the data are an inference about an
 *  unlabelled file (error-bar ends, about +-1 SD; see the CSV's header): the band check inherits
 *  that reading. Writes the computed curve to membrane_stretching.csv (or $HEMOSCALE_MEMBRANE_CSV)
 *  for tools/plot_stretching.py.
 */
#include "../../support/mills2004.hpp"

#include "core/deck.hpp"
#include "core/log.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "drivers/experiments/stretching.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;
using namespace hemoscale::test;


TEST(MembraneStretching, Mills2004OpticalTweezers)
{
    const auto data = mills2004();
    ASSERT_EQ(data.size(), 13u);
    Deck d = Deck::from_string(stretching_deck());
    Registry reg;
    register_all(reg);
    Simulation sim(d, reg, MPI_COMM_WORLD);
    sim.setup();
    auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
    ASSERT_NE(m, nullptr);
    // docs/membrane.md: the effective link length l0_eff = 2 sqrt(3) A / sum l0,i of the 613 mesh is
    // 0.488 um (the rim is refined; an equilateral mesh of the same area would have 0.5034 um). It sets
    // p and k_p, so a change of the mesh generator that moves it changes every force here.
    const double l0_eff = 2.0 * std::sqrt(3.0) * m->cells().sum_A0 / m->cells().sum_l0;
    std::printf("[ measured ] l0_eff = %.4f um\n", l0_eff * 1e6);
    EXPECT_NEAR(l0_eff * 1e6, 0.488, 0.0005); // the documented 3 digits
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
        const MillsRow& r = data[i];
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
    // A systematic offset is invisible to the per-point checks: the mean signed deviation over the
    // forces, of D_A and of D_T, must stay within the bound (tests/support/mills2004.hpp gives its
    // reason); test_stretching_modulus shows that mu0 20 % softer or stiffer fails it on the three
    // control forces, on which the calibrated cell is asserted here too.
    std::vector<int> loaded, low, ctrl = mills_control_rows();
    for (int i = 1; i < int(data.size()); ++i) {
        loaded.push_back(i);
        if (data[i].F <= 100.0) low.push_back(i);
    }
    auto pick = [&](const std::vector<int>& rows) {
        std::vector<StretchPoint> c;
        for (int i : rows) c.push_back(curve[i]);
        return c;
    };
    for (const auto& [what, rows] : {std::pair<const char*, std::vector<int>>{"all 12 loaded forces", loaded},
                                     {"F <= 100 pN", low}, {"the 3 control forces", ctrl}}) {
        const MeanDeviation md = mean_deviation(data, rows, pick(rows));
        std::printf("[ measured ] mean signed deviation over %s: D_A %+.2f %%, D_T %+.2f %% (bound +-%.0f %%)\n", what,
                    100 * md.axial, 100 * md.transverse, 100 * kMillsMeanDeviationBound);
        EXPECT_LE(std::abs(md.axial), kMillsMeanDeviationBound) << what;
        EXPECT_LE(std::abs(md.transverse), kMillsMeanDeviationBound) << what;
    }
}

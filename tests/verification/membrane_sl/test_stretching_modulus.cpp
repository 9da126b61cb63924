// hemoscale — tests/verification/membrane_sl/test_stretching_modulus.cpp
/*! Negative controls of the Mills 2004 check (test_stretching): a shear modulus 20 % softer or
 *  stiffer than the calibrated mu0 = 6.3 uN/m must fail the mean-signed-deviation criterion that the
 *  calibrated cell passes, on the same three forces (19.3, 47.2, 87.8 pN; test_stretching asserts the
 *  calibrated cell on these three as well as on all twelve). Per-point checks alone (inside the
 *  +-1 SD band, within 10 % of the mean) cannot see a systematic offset of this size.
 *  A softer network stretches further (D_A up), a stiffer one contracts less across (D_T up).
 */
#include "../../support/mills2004.hpp"

#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;
using namespace hemoscale::test;

TEST(MembraneStretching, ShearModulusTwentyPercentOffFailsTheMeanDeviation)
{
    const auto table = mills2004();
    ASSERT_EQ(table.size(), 13u);
    const std::vector<int> rows = mills_control_rows();
    std::vector<double> forces;
    for (int i : rows) forces.push_back(table[i].F * 1e-12);
    for (const double factor : {0.8, 1.2}) {
        char extra[128];
        std::snprintf(extra, sizeof extra, "    shear_modulus: %.6g uN/m\n", 6.3 * factor);
        Deck d = Deck::from_string(stretching_deck(extra));
        Registry reg;
        register_all(reg);
        Simulation sim(d, reg, MPI_COMM_WORLD);
        sim.setup();
        auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
        ASSERT_NE(m, nullptr);
        const auto curve = stretch_curve(*m, forces, 0.9 * m->dt_bound());
        for (std::size_t k = 0; k < rows.size(); ++k) {
            const MillsRow& r = table[rows[k]];
            std::printf("[ measured ] mu0 x %.1f, F = %6.2f pN: D_A = %6.3f um (%+5.1f %%), D_T = %5.3f um (%+5.1f %%)%s\n",
                        factor, r.F, curve[k].axial * 1e6, 100 * (curve[k].axial * 1e6 / r.dA - 1),
                        curve[k].transverse * 1e6, 100 * (curve[k].transverse * 1e6 / r.dT - 1),
                        curve[k].converged ? "" : " (not converged)");
            EXPECT_TRUE(curve[k].converged);
        }
        const MeanDeviation md = mean_deviation(table, rows, curve);
        std::printf("[ measured ] mu0 x %.1f: mean signed deviation D_A %+.2f %%, D_T %+.2f %% (bound +-%.0f %%)\n", factor,
                    100 * md.axial, 100 * md.transverse, 100 * kMillsMeanDeviationBound);
        EXPECT_FALSE(std::abs(md.axial) <= kMillsMeanDeviationBound && std::abs(md.transverse) <= kMillsMeanDeviationBound)
            << "mu0 x " << factor << " passes the mean-deviation check: it cannot see a 20 % modulus error";
    }
}

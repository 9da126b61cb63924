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

// docs/membrane.md, "k_a, k_d, k_v": the choice of the local area modulus (Fedosov's ratio,
// k_d = 2.84 uN/m, against Mirheo's 142 uN/m) moves D_T at 47.2 pN by about 1.2 % (5.828 against
// 5.900 um, +7.9 % and +9.3 % of the Mills mean). Asserted: Mirheo's k_d gives a D_T larger by
// 0.6-2.4 % (half to twice the documented figure), with D_A within 3 % (documented: -2.2 %).
TEST(MembraneStretching, LocalAreaModulusChoiceMovesTheTransverseDiameter)
{
    const auto table = mills2004();
    ASSERT_EQ(table.size(), 13u);
    std::vector<StretchPoint> p;
    for (const char* extra : {"", "    local_area_modulus: 142 uN/m\n"}) {
        Deck d = Deck::from_string(stretching_deck(extra));
        Registry reg;
        register_all(reg);
        Simulation sim(d, reg, MPI_COMM_WORLD);
        sim.setup();
        auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
        ASSERT_NE(m, nullptr);
        p.push_back(stretch_curve(*m, {table[5].F * 1e-12}, 0.9 * m->dt_bound()).back());
        EXPECT_TRUE(p.back().converged);
    }
    const double dT = p[1].transverse / p[0].transverse - 1.0, dA = p[1].axial / p[0].axial - 1.0;
    std::printf("[ measured ] F = %.2f pN: D_T %.3f um (k_d 2.84 uN/m), %.3f um (142 uN/m): %+.2f %%; D_A %.3f, %.3f um: "
                "%+.2f %%\n",
                table[5].F, p[0].transverse * 1e6, p[1].transverse * 1e6, 100 * dT, p[0].axial * 1e6, p[1].axial * 1e6,
                100 * dA);
    EXPECT_GT(dT, 0.006);
    EXPECT_LT(dT, 0.024);
    EXPECT_LT(std::abs(dA), 0.03);
}

// hemoscale — tests/verification/membrane_sl/test_hard_cases.cpp
/*! Hard cases at 0.9x the stable step: a sudden 200 pN load on the resting cell, a strongly
 *  perturbed start (every vertex moved by up to 30 % of the mean edge, uniformly in a ball, the
 *  largest the deck allows), and both together. With the default (fluid-like, overdamped) vertex
 *  drag; the quasi-static 200 pN equilibrium is test_stretching's last point. An underdamped cell
 *  (the stretching test's weak drag) hit by 200 pN at once overshoots towards l_m: it must either
 *  meet the same requirements or stop with that reason. Requirement: no NaN, no inverted
 *  triangle (checked every 200 steps), and the volume within 1 % of the reference at the end.
 */
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "core/error.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {

void hard_case(const std::string& extra, double force_pN, const char* label, int blocks = 30)
{
    Deck d = Deck::from_string("scene: {name: hard}\n"
                               "domain: {shape: box, length: 24 um, height: 12 um, width: 12 um, dx: 0.5 um}\n"
                               "time: {dt: 1e-7 s, steps: 1}\n"
                               "modules:\n  rbc:\n    type: membrane_sl\n" + extra +
                               "    write_meshes: false\n"
                               "output: {snapshots: 0, series: 0}\n");
    Registry reg;
    register_all(reg);
    Simulation sim(d, reg, MPI_COMM_WORLD);
    sim.setup();
    auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
    const double dt = 0.9 * m->dt_bound();
    m->set_load(force_pN * 1e-12);
    int worst_inverted = 0;
    bool finite = true;
    for (int block = 0; block < blocks; ++block) {
        m->advance(200, dt);
        auto x = m->positions();
        for (int i = 0; i < m->cells().nv; ++i)
            for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(x(i, k));
        worst_inverted = std::max(worst_inverted, count_inverted(m->cells(), x));
    }
    const auto [ea, ev] = m->area_volume_errors();
    const auto [da, dtr] = m->diameters(0);
    std::printf("[ measured ] %s: %d steps of %.3e s, inner sub-steps up to %d, max l/l_m %.3f, D_A %.2f um, "
                "D_T %.2f um, area error %.2e, volume error %.2e, inverted %d\n",
                label, 200 * blocks, dt, m->max_inner_substeps(), m->last_stats().max_extension, da * 1e6, dtr * 1e6, ea, ev,
                worst_inverted);
    EXPECT_TRUE(finite) << label;
    EXPECT_EQ(worst_inverted, 0) << label;
    EXPECT_LT(ev, 0.01) << label;
}

} // namespace

TEST(MembraneHardCases, SuddenLoadOf200pN) { hard_case("    mesh: {vertices: 613}\n", 200.0, "200 pN at once"); }

TEST(MembraneHardCases, UnderdampedSuddenLoadNeverSilent)
{
    // Weak drag (the stretching test's) and 200 pN at once: the tips overshoot their equilibrium
    // towards the WLC's maximum length. Either the run meets the hard-case requirements or it stops
    // with that reason; never NaN or a silently wrong state.
    try {
        hard_case("    mesh: {vertices: 613}\n    drag: 3e-12 N*s/m\n", 200.0, "200 pN at once, weak drag", 10);
    } catch (const Error& e) {
        std::printf("[ measured ] stopped: %s\n", e.what());
        EXPECT_NE(std::string(e.what()).find("maximum length l_m"), std::string::npos) << e.what();
    }
}

TEST(MembraneHardCases, StronglyPerturbedStart)
{
    hard_case("    mesh: {vertices: 613, perturbation: 0.3, seed: 11}\n", 0.0, "30 % perturbation");
}

TEST(MembraneHardCases, PerturbedAndLoaded)
{
    hard_case("    mesh: {vertices: 613, perturbation: 0.3, seed: 5}\n", 200.0, "30 % perturbation + 200 pN");
}

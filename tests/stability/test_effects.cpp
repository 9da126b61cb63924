// hemoscale — tests/stability/test_effects.cpp
// Requirement (issue 17, "only the effects a scene calls for"): a scene lacking an effect builds
// nothing for it and runs nothing for it. Per case, asserted on the built modules, the scheduler's
// per-phase timers and the modules' own counters, with a control where the effect is on:
// - a cell-free scene constructs no membrane and no fluid-membrane coupler (no link search), and
//   its fluid is bitwise the same whether or not a particle module shares the scene one-way;
// - a scene without thermal noise draws no random numbers in its steps (and its particles do not
//   depend on the seed);
// - a one-way particle scene spreads nothing: no node force is published, the fluid is bitwise the
//   fluid alone (a two-way scene with the same particles changes it: control);
// - contact pairs absent from a scene cost nothing: no cell bins without cells, no particle
//   evaluation in a box without cells, no cell-cell pair with one cell.
#include "coupling/particle_fluid/particle_fluid.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "tests/support/scene.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

using namespace hemoscale;
using hemoscale::test_support::SceneRun;

namespace {

const std::string kTube = "domain: {shape: tube, diameter: 6 um, length: 4 um, dx: 0.5 um}\n";
const std::string kFluid = "  fluid: {type: fluid_lbm, collision: trt, wall: bouzidi, drive: {wall_shear_rate: 1000 1/s}}\n";

std::string deck(const std::string& domain, const std::string& modules, long steps = 50, const std::string& time = "")
{
    return "scene: {name: effects}\n" + domain + "time: {steps: " + std::to_string(steps) + time + "}\nmodules:\n" +
           modules + "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

std::string particles(const std::string& extra = "", long count = 200)
{
    return "  particles: {type: brownian_ld, count: " + std::to_string(count) +
           ", diameter: 100 nm, placement: {region: uniform, radius_fraction: 0.8}" + extra + "}\n";
}

std::set<std::string> types(SceneRun& s)
{
    std::set<std::string> t;
    for (const auto& m : s.sim->scheduler().modules()) t.insert(m->type());
    return t;
}

/// Modules that have a timer row (they ran in some phase) and the calls of (phase, module).
long calls(SceneRun& s, const std::string& phase, const std::string& module)
{
    for (const auto& t : s.sim->scheduler().timings())
        if (t.phase == phase && t.module == module) return t.calls;
    return 0;
}

} // namespace

TEST(Effects, ACellFreeSceneBuildsNoMembraneAndNoLinkSearch)
{
    SceneRun s(deck(kTube, kFluid + particles() + "  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: one_way}\n"),
               "hemoscale_effects_cellfree");
    s.sim->advance(10);
    const auto t = types(s);
    EXPECT_EQ(t.count("membrane_sl"), 0u);
    EXPECT_EQ(t.count("fluid_membrane"), 0u);
    // Every timer row belongs to a module of the scene: nothing ran for cells or links.
    std::set<std::string> names;
    for (const auto& m : s.sim->scheduler().modules()) names.insert(m->name());
    for (const auto& row : s.sim->scheduler().timings()) {
        EXPECT_TRUE(names.count(row.module)) << row.phase << " / " << row.module;
        EXPECT_EQ(row.module.find("membrane"), std::string::npos);
    }
    // The Correct phase (the coupler's new wall velocities, docs/architecture.md) holds only the fluid.
    for (const auto& [phase, mods] : s.sim->scheduler().phase_table()) {
        if (phase != Phase::Correct) continue;
        for (const Module* m : mods) {
            EXPECT_EQ(m->type(), "fluid_lbm");
        }
    }
    // Control: a scene with a cell builds the membrane.
    SceneRun c(deck("domain: {shape: box, length: 12 um, height: 12 um, width: 12 um, dx: 0.5 um}\n",
                    "  cells: {type: membrane_sl, mesh: {vertices: 162}, cells: {centres: [6, 6, 6]}}\n", 2, ", dt: 1e-8 s"),
               "hemoscale_effects_cell");
    EXPECT_EQ(types(c).count("membrane_sl"), 1u);
}

TEST(Effects, ASceneWithoutThermalNoiseDrawsNoRandomNumbers)
{
    // Point placement (no placement draws either), pulled along x so that the particles move.
    auto run = [](bool noise, int seed, long& draws) {
        SceneRun s(deck(kTube, "  particles: {type: brownian_ld, count: 50, diameter: 100 nm, seed: " + std::to_string(seed) +
                                   ", noise: " + (noise ? "true" : "false") +
                                   ", external_force: [0.1, 0, 0], placement: {region: point, point: [1, 0, 0]}}\n",
                        20, ", dt: 1e-7 s"),
                   "hemoscale_effects_noise");
        s.sim->advance(20);
        auto* ld = s.module<brownian_ld::BrownianLD>("particles");
        draws = ld->noise_draws();
        return ld->state_hash();
    };
    long d1 = -1, d2 = -1, d3 = -1, d4 = -1;
    const auto a = run(false, 1, d1), b = run(false, 2, d2);
    EXPECT_EQ(d1, 0);
    EXPECT_EQ(d2, 0);
    EXPECT_EQ(a, b) << "without noise the trajectories must not depend on the seed";
    // Control: with noise, 50 particles x 20 steps draw 1000 blocks and the seed matters.
    const auto c = run(true, 1, d3), d = run(true, 2, d4);
    EXPECT_EQ(d3, 1000);
    EXPECT_NE(c, d);
}

TEST(Effects, AOneWayParticleSceneSpreadsNothing)
{
    const std::string pulled = particles(", external_force: [0.5, 0, 0]");
    auto fluid_hash = [&](const std::string& mods, bool& has_force) {
        SceneRun s(deck(kTube, mods), "hemoscale_effects_oneway");
        s.sim->advance(50);
        auto* pf = s.module<coupling::ParticleFluid>("coupling");
        has_force = pf && pf->two_way();
        return s.module<fluid_lbm::FluidLBM>("fluid")->state_hash();
    };
    // The staircase wall: the Bouzidi wall applies its interpolation before the next step or before
    // moments are read, whichever comes first (docs/verification.md), so with a consumer of the
    // velocity its raw populations are hashed at another point of the same state.
    const std::string fluid = "  fluid: {type: fluid_lbm, collision: trt, drive: {wall_shear_rate: 1000 1/s}}\n";
    bool f0 = false, f1 = false, f2 = false;
    const auto alone = fluid_hash(fluid, f0);
    const auto one_way =
        fluid_hash(fluid + pulled + "  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: one_way}\n", f1);
    const auto two_way =
        fluid_hash(fluid + pulled + "  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}\n", f2);
    EXPECT_FALSE(f1);
    EXPECT_TRUE(f2);
    EXPECT_EQ(one_way, alone) << "one-way particles changed the fluid";
    EXPECT_NE(two_way, alone) << "control: two-way pulled particles must change the fluid";
}

TEST(Effects, ContactPairsAbsentFromASceneCostNothing)
{
    // Tube, particles, no membrane: only particle-wall; no cell bins (no surface); one wall test per
    // particle per evaluation.
    {
        SceneRun s(deck(kTube, "  contact: {type: contact_morse, particles: particles}\n" + particles(), 5, ", dt: 1e-7 s"),
                   "hemoscale_effects_contact_tube");
        s.sim->advance(5);
        auto* c = s.module<contact_morse::ContactMorse>("contact");
        EXPECT_EQ(c->surface(), nullptr);
        EXPECT_EQ(c->active_pairs(), std::vector<std::string>{"particle-wall"});
        EXPECT_EQ(c->evaluations(), 200);
        EXPECT_EQ(calls(s, "forces", "contact"), 5);
    }
    // A box, particles, no membrane: no pair at all. Nothing is evaluated, and the particles are
    // bitwise those of the scene without a contact module.
    const std::string box = "domain: {shape: box, length: 4 um, height: 4 um, width: 4 um, dx: 0.5 um}\n";
    const std::string p = "  particles: {type: brownian_ld, count: 200, diameter: 100 nm, seed: 3}\n";
    std::uint64_t with = 0, without = 0;
    {
        SceneRun s(deck(box, "  contact: {type: contact_morse, particles: particles}\n" + p, 20, ", dt: 1e-7 s"),
                   "hemoscale_effects_contact_box");
        s.sim->advance(20);
        auto* c = s.module<contact_morse::ContactMorse>("contact");
        EXPECT_TRUE(c->active_pairs().empty());
        EXPECT_EQ(c->evaluations(), 0);
        with = s.module<brownian_ld::BrownianLD>("particles")->state_hash();
    }
    {
        SceneRun s(deck(box, p, 20, ", dt: 1e-7 s"), "hemoscale_effects_nocontact_box");
        s.sim->advance(20);
        without = s.module<brownian_ld::BrownianLD>("particles")->state_hash();
    }
    EXPECT_EQ(with, without);
    // One cell, no particles, its own opposite sheet not asked for (cell_cell.self: false): no
    // cell-cell pair (nothing to touch), so no triangle bins either: the cell-wall pair tests each
    // vertex against the analytic wall. With cell_cell.self (the default) the one cell has a pair.
    {
        SceneRun s(deck("domain: {shape: tube, diameter: 12 um, length: 12 um, dx: 0.5 um}\n",
                        "  contact: {type: contact_morse, membrane: cells, cell_cell: {self: false}}\n"
                        "  cells: {type: membrane_sl, mesh: {vertices: 162}, cells: {centres: [6, 0, 0]}}\n",
                        2, ", dt: 1e-8 s"),
                   "hemoscale_effects_one_cell");
        auto* c = s.module<contact_morse::ContactMorse>("contact");
        EXPECT_EQ(c->active_pairs(), std::vector<std::string>{"cell-wall"});
        EXPECT_EQ(c->surface(), nullptr);
    }
    {
        SceneRun s(deck("domain: {shape: tube, diameter: 12 um, length: 12 um, dx: 0.5 um}\n",
                        "  contact: {type: contact_morse, membrane: cells}\n"
                        "  cells: {type: membrane_sl, mesh: {vertices: 162}, cells: {centres: [6, 0, 0]}}\n",
                        2, ", dt: 1e-8 s"),
                   "hemoscale_effects_one_cell_self");
        auto* c = s.module<contact_morse::ContactMorse>("contact");
        EXPECT_EQ(c->active_pairs(), (std::vector<std::string>{"cell-self", "cell-wall"}));
        EXPECT_NE(c->surface(), nullptr);
    }
}

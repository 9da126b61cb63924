// hemoscale — tests/stability/test_stability_cells.cpp
// Requirement (issue 14 "Hard cases", issue 17 stability suite): cells coupled to the plasma by the
// paper's link bounce-back (coupling/fluid_membrane) in hard scenes either run their length with
// asserted invariants or are refused before the first step with the reason and the bound:
//   capillary number 2 (an RBC in the 10 um tube with its shear modulus lowered); a cell brushing
//   the tube wall (gap 0.5 um, with and without Morse cell-wall contact); two capsules colliding
//   head on in shear between moving walls (Morse cell-cell on); a capsule squeezed against both
//   walls of a narrow channel by a load; a cell wider than its tube (refused); the capsule across
//   the slab boundary under 2 ranks.
// Invariants, sampled along the run: no NaN (vertex positions, the fluid's mass); each cell's area
// and volume within 3 % and 2 % of its reference; no membrane crossing (no vertex of one cell
// inside another, by the solid-angle winding number of the other's closed mesh, and no vertex
// beyond the wall); the minimum cell-wall and cell-cell distances stay positive; the fluid's mass
// kept; every counted clamp or fallback (the fluid's wall-link fallbacks and clamped fractions)
// zero (tests/stability/cells_watch.hpp). Measured numbers are printed as [ measured ] lines.
#include "coupling/fluid_membrane/fluid_membrane.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "tests/support/scene.hpp"
#include "modules/fluid_lbm/lattice.hpp"
#include "tests/stability/cells_watch.hpp"

#include "core/error.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

using namespace hemoscale;
using hemoscale::test_support::SceneRun;
using hemoscale::test_support::start_in_shear;
using namespace hemoscale::stability_cells;

namespace {

std::string refusal(const std::string& text)
{
    try {
        SceneRun s(text, "hemoscale_stab_cells_refused");
    } catch (const Error& e) {
        std::printf("[ message ] %s\n", e.what());
        return e.what();
    }
    return "";
}

/// The 10 um tube of inputs/rbc_tube10.yaml (relaxed Reynolds 0.5, wall shear rate 1000 1/s, the
/// cell's density raised with the fluid's), shorter in time.
std::string tube_deck(const std::string& cells, long steps, const std::string& extra = "", double diameter = 10.0)
{
    return "scene: {name: stability_cells}\n"
           "domain: {shape: tube, diameter: " + std::to_string(diameter) + " um, length: 20 um, dx: 0.5 um}\n"
           "physics: {temperature: 310 K, viscosity: 1.2 cP}\n"
           "time: {steps: " + std::to_string(steps) + "}\n"
           "modules:\n"
           "  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0, reynolds_mode: relaxed, reynolds: 0.5, "
           "drive: {wall_shear_rate: 1000 1/s}}\n"
           "  cells: {type: membrane_sl, cell_density: 24000 kg/m^3, " + cells + "}\n"
           "  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}\n" + extra +
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}


/// A channel of `height` um between walls moving at +-U (m/s), 162-vertex spherical capsules of
/// radius 2 um at `centres`, contact lines `extra`.
std::string channel_deck(double length, double height, double width, double U, const std::string& cells,
                         long steps, const std::string& extra)
{
    return "scene: {name: stability_cells}\n"
           "domain: {shape: channel, length: " + std::to_string(length) + " um, height: " + std::to_string(height) +
           " um, width: " + std::to_string(width) + " um, dx: 0.5 um}\n"
           "physics: {temperature: 310 K}\n"
           "time: {steps: " + std::to_string(steps) + "}\n"
           "modules:\n"
           "  fluid: {type: fluid_lbm, walls: {top_velocity: " + std::to_string(U) + " m/s, bottom_velocity: " +
           std::to_string(-U) + " m/s}}\n"
           "  cells: {type: membrane_sl, mesh: {shape: sphere, radius: 2 um, vertices: 162}, " + cells + "}\n"
           "  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}\n" + extra +
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

} // namespace

TEST(StabilityCells, CapillaryNumberTwoInTheTenMicronTube)
{
    // inputs/rbc_tube10.yaml at Ca = mu gamma_w a_RBC / G_s = 2: G_s = 1.2e-3 x 1000 x 3.91e-6 / 2
    // = 2.35 uN/m (the deck's 6.3 uN/m gives 0.74). 1500 steps (1.25 ms, gamma_w t = 1.25): the disc
    // folds into a deep parachute. Measured: area +1.37 %, volume +0.14 %, closest vertex 1.08 um
    // from the wall, fluid mass 8e-14 (3000 steps by hand with the driver: area 1.48 %, volume
    // 0.33 %, still bounded).
    SceneRun s(tube_deck("cells: {centres: [10, 0, 0], axis: x}, shear_modulus: 2.35 uN/m", 1500), "hemoscale_stab_ca2");
    const Watch w = run(s, 1500, 5, "Ca = 2, RBC in the 10 um tube");
    expect_invariants(s, w);
}

TEST(StabilityCells, ACellBrushingTheTubeWallWithAndWithoutCellWallContact)
{
    // The deck's RBC across the flow, its centre 0.6 um off the axis: its rim 0.5 um from the wall
    // of the 10 um tube (measured min vertex-wall distance at the start below). 2000 steps
    // (1.7 ms): the flow carries it along the wall; with contact_morse cell-wall (r0 = 0.25 um) the
    // pair is active but the gap stays above r0 unless the cell is pushed into the wall.
    double gap_without = -1.0;
    for (bool contact : {false, true}) {
        SceneRun s(tube_deck("cells: {centres: [10, 0.6, 0], axis: x}", 2000,
                             contact ? "  contact: {type: contact_morse, membrane: cells}\n" : ""),
                   "hemoscale_stab_brush");
        ASSERT_EQ(s.module<contact_morse::ContactMorse>("contact") != nullptr, contact);
        Watch w0;
        sample(s, w0);
        // The start: the gap is ~0.5 um (the rim's outermost vertex).
        EXPECT_NEAR(w0.min_wall, 0.5e-6, 0.1e-6);
        const Watch w = run(s, 2000, 5, contact ? "brushing the wall, cell-wall contact on" : "brushing the wall, no contact");
        // The rim comes within one spacing of the wall: links from the last fluid row across the
        // membrane into wall nodes have no second fluid end and are left to the wall's bounce-back
        // (coupling.wall_links_skipped, measured 6621 link-steps; docs/fluid-membrane.md, hard
        // cases). The wall bounces them at rest: the membrane is missed there, the mass is kept.
        expect_invariants(s, w, {"wall_links_skipped"});
        // The flow's lift keeps the rim off the wall (measured 0.491 um at the closest): the
        // cell-wall pair stays outside its range r0 = 0.25 um, so with contact on the run is the
        // same to round-off. Measured: area 1.59 %, volume 0.19 % in both.
        if (contact) {
            EXPECT_GT(w.min_cw, 0.25e-6);
            EXPECT_NEAR(w.min_wall, gap_without, 1e-12);
        } else {
            gap_without = w.min_wall;
        }
    }
}

TEST(StabilityCells, TwoCapsulesCollidingHeadOnInShearWithCellCellContact)
{
    // Walls at +-0.2 m/s, 12 um apart: gamma = 3.3e4 1/s (lattice wall speed 0.014), Re = gamma
    // a^2/nu = 0.11, Ca = mu gamma a/G_s = 1.2e-3 x 3.3e4 x 2e-6 / 1600e-6 = 0.05, the area modulus
    // raised to 20 mN/m (K/G_s ~ 14) so that the capsules hold their area as an RBC does. Radius
    // 2 um, centres 0.8 um above and below the mid-plane and 5 um apart along x: they approach at
    // gamma x 1.6 um = 0.053 m/s and meet nearly head on (their y offsets overlap by 2.4 of the
    // 4 um diameter); 3500 steps take them past the closest approach, with the cell-cell pair
    // inside its range r0 = 0.25 um. Measured: area 1.62 %, volume 1.31 % (a single capsule in the
    // same shear: 0.29 % over the same strain, 0.08 % at half the wall speed: the leak into cells
    // scales with the lattice velocity), closest contact distance 0.118 um, no vertex inside the
    // other capsule; the fluid's mass is kept to 2e-13 while links cross both membranes (it fell
    // by 2.1e-4 before both directions of such a link shared one wall velocity).
    // Measured before: with lattice wall speed 0.043 (gamma 1e5) the capsules' volume grows 4 %
    // in 2000 steps (the link bounce-back's leak into cells, docs/fluid-membrane.md, grows with the
    // membrane's lattice velocity): a too-long time step for this membrane, not a refusal.
    const double U = 0.2;
    SceneRun s(channel_deck(20, 12, 10, U, "cells: {centres: [7.5, 0.8, 5, 12.5, -0.8, 5]}, shear_modulus: 1600 uN/m, "
                                           "area_modulus: 20000 uN/m", 3500,
                            "  contact: {type: contact_morse, membrane: cells}\n"),
               "hemoscale_stab_collide");
    start_in_shear(s, U * s.sim->units().dt() / 0.5e-6);
    const Watch w = run(s, 3500, 20, "two capsules head on, cell-cell contact on");
    expect_invariants(s, w);
    // They did meet: the cell-cell pair came inside its range (measured 0.118 um).
    EXPECT_LT(w.min_cc, 0.25e-6);
}

TEST(StabilityCells, ACapsuleSqueezedAgainstBothWallsByALoad)
{
    // A soft capsule (radius 2 um, G_s = 72 uN/m) in a channel 5 um high (0.5 um gap to each wall),
    // fluid at rest, pulled toward both walls by the tweezers' load along y (200 pN per side):
    // cell-wall contact holds it off them. Control: without contact the same load presses the membrane
    // far closer to the wall. Measured with contact: area 2.37 %, volume 0.48 %, closest vertex
    // 0.121 um from the wall (inside the contact's range, and beyond the last fluid row at
    // 0.25 um), fluid mass kept to 1e-13 (-6.3e-6 before the two-sheet links' shared wall velocity).
    double held = 0.0;
    for (bool contact : {true, false}) {
        SceneRun s(channel_deck(12, 5, 10, 0.0, "cells: {centres: [6, 0, 5]}, shear_modulus: 72 uN/m, "
                                                "load: {force: 200 pN, axis: y}", 1500,
                                contact ? "  contact: {type: contact_morse, membrane: cells}\n" : ""),
                   "hemoscale_stab_squeeze");
        const Watch w = run(s, 1500, 10, contact ? "capsule squeezed against both walls, cell-wall contact on"
                                                 : "capsule squeezed against both walls, no contact (control)");
        if (contact) {
            // Pressed beyond the last fluid row: its crossed links into wall nodes are left to the
            // wall (coupling.wall_links_skipped, measured 14520 link-steps).
            expect_invariants(s, w, {"wall_links_skipped"});
            // It is pressed: the contact's cell-wall distance fell below its range r0 = 0.25 um
            // (measured 0.121 um).
            EXPECT_LT(w.min_cw, 0.25e-6);
            held = w.min_wall;
        } else {
            // Control: without contact the same load presses the membrane onto the wall (measured
            // 0.007 um against 0.121 um with contact; the fluid's wall links still keep it inside).
            EXPECT_LT(w.min_wall, 0.25 * held) << "control: the contact is what holds the membrane off the wall";
            EXPECT_TRUE(w.finite);
            EXPECT_EQ(w.beyond_wall, 0);
        }
    }
}

TEST(StabilityCells, ACellWiderThanItsTubeIsRefusedBeforeTheFirstStep)
{
    // The deck's RBC across the flow (7.8 um across) in a 7 um tube: 0.4 um of its rim lies in the
    // wall. Refused by membrane_sl at set-up with the cell, how far it reaches and the fixes.
    const std::string msg = refusal(tube_deck("cells: {centres: [10, 0, 0], axis: x}", 10, "", 7.0));
    EXPECT_NE(msg.find("key 'modules.cells.cells.centres'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("cell 0 centred at (10, 0, 0) um reaches 0.4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("um beyond the wall"), std::string::npos) << msg;
    EXPECT_NE(msg.find("move the centre, turn the cell with cells.axis, or widen the tube or channel"), std::string::npos)
        << msg;
    // The same cell centred 2.6 um off the axis of the 10 um tube (rim 1.5 um into the wall) too.
    EXPECT_NE(refusal(tube_deck("cells: {centres: [10, 2.6, 0], axis: x}", 10)).find("beyond the wall"), std::string::npos);
    // Negative control: turned along the flow (cells.axis: y: 2.6 um thick across y, 7.8 um along
    // x and z) it still does not fit the 7 um tube; in the 10 um tube it is accepted.
    EXPECT_NE(refusal(tube_deck("cells: {centres: [10, 0, 0], axis: y}", 10, "", 7.0)).find("beyond the wall"),
              std::string::npos);
    EXPECT_EQ(refusal(tube_deck("cells: {centres: [10, 0, 0], axis: x}", 10)), "");
}

TEST(StabilityCells, TheCapsuleAcrossTheSlabBoundaryUnderTwoRanks)
{
    // tests/decks/bitwise_cells.yaml: a perturbed capsule centred at x = 6.1 um of a 12 um channel,
    // across the boundary of the two ranks' slabs (x = 6 um), in shear with net flow; 400 steps
    // instead of the deck's 60. Run by ctest on 2 ranks (test_stability_cells_np2) and within the
    // 1-rank binary; the invariants are the same. Measured (both): the perturbed start's errors
    // (area 0.46 %, volume 1.56 %) do not grow; fluid mass 2e-14 (4.9e-6 before the shared wall velocity).
    std::FILE* f = std::fopen(HEMOSCALE_SOURCE_DIR "/tests/decks/bitwise_cells.yaml", "r");
    ASSERT_NE(f, nullptr);
    std::string text;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
    std::fclose(f);
    SceneRun s(text, "hemoscale_stab_ranks");
    int ranks = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    const Watch w = run(s, 400, 8, "capsule across the slab boundary, " + std::to_string(ranks) + " rank(s)");
    expect_invariants(s, w);
}

TEST(StabilityCells, LightVerticesAtThePhysicalDensityStayStableWhenTheMembraneSubSteps)
{
    // inputs/rbc_tube10.yaml's scene (relaxed Re 0.5: the fluid's simulated density is 24000 kg/m^3)
    // with the cell at the physical 1100 kg/m^3: M = 1100 x 93.3 um^3 / 613 / (24000 x 0.125 um^3)
    // = 0.056 fluid-node masses per vertex. The link drag is taken implicitly (eqn:sl2 with
    // f_c - Z (v' - V)), which is stable for any vertex mass if V is the velocity the links were built
    // with. Until 2026-12-18 the membrane refreshed that mirror after every sub-step, so sub-step 2
    // onwards carried an explicit error Z (v_1 - V): the cell diverged at step 5 with its 29 sub-steps
    // (measured at 7ddd846), which was documented as a light-vertex threshold and refused below 0.5
    // node masses. Also measured after the fix: 6000 steps give v/U 1.3954 against 1.3952 at
    // 24000 kg/m^3 (docs/fluid-membrane.md, "Vertex mass").
    auto deck = [](const std::string& extra) {
        std::string d = tube_deck("cells: {centres: [10, 0, 0], axis: x}" + extra, 10);
        const std::string from = "cell_density: 24000 kg/m^3";
        d.replace(d.find(from), from.size(), "cell_density: 1100 kg/m^3");
        return d;
    };
    {
        // Coupled, the stand-alone drag is gone and the elastic bound alone sets the sub-steps: 1.
        SceneRun s(deck(""), "hemoscale_stab_light");
        auto* cells = s.module<membrane_sl::MembraneSL>("cells");
        ASSERT_TRUE(cells);
        const Watch w = run(s, 600, 3, "RBC at 0.056 fluid-node masses per vertex, 1 sub-step");
        EXPECT_EQ(cells->substeps(), 1) << "omega_max dt = " << cells->omega_max() * 8.333e-7;
        expect_invariants(s, w);
    }
    {
        // The hard case of the fix: ~30 membrane sub-steps per fluid step (stability_safety 0.0118 of
        // the linear limit), each taking the links' drag about the same V.
        SceneRun s(deck(", stability_safety: 0.0118"), "hemoscale_stab_light_sub");
        auto* cells = s.module<membrane_sl::MembraneSL>("cells");
        ASSERT_TRUE(cells);
        const Watch w = run(s, 400, 2, "RBC at 0.056 fluid-node masses per vertex, 30 sub-steps");
        EXPECT_GE(cells->substeps(), 20) << "the case must sub-step many times to test the mirror";
        expect_invariants(s, w);
    }
}

TEST(StabilityCells, AStiffCapsuleUnderTheImmersedBoundaryIsRefusedBeforeTheFirstStep)
{
    // inputs/capsule_shear.yaml's scene (R = 3 um, 642 vertices, gamma 1e4 1/s) under ibm with the
    // 4-point kernel, the membrane made stiffer: the explicit immersed-boundary step behaves as a
    // mass 1/sum(phi^2) on the stiffest mode's spring, B = dt^2 m omega_max^2 sum(phi^2)/(rho dx^3)
    // (stable for B < 4 in that model). Measured by hand (400 steps): G_s = 300000 uN/m (B = 2.16)
    // and 400000 (2.88) run, 470000 (3.38) and 550000 (3.95) stop with a link at its maximum length.
    auto deck = [](double G, double bmax) {
        char d[1024];
        std::snprintf(d, sizeof d, R"(scene: {name: stability_ibm}
domain: {shape: channel, length: 16 um, height: 16 um, width: 16 um, dx: 0.5 um}
physics: {temperature: 310 K}
time: {steps: 400}
modules:
  fluid: {type: fluid_lbm, walls: {top_velocity: 0.08 m/s, bottom_velocity: -0.08 m/s}}
  cells:
    type: membrane_sl
    mesh: {shape: sphere, radius: 3 um, vertices: 642}
    cells: {centres: [8, 0, 8]}
    shear_modulus: %g uN/m
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ibm, ibm_stability_max: %g}
output: {snapshots: 0, series: 0, checkpoints: 0}
)", G, bmax);
        return std::string(d);
    };
    const std::string msg = refusal(deck(550000.0, 2.5));
    EXPECT_NE(msg.find("the stability number B = dt^2 m omega_max^2 sum(phi^2) / (rho dx^3) is 3.9"), std::string::npos) << msg;
    EXPECT_NE(msg.find("above ibm_stability_max = 2.5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("or use method: ald"), std::string::npos) << msg;
    // Negative control: the check off, the refused capsule diverges (a guard trips within 400 steps).
    {
        std::string err;
        try {
            SceneRun s(deck(550000.0, 0.0), "hemoscale_stab_ibm");
            s.sim->advance(400);
        } catch (const Error& e) {
            err = e.what();
        }
        EXPECT_NE(err.find("reached its maximum length"), std::string::npos) << "B = 3.95 with the check off: " << err;
    }
    // Below the bound (B = 2.16): accepted and stable for 400 steps.
    EXPECT_EQ(refusal(deck(300000.0, 2.5)), "");
    SceneRun s(deck(300000.0, 2.5), "hemoscale_stab_ibm");
    const Watch w = run(s, 400, 4, "stiff capsule under ibm at B = 2.16");
    expect_invariants(s, w);
}

namespace {
struct Kicks {
    double vmax = 0.0;     ///< largest vertex speed over the run, over the centre-line speed U_max
    long touching = 0;     ///< particle-cell contacts summed over the sampled steps
};

/// One RBC in the 10 um tube with 100 nm particles at the paper's Morse depth (1e7 kT), coupled
/// both ways, each put 2 nm outside the Morse range of a random triangle (its free Brownian step
/// is 2.8 nm per axis: they enter the range at once and keep touching); `reaction` is the
/// contact's particle_cell.reaction; `galilean` false linearises the contact against the lab frame
/// (ContactMorse::set_galilean_contact), which presses the particles on the cell's leading faces in
/// by about one step's travel, U h (docs/contact.md, "In the relative motion").
Kicks particle_kicks(const std::string& reaction, long steps, bool galilean = true)
{
    SceneRun s(tube_deck("cells: {centres: [10, 0, 0], axis: x}", steps,
                         "  particles: {type: brownian_ld, count: 400, diameter: 100 nm, placement: {region: uniform, "
                         "radius_fraction: 0.6, avoid: cells}}\n"
                         "  pcoupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}\n"
                         "  contact: {type: contact_morse, particles: particles, membrane: cells, particle_cell: "
                         "{reaction: " + reaction + "}}\n"),
               "hemoscale_stab_kicks");
    auto* m = s.module<membrane_sl::MembraneSL>("cells");
    auto* c = s.module<contact_morse::ContactMorse>("contact");
    c->set_galilean_contact(galilean);
    {
        const auto x = s.module<brownian_ld::BrownianLD>("particles")->fields().x;
        const auto X = m->positions();
        const auto& cl = m->cells();
        const double off = c->particle_cell().r0 + 2e-9, dx = s.sim->domain().dx(), L = s.sim->domain().length();
        const auto o = s.sim->domain().origin();
        std::mt19937_64 rng(3);
        std::uniform_int_distribution<int> pick(0, cl.nt - 1);
        for (long i = 0; i < long(x.extent(0)); ++i) {
            const int t = pick(rng), a = cl.tri(t, 0), b = cl.tri(t, 1), cc = cl.tri(t, 2);
            double e1[3], e2[3], n[3], p[3];
            for (int k = 0; k < 3; ++k) {
                e1[k] = X(b, k) - X(a, k);
                e2[k] = X(cc, k) - X(a, k);
            }
            n[0] = e1[1] * e2[2] - e1[2] * e2[1];
            n[1] = e1[2] * e2[0] - e1[0] * e2[2];
            n[2] = e1[0] * e2[1] - e1[1] * e2[0];
            const double ln = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int k = 0; k < 3; ++k) p[k] = (X(a, k) + X(b, k) + X(cc, k)) / 3.0 + off * n[k] / ln; // outward
            p[0] -= L * std::floor(p[0] / L);
            for (int k = 0; k < 3; ++k) x(i, k) = (p[k] - o[k]) / dx;
        }
    }
    const double umax = 1000.0 * 5e-6 / 2.0 * s.sim->units().dt() / s.sim->domain().dx(); // gamma_w R/2, dx/dt
    Kicks k;
    for (long n = 0; n < steps; ++n) {
        s.sim->advance(1);
        const SurfaceMesh& mesh = m->mesh();
        for (long v = 0; v < mesh.nv; ++v) {
            const double sp = std::sqrt(mesh.v(v, 0) * mesh.v(v, 0) + mesh.v(v, 1) * mesh.v(v, 1) + mesh.v(v, 2) * mesh.v(v, 2));
            if (!(sp <= k.vmax * umax)) k.vmax = sp / umax; // NaN counts
        }
        if (n % 10 == 0) k.touching += c->stats().particle_cell;
    }
    return k;
}
} // namespace

TEST(StabilityCells, ParticlesAtThePapersDepthOnACellInFlowDoNotKickItsVertices)
{
    // The paper's particle-cell Morse (1e7 kT, beta 2 1/um) is stiff: h k/zeta ~ 300 for a 100 nm
    // particle at this step, and the particle steps linearly implicitly. The membrane must get what
    // that step transmits, not the Morse force at the step's start: a particle pressed in by some nm
    // gives ~nN there, 1e3 times the membrane's elastic forces, and the vertex (fictitious mass,
    // 4.6e-15 kg) jumps to several times the flow's speed. In the paper case
    // inputs/paper/dv10_hct20_dp100.yaml such kicks stretched a link to l_m at t gamma_w ~ 46
    // (docs/contact.md, "Particle reactions on membranes"). 1500 steps (gamma_w t = 1.25 ms x 1000).
    // Bound: the vertices move with the flow, below 2 U_max (the cell's own speed is ~1.4 U_mean =
    // 0.7 U_max; tank-treading and the parachute's folding add to it, not twice).
    // What pressed the particles in the paper case was the lab-frame linearisation of the contact (the
    // particles lagged the leading faces by U h, ~28 nm of the 60 nm range there); linearised in the
    // relative motion they ride at r0 and touch ~8 times less (3159 contacts sampled against 27000),
    // and the instantaneous reaction no longer kicks (1.03 U_max measured). So the press is made by
    // the lab-frame linearisation in the two runs that test the reaction under it. Measured: relative
    // motion, transmitted 1.09 U_max; lab frame, transmitted 0.84 U_max (~27000 contacts) and
    // instantaneous 14.4 U_max (the control, bound > 3: the kicked particles and vertices part).
    const Kicks t = particle_kicks("transmitted", 1500);
    std::printf("[ measured ] transmitted: max vertex speed %.3f U_max, %ld particle-cell contacts sampled\n", t.vmax, t.touching);
    EXPECT_GT(t.touching, 100) << "the particles must touch the cell (the test would be empty)";
    EXPECT_LT(t.vmax, 2.0);
    const Kicks p = particle_kicks("transmitted", 1500, false);
    std::printf("[ measured ] pressed (lab frame), transmitted: max vertex speed %.3f U_max, %ld contacts sampled\n", p.vmax, p.touching);
    EXPECT_GT(p.touching, 3 * t.touching) << "the lab-frame linearisation must press the particles in";
    EXPECT_LT(p.vmax, 2.0);
    const Kicks i = particle_kicks("instantaneous", 1500, false);
    std::printf("[ measured ] pressed (lab frame), instantaneous: max vertex speed %.3f U_max, %ld contacts sampled\n", i.vmax, i.touching);
    EXPECT_GT(i.vmax, 3.0) << "control: the instantaneous reaction must kick the vertices of a pressed cell";
}

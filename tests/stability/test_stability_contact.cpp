// hemoscale — tests/stability/test_stability_contact.cpp
// Requirement (issue 17, stability suite): Morse contact at ten times the paper's depth (D_e = 1e8
// k_BT) with 10 nm particles pressed against the wall (with and without a two-way coupled fluid)
// and against a cell runs its length with: no NaN, no particle inside the cell, the minimum
// distance kept (r0 minus the free entry step, docs/contact.md), the cell's area and volume kept,
// the fluid's mass kept, and no clamp: the particles' wall backstop (reflection at d_p/2) counts
// its events and the count must stay 0. Particles started inside a cell or the wall, and a time step
// beyond a module's stability bound (inertial particles with explicit Morse forces; a membrane
// with `stability: refuse`), are refused before the first step with the reason and the bound.
// Negative control of the counter: without contact the same pressed particles are reflected.
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/contact_morse/kernels.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "tests/support/scene.hpp"

#include "core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace hemoscale;
using hemoscale::test_support::SceneRun;

namespace {

const std::string kCell = "  cells: {type: membrane_sl, mesh: {vertices: 162}, drag: 1e-3 N*s/m, cell_density: 1e9 kg/m^3, "
                          "cells: {centres: [10, 0, 0]}}\n";

/// 8 um tube, 20 um long, dx 0.5 um; the paper's particle step at this lattice (3.5e-8 s) unless a
/// fluid sets it (physical density, tau = 1: 3.56e-8 s).
std::string deck(const std::string& modules, long steps, bool fluid = false)
{
    return "scene: {name: stability_contact}\n"
           "domain: {shape: tube, diameter: 8 um, length: 20 um, dx: 0.5 um}\n"
           "time: {steps: " + std::to_string(steps) + (fluid ? "" : ", dt: 3.5e-8 s") + "}\n"
           "modules:\n" + modules +
           (fluid ? "  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}\n"
                    "  fluid: {type: fluid_lbm, collision: trt, wall: bouzidi, reynolds_mode: physical, "
                    "drive: {wall_shear_rate: 1000 1/s}}\n"
                  : "") +
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

std::string contact_line(bool cells, double depth = 1e8)
{
    const std::string d = std::to_string(depth);
    return "  contact: {type: contact_morse, particles: particles" + std::string(cells ? ", membrane: cells" : "") +
           ", particle_wall: {depth: " + d + "}" + (cells ? ", particle_cell: {depth: " + d + "}" : "") + "}\n";
}

std::string particles_line(const std::string& force, const std::string& placement, long count = 400,
                           const std::string& extra = "")
{
    return "  particles: {type: brownian_ld, count: " + std::to_string(count) +
           ", diameter: 10 nm, seed: 5, external_force: " + force + ", placement: " + placement + extra + "}\n";
}

/// The free step of a particle outside the range (drift F dt/zeta plus 6 sigma of the noise):
/// how deep into the range its last free step may end (docs/contact.md, "Limit: entering the range").
double entry_allowance(double F, double dt, double zeta, double kT)
{
    return F * dt / zeta + 6.0 * std::sqrt(2.0 * kT * dt / zeta);
}

double fluid_mass(fluid_lbm::FluidLBM& f, bool& finite)
{
    std::vector<std::pair<std::string, double>> v;
    std::vector<std::string> u;
    f.diagnostics(v, u);
    double m = 0;
    for (const auto& [n, x] : v) {
        finite = finite && std::isfinite(x);
        if (n == "fluid.mass") m = x;
    }
    return m;
}

/// Penetration d at which the Morse force balances F (N): Fn(r0 - d) = F, by bisection.
double penetration(const contact_morse::Morse& m, double F)
{
    double a = 0.0, b = m.r0 + 1e-6;
    for (int i = 0; i < 200; ++i) {
        const double c = 0.5 * (a + b);
        (contact_morse::morse(m, m.r0 - c).Fn < F ? a : b) = c;
    }
    return 0.5 * (a + b);
}

std::string refusal(const std::string& text)
{
    try {
        SceneRun s(text, "hemoscale_stab_refused");
    } catch (const Error& e) {
        std::printf("[ message ] %s\n", e.what());
        return e.what();
    }
    return "";
}

} // namespace

TEST(StabilityContact, TenfoldDepthAgainstTheWallKeepsTheDistanceWithAndWithoutAFluid)
{
    // 400 particles of 10 nm pushed toward +y by 20 pN (47 kT across the 10 nm gap); explicit ratio
    // dt k/(2 zeta) = 530. 2000 steps: all arrive (7.8 um at 6.2 nm per step) and stay pressed.
    for (bool fluid : {false, true}) {
        SceneRun s(deck(contact_line(false) + particles_line("[0, 20, 0]", "{region: uniform, radius_fraction: 0.95}"),
                        2000, fluid),
                   "hemoscale_stab_wall");
        auto* c = s.module<contact_morse::ContactMorse>("contact");
        auto* ld = s.module<brownian_ld::BrownianLD>("particles");
        auto* fl = s.module<fluid_lbm::FluidLBM>("fluid");
        ASSERT_TRUE(c && ld && (fl || !fluid));
        bool finite = true;
        const double m0 = fl ? fluid_mass(*fl, finite) : 0.0;
        const auto& m = c->particle_wall();
        const double entry = m.r0 - entry_allowance(20e-12, s.sim->units().dt(), ld->zeta_si(), ld->kT_si());
        double rmin = 1e300;
        for (int k = 0; k < 20; ++k) {
            s.sim->advance(100);
            rmin = std::min(rmin, c->stats().min_particle_wall);
        }
        const double m1 = fl ? fluid_mass(*fl, finite) : 0.0;
        std::printf("[ measured ] wall, 1e8 kT%s: min distance %.3f nm (r0 %.1f nm, entry bound %.3f nm), pressed %ld, "
                    "reflections %ld, fluid mass drift %.2e\n",
                    fluid ? ", two-way fluid" : "", rmin * 1e9, m.r0 * 1e9, entry * 1e9, long(c->stats().particle_wall),
                    ld->wall_reflections(), fl ? m1 / m0 - 1.0 : 0.0);
        EXPECT_EQ(ld->wall_clearance().second, 0) << "NaN positions";
        // The entry bound is negative here (the free step, 16 nm, exceeds r0 = 15 nm), so the kept
        // distance asserted is the particle's radius: no particle overlaps the wall at any sampled
        // step (measured 9.7 nm; 7.2 nm over 1e5 steps, `hemoscale bench contact hard`); at the end
        // every pressed particle is at the force balance r0 - d(F), less 1 nm of thermal spread.
        EXPECT_GE(rmin, std::max(entry, 0.5 * 10e-9));
        EXPECT_GE(c->stats().min_particle_wall, m.r0 - penetration(m, 20e-12) - 1e-9);
        EXPECT_EQ(c->stats().particle_wall, 400) << "every particle pressed at the end";
        EXPECT_EQ(ld->wall_reflections(), 0) << "the backstop clamped particles: the contact did not hold them";
        if (fl) {
            EXPECT_TRUE(finite);
            // The interpolated wall's half-way fallbacks (q < 1/2 beside a one-node gap): counted,
            // reported, and none in this tube (16 nodes across).
            const Report rep = s.sim->report();
            const auto* fb = rep.find("fluid", "wall_link_fallbacks");
            ASSERT_NE(fb, nullptr);
            EXPECT_EQ(fb->value, 0.0);
            EXPECT_GT(rep.find("fluid", "wall_links")->value, 0.0);
            EXPECT_EQ(rep.find("fluid", "wall_link_fractions_clamped")->value, 0.0);
            // Bouzidi wall with its mass correction: round-off (docs/verification.md, test_mass 1.1e-12 / 2e4 steps).
            EXPECT_LT(std::abs(m1 / m0 - 1.0), 1e-12);
        }
    }
}

TEST(StabilityContact, TenfoldDepthAgainstACellKeepsTheDistanceAndTheCell)
{
    // A heavy, damped 162-vertex cell (vertex mass 5.8e-10 kg, drag 1e-3 N s/m: docs/contact.md's
    // hard case), 400 particles released 2.2 um above its centre and pushed into the dimple by 20 pN.
    SceneRun s(deck(contact_line(true) + particles_line("[0, 0, -20]", "{region: point, point: [10, 0, 2.2]}") + kCell,
                    1500),
               "hemoscale_stab_cell");
    auto* c = s.module<contact_morse::ContactMorse>("contact");
    auto* ld = s.module<brownian_ld::BrownianLD>("particles");
    auto* cells = s.module<membrane_sl::MembraneSL>("cells");
    ASSERT_TRUE(c && ld && cells);
    const auto& m = c->particle_cell();
    const double entry = m.r0 - entry_allowance(20e-12, s.sim->units().dt(), ld->zeta_si(), ld->kT_si());
    const auto e0 = cells->area_volume_errors();
    double rmin = 1e300;
    long inside = 0;
    for (int k = 0; k < 15; ++k) {
        s.sim->advance(100);
        rmin = std::min(rmin, c->stats().min_particle_cell);
        inside = std::max(inside, c->particles_inside());
    }
    const auto e1 = cells->area_volume_errors();
    const double area_err = e1.first - e0.first, vol_err = e1.second - e0.second;
    std::printf("[ measured ] cell, 1e8 kT: min distance %.3f nm (r0 %.1f nm, entry bound %.3f nm), pressed %ld, inside %ld, "
                "reflections %ld, change of the area error %.2e, of the volume error %.2e\n",
                rmin * 1e9, m.r0 * 1e9, entry * 1e9, long(c->stats().particle_cell), inside, ld->wall_reflections(),
                area_err, vol_err);
    EXPECT_EQ(ld->wall_clearance().second, 0) << "NaN positions";
    // The entry bound (negative here: the free step, 16 nm, exceeds r0) and, stronger, outside the
    // membrane at every sampled step (signed distance > 0; measured 3.4 nm).
    EXPECT_GE(rmin, std::max(entry, 0.0));
    EXPECT_EQ(inside, 0);
    EXPECT_GE(c->stats().particle_cell, 200) << "the particles must be pressed onto the cell";
    EXPECT_EQ(ld->wall_reflections(), 0);
    // The cell under the 8 nN the particles press into its dimple: its area and volume within 1 % of
    // the reference (the membrane's own bound under the tweezers' 193 pN is 0.7 %, docs/membrane.md;
    // measured here 0.08 % and 0.13 %: the heavy, strongly damped cell dents but does not collapse).
    EXPECT_LT(std::abs(area_err), 1e-2);
    EXPECT_LT(std::abs(vol_err), 1e-2);
}

TEST(StabilityContact, ParticlesStartedInsideACellOrTheWallAreRefused)
{
    const std::string cell_msg = refusal(
        deck(contact_line(true) + particles_line("[0, 0, 0]", "{region: point, point: [10, 0, 0]}", 1) + kCell, 10));
    EXPECT_NE(cell_msg.find("1 particles of 'particles' start inside cells of 'cells'"), std::string::npos) << cell_msg;
    EXPECT_NE(cell_msg.find("place them outside"), std::string::npos) << cell_msg;
    // 4.2 um from the axis of a 4 um radius tube: beyond the wall.
    const std::string wall_msg =
        refusal(deck(contact_line(false) + particles_line("[0, 0, 0]", "{region: point, point: [10, 4.2, 0]}", 1), 10));
    EXPECT_NE(wall_msg.find("key 'modules.particles.placement.region': a particle overlaps the wall"), std::string::npos)
        << wall_msg;
    EXPECT_NE(wall_msg.find("closer to the wall than d_p/2"), std::string::npos) << wall_msg;
    // Negative control: the same particle 3 um above the cell's centre is accepted.
    EXPECT_EQ(refusal(deck(contact_line(true) + particles_line("[0, 0, 0]", "{region: point, point: [10, 0, 3]}", 1) +
                           kCell, 10)),
              "");
}

TEST(StabilityContact, TimeStepsBeyondAModulesStabilityBoundAreRefusedWithTheBound)
{
    // Inertial particles add the Morse force explicitly: stable for dt k/(2 zeta) < 1; at 1e8 kT
    // and 3.5e-8 s it is 530. Refused in the contact's connect(), before the first step.
    const std::string inertial =
        refusal(deck(contact_line(false) + particles_line("[0, 20, 0]", "{region: uniform, radius_fraction: 0.5}", 10,
                                                          ", integrator: inertial"),
                     10));
    EXPECT_NE(inertial.find("key 'modules.contact.particle_wall.depth'"), std::string::npos) << inertial;
    EXPECT_NE(inertial.find("stable only for dt k/(2 zeta) < 1; here dt k(r0)/(2 zeta) = 529.8"), std::string::npos)
        << inertial;
    EXPECT_NE(inertial.find("use integrator: overdamped"), std::string::npos) << inertial;
    // Negative control: at D_e = 1e5 kT the ratio is 0.53 and the inertial particles run.
    {
        SceneRun s(deck(contact_line(false, 1e5) +
                            particles_line("[0, 20, 0]", "{region: uniform, radius_fraction: 0.5}", 10, ", integrator: inertial"),
                        10),
                   "hemoscale_stab_inertial_ok");
        s.sim->advance(10);
        EXPECT_EQ(s.module<brownian_ld::BrownianLD>("particles")->wall_clearance().second, 0);
    }
    // The membrane with stability: refuse and time.dt 1e-5 s, 17.7 x its stable step.
    const std::string membrane = refusal(
        "scene: {name: m}\ndomain: {shape: box, length: 20 um, height: 12 um, width: 12 um, dx: 0.5 um}\n"
        "time: {steps: 10, dt: 1e-5 s}\nmodules:\n"
        "  cells: {type: membrane_sl, mesh: {vertices: 162}, stability: refuse, cells: {centres: [10, 6, 6]}}\n"
        "output: {snapshots: 0, series: 0, checkpoints: 0}\n");
    EXPECT_NE(membrane.find("key 'modules.cells.stability': the time step 1e-05 s is"), std::string::npos) << membrane;
    EXPECT_NE(membrane.find("x the membrane's stable step"), std::string::npos) << membrane;
    EXPECT_NE(membrane.find("lower time.dt, or set stability: substep"), std::string::npos) << membrane;
}

TEST(StabilityContact, WithoutContactThePressedParticlesAreReflectedAndCounted)
{
    // Negative control of the zero count asserted above: the same 400 particles pushed onto the wall
    // with no contact module reach the backstop, which counts every reflection.
    SceneRun s(deck(particles_line("[0, 20, 0]", "{region: uniform, radius_fraction: 0.95}"), 2000), "hemoscale_stab_refl");
    auto* ld = s.module<brownian_ld::BrownianLD>("particles");
    s.sim->advance(2000);
    std::printf("[ measured ] no contact: %ld reflections in 2000 steps\n", ld->wall_reflections());
    EXPECT_GT(ld->wall_reflections(), 400);
    EXPECT_EQ(ld->wall_clearance().second, 0);
}

TEST(StabilityContact, AStepLongerThanTheContactRangeIsCountedNotHidden)
{
    // The same pressed particles at ten times the step (3.5e-7 s): the free drift alone, F dt/zeta =
    // 62 nm, exceeds r0 = 15 nm, so a particle just outside the range lands beyond the wall in one
    // step and only the backstop stops it. That is a clamp: it must show in the count (the zero
    // asserted above is meaningful), and the Morse pair must still hold them at the end.
    SceneRun s("scene: {name: stability_contact}\n"
               "domain: {shape: tube, diameter: 8 um, length: 20 um, dx: 0.5 um}\n"
               "time: {steps: 400, dt: 3.5e-7 s}\nmodules:\n" +
                   contact_line(false) + particles_line("[0, 20, 0]", "{region: uniform, radius_fraction: 0.95}") +
                   "output: {snapshots: 0, series: 0, checkpoints: 0}\n",
               "hemoscale_stab_long_step");
    auto* ld = s.module<brownian_ld::BrownianLD>("particles");
    s.sim->advance(400);
    std::printf("[ measured ] step 3.5e-7 s: %ld reflections\n", ld->wall_reflections());
    EXPECT_GT(ld->wall_reflections(), 0);
    EXPECT_EQ(ld->wall_clearance().second, 0);
}

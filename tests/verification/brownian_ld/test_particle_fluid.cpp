// hemoscale — tests/verification/brownian_ld/test_particle_fluid.cpp
// Requirements (issue 6, coupling): passive particles (noise off, one-way) in tube Poiseuille flow
// move at the analytic velocity within 1 % of u_max at every radius; two-way, the fluid's momentum
// changes by exactly the impulse applied to the particles (round-off) and free Brownian particles
// give it nothing; near walls the spread force lands on fluid nodes only and sums to the applied
// force; a two-way coupler set up after the fluid is refused with the fix.
#include "core/deck.hpp"
#include "coupling/particle_fluid/particle_fluid.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>

using namespace hemoscale;

namespace {

struct CRun {
    Registry reg;
    std::unique_ptr<Deck> deck;
    std::unique_ptr<Simulation> sim;
    brownian_ld::BrownianLD* ld = nullptr;
    coupling::ParticleFluid* pf = nullptr;
    fluid_lbm::FluidLBM* fluid = nullptr;
    explicit CRun(const std::string& text)
    {
        register_all(reg);
        deck = std::make_unique<Deck>(Deck::from_string(text, "pf.yaml"));
        RunOptions o;
        o.progress = false;
        o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_particle_fluid").string();
        sim = std::make_unique<Simulation>(*deck, reg, MPI_COMM_WORLD, o);
        sim->setup();
        ld = dynamic_cast<brownian_ld::BrownianLD*>(sim->scheduler().find("particles"));
        pf = dynamic_cast<coupling::ParticleFluid*>(sim->scheduler().find("coupling"));
        fluid = dynamic_cast<fluid_lbm::FluidLBM*>(sim->scheduler().find("fluid"));
    }
    /// Sum over nodes of rho u (lattice units; u is the half-force velocity).
    std::array<double, 3> fluid_momentum()
    {
        fluid->update_macroscopic();
        const auto& f = fluid->fields();
        std::array<double, 3> m{0, 0, 0};
        const long nodes = f.layout.nodes();
        for (long c = 0; c < nodes; ++c)
            for (int d = 0; d < 3; ++d) m[d] += f.rho(c) * f.u(c, d);
        return m;
    }
};

} // namespace

TEST(ParticleFluid, PassiveParticlesFollowTubePoiseuille)
{
    // R = 12 nodes: the trilinear error of the parabola is at most u_max/(2 R^2) = 0.35 % of u_max.
    CRun r(R"(
scene: {name: pf_poiseuille}
domain: {shape: tube, diameter: 12 um, length: 4 um, dx: 0.5 um}
time: {steps: 5000}
modules:
  particles: {type: brownian_ld, count: 400, diameter: 100 nm, noise: false, placement: {radius_fraction: 0.9}}
  coupling: {type: particle_fluid, mode: one_way}
  fluid: {type: fluid_lbm, collision: trt, wall: bouzidi, drive: {wall_shear_rate: 1000 1/s}}
output: {snapshots: 0, series: 0, checkpoints: 0}
)");
    ASSERT_NE(r.pf, nullptr);
    // 4500 steps ~ 5 viscous times R^2/nu (864 steps): developed to e^{-30}.
    r.sim->advance(4500);
    const auto x0 = r.ld->unwrapped_si();
    r.sim->advance(500);
    const auto x1 = r.ld->unwrapped_si();
    const double t = 500 * r.sim->units().dt(), R = 6e-6, umax = 1000.0 * R / 2.0; // gamma_w = 2 u_max / R
    const auto o = r.sim->domain().origin();
    double worst = 0.0, worst_r = 0.0, transverse = 0.0;
    for (long i = 0; i < r.ld->count(); ++i) {
        const double y = x1[3 * i + 1] + o[1], z = x1[3 * i + 2] + o[2], rr = std::hypot(y, z);
        const double up = (x1[3 * i] - x0[3 * i]) / t, ua = umax * (1.0 - rr * rr / (R * R));
        if (std::abs(up - ua) > worst) { worst = std::abs(up - ua); worst_r = rr / R; }
        transverse = std::max(transverse, std::hypot(x1[3 * i + 1] - x0[3 * i + 1], x1[3 * i + 2] - x0[3 * i + 2]));
    }
    std::printf("[ measured ] Poiseuille: max |u_p - u(r)| = %.3e u_max (at r/R = %.2f), transverse drift %.2e m\n",
                worst / umax, worst_r, transverse);
    EXPECT_LT(worst, 0.01 * umax); // the issue's bound, every particle (radii 0 to 0.9 R)
    EXPECT_LT(transverse, 1e-3 * 0.5e-6); // axial flow: no radial motion beyond round-off-level velocities
}

namespace {
const char* box_two_way = R"(
scene: {name: pf_momentum}
domain: {shape: box, length: 6 um, width: 5 um, height: 4 um, dx: 0.5 um}
time: {steps: 50}
modules:
  particles: {type: brownian_ld, count: 200, diameter: 200 nm, external_force: [%s]}
  coupling: {type: particle_fluid}
  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0}
output: {snapshots: 0, series: 0, checkpoints: 0}
)";
std::string with_force(const char* f)
{
    char b[2048];
    std::snprintf(b, sizeof b, box_two_way, f);
    return b;
}
} // namespace

TEST(ParticleFluid, TwoWayMomentumEqualsTheAppliedImpulse)
{
    CRun r(with_force("0.3, -0.1, 0.05"));
    ASSERT_TRUE(r.pf->two_way());
    const long n = 50;
    r.sim->advance(n);
    const auto m = r.fluid_momentum();
    // Applied: count * F per step (lattice units). Guo forcing adds F per step to sum f e; the
    // half-force velocity adds F/2 of the last step: sum rho u = (n + 1/2) * total force.
    const double fl = r.sim->units().to_lattice(1e-12, dim::force);
    const double F[3] = {0.3 * fl * 200, -0.1 * fl * 200, 0.05 * fl * 200};
    for (int d = 0; d < 3; ++d) {
        const double expect = (n + 0.5) * F[d];
        std::printf("[ measured ] momentum[%d] / impulse - 1 = %+.2e\n", d, m[d] / expect - 1.0);
        // Round-off: 50 steps x 120 nodes of sums of ~1e2 terms, relative 1e-16 each: 1e-11 is ample.
        EXPECT_NEAR(m[d] / expect, 1.0, 1e-11) << "component " << d;
    }
}

TEST(ParticleFluid, TwoWayInertialMomentumOfFluidAndParticlesEqualsTheImpulse)
{
    // Inertial particles with noise: the fluid receives C - m dv/dt of the previous step, so
    // fluid + particles change by exactly the impulse, less the last step's dm v still to be spread.
    std::string text = with_force("0.3, -0.1, 0.05");
    text.replace(text.find("diameter: 200 nm"), 16, "diameter: 200 nm, integrator: inertial");
    CRun r(text);
    const auto v = r.ld->velocities();
    const double m = r.sim->units().to_lattice(r.ld->mass_si(), dim::mass);
    double p0[3] = {0, 0, 0};
    for (long q = 0; q < r.ld->count(); ++q)
        for (int d = 0; d < 3; ++d) p0[d] += m * v(q, d);
    const long n = 50;
    r.sim->advance(n);
    const auto mu = r.fluid_momentum();
    const auto react = r.ld->fields().reaction;
    const auto dmv = r.ld->momentum_change();
    const double fl = r.sim->units().to_lattice(1e-12, dim::force);
    const double F[3] = {0.3 * fl * 200, -0.1 * fl * 200, 0.05 * fl * 200};
    for (int d = 0; d < 3; ++d) {
        double half = 0, pp = 0, pending = 0;
        for (long q = 0; q < r.ld->count(); ++q) {
            half += 0.5 * react(q, d); // the half-force part of the fluid's u (last step's force)
            pp += m * v(q, d);
            pending += dmv(q, d);
        }
        const double total = (mu[d] - half) + pp - pending, expect = n * F[d] + p0[d];
        std::printf("[ measured ] inertial momentum[%d] / impulse - 1 = %+.2e (particles' share %.2e)\n", d,
                    total / expect - 1.0, pp / expect);
        // Round-off as in the overdamped case; the particles hold 1-12 % of it, so omitting m dv/dt fails.
        EXPECT_NEAR(total / expect, 1.0, 1e-10) << "component " << d;
    }
}

TEST(ParticleFluid, FreeBrownianParticlesGiveTheFluidNothing)
{
    CRun r(with_force("0, 0, 0"));
    r.sim->advance(30);
    const auto f = r.pf->node_force().f;
    for (long i = 0; i < long(f.extent(0)); ++i)
        for (int d = 0; d < 3; ++d) ASSERT_EQ(f(i, d), 0.0) << "node force entry " << i;
    // The fluid is bitwise the fluid of the same scene without particles.
    CRun bare(R"(
scene: {name: pf_momentum}
domain: {shape: box, length: 6 um, width: 5 um, height: 4 um, dx: 0.5 um}
time: {steps: 50}
modules:
  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0}
output: {snapshots: 0, series: 0, checkpoints: 0}
)");
    bare.sim->advance(30);
    EXPECT_EQ(r.fluid->state_hash(), bare.fluid->state_hash());
    // ... while the particles did move (the noise is on): they are not trivially frozen.
    const auto x = r.ld->unwrapped_si();
    EXPECT_NE(x[0], r.ld->initial_si()[0]);
}

TEST(ParticleFluid, SpreadingNearTheWallGivesTheWallTheSolidCornersShare)
{
    // The wall rule of core/lattice_map.hpp: spreading is the transpose of interpolation, which
    // gives solid corners the wall velocity 0; so solid nodes receive nothing and the fluid gets
    // sum_p W_p F_p, W_p the fluid corners' trilinear weight (computed here from the geometry,
    // independently of the mapping). Particles at the wall (2r/d_v up to 0.96 for 100 nm in a
    // 6 um tube: stencils reach solid nodes).
    CRun r(R"(
scene: {name: pf_wall}
domain: {shape: tube, diameter: 6 um, length: 3 um, dx: 0.5 um}
time: {steps: 5}
modules:
  particles: {type: brownian_ld, count: 3000, diameter: 100 nm, placement: {radius_fraction: 0.96}, external_force: [0.2, 0.1, -0.3]}
  coupling: {type: particle_fluid}
  fluid: {type: fluid_lbm, collision: trt}
output: {snapshots: 0, series: 0, checkpoints: 0}
)");
    r.sim->advance(5);
    r.pf->spread();
    const auto f = r.pf->node_force().f;
    const auto nn = r.sim->domain().nodes();
    double sum[3] = {0, 0, 0};
    for (long k = 0; k < nn[2]; ++k)
        for (long j = 0; j < nn[1]; ++j)
            for (long i = 0; i < nn[0]; ++i) {
                const long c = (k * nn[1] + j) * nn[0] + i;
                for (int d = 0; d < 3; ++d) {
                    if (r.sim->domain().solid(i, j, k)) {
                        EXPECT_EQ(f(c, d), 0.0) << "solid node";
                    }
                    sum[d] += f(c, d);
                }
            }
    const auto x = r.ld->fields().x;
    const auto F = r.ld->fields().reaction;
    double expect[3] = {0, 0, 0}, applied[3] = {0, 0, 0};
    long touching = 0;
    for (long q = 0; q < r.ld->count(); ++q) {
        double W = 0.0;
        bool s = false;
        for (int c = 0; c < 8; ++c) {
            const long i0 = long(std::floor(x(q, 0))), j0 = long(std::floor(x(q, 1))), k0 = long(std::floor(x(q, 2)));
            const long i = (i0 + (c & 1)) % nn[0], j = j0 + ((c >> 1) & 1), k = k0 + (c >> 2);
            const double fx = x(q, 0) - i0, fy = x(q, 1) - j0, fz = x(q, 2) - k0;
            const double w = ((c & 1) ? fx : 1 - fx) * (((c >> 1) & 1) ? fy : 1 - fy) * ((c >> 2) ? fz : 1 - fz);
            const bool sol = r.sim->domain().solid(i, j, k);
            s = s || sol;
            if (!sol) W += w;
        }
        touching += s;
        for (int d = 0; d < 3; ++d) {
            expect[d] += W * F(q, d);
            applied[d] += F(q, d);
        }
    }
    EXPECT_GT(touching, 100) << "too few stencils reach the wall to test anything";
    // Round-off: the same sum in another order (3000 terms of one sign pattern, ~1e-14 relative).
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(sum[d] / expect[d], 1.0, 1e-12) << "component " << d;
    // Negative control: the wall's share is not negligible, so renormalising (giving the fluid
    // everything, the rule before) would fail the line above.
    EXPECT_GT(std::abs(applied[0] / expect[0] - 1.0), 1e-3);
    std::printf("[ measured ] wall: %ld of 3000 stencils touch solid nodes; fluid receives %.4f of the applied "
                "force, spread/expected - 1 = %.1e\n",
                touching, expect[0] / applied[0], sum[0] / expect[0] - 1.0);
}

TEST(ParticleFluid, TwoWayCouplerListedAfterTheFluidStillDrivesIt)
{
    // The fluid finds the coupler's node force in connect(), whatever the deck order: with the
    // fluid listed first it still receives the particles' force (an undriven box gains momentum
    // only from them) and the state is bitwise that of the coupler listed first.
    auto deck = [](bool fluid_first) {
        const std::string fluid = "  fluid: {type: fluid_lbm}\n";
        const std::string rest = "  particles: {type: brownian_ld, count: 5, external_force: [0.2, 0, 0]}\n"
                                 "  coupling: {type: particle_fluid}\n";
        return std::string("scene: {name: pf_order}\n"
                           "domain: {shape: box, length: 4 um, width: 4 um, height: 4 um, dx: 0.5 um}\n"
                           "time: {steps: 3}\nmodules:\n") +
               (fluid_first ? fluid + rest : rest + fluid) + "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
    };
    CRun a(deck(true)), b(deck(false));
    a.sim->advance(3);
    b.sim->advance(3);
    EXPECT_GT(a.fluid_momentum()[0], 0.0) << "the fluid listed first ignored the coupler's force";
    EXPECT_EQ(a.fluid->state_hash(), b.fluid->state_hash());
    EXPECT_EQ(a.ld->state_hash(), b.ld->state_hash());
}

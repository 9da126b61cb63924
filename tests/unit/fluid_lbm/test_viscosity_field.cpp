// hemoscale — tests/unit/fluid_lbm/test_viscosity_field.cpp
// Requirements (per-node viscosity, core/seams.hpp NodeViscosity):
// - a field of ratio 1 everywhere gives populations bitwise identical to the uniform fluid (BGK and
//   TRT, with a node force and moving walls, both AA parities); one node at another ratio changes
//   them (negative control: the field is used);
// - a ratio written by the owner takes effect at the next step, and the ratios are checked at
//   the first step of each new `version` (the contract that lets the fluid skip the check);
// - fluid_lbm takes a `*.viscosity` published by another module in connect(), and refuses two.
#include "core/context.hpp"
#include "core/deck.hpp"
#include "core/error.hpp"
#include "core/registry.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

using namespace hemoscale;
using namespace hemoscale::fluid_lbm;

namespace {

/// 8 x 10 x 6 channel (walls normal to y, the top one moving), a body force and a node force.
struct Scene {
    Domain d = Domain::make(Shape::Channel, 1.0, 8, 6, 10);
    AALattice lat{d, 1.0};
    Kokkos::View<double* [3]> nf;
    long nodes;
    Scene()
    {
        const auto n = lat.n();
        nodes = n[0] * n[1] * n[2];
        nf = Kokkos::View<double* [3]>("nf", nodes);
        for (long c = 0; c < nodes; ++c) {
            nf(c, 0) = 1e-5 * double(c % 7);
            nf(c, 1) = -2e-6 * double(c % 5);
            nf(c, 2) = 3e-6 * double(c % 3);
        }
        lat.set_wall_velocity([](long, long j, long) { return std::array<double, 3>{j > 5 ? 0.01 : 0.0, 0.0, 0.002}; });
    }
    std::uint64_t run(const Collision& c, long steps)
    {
        for (long s = 0; s < steps; ++s) lat.step(c, {1e-5, 0, 0}, nf);
        return lat.hash();
    }
};

NodeViscosity uniform_field(long nodes, double value)
{
    NodeViscosity v;
    v.ratio = ScalarView("ratio", nodes);
    Kokkos::deep_copy(v.ratio, value);
    v.version = 1;
    return v;
}

} // namespace

TEST(ViscosityField, RatioOneIsBitwiseTheUniformFluid)
{
    const double tau = 0.8, lam = 3.0 / 16.0;
    for (const bool trt : {false, true}) {
        const Collision c = trt ? Collision::trt(tau, lam) : Collision::bgk(tau);
        for (long steps : {7L, 20L}) { // odd and even step counts (both AA parities last)
            Scene a, b, e;
            const auto h_uniform = a.run(c, steps);
            NodeViscosity one = uniform_field(b.nodes, 1.0);
            b.lat.set_viscosity(&one, tau, trt ? lam : 0.0);
            EXPECT_EQ(b.run(c, steps), h_uniform) << (trt ? "trt" : "bgk") << " " << steps << " steps";
            // Negative control: one fluid node (i 3, j 4, k 2) at ratio 1.5.
            NodeViscosity other = uniform_field(e.nodes, 1.0);
            other.ratio(3 + 8 * (4 + 12 * 2)) = 1.5;
            e.lat.set_viscosity(&other, tau, trt ? lam : 0.0);
            EXPECT_NE(e.run(c, steps), h_uniform) << (trt ? "trt" : "bgk");
        }
    }
}

TEST(ViscosityField, ChangesTakeEffectAtTheNextStepAndEachVersionIsChecked)
{
    const Collision c = Collision::bgk(0.8);
    Scene ref, s, bad;
    NodeViscosity one = uniform_field(s.nodes, 1.0), two = uniform_field(s.nodes, 2.0);
    ref.lat.set_viscosity(&one, 0.8, 0.0);
    NodeViscosity v = uniform_field(s.nodes, 1.0);
    s.lat.set_viscosity(&v, 0.8, 0.0);
    // 5 steps at ratio 1, then the owner writes ratio 2 and a new version: the same as switching
    // to a field of ratio 2 after 5 steps.
    ref.run(c, 5);
    s.run(c, 5);
    Kokkos::deep_copy(v.ratio, 2.0);
    ++v.version;
    ref.lat.set_viscosity(&two, 0.8, 0.0);
    EXPECT_EQ(s.run(c, 6), ref.run(c, 6));
    Scene never;
    never.lat.set_viscosity(&two, 0.8, 0.0);
    EXPECT_NE(never.run(c, 11), ref.lat.hash()); // control: ratio 2 from the start differs
    // A ratio out of range written later is refused at the first step of its version.
    NodeViscosity w = uniform_field(bad.nodes, 1.0);
    bad.lat.set_viscosity(&w, 0.8, 0.0);
    bad.run(c, 3);
    w.ratio(3 + 8 * (4 + 12 * 2)) = 20.0; // tau_n = 6.5 > 3 (BGK)
    ++w.version;
    EXPECT_THROW(bad.run(c, 1), Error);
}

TEST(ViscosityField, WrongSizeAndAMismatchedCollisionAreRefused)
{
    Scene s;
    NodeViscosity v = uniform_field(s.nodes - 1, 1.0);
    s.lat.set_viscosity(&v, 0.8, 0.0);
    EXPECT_THROW(s.lat.step(Collision::bgk(0.8), {0, 0, 0}, {}), Error);
    Scene t;
    NodeViscosity w = uniform_field(t.nodes, 1.0);
    t.lat.set_viscosity(&w, 0.8, 0.0);
    EXPECT_THROW(t.lat.step(Collision::trt(0.8, 3.0 / 16.0), {0, 0, 0}, {}), Error); // set for BGK
    EXPECT_THROW(t.lat.set_viscosity(&w, 0.5, 0.0), Error);
}

// ---- the module path: a `*.viscosity` provider found in connect() ----
namespace {

/// Test-only module: a uniform viscosity ratio on every node of the fluid's slab.
class UniformViscosity final : public Module {
public:
    UniformViscosity(const std::string& name, const Parameters& p, const Domain& d)
        : Module(name), ratio_(p.real("ratio")), domain_(d) {}
    std::string type() const override { return "test_uniform_viscosity"; }
    std::vector<FieldDecl> provides() const override { return {{name() + ".viscosity", "uniform ratio"}}; }
    std::vector<Phase> phases() const override { return {}; }
    void setup(Context& ctx) override
    {
        const SlabDecomposition dec(ctx.comm(), domain_.nodes()[0]);
        v_ = uniform_field(dec.count() * domain_.nodes()[1] * domain_.nodes()[2], ratio_);
        ctx.fields().publish<NodeViscosity*>(name() + ".viscosity", &v_, name());
    }
    void run(Phase, const StepInfo&) override {}

private:
    double ratio_;
    Domain domain_;
    NodeViscosity v_;
};

void register_test(Registry& r)
{
    r.add("test_uniform_viscosity",
          {"test", "uniform viscosity ratio (tests only)",
           [] {
               ParameterSchema s("test_uniform_viscosity", "Uniform viscosity ratio.");
               s.real("ratio", "ratio").required();
               return s;
           },
           [](const std::string& n, const Parameters& p, const Domain& d, const Physics&) {
               return std::make_unique<UniformViscosity>(n, p, d);
           }});
}

std::string deck(const std::string& extra)
{
    return R"(
scene: {name: viscosity}
domain: {shape: channel, height: 8 um, width: 2 um, length: 4 um, dx: 0.5 um}
time: {steps: 40}
modules:
  fluid: {type: fluid_lbm, collision: trt, reynolds_mode: physical, drive: {pressure_gradient: 2e5 Pa/m}}
)" + extra + "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

std::uint64_t run(const std::string& text)
{
    Registry reg;
    register_all(reg);
    register_test(reg);
    Deck d = Deck::from_string(text, "viscosity.yaml");
    RunOptions o;
    o.progress = false;
    o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_viscosity_field").string();
    Simulation sim(d, reg, MPI_COMM_WORLD, o);
    sim.setup();
    sim.advance(sim.total_steps());
    return sim.scheduler().find("fluid")->state_hash();
}

} // namespace

TEST(ViscosityField, TheModuleTakesOneProviderAndRefusesTwo)
{
    const auto h_none = run(deck(""));
    EXPECT_EQ(run(deck("  a: {type: test_uniform_viscosity, ratio: 1}\n")), h_none);
    EXPECT_NE(run(deck("  a: {type: test_uniform_viscosity, ratio: 2}\n")), h_none);
    try {
        run(deck("  a: {type: test_uniform_viscosity, ratio: 1}\n  b: {type: test_uniform_viscosity, ratio: 1}\n"));
        ADD_FAILURE() << "two viscosity providers were accepted";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("'a.viscosity' and 'b.viscosity'"), std::string::npos) << msg;
    }
    // A ratio out of range is refused at the first step, naming the provider and the bound.
    try {
        run(deck("  a: {type: test_uniform_viscosity, ratio: 0.001}\n"));
        ADD_FAILURE() << "ratio 0.001 was accepted";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("a.viscosity"), std::string::npos) << msg;
        EXPECT_NE(msg.find("below the bound 0.51"), std::string::npos) << msg;
    }
}

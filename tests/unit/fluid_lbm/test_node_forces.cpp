// hemoscale — tests/unit/fluid_lbm/test_node_forces.cpp
// Requirement: a per-node force density supplied by other modules through `*.node_force` enters
// Guo's forcing exactly like the body force: two providers of F/2 each, gathered by the fluid in
// name order, give a state bitwise identical to a body force F; the providers are set up first.
#include "core/context.hpp"
#include "core/deck.hpp"
#include "core/registry.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace hemoscale;

namespace {

/// Test-only module: a uniform force density along x on every fluid node (lattice units).
class UniformForce final : public Module {
public:
    UniformForce(const std::string& name, const Parameters& p, const Domain& d)
        : Module(name), g_(p.real("pressure_gradient")), domain_(d) {}
    std::string type() const override { return "test_uniform_force"; }
    std::vector<FieldDecl> provides() const override { return {{name() + ".node_force", "uniform force"}}; }
    std::vector<Phase> phases() const override { return {}; }
    void setup(Context& ctx) override
    {
        const SlabDecomposition dec(ctx.comm(), domain_.nodes()[0]);
        const long nodes = dec.count() * domain_.nodes()[1] * domain_.nodes()[2];
        nf_.f = Vec3View("test::force", nodes);
        const double f = ctx.units().to_lattice(g_, dim::pressure_gradient);
        for (long c = 0; c < nodes; ++c) nf_.f(c, 0) = f;
        ctx.fields().publish<NodeForce*>(name() + ".node_force", &nf_, name());
    }
    void run(Phase, const StepInfo&) override {}

private:
    double g_;
    Domain domain_;
    NodeForce nf_;
};

void register_test(Registry& r)
{
    r.add("test_uniform_force",
          {"test", "uniform node force (tests only)",
           [] {
               ParameterSchema s("test_uniform_force", "Uniform node force density along x.");
               s.quantity("pressure_gradient", dim::pressure_gradient, "Pa/m", "force density").required();
               return s;
           },
           [](const std::string& n, const Parameters& p, const Domain& d, const Physics&) {
               return std::make_unique<UniformForce>(n, p, d);
           }});
}

const char* deck_body = R"(
scene: {name: forces}
domain: {shape: channel, height: 8 um, width: 2 um, length: 4 um, dx: 0.5 um}
time: {steps: 200}
modules:
  fluid: {type: fluid_lbm, collision: trt, reynolds_mode: physical, drive: {pressure_gradient: 2e5 Pa/m}}
output: {snapshots: 0, series: 0, checkpoints: 0}
)";

const char* deck_field = R"(
scene: {name: forces}
domain: {shape: channel, height: 8 um, width: 2 um, length: 4 um, dx: 0.5 um}
time: {steps: 200}
modules:
  b: {type: test_uniform_force, pressure_gradient: 1e5 Pa/m}
  fluid: {type: fluid_lbm, collision: trt, reynolds_mode: physical}
  a: {type: test_uniform_force, pressure_gradient: 1e5 Pa/m}
output: {snapshots: 0, series: 0, checkpoints: 0}
)";

std::uint64_t run(const char* text, double* flow)
{
    Registry reg;
    register_all(reg);
    register_test(reg);
    Deck deck = Deck::from_string(text, "forces.yaml");
    RunOptions o;
    o.progress = false;
    o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_node_forces").string();
    Simulation sim(deck, reg, MPI_COMM_WORLD, o);
    sim.setup();
    sim.advance(sim.total_steps());
    auto* f = dynamic_cast<fluid_lbm::FluidLBM*>(sim.scheduler().find("fluid"));
    *flow = f->flow_rate();
    return f->state_hash();
}

} // namespace

TEST(NodeForces, TwoProvidersOfHalfTheForceEqualTheBodyForceBitwise)
{
    double q_body = 0, q_field = 0;
    const auto h_body = run(deck_body, &q_body);
    const auto h_field = run(deck_field, &q_field);
    EXPECT_GT(q_body, 0.0);
    // Same dt in both (physical Re: the relaxation needs a drive to know the velocity scale).
    EXPECT_EQ(h_body, h_field); // F/2 + F/2 == F exactly, and 0 + F == F: the same arithmetic
    EXPECT_EQ(q_body, q_field);
}

// hemoscale — tests/unit/coupling/test_scheduler.cpp
// Requirement: the scheduler runs phases in the fixed order forces, spread, fluid, interpolate,
// integrate (sub-stepped), sets up providers before consumers and refuses a missing provider.
#include "core/context.hpp"
#include "core/error.hpp"
#include "coupling/run/scheduler.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

using namespace hemoscale;

namespace {

struct Recorder : Module {
    Recorder(std::string n, std::vector<Phase> ph, std::vector<std::string>* log, std::vector<FieldDecl> prov = {},
             std::vector<FieldDecl> need = {}, int sub = 1)
        : Module(std::move(n)), ph_(std::move(ph)), log_(log), prov_(std::move(prov)), need_(std::move(need)), sub_(sub)
    {
    }
    std::string type() const override { return "recorder"; }
    std::vector<Phase> phases() const override { return ph_; }
    std::vector<FieldDecl> provides() const override { return prov_; }
    std::vector<FieldDecl> needs() const override { return need_; }
    int substeps() const override { return sub_; }
    void setup(Context& ctx) override
    {
        log_->push_back("setup " + name());
        for (const auto& p : prov_) ctx.fields().publish(p.name, 1, name());
        for (const auto& n : need_) {
            if (!n.optional) {
                EXPECT_TRUE(ctx.fields().has(n.name)) << n.name << " published before " << name();
            }
        }
    }
    void run(Phase p, const StepInfo& s) override
    {
        log_->push_back(std::string(phase_name(p)) + " " + name() +
                        (s.substeps > 1 ? " " + std::to_string(s.substep) + "/" + std::to_string(s.substeps) : ""));
    }
    std::vector<Phase> ph_;
    std::vector<std::string>* log_;
    std::vector<FieldDecl> prov_, need_;
    int sub_;
};

struct Fixture {
    Domain domain = Domain::make(Shape::Box, 1.0, 4, 4, 4);
    UnitSystem units{1.0, 1.0, 1.0};
    Physics physics;
    FieldRegistry fields;
    Context ctx{domain, units, physics, fields, MPI_COMM_WORLD};
};

} // namespace

TEST(Scheduler, RunsPhasesInTheFixedOrderWhateverTheDeckOrder)
{
    std::vector<std::string> log;
    Scheduler s;
    // Added in reverse of the phase order on purpose.
    s.add(std::make_unique<Recorder>("particles", std::vector<Phase>{Phase::Integrate, Phase::Forces}, &log));
    s.add(std::make_unique<Recorder>("coupler", std::vector<Phase>{Phase::Interpolate, Phase::Spread}, &log));
    s.add(std::make_unique<Recorder>("fluid", std::vector<Phase>{Phase::Fluid}, &log));
    Fixture f;
    s.setup(f.ctx);
    log.clear();
    s.step({0, 0.0, 1.0, 0, 1});
    const std::vector<std::string> expected{"forces particles", "spread coupler", "fluid fluid",
                                            "interpolate coupler", "integrate particles"};
    EXPECT_EQ(log, expected);
}

TEST(Scheduler, SubStepsOnlyTheIntegratePhaseOfTheModuleThatAsks)
{
    std::vector<std::string> log;
    Scheduler s;
    s.add(std::make_unique<Recorder>("cells", std::vector<Phase>{Phase::Forces, Phase::Integrate}, &log,
                                     std::vector<FieldDecl>{}, std::vector<FieldDecl>{}, 3));
    Fixture f;
    s.setup(f.ctx);
    log.clear();
    s.step({0, 0.0, 1.0, 0, 1});
    const std::vector<std::string> expected{"forces cells", "integrate cells 0/3", "integrate cells 1/3",
                                            "integrate cells 2/3"};
    EXPECT_EQ(log, expected);
    EXPECT_NE(s.schedule().find("x3 sub-steps"), std::string::npos) << s.schedule();
}

TEST(Scheduler, SetsUpProvidersBeforeConsumers)
{
    std::vector<std::string> log;
    Scheduler s;
    s.add(std::make_unique<Recorder>("consumer", std::vector<Phase>{Phase::Integrate}, &log, std::vector<FieldDecl>{},
                                     std::vector<FieldDecl>{{"fluid.velocity", "velocity"}}));
    s.add(std::make_unique<Recorder>("fluid", std::vector<Phase>{Phase::Fluid}, &log,
                                     std::vector<FieldDecl>{{"fluid.velocity", "velocity"}}));
    Fixture f;
    s.setup(f.ctx);
    ASSERT_GE(log.size(), 2u);
    EXPECT_EQ(log[0], "setup fluid");
    EXPECT_EQ(log[1], "setup consumer");
    // Providers learn what is consumed, so they compute nothing for nobody.
    EXPECT_TRUE(f.ctx.is_needed("fluid.velocity"));
    EXPECT_FALSE(f.ctx.is_needed("fluid.density"));
}

TEST(Context, WildcardNeedsMatchBySuffix)
{
    Fixture f;
    f.ctx.set_needed({"*.node_force"});
    EXPECT_TRUE(f.ctx.is_needed("particles.node_force"));
    EXPECT_FALSE(f.ctx.is_needed("node_force"));
    EXPECT_FALSE(f.ctx.is_needed("particles.node_forces"));
}

TEST(Scheduler, RefusesAMissingProviderNamingModuleAndField)
{
    std::vector<std::string> log;
    Scheduler s;
    s.add(std::make_unique<Recorder>("tracers", std::vector<Phase>{Phase::Integrate}, &log, std::vector<FieldDecl>{},
                                     std::vector<FieldDecl>{{"fluid.velocity", "fluid velocity to advect with"}}));
    s.add(std::make_unique<Recorder>("cells", std::vector<Phase>{Phase::Forces}, &log,
                                     std::vector<FieldDecl>{{"cells.node_force", "force"}}));
    Fixture f;
    try {
        s.setup(f.ctx);
        FAIL() << "a missing provider was accepted";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'tracers'"), std::string::npos) << m;
        EXPECT_NE(m.find("'fluid.velocity'"), std::string::npos) << m;
        EXPECT_NE(m.find("cells.node_force"), std::string::npos) << m; // lists what is provided
    }
    EXPECT_TRUE(log.empty()) << "nothing may be set up when the check fails";
}

TEST(Scheduler, OptionalWildcardNeedsMatchEveryProviderOrNone)
{
    std::vector<std::string> log;
    Scheduler s;
    s.add(std::make_unique<Recorder>("fluid", std::vector<Phase>{Phase::Fluid}, &log, std::vector<FieldDecl>{},
                                     std::vector<FieldDecl>{{"*.node_force", "forces", true}}));
    Fixture f;
    EXPECT_NO_THROW(s.setup(f.ctx));
    EXPECT_EQ(log, std::vector<std::string>{"setup fluid"});
}

TEST(Scheduler, RefusesDuplicateModuleNamesAndDuplicateProviders)
{
    std::vector<std::string> log;
    Scheduler s;
    s.add(std::make_unique<Recorder>("a", std::vector<Phase>{}, &log, std::vector<FieldDecl>{{"x.f", ""}}));
    EXPECT_THROW(s.add(std::make_unique<Recorder>("a", std::vector<Phase>{}, &log)), Error);
    s.add(std::make_unique<Recorder>("b", std::vector<Phase>{}, &log, std::vector<FieldDecl>{{"x.f", ""}}));
    EXPECT_THROW(s.check(), Error);
}

TEST(Scheduler, TimesEveryPhaseAndModule)
{
    std::vector<std::string> log;
    Scheduler s;
    s.add(std::make_unique<Recorder>("fluid", std::vector<Phase>{Phase::Fluid}, &log));
    Fixture f;
    s.setup(f.ctx);
    for (int i = 0; i < 3; ++i) s.step({i, 0.0, 1.0, 0, 1});
    const auto t = s.timings();
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t[0].phase, "fluid");
    EXPECT_EQ(t[0].module, "fluid");
    EXPECT_EQ(t[0].calls, 3);
    EXPECT_NE(s.timing_table(3).find("fluid"), std::string::npos);
}

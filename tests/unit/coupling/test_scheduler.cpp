// hemoscale — tests/unit/coupling/test_scheduler.cpp
// Requirement: the scheduler runs phases in the fixed order forces, spread, fluid, interpolate,
// integrate (sub-stepped); calls setup() (publish) of every module before any connect() (look up),
// connecting a module after the providers of what it needs (cycles by name);
// orders the modules within a phase by their declared accesses (writers before readers, ties by
// type then name), whatever the insertion (deck) order; refuses an undeclared cycle or lag, accepts
// a declared one; and refuses a missing provider.
#include "core/context.hpp"
#include "core/error.hpp"
#include "coupling/run/scheduler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

using namespace hemoscale;

namespace {

struct Recorder : Module {
    Recorder(std::string n, std::vector<Phase> ph, std::vector<std::string>* log, std::vector<FieldDecl> prov = {},
             std::vector<FieldDecl> need = {}, int sub = 1, std::vector<Access> acc = {}, std::string type = "recorder")
        : Module(std::move(n)), ph_(std::move(ph)), log_(log), prov_(std::move(prov)), need_(std::move(need)), sub_(sub),
          acc_(std::move(acc)), type_(std::move(type))
    {
    }
    std::string type() const override { return type_; }
    std::vector<Access> access() const override { return acc_; }
    std::vector<Phase> phases() const override { return ph_; }
    std::vector<FieldDecl> provides() const override { return prov_; }
    std::vector<FieldDecl> needs() const override { return need_; }
    int substeps() const override { return sub_; }
    void setup(Context& ctx) override
    {
        log_->push_back("setup " + name());
        for (const auto& p : prov_) ctx.fields().publish(p.name, 1, name());
    }
    void connect(Context& ctx) override
    {
        log_->push_back("connect " + name());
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
    std::vector<Access> acc_;
    std::string type_;
};

/// A module taking part in `ph` with the accesses `acc` (no fields published).
std::unique_ptr<Recorder> actor(const std::string& name, std::vector<Phase> ph, std::vector<Access> acc,
                                std::vector<std::string>* log, const std::string& type = "recorder")
{
    return std::make_unique<Recorder>(name, std::move(ph), log, std::vector<FieldDecl>{}, std::vector<FieldDecl>{}, 1,
                                      std::move(acc), type);
}

std::vector<std::string> names(const std::vector<const Module*>& ms)
{
    std::vector<std::string> out;
    for (const Module* m : ms) out.push_back(m->name());
    return out;
}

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

TEST(Scheduler, PublishesEverythingBeforeAnyLookUp)
{
    std::vector<std::string> log;
    Scheduler s;
    // The consumer comes first in both the deck and name order: set-up in two stages makes that work.
    s.add(std::make_unique<Recorder>("consumer", std::vector<Phase>{Phase::Integrate}, &log, std::vector<FieldDecl>{},
                                     std::vector<FieldDecl>{{"fluid.velocity", "velocity"}}));
    s.add(std::make_unique<Recorder>("fluid", std::vector<Phase>{Phase::Fluid}, &log,
                                     std::vector<FieldDecl>{{"fluid.velocity", "velocity"}}));
    Fixture f;
    s.setup(f.ctx);
    // Set-up by name; the consumer connects after the provider of what it needs (a provider may
    // still change what it publishes in its connect: brownian_ld seeds among cells there).
    const std::vector<std::string> expected{"setup consumer", "setup fluid", "connect fluid", "connect consumer"};
    EXPECT_EQ(log, expected);
    // Providers learn what is consumed, so they compute nothing for nobody.
    EXPECT_TRUE(f.ctx.is_needed("fluid.velocity"));
    EXPECT_FALSE(f.ctx.is_needed("fluid.density"));
}

TEST(Scheduler, ConnectsProvidersFirstAndBreaksCyclesByName)
{
    std::vector<std::string> log;
    Scheduler s;
    using V = std::vector<FieldDecl>;
    const std::vector<Phase> ph{Phase::Forces};
    // a_contact needs z_particles.points, which needs b_cells.mesh: connect b, z, a (the first
    // ready by name each time). A fluid and its coupler need each other: with nothing else ready
    // the cycle falls back to name order (c_coupler before d_fluid).
    s.add(std::make_unique<Recorder>("a_contact", ph, &log, V{}, V{{"z_particles.points", ""}}));
    s.add(std::make_unique<Recorder>("z_particles", ph, &log, V{{"z_particles.points", ""}}, V{{"b_cells.mesh", ""}}));
    s.add(std::make_unique<Recorder>("b_cells", ph, &log, V{{"b_cells.mesh", ""}}));
    s.add(std::make_unique<Recorder>("d_fluid", ph, &log, V{{"d_fluid.lattice", ""}}, V{{"*.links", "", true}}));
    s.add(std::make_unique<Recorder>("c_coupler", ph, &log, V{{"c_coupler.links", ""}}, V{{"d_fluid.lattice", ""}}));
    Fixture f;
    s.setup(f.ctx);
    std::vector<std::string> connects;
    for (const auto& l : log)
        if (l.rfind("connect ", 0) == 0) connects.push_back(l.substr(8));
    EXPECT_EQ(connects, (std::vector<std::string>{"b_cells", "z_particles", "a_contact", "c_coupler", "d_fluid"}));
}

TEST(Scheduler, OrdersWritersBeforeReadersWithinAPhase)
{
    std::vector<std::string> log;
    Scheduler s;
    // Name and type both put the reader first; only its declared read can put it after the writer.
    s.add(actor("a_reader", {Phase::Forces}, {Access::reads(Phase::Forces, "*.particle_force")}, &log, "aaa"));
    s.add(actor("z_writer", {Phase::Forces}, {Access::writes(Phase::Forces, "z_writer.particle_force")}, &log, "zzz"));
    s.add(actor("m_other", {Phase::Forces}, {}, &log, "mmm"));
    Fixture f;
    s.setup(f.ctx);
    EXPECT_EQ(names(s.phase_table()[0].second), (std::vector<std::string>{"m_other", "z_writer", "a_reader"}));
    log.clear();
    s.step({0, 0.0, 1.0, 0, 1});
    EXPECT_EQ(log, (std::vector<std::string>{"forces m_other", "forces z_writer", "forces a_reader"}));
    EXPECT_NE(s.schedule().find("a_reader [aaa] (reads z_writer.particle_force of z_writer)"), std::string::npos)
        << s.schedule();
    // Negative control: without the declarations the tie-break (type) decides, reader first.
    Scheduler plain;
    plain.add(actor("a_reader", {Phase::Forces}, {}, &log, "aaa"));
    plain.add(actor("z_writer", {Phase::Forces}, {}, &log, "zzz"));
    EXPECT_EQ(names(plain.phase_table()[0].second), (std::vector<std::string>{"a_reader", "z_writer"}));
}

TEST(Scheduler, PartsOfAFieldAreOrderedSeparately)
{
    std::vector<std::string> log;
    Scheduler s;
    // The contact pattern: reads positions lagged, writes forces the particles read; the particles
    // write their own forces in the same phase. Parts keep that from looking like a cycle.
    s.add(actor("particles", {Phase::Forces, Phase::Integrate},
                {Access::reads(Phase::Forces, "*.particle_force"), Access::writes(Phase::Forces, "particles.p:f"),
                 Access::writes(Phase::Integrate, "particles.p:x")},
                &log, "brownian"));
    s.add(actor("contact", {Phase::Forces},
                {Access::reads_lagged(Phase::Forces, "particles.p:x"),
                 Access::writes(Phase::Forces, "contact.particle_force")},
                &log, "morse"));
    EXPECT_EQ(names(s.phase_table()[0].second), (std::vector<std::string>{"contact", "particles"}));
    const auto plan = s.plan();
    ASSERT_EQ(plan.lags.size(), 1u);
    EXPECT_EQ(plan.lags[0].reader->name(), "contact");
    EXPECT_EQ(plan.lags[0].field, "particles.p:x");
    EXPECT_EQ(plan.lags[0].written, Phase::Integrate);
    EXPECT_NE(s.schedule().find("contact reads particles.p:x in forces, written by particles in integrate"),
              std::string::npos)
        << s.schedule();
}

TEST(Scheduler, RefusesAnUndeclaredCycleNamingModulesAndFields)
{
    std::vector<std::string> log;
    Scheduler s;
    s.add(actor("a", {Phase::Forces}, {Access::writes(Phase::Forces, "a.f"), Access::reads(Phase::Forces, "b.g")}, &log));
    s.add(actor("b", {Phase::Forces}, {Access::writes(Phase::Forces, "b.g"), Access::reads(Phase::Forces, "a.f")}, &log));
    s.add(actor("c", {Phase::Forces}, {Access::reads(Phase::Forces, "a.f")}, &log)); // downstream, not in the cycle
    Fixture f;
    try {
        s.setup(f.ctx);
        FAIL() << "a cycle was accepted";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'a' (recorder)"), std::string::npos) << m;
        EXPECT_NE(m.find("'b' (recorder)"), std::string::npos) << m;
        EXPECT_EQ(m.find("'c'"), std::string::npos) << m;
        EXPECT_NE(m.find("'a.f'"), std::string::npos) << m;
        EXPECT_NE(m.find("'b.g'"), std::string::npos) << m;
        EXPECT_NE(m.find("forces"), std::string::npos) << m;
        EXPECT_NE(m.find("reads_lagged"), std::string::npos) << m; // how to declare the lag
    }
    EXPECT_TRUE(log.empty()) << "nothing may be set up when the order cannot be derived";
}

TEST(Scheduler, AcceptsADeclaredLagInACycleAndRunsTheReaderFirst)
{
    std::vector<std::string> log;
    Scheduler s;
    s.add(actor("a", {Phase::Forces}, {Access::writes(Phase::Forces, "a.f"), Access::reads(Phase::Forces, "b.g")}, &log));
    s.add(actor("b", {Phase::Forces},
                {Access::writes(Phase::Forces, "b.g"), Access::reads_lagged(Phase::Forces, "a.f")}, &log));
    Fixture f;
    ASSERT_NO_THROW(s.setup(f.ctx));
    // b reads a.f of the previous step, so it runs before a, which then reads this step's b.g.
    EXPECT_EQ(names(s.phase_table()[0].second), (std::vector<std::string>{"b", "a"}));
    EXPECT_NE(s.schedule().find("b reads a.f in forces, written by a in forces"), std::string::npos) << s.schedule();
}

TEST(Scheduler, RefusesAnUndeclaredReadOfWhatIsWrittenLaterInTheStep)
{
    std::vector<std::string> log;
    auto build = [&](bool lagged) {
        auto s = std::make_unique<Scheduler>();
        s->add(actor("contact", {Phase::Forces},
                     {lagged ? Access::reads_lagged(Phase::Forces, "particles.x") : Access::reads(Phase::Forces, "particles.x")},
                     &log));
        s->add(actor("particles", {Phase::Integrate}, {Access::writes(Phase::Integrate, "particles.x")}, &log));
        return s;
    };
    try {
        build(false)->check();
        FAIL() << "an undeclared lag was accepted";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'contact'"), std::string::npos) << m;
        EXPECT_NE(m.find("'particles'"), std::string::npos) << m;
        EXPECT_NE(m.find("'particles.x'"), std::string::npos) << m;
        EXPECT_NE(m.find("integrate"), std::string::npos) << m;
        EXPECT_NE(m.find("reads_lagged"), std::string::npos) << m;
    }
    EXPECT_NO_THROW(build(true)->check());
    // A lag declared on what is written earlier in the step is a mistake too: it reads this step's value.
    Scheduler s;
    s.add(actor("late", {Phase::Integrate}, {Access::reads_lagged(Phase::Integrate, "early.x")}, &log));
    s.add(actor("early", {Phase::Forces}, {Access::writes(Phase::Forces, "early.x")}, &log));
    EXPECT_THROW(s.check(), Error);
}

TEST(Scheduler, OrderDoesNotDependOnTheInsertionOrder)
{
    // The tube deck's pattern: contact, particles, coupling, fluid, analysis, in every order.
    std::vector<std::string> log;
    auto make = [&](const std::string& n) -> std::unique_ptr<Module> {
        if (n == "contact")
            return actor(n, {Phase::Forces},
                         {Access::reads_lagged(Phase::Forces, "particles.p:x"),
                          Access::writes(Phase::Forces, "contact.particle_force")},
                         &log, "contact_morse");
        if (n == "particles")
            return actor(n, {Phase::Forces, Phase::Integrate},
                         {Access::reads(Phase::Forces, "*.particle_force"), Access::writes(Phase::Forces, "particles.p:r"),
                          Access::reads(Phase::Integrate, "particles.p:u"), Access::writes(Phase::Integrate, "particles.p:x")},
                         &log, "brownian_ld");
        if (n == "coupling")
            return actor(n, {Phase::Spread, Phase::Interpolate},
                         {Access::reads(Phase::Spread, "particles.p:r"), Access::writes(Phase::Spread, "coupling.node_force"),
                          Access::reads(Phase::Interpolate, "fluid.velocity"),
                          Access::writes(Phase::Interpolate, "particles.p:u")},
                         &log, "particle_fluid");
        if (n == "fluid")
            return actor(n, {Phase::Fluid},
                         {Access::reads(Phase::Fluid, "*.node_force"), Access::writes(Phase::Fluid, "fluid.velocity")},
                         &log, "fluid_lbm");
        return actor(n, {Phase::Forces}, {Access::reads_lagged(Phase::Forces, "particles.p:x")}, &log,
                     "radial_analysis");
    };
    std::vector<std::string> deck{"analysis", "contact", "coupling", "fluid", "particles"};
    std::string first;
    int perms = 0;
    do {
        Scheduler s;
        for (const auto& n : deck) s.add(make(n));
        Fixture f;
        log.clear();
        s.setup(f.ctx);
        std::string got = s.schedule();
        for (const auto& l : log) got += "\n" + l; // the set-up order too
        if (first.empty()) first = got;
        EXPECT_EQ(got, first) << "insertion order " << deck[0] << " " << deck[1] << " " << deck[2] << " " << deck[3];
        ++perms;
    } while (std::next_permutation(deck.begin(), deck.end()));
    EXPECT_EQ(perms, 120);
    EXPECT_NE(first.find("1. forces: contact [contact_morse], particles [brownian_ld]"), std::string::npos) << first;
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
    EXPECT_EQ(log, (std::vector<std::string>{"setup fluid", "connect fluid"}));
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

// hemoscale — coupling/scheduler.cpp
#include "scheduler.hpp"

#include "core/error.hpp"
#include "core/log.hpp"

#include <Kokkos_Core.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>

namespace hemoscale {

namespace {
bool wildcard(const std::string& name) { return name.rfind("*.", 0) == 0; }
bool matches(const std::string& need, const std::string& provided)
{
    if (!wildcard(need)) return need == provided;
    const std::string suffix = need.substr(1);
    return provided.size() > suffix.size() &&
           provided.compare(provided.size() - suffix.size(), suffix.size(), suffix) == 0;
}
} // namespace

void Scheduler::add(std::unique_ptr<Module> m)
{
    if (setup_done_) throw Error("module '" + m->name() + "' added after set-up");
    if (find(m->name())) throw Error("two modules are named '" + m->name() + "'; module names must be unique");
    modules_.push_back(std::move(m));
}

Module* Scheduler::find(const std::string& name) const
{
    for (const auto& m : modules_)
        if (m->name() == name) return m.get();
    return nullptr;
}

std::vector<Module*> Scheduler::check() const
{
    // provider of each field
    std::map<std::string, Module*> provider;
    for (const auto& m : modules_)
        for (const auto& f : m->provides()) {
            if (provider.count(f.name))
                throw Error("field '" + f.name + "' is provided by both '" + provider[f.name]->name() + "' and '" +
                            m->name() + "'");
            provider[f.name] = m.get();
        }
    std::map<Module*, std::set<Module*>> deps;
    for (const auto& m : modules_) {
        deps[m.get()];
        for (const auto& need : m->needs()) {
            bool found = false;
            for (const auto& [name, p] : provider)
                if (matches(need.name, name)) {
                    found = true;
                    if (p != m.get()) deps[m.get()].insert(p);
                }
            if (!found && !need.optional) {
                std::string avail;
                for (const auto& [name, p] : provider) avail += (avail.empty() ? "" : ", ") + name;
                throw Error("module '" + m->name() + "' (" + m->type() + ") needs field '" + need.name + "' (" +
                            need.description + "), which no module of this scene provides (provided: " +
                            (avail.empty() ? "none" : avail) + "); add a module that provides it to the deck");
            }
        }
    }
    // Providers first; ties keep deck order. A cycle is allowed (fields are published in setup,
    // looked up lazily) but then deck order decides.
    std::vector<Module*> order;
    std::set<Module*> done;
    while (order.size() < modules_.size()) {
        bool progress = false;
        for (const auto& m : modules_) {
            if (done.count(m.get())) continue;
            bool ready = std::all_of(deps[m.get()].begin(), deps[m.get()].end(),
                                     [&](Module* d) { return done.count(d) != 0; });
            if (ready) {
                order.push_back(m.get());
                done.insert(m.get());
                progress = true;
            }
        }
        if (!progress)
            for (const auto& m : modules_)
                if (!done.count(m.get())) {
                    order.push_back(m.get());
                    done.insert(m.get());
                    break;
                }
    }
    return order;
}

void Scheduler::setup(Context& ctx)
{
    const auto order = check();
    std::set<std::string> needed;
    for (const auto& m : modules_)
        for (const auto& n : m->needs()) needed.insert(n.name);
    ctx.set_needed(std::move(needed));
    for (Module* m : order) m->setup(ctx);
    by_phase_.assign(static_cast<int>(Phase::Count), {});
    for (const auto& m : modules_)
        for (Phase p : m->phases()) by_phase_[static_cast<int>(p)].push_back(m.get());
    setup_done_ = true;
}

std::vector<std::pair<Phase, std::vector<const Module*>>> Scheduler::phase_table() const
{
    std::vector<std::pair<Phase, std::vector<const Module*>>> out;
    for (int p = 0; p < static_cast<int>(Phase::Count); ++p) {
        std::vector<const Module*> ms;
        for (const auto& m : modules_) {
            const auto ph = m->phases();
            if (std::find(ph.begin(), ph.end(), static_cast<Phase>(p)) != ph.end()) ms.push_back(m.get());
        }
        out.emplace_back(static_cast<Phase>(p), ms);
    }
    return out;
}

std::string Scheduler::schedule() const
{
    std::string s = "schedule of one step:\n";
    int n = 1;
    for (const auto& [p, ms] : phase_table()) {
        s += "  " + std::to_string(n++) + ". " + phase_name(p) + ": ";
        if (ms.empty()) s += "(nothing)";
        for (std::size_t i = 0; i < ms.size(); ++i) {
            s += (i ? ", " : "") + ms[i]->name() + " [" + ms[i]->type() + "]";
            if (p == Phase::Integrate && ms[i]->substeps() > 1)
                s += " x" + std::to_string(ms[i]->substeps()) + " sub-steps";
        }
        s += "\n";
    }
    s += "  then: output and diagnostics on their trigger steps";
    return s;
}

Scheduler::Timing& Scheduler::timing(const std::string& phase, const std::string& module)
{
    for (auto& t : timings_)
        if (t.phase == phase && t.module == module) return t;
    timings_.push_back({phase, module, 0.0, 0});
    return timings_.back();
}

void Scheduler::add_timing(const std::string& phase, const std::string& module, double seconds)
{
    auto& t = timing(phase, module);
    t.seconds += seconds;
    t.calls += 1;
}

void Scheduler::step(const StepInfo& s)
{
    if (!setup_done_) throw Error("Scheduler::step called before setup");
    using clock = std::chrono::steady_clock;
    for (int p = 0; p < static_cast<int>(Phase::Count); ++p) {
        const Phase phase = static_cast<Phase>(p);
        for (Module* m : by_phase_[p]) {
            const auto t0 = clock::now();
            if (phase == Phase::Integrate && m->substeps() > 1) {
                StepInfo sub = s;
                sub.substeps = m->substeps();
                for (int k = 0; k < sub.substeps; ++k) {
                    sub.substep = k;
                    m->run(phase, sub);
                }
            } else {
                m->run(phase, s);
            }
            Kokkos::fence(); // the timing belongs to this module
            auto& t = timing(phase_name(phase), m->name());
            t.seconds += std::chrono::duration<double>(clock::now() - t0).count();
            t.calls += 1;
        }
    }
}

std::vector<Scheduler::Timing> Scheduler::timings() const { return timings_; }

std::string Scheduler::timing_table(long steps) const
{
    double total = 0.0;
    for (const auto& t : timings_) total += t.seconds;
    std::string s = "time per phase and module:\n";
    char line[256];
    std::snprintf(line, sizeof line, "  %-12s %-16s %10s %8s %14s\n", "phase", "module", "total (s)", "share",
                  "per step (ms)");
    s += line;
    for (const auto& t : timings_) {
        std::snprintf(line, sizeof line, "  %-12s %-16s %10.3f %7.1f%% %14.4f\n", t.phase.c_str(), t.module.c_str(),
                      t.seconds, total > 0 ? 100.0 * t.seconds / total : 0.0,
                      steps > 0 ? 1e3 * t.seconds / steps : 0.0);
        s += line;
    }
    std::snprintf(line, sizeof line, "  %-29s %10.3f", "total", total);
    return s + line;
}

} // namespace hemoscale

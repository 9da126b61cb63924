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
/// Two access names denote overlapping data: the fields match (either may be "*.<what>") and
/// the parts after ':' are equal or one of them names the whole field.
bool overlaps(const std::string& a, const std::string& b)
{
    const auto ca = a.find(':'), cb = b.find(':');
    const std::string fa = a.substr(0, ca), fb = b.substr(0, cb);
    const std::string pa = ca == std::string::npos ? "" : a.substr(ca + 1);
    const std::string pb = cb == std::string::npos ? "" : b.substr(cb + 1);
    if (!pa.empty() && !pb.empty() && pa != pb) return false;
    if (wildcard(fa) && wildcard(fb)) return fa == fb;
    return wildcard(fa) ? matches(fa, fb) : matches(fb, fa);
}
/// Deterministic tie-break, never deck order: by type, then instance name.
bool before(const Module* a, const Module* b)
{
    return a->type() != b->type() ? a->type() < b->type() : a->name() < b->name();
}
std::string label(const Module* m) { return "'" + m->name() + "' (" + m->type() + ")"; }
bool takes_part(const Module* m, Phase p)
{
    const auto ph = m->phases();
    return std::find(ph.begin(), ph.end(), p) != ph.end();
}
const char* lag_hint = "a read of the previous step's value is declared in the reader's access() as "
                       "Access::reads_lagged(phase, field) (core/module.hpp)";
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
    std::map<std::string, Module*> provider;
    for (const auto& m : modules_)
        for (const auto& f : m->provides()) {
            if (provider.count(f.name))
                throw Error("field '" + f.name + "' is provided by both '" + provider[f.name]->name() + "' and '" +
                            m->name() + "'");
            provider[f.name] = m.get();
        }
    for (const auto& m : modules_)
        for (const auto& need : m->needs()) {
            bool found = false;
            for (const auto& [name, p] : provider) found = found || matches(need.name, name);
            if (!found && !need.optional) {
                std::string avail;
                for (const auto& [name, p] : provider) avail += (avail.empty() ? "" : ", ") + name;
                throw Error("module '" + m->name() + "' (" + m->type() + ") needs field '" + need.name + "' (" +
                            need.description + "), which no module of this scene provides (provided: " +
                            (avail.empty() ? "none" : avail) + "); add a module that provides it to the deck");
            }
        }
    plan(); // refuses a cycle or an undeclared lag before anything is set up
    // Set-up publishes and connect looks up, so any fixed order works: by name.
    std::vector<Module*> order;
    for (const auto& m : modules_) order.push_back(m.get());
    std::sort(order.begin(), order.end(), [](const Module* a, const Module* b) { return a->name() < b->name(); });
    return order;
}

std::vector<Module*> Scheduler::connect_order(const std::vector<Module*>& by_name) const
{
    // A module may still change what it publishes in its connect (brownian_ld seeds among the
    // cells there, once the membrane has published them), so a module connects after the providers
    // of the fields it needs: the first module by name whose needs' providers have all connected
    // goes next; where needs form a cycle (a fluid and its couplers) the first remaining by name.
    std::map<const Module*, std::set<const Module*>> deps;
    for (Module* m : by_name)
        for (const auto& need : m->needs())
            for (Module* p : by_name)
                if (p != m)
                    for (const auto& f : p->provides())
                        if (matches(need.name, f.name)) deps[m].insert(p);
    std::vector<Module*> out, left = by_name;
    std::set<const Module*> done;
    while (!left.empty()) {
        auto ready = std::find_if(left.begin(), left.end(), [&](const Module* m) {
            for (const Module* d : deps[m])
                if (!done.count(d)) return false;
            return true;
        });
        if (ready == left.end()) ready = left.begin(); // a cycle: name order
        out.push_back(*ready);
        done.insert(*ready);
        left.erase(ready);
    }
    return out;
}

Scheduler::Plan Scheduler::plan() const
{
    const int np = static_cast<int>(Phase::Count);
    Plan plan;
    plan.by_phase.assign(np, {});
    struct Acc {
        Module* m;
        Access a;
    };
    std::vector<Acc> acc;
    for (const auto& m : modules_)
        for (const auto& a : m->access()) {
            if (!takes_part(m.get(), a.phase))
                throw Error("module " + label(m.get()) + " declares an access to '" + a.field + "' in phase " +
                            phase_name(a.phase) + ", in which it takes no part (its access() and phases() disagree)");
            if (a.write && a.lagged)
                throw Error("module " + label(m.get()) + " declares a lagged write of '" + a.field +
                            "'; only reads are lagged");
            acc.push_back({m.get(), a});
        }
    // Reads against writes of other modules. A module's reads of its own writes are its business.
    for (const auto& r : acc) {
        if (r.a.write) continue;
        std::vector<const Acc*> earlier, same, later;
        for (const auto& w : acc) {
            if (!w.a.write || w.m == r.m || !overlaps(w.a.field, r.a.field)) continue;
            if (w.a.phase < r.a.phase) earlier.push_back(&w);
            if (w.a.phase == r.a.phase) same.push_back(&w);
            if (w.a.phase > r.a.phase) later.push_back(&w);
        }
        if (!r.a.lagged) {
            if (!later.empty())
                throw Error("module " + label(r.m) + " reads '" + r.a.field + "' in phase " + phase_name(r.a.phase) +
                            ", but " + label(later[0]->m) + " writes it ('" + later[0]->a.field +
                            "') later in the step, in phase " + phase_name(later[0]->a.phase) +
                            ", so the read sees the previous step's value; declare that lag (" + lag_hint +
                            ") or read it in a later phase");
            for (const Acc* w : same) plan.edges.push_back({w->m, r.m, w->a.field, r.a.phase, false});
        } else {
            if (same.empty() && later.empty() && !earlier.empty())
                throw Error("module " + label(r.m) + " declares its read of '" + r.a.field + "' in phase " +
                            phase_name(r.a.phase) + " lagged, but " + label(earlier[0]->m) +
                            " writes it earlier in the step (phase " + phase_name(earlier[0]->a.phase) +
                            "), so the read sees this step's value; remove the lag (Access::reads)");
            for (const Acc* w : same) {
                plan.edges.push_back({r.m, w->m, w->a.field, r.a.phase, true});
                plan.lags.push_back({r.m, w->m, r.a.field, r.a.phase, w->a.phase});
            }
            for (const Acc* w : later) plan.lags.push_back({r.m, w->m, r.a.field, r.a.phase, w->a.phase});
        }
    }
    // Printed in an order independent of the deck: by phase, module (type, name), field.
    auto order_of = [](const Module* a, const Module* b) { return a != b && before(a, b); };
    std::sort(plan.edges.begin(), plan.edges.end(), [&](const Edge& x, const Edge& y) {
        if (x.phase != y.phase) return x.phase < y.phase;
        if (x.after != y.after) return order_of(x.after, y.after);
        if (x.before != y.before) return order_of(x.before, y.before);
        return x.field < y.field;
    });
    std::sort(plan.lags.begin(), plan.lags.end(), [&](const Lag& x, const Lag& y) {
        if (x.phase != y.phase) return x.phase < y.phase;
        if (x.reader != y.reader) return order_of(x.reader, y.reader);
        if (x.field != y.field) return x.field < y.field;
        if (x.writer != y.writer) return order_of(x.writer, y.writer);
        return x.written < y.written;
    });
    // Within each phase: topological order of the edges, ready modules taken by type then name.
    for (int p = 0; p < np; ++p) {
        std::vector<Module*> ms;
        for (const auto& m : modules_)
            if (takes_part(m.get(), static_cast<Phase>(p))) ms.push_back(m.get());
        auto in_phase = [&](const Edge& e) { return e.phase == static_cast<Phase>(p); };
        std::vector<Module*> done;
        auto is_done = [&](const Module* m) { return std::find(done.begin(), done.end(), m) != done.end(); };
        while (done.size() < ms.size()) {
            Module* next = nullptr;
            for (Module* m : ms) {
                if (is_done(m)) continue;
                bool ready = true;
                for (const auto& e : plan.edges)
                    if (e.after == m && !is_done(e.before) && in_phase(e)) ready = false;
                if (ready && (!next || before(m, next))) next = m;
            }
            if (!next) {
                // Keep the modules of the cycle: drop, again and again, those no remaining one waits for.
                std::vector<const Module*> rest;
                for (Module* m : ms)
                    if (!is_done(m)) rest.push_back(m);
                bool pruned = true;
                while (pruned) {
                    pruned = false;
                    for (std::size_t i = 0; i < rest.size(); ++i) {
                        bool waited_for = false;
                        for (const auto& e : plan.edges)
                            if (e.before == rest[i] && in_phase(e) &&
                                std::find(rest.begin(), rest.end(), e.after) != rest.end())
                                waited_for = true;
                        if (!waited_for) {
                            rest.erase(rest.begin() + long(i));
                            pruned = true;
                            break;
                        }
                    }
                }
                std::string why;
                for (const auto& e : plan.edges)
                    if (in_phase(e) && std::find(rest.begin(), rest.end(), e.before) != rest.end() &&
                        std::find(rest.begin(), rest.end(), e.after) != rest.end())
                        why += (why.empty() ? "" : "; ") +
                               (e.lag ? "'" + e.before->name() + "' reads '" + e.field + "' lagged, before '" +
                                            e.after->name() + "' writes it"
                                      : "'" + e.after->name() + "' reads '" + e.field + "', which '" +
                                            e.before->name() + "' writes");
                std::string names;
                for (const Module* m : rest) names += (names.empty() ? "" : ", ") + label(m);
                throw Error(std::string("the modules ") + names + " wait for each other in phase " +
                            phase_name(static_cast<Phase>(p)) + " (" + why +
                            "), so no order of them is right. Where a module may use the previous step's value, "
                            "declare that lag (" + lag_hint + "); otherwise move one of the accesses to another phase");
            }
            done.push_back(next);
        }
        plan.by_phase[p] = done;
    }
    return plan;
}

void Scheduler::setup(Context& ctx)
{
    const auto order = check();
    std::set<std::string> needed;
    for (const auto& m : modules_)
        for (const auto& n : m->needs()) needed.insert(n.name);
    ctx.set_needed(std::move(needed));
    for (Module* m : order) m->setup(ctx);   // publish
    const auto corder = connect_order(order);
    for (Module* m : corder) m->connect(ctx); // look up
    for (Module* m : corder) m->connected();  // finish what needs every module connected
    by_phase_ = plan().by_phase;
    setup_done_ = true;
}

std::vector<std::pair<Phase, std::vector<const Module*>>> Scheduler::phase_table() const
{
    const Plan pl = plan();
    std::vector<std::pair<Phase, std::vector<const Module*>>> out;
    for (int p = 0; p < static_cast<int>(Phase::Count); ++p)
        out.emplace_back(static_cast<Phase>(p),
                         std::vector<const Module*>(pl.by_phase[p].begin(), pl.by_phase[p].end()));
    return out;
}

std::string Scheduler::schedule() const
{
    const Plan pl = plan();
    std::string s = "schedule of one step (order within a phase: writers of a field before its readers):\n";
    for (int p = 0; p < static_cast<int>(Phase::Count); ++p) {
        const auto& ms = pl.by_phase[p];
        s += "  " + std::to_string(p + 1) + ". " + phase_name(static_cast<Phase>(p)) + ": ";
        if (ms.empty()) s += "(nothing)";
        for (std::size_t i = 0; i < ms.size(); ++i) {
            s += (i ? ", " : "") + ms[i]->name() + " [" + ms[i]->type() + "]";
            if (static_cast<Phase>(p) == Phase::Integrate && ms[i]->substeps() > 1)
                s += " x" + std::to_string(ms[i]->substeps()) + " sub-steps";
            std::string after;
            for (const auto& e : pl.edges)
                if (e.after == ms[i] && !e.lag && e.phase == static_cast<Phase>(p))
                    after += (after.empty() ? "" : ", ") + e.field + " of " + e.before->name();
            if (!after.empty()) s += " (reads " + after + ")";
        }
        s += "\n";
    }
    if (!pl.lags.empty()) {
        s += "  lags (declared; the reader sees the previous step's value):\n";
        for (const auto& l : pl.lags)
            s += "    " + l.reader->name() + " reads " + l.field + " in " + phase_name(l.phase) + ", written by " +
                 l.writer->name() + " in " + phase_name(l.written) + "\n";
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

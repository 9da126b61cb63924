// hemoscale — coupling/run/scheduler.hpp
/// \file
/// \brief The coupling scheduler: the one place where the order of a step is written.
///
/// A step runs forces → spread → fluid → interpolate → integrate (sub-stepped per module);
/// output and diagnostics follow on the steps their triggers select (coupling/simulation.cpp).
/// At set-up the scheduler checks that every field a module needs has a provider, calls setup()
/// (publish) of every module and then connect() (look up) of every module, both in name order, and
/// derives the order within each phase from the modules' declared accesses (core/module.hpp,
/// Access): writers of a field before its readers, ties by type then name, never by deck order.
/// A read of what is written later in the step must be declared a lag. At the end it prints the
/// time per phase and module.
#pragma once
#include "core/context.hpp"
#include "core/module.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hemoscale {

class Scheduler {
public:
    void add(std::unique_ptr<Module> m);
    const std::vector<std::unique_ptr<Module>>& modules() const { return modules_; }
    Module* find(const std::string& name) const;

    /// Every non-optional need has a provider (otherwise Error naming the module, the field and
    /// the fields that are provided) and the order within each phase can be derived (otherwise
    /// Error naming the modules and fields of the cycle or the undeclared lag). Returns the set-up
    /// order: by module name, whatever the deck order.
    std::vector<Module*> check() const;
    /// check(), then setup() of every module (by name), then connect() of every module, each after
    /// the providers of the fields it needs where the needs allow (connect_order).
    void setup(Context& ctx);
    std::vector<Module*> connect_order(const std::vector<Module*>& by_name) const;
    /// The schedule as text: each phase and the modules in it in their derived order (with what
    /// orders them), sub-steps, and the declared lags.
    std::string schedule() const;
    /// The phases in run order, each with its modules in the derived order.
    std::vector<std::pair<Phase, std::vector<const Module*>>> phase_table() const;

    /// A read of the previous step's value: `reader` reads `field` in `phase` before `writer`
    /// writes it (in `written`, the same or a later phase).
    struct Lag {
        const Module* reader;
        const Module* writer;
        std::string field;
        Phase phase, written;
    };
    /// Why `after` follows `before` within a phase: `after` reads `field`, which `before` writes.
    struct Edge {
        const Module* before;
        const Module* after;
        std::string field;
        Phase phase;
        bool lag = false;   ///< the reader goes first: it reads the previous step's value
    };
    struct Plan {
        std::vector<std::vector<Module*>> by_phase;   ///< [phase] modules in run order
        std::vector<Edge> edges;                      ///< the constraints within phases
        std::vector<Lag> lags;
    };
    /// The derived order and lags (Error on a cycle or an undeclared lag).
    Plan plan() const;

    /// One full step.
    void step(const StepInfo& s);

    /// Time spent (s) per phase and module, and a formatted table.
    struct Timing {
        std::string phase, module;
        double seconds = 0.0;
        long calls = 0;
    };
    std::vector<Timing> timings() const;
    std::string timing_table(long steps) const;
    /// Time spent outside the phases (output, diagnostics): added by the simulation loop.
    void add_timing(const std::string& phase, const std::string& module, double seconds);

private:
    std::vector<std::unique_ptr<Module>> modules_;
    std::vector<std::vector<Module*>> by_phase_;   // filled by setup()
    std::vector<Timing> timings_;                  // same order as first use
    Timing& timing(const std::string& phase, const std::string& module);
    bool setup_done_ = false;
};

} // namespace hemoscale

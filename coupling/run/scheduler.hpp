// hemoscale — coupling/run/scheduler.hpp
/// \file
/// \brief The coupling scheduler: the one place where the order of a step is written.
///
/// A step runs forces → spread → fluid → interpolate → integrate (sub-stepped per module);
/// output and diagnostics follow on the steps their triggers select (coupling/simulation.cpp).
/// At set-up the scheduler checks that every field a module needs has a provider, sets modules
/// up providers first, and prints the schedule; at the end it prints the time per phase and module.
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

    /// Every non-optional need has a provider; otherwise Error naming the module, the field and
    /// the fields that are provided. Returns the set-up order (providers before consumers).
    std::vector<Module*> check() const;
    /// check(), then setup() of each module in that order.
    void setup(Context& ctx);
    /// The schedule as text: each phase and the modules in it, with sub-steps.
    std::string schedule() const;
    /// The order phases are run in (for tests and the printed schedule).
    std::vector<std::pair<Phase, std::vector<const Module*>>> phase_table() const;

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

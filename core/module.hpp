// hemoscale — core/module.hpp
/// \file
/// \brief The module interface every physics and coupling module implements.
///
/// A module owns its data (Kokkos views), declares the named fields it provides and needs, and
/// takes part in some of the step's phases. It never includes another module: data crosses
/// only through named fields in the FieldRegistry, and the order of a step is written only in
/// coupling/run/scheduler.cpp. Exchanges happen on fields (a node force density, a velocity field)
/// and on links (the link bounce-back of moving membranes, see core/links.hpp).
#pragma once
#include "parameters.hpp"
#include "units.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace hemoscale {

class Context;
class OutputWriter;
class Report;
class CheckpointWriter;
class CheckpointReader;

/// The phases of one step, in the order the scheduler runs them.
enum class Phase : int {
    Forces = 0,   ///< internal and contact forces (membranes, Morse, external loads)
    Spread,       ///< forces of solids onto fluid nodes (coupling modules)
    Fluid,        ///< collide and stream, including link bounce-back off moving surfaces
    Interpolate,  ///< fluid velocity onto vertices and particles (coupling modules)
    Integrate,    ///< move vertices and particles (sub-stepped where a module asks)
    Correct,      ///< exchange terms that depend on the integrated state (the link bounce-back's wall
                  ///< velocity taken at the new vertex velocities: a Gauss-Seidel exchange)
    Count
};
const char* phase_name(Phase p);

/// What a step is. Times in seconds; sub-steps split dt evenly.
struct StepInfo {
    long step = 0;        ///< steps completed before this one
    double time = 0.0;    ///< simulated time at the start of this step (s)
    double dt = 0.0;      ///< the full step (s)
    int substep = 0;      ///< 0 .. substeps-1 within Integrate
    int substeps = 1;
};

/// A named field or entity. Names are "<module instance>.<what>", e.g. "fluid.lattice".
/// A need may name "*.<what>" to take every provider of <what> (e.g. all link sources).
struct FieldDecl {
    std::string name;
    std::string description;
    bool optional = false;
};

/// What a module does to a field in one phase, from which the scheduler derives the order of
/// the modules within that phase: writers of a field run before its readers. `field` names a
/// field ("fluid.lattice"), a part of one after a colon ("particles.points:x", so that writing
/// a point set's forces and reading its positions are not ordered against each other) or every
/// provider of a kind ("*.node_force"). A read of a field that another module writes later in the
/// step (a later phase, or the same phase with the reader first) is a lag: it sees the previous
/// step's value and must be declared `lagged`; the scheduler refuses an undeclared one. A
/// module's reads of what it writes itself are its own business and need no declaration.
struct Access {
    Phase phase;
    std::string field;
    bool write = false;
    bool lagged = false;   ///< a read of the previous step's value (reader runs before the writer)
    static Access reads(Phase p, std::string f) { return {p, std::move(f), false, false}; }
    static Access writes(Phase p, std::string f) { return {p, std::move(f), true, false}; }
    static Access reads_lagged(Phase p, std::string f) { return {p, std::move(f), false, true}; }
};

class Module {
public:
    explicit Module(std::string name) : name_(std::move(name)) {}
    virtual ~Module() = default;
    Module(const Module&) = delete;
    Module& operator=(const Module&) = delete;

    const std::string& name() const { return name_; }  ///< instance name from the deck
    virtual std::string type() const = 0;              ///< registry key, e.g. "fluid_lbm"

    virtual std::vector<FieldDecl> provides() const { return {}; }
    virtual std::vector<FieldDecl> needs() const { return {}; }
    virtual std::vector<Phase> phases() const = 0;
    /// Per phase, the fields this module writes and reads (see Access): the order within a phase.
    virtual std::vector<Access> access() const { return {}; }

    /// Propose the time step (s) and reference density (kg/m^3) when this module sets the time
    /// scale (the fluid does: dt follows from dx, tau and the viscosity). 0 = no proposal.
    virtual double propose_dt() const { return 0.0; }
    virtual double propose_rho_ref() const { return 0.0; }
    /// The scene's time step (s), known once every module is built and before `info` or setup
    /// (modules that turn deck times into step counts report them from here).
    virtual void time_step_known(double /*dt*/) {}

    /// Set-up, stage 1: allocate and publish what this module provides; look nothing up (the
    /// scheduler calls setup() of every module, in name order, before any connect()).
    virtual void setup(Context& ctx) = 0;
    /// Set-up, stage 2: look up what this module needs (every field is published by now) and
    /// finish what depends on it. Called in name order; read_checkpoint() follows.
    virtual void connect(Context& /*ctx*/) {}
    /// Set-up, stage 3: every module is connected. Finish what depends on another module's connect
    /// (brownian_ld's friction correction needs the two-way coupler's fluid). Called in connect
    /// order, before read_checkpoint() and the first step.
    virtual void connected() {}
    virtual void run(Phase phase, const StepInfo& step) = 0;
    /// Sub-steps this module takes in Integrate per step (stability bounds), fixed after setup.
    virtual int substeps() const { return 1; }

    /// Derived numbers for `hemoscale info` and the output attributes.
    virtual void report(Report& /*r*/) const {}
    /// Scalars for the run's time series (name, value in SI, unit); called on output steps.
    virtual void diagnostics(std::vector<std::pair<std::string, double>>& /*values*/,
                             std::vector<std::string>& /*units*/) {}
    /// Write this module's output for the current output time (collective).
    virtual void write_output(OutputWriter& /*out*/, const StepInfo& /*step*/) {}
    /// Called once after the last step of `run` (or when a signal stops it), `step.step` = steps
    /// done (collective): analyses write their results into `out_dir` here.
    virtual void finish(const StepInfo& /*step*/, const std::string& /*out_dir*/) {}
    /// Write everything needed to continue bitwise into the module's group `name()` (collective).
    virtual void write_checkpoint(CheckpointWriter& /*w*/) {}
    /// Restore from a checkpoint after setup() (collective); refuse a mismatching one with an Error.
    virtual void read_checkpoint(const CheckpointReader& /*r*/) {}
    /// Bytes of memory this module holds (for `info`); an estimate before setup is fine.
    virtual double memory_bytes() const { return 0.0; }
    /// Lattice node updates per step (a fluid's), for MLUPS in the progress line and info's estimate
    /// at a nominal fluid rate; other modules give 0 and their cost by nominal_step_seconds().
    virtual double work_per_step() const { return 0.0; }
    /// Rough wall time (s) of this module's share of one step on 2 threads of the reference machine
    /// (per-vertex costs of `hemoscale bench cells`, docs/performance.md), for `info`'s estimate;
    /// 0: the module is counted by work_per_step() at the nominal fluid rate.
    virtual double nominal_step_seconds() const { return 0.0; }
    /// A hash of the module's full state (bit patterns), for bitwise reproducibility checks across
    /// thread counts, ranks and restarts. 0 = the module has no state worth hashing.
    virtual std::uint64_t state_hash() { return 0; }

private:
    std::string name_;
};

/// Derived numbers of a scene, printed by `info` and written as output attributes.
class Report {
public:
    struct Item {
        std::string module, name;
        double value;
        std::string unit, note;
    };
    void add(const std::string& module, const std::string& name, double value, const std::string& unit = "",
             const std::string& note = "")
    {
        items_.push_back({module, name, value, unit, note});
    }
    void text(const std::string& module, const std::string& name, const std::string& value)
    {
        texts_.push_back({module, name, value});
    }
    const std::vector<Item>& items() const { return items_; }
    struct Text {
        std::string module, name, value;
    };
    const std::vector<Text>& texts() const { return texts_; }
    const Item* find(const std::string& module, const std::string& name) const
    {
        for (const auto& i : items_)
            if (i.module == module && i.name == name) return &i;
        return nullptr;
    }

private:
    std::vector<Item> items_;
    std::vector<Text> texts_;
};

} // namespace hemoscale

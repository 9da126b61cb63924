// hemoscale — coupling/run/simulation.hpp
/// \file
/// \brief A scene built from a deck: validated sections, modules from the registry, the unit
/// system, the scheduler, and the run loop with output triggers and progress.
#pragma once
#include "scheduler.hpp"

#include "core/context.hpp"
#include "core/deck.hpp"
#include "core/domain.hpp"
#include "core/module.hpp"
#include "core/registry.hpp"

#include <mpi.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hemoscale {

class OutputWriter;
class TimeSeries;

struct RunOptions {
    std::string out_dir;    ///< overrides output.dir
    long steps = -1;        ///< overrides the step count from time.*
    bool progress = true;   ///< progress line / log lines
    std::string restart;    ///< checkpoint to continue from
};

/// The paper's dimensionless numbers (its physical-problem section; docs/units.md), SI inputs.
struct DimensionlessInput {
    double viscosity = 0;         ///< mu (Pa s)
    double wall_shear_rate = 0;   ///< gamma_w (1/s)
    double a_rbc = 2.9e-6;        ///< the paper's effective hydrodynamic RBC radius (m)
    double shear_modulus = 6.3e-6;///< G_s (N/m): the cells' when there are cells, else the paper's
    double kT = 0;                ///< J
    double particle = 0;          ///< d_p (m), 0 without particles
    double vessel = 0;            ///< d_v (m), 0 for a box
};
struct Dimensionless {
    double ca = 0;      ///< mu gamma_w a_RBC / G_s
    double pe = 0;      ///< 3 pi mu gamma_w d_p a_RBC^2 / kT (0 without particles)
    double dv_star = 0; ///< a_RBC / d_v (0 for a box)
    double dp_star = 0; ///< d_p / a_RBC
};
Dimensionless dimensionless_numbers(const DimensionlessInput& in);

class Simulation {
public:
    /// Validates every section and builds the modules (nothing large is allocated yet).
    Simulation(Deck& deck, const Registry& registry, MPI_Comm comm, RunOptions options = {});
    ~Simulation();

    /// Allocate and set up the modules; print the schedule.
    void setup();
    /// Set the modules up (allocate, seed, connect fields) without touching the output folder:
    /// what `info` does so that numbers needing several modules (e.g. a contact's stability
    /// margin, which needs the particles' friction) are reported. setup() continues from here.
    void setup_modules();
    /// Memory the modules estimate they hold (bytes), known before set-up.
    double memory_estimate() const;
    /// Run all steps; output and diagnostics on their trigger steps. Returns steps done. A SIGINT
    /// or SIGTERM writes a checkpoint and returns early (interrupted() then gives the signal).
    long run();
    int interrupted() const { return interrupted_; }
    /// Install the SIGINT/SIGTERM handlers now (the driver calls this before loading the deck), so
    /// that a signal during set-up stops the run cleanly at the start of run(), without a
    /// checkpoint; they stay installed for the rest of the process.
    static void catch_signals();
    /// Write a checkpoint of every module now (collective); returns its path.
    std::string write_checkpoint();
    /// Continue from a checkpoint (after setup; collective).
    void restart(const std::string& path);
    /// Advance n steps without output or progress (tests).
    void advance(long n);

    Scheduler& scheduler() { return scheduler_; }
    const Domain& domain() const { return domain_; }
    const UnitSystem& units() const { return units_; }
    const Physics& physics() const { return physics_; }
    long total_steps() const { return total_steps_; }
    long steps_done() const { return step_; }
    const std::string& out_dir() const { return out_dir_; }
    const std::string& name() const { return name_; }
    /// Derived numbers of the scene and of every module.
    Report report() const;
    /// Adds the paper's Ca, Pe, d_v*, d_p* (group "dimensionless") from the modules' reports.
    void report_dimensionless(Report& r) const;
    /// "module: hash" lines of every module's state_hash() (bitwise reproducibility checks).
    std::string state_hashes();
    /// `hemoscale info` as text or JSON.
    std::string info(bool json) const;
    /// Names of the top-level deck sections the simulation reads.
    static std::vector<std::string> sections();
    /// Schemas of the scene sections (scene, physics, time, output), for docs/input-deck.md.
    static std::vector<ParameterSchema> scene_schemas();

private:
    void write_output();
    void write_series();
    Deck& deck_;
    MPI_Comm comm_;
    RunOptions options_;
    std::string name_, description_, out_dir_;
    Domain domain_;
    Physics physics_;
    UnitSystem units_;
    FieldRegistry fields_;
    std::vector<std::unique_ptr<ParameterSchema>> schemas_; ///< outlive the modules (declared first)
    Scheduler scheduler_;
    std::unique_ptr<Context> ctx_;
    std::unique_ptr<OutputWriter> writer_;
    std::unique_ptr<TimeSeries> series_;
    long total_steps_ = 0, step_ = 0, output_every_ = 0, series_every_ = 0, checkpoint_every_ = 0;
    int keep_checkpoints_ = 3, interrupted_ = 0;
    bool write_fields_ = true;
    double duration_ = 0.0;
    /// For the capillary number (report_dimensionless), read from the deck: the radius (m) of the
    /// membrane modules whose mesh is a generated sphere, by module name; the first fluid's moving
    /// walls (m/s) and whether it has a pressure drive.
    std::map<std::string, double> sphere_radius_;
    double wall_top_ = 0.0, wall_bottom_ = 0.0;
    bool fluid_seen_ = false, fluid_driven_ = false;
};

} // namespace hemoscale

// hemoscale — modules/radial_analysis/radial_analysis.hpp
/// \file
/// \brief Deck module `radial_analysis`: the paper's radial concentration (eqn:radcon) and radial
/// diffusivity (eqn:raddiff) of a particle module's particles, sampled during a tube run.
///
/// Needs `<particles>.points` (core/seams.hpp PointSet*). Phase Forces: at steps that are
/// multiples of the sampling interval the (y, z) of every particle are gathered by global id to
/// rank 0 (MPI_Gatherv when the particles are distributed; rank 0's own copy when replicated) and
/// handed to a RadialAccumulator, so results do not depend on ranks or threads. Forces runs before
/// anything moves in a step, so the sample of step s holds the positions after s steps (a declared
/// lagged read of the positions). Results (radial_stats.hpp, radial_io.hpp) are written on every output time and
/// at the end of the run; then tools/plot_radial.py draws them when python3 with matplotlib is
/// there, otherwise the command is printed.
///
/// With `membrane:` (its `<membrane>.mesh`, SurfaceMesh*, replicated) and/or `fluid:` (its
/// `<fluid>.lattice`, LatticeFields*) the same samples also give the tube statistics of
/// tube_stats.hpp (phi(r), u(r), gamma(r), Q, mu_app/mu, H_T, H_D, delta_CFL, the margination
/// ratio). The fluid's u is read at the Forces phase of a sampling step, refreshed at every fluid
/// node after the step before: the module publishes `<name>.velocity_nodes` listing every fluid
/// node on that step and none otherwise. The accumulated samples are checkpointed.
#pragma once
#include "radial_stats.hpp"
#include "tube_stats.hpp"

#include "core/context.hpp"
#include "core/lattice_map.hpp"
#include "core/module.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hemoscale {
class Registry;
void register_radial_analysis(Registry& r);
} // namespace hemoscale

namespace hemoscale {
struct PointSet;
struct SurfaceMesh;
struct LatticeFields;
}

namespace hemoscale::radial {

class RadialAnalysis final : public Module {
public:
    static ParameterSchema schema();
    RadialAnalysis(const std::string& name, const Parameters& p, const Domain& domain);

    std::string type() const override { return "radial_analysis"; }
    std::vector<FieldDecl> needs() const override;
    std::vector<FieldDecl> provides() const override;
    std::vector<Phase> phases() const override;
    void time_step_known(double dt) override;
    std::vector<Access> access() const override;
    void setup(Context& ctx) override;
    void connect(Context& ctx) override;
    void run(Phase phase, const StepInfo& step) override;
    void report(Report& r) const override;
    void write_output(OutputWriter& out, const StepInfo& step) override;
    void finish(const StepInfo& step, const std::string& out_dir) override;
    /// Hash of the accumulated sample counts and squared-displacement sums (rank 0's; others 0).
    std::uint64_t state_hash() override;
    /// The accumulated samples (rank 0's, by name; docs/analysis.md): a restarted run gives the
    /// results of the uninterrupted one.
    void write_checkpoint(CheckpointWriter& w) override;
    void read_checkpoint(const CheckpointReader& r) override;

    long interval_steps() const { return every_; }
    /// The analysis settings of the deck (for `hemoscale analyze` on saved output); count,
    /// radius, length and diffusivity are left for the caller.
    RadialConfig settings() const;
    const std::string& particles() const { return particles_; }
    /// Rank 0 holds the samples (other ranks: an empty accumulator).
    const RadialAccumulator& accumulator() const { return *acc_; }
    /// The tube statistics (rank 0; null without `membrane` and `fluid`).
    const TubeAccumulator* tube() const { return tube_.get(); }
    /// Write the result files into `dir` (rank 0); returns their paths.
    std::vector<std::string> write(const std::string& dir) const;
    /// For `hemoscale analyze`: the deck's membrane and fluid (empty: none), the plasma viscosity
    /// (Pa s; 0: physics.viscosity), phi(r) lines per bin width, the cell-free layer's axial slices
    /// and angular sectors, and the closing summary of tube results.
    const std::string& membrane() const { return membrane_; }
    const std::string& fluid() const { return fluid_; }
    double plasma_viscosity() const { return plasma_viscosity_; }
    int phi_lines() const { return phi_lines_; }
    int cfl_slices() const { return cfl_slices_; }
    int cfl_sectors() const { return cfl_sectors_; }
    std::string tube_summary(const TubeResults& t) const;

private:
    void sample(const StepInfo& step);
    /// The fluid part of a sample: u_x bin means (m/s) and Q (m^3/s) on rank 0 (collective).
    void sample_fluid(const StepInfo& step, TubeSample& s);
    /// The cells' part of a sample (rank 0): phi(r), H_T, the cells' volume flux, delta_CFL.
    void sample_mesh(TubeSample& s);

    Parameters params_;
    const Domain domain_;
    std::string particles_;
    long every_ = 1000;
    int lag_ = 1, bins_ = 10, blocks_ = 10;
    double average_from_ = 0.0, dt_ = 0.0, diffusivity_ = 0.0;
    bool detect_ = false;          ///< equilibrium: detect
    double tolerance_ = 0.05;      ///< equilibrium_tolerance
    double drr_tolerance_ = 0.2;   ///< equilibrium_drr_tolerance
    mutable std::string evidence_; ///< the last equilibrium verdict (write)
    bool plot_ = true;
    const PointSet* pf_ = nullptr;
    std::unique_ptr<RadialAccumulator> acc_;
    // Tube statistics with cells (`membrane`) and/or the fluid (`fluid`); docs/analysis.md.
    std::string membrane_, fluid_;
    int phi_lines_ = 4, cfl_sectors_ = 12, cfl_slices_ = 1;
    double plasma_viscosity_ = 0.0, pressure_gradient_ = 0.0, vel_unit_ = 0.0;
    const SurfaceMesh* mesh_ = nullptr;
    const LatticeFields* lattice_ = nullptr;
    NodeList velocity_nodes_;           ///< all fluid nodes on the step before a sample, else none
    Kokkos::View<long*> fluid_nodes_;   ///< compact indices of this rank's fluid nodes (sorted)
    FluidBins fluid_bins_;              ///< radial bin per compact node of this rank's slab
    std::vector<long> bin_nodes_;       ///< fluid nodes per bin over all ranks
    std::unique_ptr<HematocritLines> lines_;
    std::unique_ptr<TubeAccumulator> tube_;
    MPI_Comm comm_ = MPI_COMM_WORLD;
    int rank_ = 0;
    long last_sampled_ = -1;
    std::string out_dir_;
};

/// Runs tools/plot_radial.py on `h5` when /usr/bin/python3 (or python3) imports matplotlib and the
/// script is found (source tree); returns what to tell the user.
std::string plot_or_hint(const std::string& h5);

} // namespace hemoscale::radial

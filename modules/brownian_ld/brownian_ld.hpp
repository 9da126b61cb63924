// hemoscale — modules/brownian_ld/brownian_ld.hpp
/// \file
/// \brief Langevin-dynamics point particles (the paper's eqn:ld1-eqn:ld5) behind the module
/// interface: overdamped (the paper's choice) or inertial with an exact Ornstein-Uhlenbeck update.
///
/// Phases: Forces (conservative force C_p: external load and harmonic trap for verification; the
/// Contact module's forces will arrive through a field later), Integrate (sub-stepped on request).
/// Provides `<name>.points` (core/seams.hpp PointSet*, lattice units; `layout_version` changes on
/// migration). A coupler (coupling/particle_fluid) fills the
/// fluid velocity at the particles; without one u = 0 (a quiescent, unresolved solvent).
/// Walls (tube, channel): a particle centre closer than d_p/2 to the wall is reflected back, a
/// documented stand-in until the Contact module. MPI: each particle lives on the rank owning the
/// x-slab of floor(X) (PointSet::distributed) and moves to a neighbour after Integrate;
/// outputs, checkpoints, diagnostics and the state hash gather by global id (rank-count free).
#pragma once
#include "ahlrichs_dunweg.hpp"

#include "core/context.hpp"
#include "core/decomposition.hpp"
#include "core/entity_forces.hpp"
#include "core/module.hpp"
#include "core/philox.hpp"
#include "core/seams.hpp"

#include <string>
#include <vector>

namespace hemoscale {
class Registry;
void register_brownian_ld(Registry& r);
} // namespace hemoscale

namespace hemoscale::brownian_ld {

enum class Integrator { Overdamped, Inertial };

/// Per-component variances of the exact OU step of length h at rate gamma, in units of kT/m:
/// s_vv, s_xv, s_xx (eqn:ld1 with eqn:ld3, eqn:ld5 and a drift constant over the step).
struct OUCoefficients {
    double decay, one_minus_decay_over_gamma, s_vv, s_xv, s_xx;
};
OUCoefficients ou_coefficients(double gamma, double h);

class BrownianLD final : public Module {
public:
    static ParameterSchema schema();
    /// `physics.viscosity` is the plasma viscosity mu (the scene has one).
    BrownianLD(const std::string& name, const Parameters& p, const Domain& domain, const Physics& physics);

    std::string type() const override { return "brownian_ld"; }
    std::vector<FieldDecl> needs() const override;
    std::vector<FieldDecl> provides() const override;
    std::vector<Phase> phases() const override { return {Phase::Forces, Phase::Integrate}; }
    std::vector<Access> access() const override;
    void setup(Context& ctx) override;
    void connect(Context& ctx) override;
    void connected() override;
    void run(Phase phase, const StepInfo& step) override;
    int substeps() const override { return substeps_; }
    void report(Report& r) const override;
    void diagnostics(std::vector<std::pair<std::string, double>>& values, std::vector<std::string>& units) override;
    void write_output(OutputWriter& out, const StepInfo& step) override;
    void write_checkpoint(CheckpointWriter& w) override;
    void read_checkpoint(const CheckpointReader& r) override;
    double memory_bytes() const override { return double(n_) * (21 * 8 + 3 * 8 + 8); }
    /// Forces and integration: ~1 us per particle and step on 2 threads (1000 particles among the
    /// cells of the 20 um tube, docs/reproduction.md).
    double nominal_step_seconds() const override { return 1.0e-6 * double(n_global_); }
    std::uint64_t state_hash() override;

    // For tests and verification (lattice units unless said otherwise); this rank's particles.
    long count() const { return n_; }
    long count_global() const { return n_global_; }
    /// Particles that changed rank so far, summed over ranks (0 on one rank).
    long migrations() const { return migrations_; }
    const PointSet& fields() const { return pf_; }
    Vec3View velocities() const { return v_; }
    /// m_p (v_new - v_old) of the last step (inertial; lattice units): the reaction still to be spread.
    Vec3View momentum_change() const { return dmv_; }
    /// Unwrapped positions in metres relative to the domain origin, [n][3], host copy.
    std::vector<double> unwrapped_si() const;
    /// Unwrapped initial positions, same layout.
    std::vector<double> initial_si() const;
    double zeta_si() const { return zeta_si_; }
    /// Friction the integrators use: zeta, or the Ahlrichs-Duenweg input friction when corrected.
    double input_zeta_si() const { return zeta_in_si_; }
    /// Whether the Ahlrichs-Duenweg correction is on (decided at the first step); g it uses.
    bool corrected() const { return corrected_; }
    double g() const { return g_; }
    double diffusivity_si() const { return kT_si_ / zeta_si_; } ///< Stokes-Einstein D_B = kT / (3 pi mu d_p)
    double mass_si() const { return mass_si_; }
    double kT_si() const { return kT_si_; }
    Integrator integrator() const { return integrator_; }
    /// Smallest wall distance minus the radius over all particles (m; +inf in a box), and the
    /// NaN count (collective).
    std::pair<double, long> wall_clearance() const;
    /// Centres moved back by the wall backstop (reflection at d_p/2) since the start, summed over
    /// ranks (collective): a clamp, counted and reported (series `<name>.wall_reflections`).
    long wall_reflections() const;
    /// Philox blocks (4 normals each) drawn for the thermal noise by this rank since set-up: 0 in a
    /// scene without noise (`noise: false`), which draws no random numbers in its steps.
    long noise_draws() const { return noise_draws_; }

private:
    void seed();
    /// Record of one particle (id, x, img, x0, f, u, reaction[, v, dmv]) for migration and gathers.
    int record_width() const { return integrator_ == Integrator::Inertial ? 25 : 19; }
    void pack(long i, double* rec) const;
    /// Replace this rank's particles by `recs` (ascending id): views reallocated to their count.
    void place(const std::vector<double>& recs);
    /// Every particle's record in id order, on rank 0 (all = false) or every rank.
    std::vector<double> gather_records(bool all) const;
    /// Whether this rank owns x-node coordinate X (the slab of floor(X)).
    long plane_of(double X) const;
    /// Send particles that left the slab to the neighbours; error when one jumped past a neighbour.
    void migrate(double max_dx);
    void compute_forces();
    /// The Ahlrichs-Duenweg choice (ahlrichs_dunweg.hpp) for this module and its coupling.
    CorrectionChoice correction_choice() const;
    void resolve_correction();
    void add_contact_forces(const StepInfo& step);
    void integrate(const StepInfo& step);
    /// One overdamped / inertial (exact OU) sub-step of the positions; returns the largest |dX| along x.
    double step_overdamped(const StepInfo& step);
    double step_inertial(const StepInfo& step);
    /// Periodic wrap and the wall reflection after a sub-step.
    void apply_boundaries();

    Parameters params_;
    const Domain domain_;
    long n_ = 0;
    double dp_ = 0, mu_ = 0, rho_p_ = 0, kT_si_ = 0, zeta_si_ = 0, mass_si_ = 0;
    Integrator integrator_ = Integrator::Overdamped;
    bool noise_ = true;
    std::uint64_t seed_ = 1;
    int substeps_ = 1;
    // lattice units
    double kT_ = 0, zeta_ = 0, mass_ = 0, radius_ = 0, dx_ = 0;
    double zeta_in_si_ = 0, zeta_in_ = 0, g_ = 0, g_deck_ = 0;
    bool corrected_ = false, resolved_ = false;
    std::string correction_mode_, correction_warning_, correction_text_;
    std::array<double, 3> fext_{0, 0, 0}, trap_c_{0, 0, 0};
    double trap_k_ = 0;
    PointSet pf_;
    Vec3View v_;                            ///< particle velocity (inertial integrator only)
    Vec3View dmv_;                          ///< m_p (v_new - v_old) of the last step (inertial)
    Kokkos::View<std::int64_t* [3]> img_;   ///< periodic images crossed (unwrapped = x + img * n)
    Vec3View x0_;                           ///< unwrapped initial positions, m from the origin
    std::string avoid_;                     ///< placement.avoid: membrane instance kept out of ("" none)
    const SurfaceMesh* avoid_mesh_ = nullptr; ///< its mesh, during the seeding in connect()
    long seed_redraws_ = 0, seed_moved_ = 0; ///< draws rejected in or near a cell, particles redrawn (report)
    std::vector<double> x0_file_;           ///< positions read from placement.file (m), until seeding
    SlabDecomposition dec_;
    long n_global_ = 0, migrations_ = 0;
    long steps_ = 0;
    long reflections_ = 0; ///< this rank's wall backstop reflections
    long noise_draws_ = 0; ///< this rank's Philox blocks drawn for the noise
    std::vector<std::string> written_;
    std::vector<double> written_times_;
    // Forces of `*.particle_force` providers aimed at this module (name order), found at the first
    // Forces phase; their summed stiffness K makes the overdamped step linearly implicit.
    std::vector<const EntityForces*> contact_;
    Kokkos::View<double* [6]> kc_;
    Kokkos::View<double* [3]> kuc_; ///< sum of the contacts' K_c V_c (EntityForces::Ku), m_u dx/dt^3
};

/// Write particles (positions um, ids, velocity m/s) as `<dir>/<prefix>_<step>.h5` with an XDMF
/// Polyvertex companion, and rewrite the temporal collection `<dir>/<prefix>.xmf` (rank 0 only).
void write_particle_output(const std::string& dir, const std::string& prefix, long step, double time,
                           const std::vector<double>& x_um, const std::vector<std::int64_t>& id,
                           const std::vector<double>& u_ms, std::vector<std::string>& files,
                           std::vector<double>& times);

} // namespace hemoscale::brownian_ld

// hemoscale — coupling/fluid_membrane/fluid_membrane.hpp
/// \file
/// \brief The fluid-membrane coupler (issue 14): red blood cells moving with the plasma.
///
/// `method: ald` (the paper's Fluid-RBC coupling): every step the lattice links cut by the cells'
/// triangles are found from the current vertices (link_search.hpp), the fluid bounces them back
/// with the membrane velocity at the crossing (eqn:fsi1) and the momentum of each link (eqn:fsi2)
/// goes to the crossed triangle's vertices with the barycentric weights of the crossing, so what
/// the fluid loses the membrane gains. `method: ibm`: the immersed-boundary swap, through the core
/// mapping (core/lattice_map.hpp): the vertex forces spread onto the fluid, the fluid velocity
/// interpolated at the vertices, which move with it.
///
/// Both: fluid inside and outside every cell, an inside flag per node kept current as cells move
/// (cell index or -1) and, when the viscosity ratio is not 1, a per-node viscosity for the fluid.
///
/// Needs `<membrane>.mesh` (SurfaceMesh) and `<fluid>.lattice`; provides `<name>.links` (ald),
/// `<name>.node_force` (ibm), `<name>.velocity_nodes`, `<name>.viscosity` (ratio != 1); fills
/// the mesh's slot f_coupling (ald) or u_fluid (ibm). Phases: Spread (links or forces, flags),
/// Interpolate (vertex forces from the link momentum, or vertex velocities).
#pragma once
#include "core/context.hpp"
#include "core/decomposition.hpp"
#include "core/lattice_map.hpp"
#include "core/module.hpp"
#include "core/seams.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace hemoscale {
class Registry;
void register_fluid_membrane(Registry& r);
} // namespace hemoscale

namespace hemoscale::fluid_membrane {
class LinkSearch;
} // namespace hemoscale::fluid_membrane

namespace hemoscale::coupling {

class FluidMembrane final : public Module {
public:
    enum class Method { Ald, Ibm };
    static ParameterSchema schema();
    FluidMembrane(const std::string& name, const Parameters& p, const Domain& domain);

    std::string type() const override { return "fluid_membrane"; }
    std::vector<FieldDecl> provides() const override;
    std::vector<FieldDecl> needs() const override;
    std::vector<Phase> phases() const override
    {
        if (method_ == Method::Ald && implicit_) return {Phase::Spread, Phase::Interpolate, Phase::Correct};
        return {Phase::Spread, Phase::Interpolate};
    }
    std::vector<Access> access() const override;
    void setup(Context& ctx) override;
    void connect(Context& ctx) override;
    void run(Phase phase, const StepInfo& step) override;
    void report(Report& r) const override;
    void diagnostics(std::vector<std::pair<std::string, double>>& values, std::vector<std::string>& units) override;
    std::uint64_t state_hash() override;
    /// The run's running diagnostics (maxima, totals): a continued run's series goes on from them.
    void write_checkpoint(CheckpointWriter& w) override;
    void read_checkpoint(const CheckpointReader& r) override;
    void set_viscosity_ratio(); ///< viscosity_ratio inside the cells from the inside flags
    /// Link search, inside flags, gather and correction: ~1.6 us per vertex and step on 2 threads
    /// (the 20-cell tube of docs/scenes.md).
    double nominal_step_seconds() const override { return mesh_ ? 1.6e-6 * double(mesh_->nv) : 0.0; }

    Method method() const { return method_; }
    const LinkSet& links() const { return links_; }
    Kokkos::View<int*> inside() const { return inside_; }
    const NodeForce& node_force() const { return force_; }
    /// Largest vertex drag rate of the link exchange so far, g = lambda_max(Z_v)/M_v (1/dt; a
    /// Gershgorin bound), and node coverage beta (see check_drag): stable while beta + g < 2
    /// (explicit) or beta + g/(1+g) < 2 (implicit); stability_margin() = 2 - beta - that.
    double drag_rate_max() const { return drag_rate_max_; }
    double coverage_max() const { return coverage_max_; }
    double stability_margin() const { return margin_; }
    /// Nodes that changed side since the previous step, summed over the run (this rank's slab).
    long swept_nodes() const { return swept_total_; }
    /// Fluid mass (sum of rho) on the nodes flagged inside each cell, from the fluid's current
    /// fields (collective). Needs the fluid's fields current (LatticeFields::step >= 0).
    std::vector<double> inside_mass() const;
    /// Nodes flagged inside each cell (collective).
    std::vector<long> inside_nodes() const;
    /// The steps of the two phases on their own (tests).
    void build();
    void gather();
    /// Phase Correct (ald, implicit drag): the wall velocity of every link from the vertex
    /// velocities just integrated (LinkSet::uw_new), for the fluid's Gauss-Seidel correction.
    void correct();
    /// Negative controls of the tests: skip the Gauss-Seidel correction (the membrane still takes
    /// the drag implicitly), keep the reference pressure in the vertex forces.
    void set_test_options(bool correction, bool subtract_reference_pressure)
    {
        correction_ = correction;
        subtract_p0_ = subtract_reference_pressure;
    }

private:
    void refresh_inside();
    void wrap_positions();
    void check_ibm_step() const;
public:
    /// ibm: B = dt^2 m omega_max^2 sum(phi^2)/(rho dx^3), the membrane's stiffest mode against the
    /// fluid its kernel reaches (refused above ibm_stability_max; docs/fluid-membrane.md). 0 unknown.
    double ibm_stability_number() const;
private:
    void check_drag(long step);

    Parameters params_;
    const Domain domain_;
    std::string membrane_, fluid_;
    Method method_ = Method::Ald;
    bool interpolated_ = false, galilean_ = false, implicit_ = true;
    double ibm_max_ = 2.5;  // ibm_stability_max
    bool correction_ = true, subtract_p0_ = true;
    double ratio_ = 1.0;
    MapKernel kernel_ = MapKernel::peskin4;
    SurfaceMesh* mesh_ = nullptr;
    const LatticeFields* ff_ = nullptr;
    SlabDecomposition dec_;
    LinkSet links_;
    std::shared_ptr<fluid_membrane::LinkSearch> search_; ///< the link search's buffers, kept between steps
    Kokkos::View<int*> inside_, inside_old_;
    NodeViscosity visc_;
    NodeForce force_;
    NodeList velocity_nodes_;
    LatticeMap map_;
    Vec3View xw_;  ///< ibm: vertex positions wrapped into the periodic box
    Kokkos::View<std::int64_t* [9]> acc_;  ///< fixed-point vertex sums (force, drag bound, drag matrix)
    std::vector<std::int64_t> acc_force_;  ///< the force columns of acc_, packed for a reused link set's reduction
    Kokkos::View<std::int64_t* [27]> tri_acc_; ///< the same per triangle corner (the gather's first pass)
    Kokkos::View<double* [5]> ent_rec_;   ///< per link entry: momentum terms, direction, drag factor
    long step_ = 0;
    void refresh_wall_velocity(const Vec3View& uw); ///< uw of every link from the vertex velocities (LinkSet::vert_far)
    long built_version_ = -1;   ///< mesh position_version the links and flags were built from (ald)
    long searches_ = 0;         ///< link searches and inside-flag refreshes run (ald)
    bool reused_ = false;       ///< this step's links are the last build's: the drag matrices stand
    /// After a restart whose checkpoint was written while the links stood (update_interval): the
    /// first build only restores the link set the checkpoint does not hold, and is not counted.
    bool rebuild_after_restart_ = false;
    long swept_total_ = 0;
    long wall_skipped_total_ = 0; ///< crossed links into wall nodes, summed over ranks and steps
    /// Mass the links' wall terms put into the fluid (eqn:fsi1's -6 w_q rho0 c_q.u_w summed over the
    /// link set with its final uw), over ranks and steps, in fluid-node masses: zero to round-off when
    /// every link and its reverse carry the same uw (LinkSet::vert_far).
    double wall_mass_total_ = 0.0;
    void add_wall_mass(const Vec3View& uw);
    double drag_rate_max_ = 0.0, coverage_max_ = 0.0, margin_ = 2.0;
};

} // namespace hemoscale::coupling

// hemoscale — coupling/particle_fluid/particle_fluid.hpp
/// \file
/// \brief Fluid-particle coupling (the paper's eqn:fsi3, eqn:fsi4): the fluid velocity interpolated
/// trilinearly at each Langevin particle, and (two-way) the force the fluid receives spread back
/// with the same weights as a node force density.
///
/// Needs `<particles>.points` (PointSet) and `<fluid>.lattice` (LatticeFields); provides
/// `<name>.node_force` (NodeForce, [node][3]) in two-way mode. Phases: Spread (two-way), Interpolate.
/// Solid nodes in the stencil: interpolation takes the wall velocity (0) there (no slip); spreading
/// renormalises the weights over the stencil's fluid nodes (all solid: the nearest fluid node), so
/// the fluid receives every particle's force exactly and solid nodes receive none.
/// MPI: a particle is interpolated by the rank owning its lower stencil plane (with one ghost
/// velocity plane from the right neighbour); distributed particles live there already, replicated
/// ones get u by a sum over ranks. Spreading gathers each node's contributions, keyed by (particle
/// id, corner), and sums them in key order; contributions to a neighbour's first plane are sent to
/// it (distributed) or made by it (replicated), so the sums match one rank and one thread bitwise.
#pragma once
#include "core/context.hpp"
#include "core/decomposition.hpp"
#include "core/module.hpp"
#include "core/seams.hpp"

namespace hemoscale {
class Registry;
void register_particle_fluid(Registry& r);
} // namespace hemoscale

namespace hemoscale::coupling {

class ParticleFluid final : public Module {
public:
    static ParameterSchema schema();
    ParticleFluid(const std::string& name, const Parameters& p, const Domain& domain);

    std::string type() const override { return "particle_fluid"; }
    std::vector<FieldDecl> provides() const override;
    std::vector<FieldDecl> needs() const override;
    std::vector<Phase> phases() const override;
    std::vector<Access> access() const override;
    void setup(Context& ctx) override;
    void connect(Context& ctx) override;
    void run(Phase phase, const StepInfo& step) override;
    void report(Report& r) const override;

    bool two_way() const { return two_way_; }
    const NodeForce& node_force() const { return force_; }
    /// Interpolate now (tests).
    void interpolate();
    void spread();

private:
    Parameters params_;
    const Domain domain_;
    std::string particles_, fluid_;
    bool two_way_ = true;
    PointSet* pf_ = nullptr;
    const LatticeFields* ff_ = nullptr;
    NodeForce force_;
    Kokkos::View<unsigned char*> solid_; ///< [nz][ny][nx_global]: stencils see both sides of a slab face
    Kokkos::View<double*> ghost_;        ///< velocity of the right neighbour's first plane [nz][ny][3]
    SlabDecomposition dec_;
    std::array<long, 3> n_{0, 0, 0};     ///< local extents (x: owned planes)
    long nxg_ = 0;
    long fallbacks_ = 0;
    // Spreading scratch: per-particle corner entries (global node, key 8 id + corner, value) and
    // the per-node runs of the gather.
    Kokkos::View<long*> e_node_;
    Kokkos::View<std::int64_t*> e_key_;
    Kokkos::View<double* [3]> e_val_;
    Kokkos::View<long*> start_, fill_;
    Kokkos::View<std::int64_t*> skey_;
    Kokkos::View<double* [3]> sval_;
};

} // namespace hemoscale::coupling

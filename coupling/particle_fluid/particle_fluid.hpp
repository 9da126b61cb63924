// hemoscale — coupling/particle_fluid/particle_fluid.hpp
/// \file
/// \brief Fluid-particle coupling (the paper's eqn:fsi3, eqn:fsi4): the fluid velocity interpolated
/// trilinearly at each Langevin particle, and (two-way) the force the fluid receives spread back
/// with the same weights as a node force density.
///
/// Needs `<particles>.points` (PointSet) and `<fluid>.lattice` (LatticeFields); provides
/// `<name>.node_force` (NodeForce, [node][3]) in two-way mode and `<name>.velocity_nodes` (the nodes
/// it interpolates from, which the fluid refreshes every step). Phases: Spread, Interpolate.
/// The mapping itself (kernel, wall rule, keyed scatter, routing) is core/lattice_map.hpp: solid
/// nodes carry the wall velocity 0 when interpolating and receive nothing when spreading (their
/// share goes to the wall), so the two are exact transposes (docs/brownian.md, The coupling).
#pragma once
#include "core/context.hpp"
#include "core/decomposition.hpp"
#include "core/lattice_map.hpp"
#include "core/seams.hpp"
#include "core/module.hpp"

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
    /// Spreading and interpolation: ~3 us per particle and step on 2 threads (1000 particles, two-way,
    /// in the 20 um tube with cells, docs/reproduction.md).
    double nominal_step_seconds() const override { return pf_ ? 3.0e-6 * double(pf_->n_global) : 0.0; }

    bool two_way() const { return two_way_; }
    const NodeForce& node_force() const { return force_; }
    const LatticeMap& map() const { return map_; }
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
    NodeForce force_;                    ///< [node][3] over the owned planes (core seam type)
    NodeList velocity_nodes_;            ///< the nodes interpolation reads (the fluid refreshes only those)
    SlabDecomposition dec_;
    LatticeMap map_;
};

} // namespace hemoscale::coupling

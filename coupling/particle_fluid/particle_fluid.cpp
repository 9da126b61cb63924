// hemoscale — coupling/particle_fluid/particle_fluid.cpp
#include "particle_fluid.hpp"

#include "core/decomposition.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/registry.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace hemoscale {

void register_particle_fluid(Registry& r)
{
    r.add("particle_fluid",
          {"coupling", "Fluid-particle coupling: trilinear interpolation and spreading (eqn:fsi3, eqn:fsi4)",
           &coupling::ParticleFluid::schema,
           [](const std::string& name, const Parameters& p, const Domain& d, const Physics&) {
               return std::make_unique<coupling::ParticleFluid>(name, p, d);
           }});
}

} // namespace hemoscale

namespace hemoscale::coupling {

ParameterSchema ParticleFluid::schema()
{
    ParameterSchema s("particle_fluid",
                      "Couples Langevin particles to the lattice-Boltzmann fluid: the fluid velocity interpolated "
                      "trilinearly at each particle (eqn:fsi3) and, two-way, the force the fluid receives spread back "
                      "with the same weights (eqn:fsi4). Overdamped particles give the fluid C_p (C_p + F^H = 0): a "
                      "free Brownian particle gives it nothing.");
    s.string("particles", "Name of the particle module (its `<name>.points`).").default_value("particles");
    s.string("fluid", "Name of the fluid module (its `<name>.lattice`).").default_value("fluid");
    s.choice("mode", {"two_way", "one_way"},
             "two_way: the fluid receives the particles' reaction force; one_way: passive particles (verification).")
        .default_value("two_way");
    return s;
}

ParticleFluid::ParticleFluid(const std::string& name, const Parameters& p, const Domain& domain)
    : Module(name), params_(p), domain_(domain)
{
    particles_ = p.string("particles");
    fluid_ = p.string("fluid");
    two_way_ = p.string("mode") == "two_way";
}

std::vector<FieldDecl> ParticleFluid::provides() const
{
    std::vector<FieldDecl> p{{name() + ".velocity_nodes", "nodes whose fluid velocity the particles interpolate"}};
    if (two_way_) p.push_back({name() + ".node_force", "particle reaction forces spread onto the fluid nodes (eqn:fsi4)"});
    return p;
}

std::vector<FieldDecl> ParticleFluid::needs() const
{
    return {{particles_ + ".points", "Langevin particles to couple"},
            {fluid_ + ".lattice", "fluid velocity to interpolate at the particles"}};
}

std::vector<Phase> ParticleFluid::phases() const
{
    return {Phase::Spread, Phase::Interpolate}; // Spread: the force (two-way) and the velocity nodes
}

void ParticleFluid::setup(Context& ctx)
{
    dec_ = SlabDecomposition(ctx.comm(), domain_.nodes()[0]);
    // This rank's slab of the lattice, with the walls' solid mask (the fluid's split: same
    // decomposition of the same domain).
    LatticeLayout lay;
    lay.n = {dec_.count(), domain_.nodes()[1], domain_.nodes()[2]};
    lay.nx_global = domain_.nodes()[0];
    lay.x_offset = dec_.offset();
    const auto p = domain_.periodic();
    lay.periodic = {p[0], p[1], p[2]};
    lay.solid = MaskView("particle_fluid::solid", lay.nodes());
    for (long k = 0; k < lay.n[2]; ++k)
        for (long j = 0; j < lay.n[1]; ++j)
            for (long i = 0; i < lay.n[0]; ++i)
                lay.solid(lay.index(i, j, k)) = domain_.solid(lay.x_offset + i, j, k) ? 1 : 0;
    map_ = LatticeMap(lay, dec_, MapKernel::trilinear);
    // The fluid refreshes its velocity every step only where we read it.
    ctx.fields().publish<NodeList*>(name() + ".velocity_nodes", &velocity_nodes_, name());
    if (two_way_) {
        force_.f = Vec3View("particle_fluid::node_force", lay.nodes());
        ctx.fields().publish<NodeForce*>(name() + ".node_force", &force_, name());
    }
}

void ParticleFluid::connect(Context& ctx)
{
    pf_ = ctx.fields().get<PointSet*>(particles_ + ".points");
    ff_ = ctx.fields().get<LatticeFields*>(fluid_ + ".lattice");
    // The particles' Ahlrichs-Duenweg g depends on the coupled fluid's collision (docs/brownian.md).
    if (two_way_) pf_->coupled_lambda = ff_->lambda;
}

std::vector<Access> ParticleFluid::access() const
{
    // Both phases take the positions of the step's start: the particles move them in Integrate.
    const std::string pts = particles_ + ".points";
    std::vector<Access> a{Access::reads(Phase::Interpolate, fluid_ + ".lattice"),
                          Access::reads_lagged(Phase::Interpolate, pts + ":x"),
                          Access::writes(Phase::Interpolate, pts + ":u"),
                          Access::reads_lagged(Phase::Spread, pts + ":x"),
                          Access::writes(Phase::Spread, name() + ".velocity_nodes")};
    if (two_way_) {
        a.push_back(Access::reads(Phase::Spread, pts + ":reaction"));
        a.push_back(Access::writes(Phase::Spread, name() + ".node_force"));
    }
    return a;
}

void ParticleFluid::run(Phase phase, const StepInfo&)
{
    if (phase == Phase::Spread) {
        // Positions are final for this step (after migration): the nodes the interpolation of
        // this step will read, for the fluid's refresh after its step.
        map_.stencil_nodes(pf_->x, pf_->n, velocity_nodes_);
        if (two_way_) spread();
    }
    if (phase == Phase::Interpolate) interpolate();
}

void ParticleFluid::interpolate()
{
    // eqn:fsi3's u(r_p, t): trilinear from the half-force velocity; solid corners carry 0 (no slip).
    map_.interpolate(ff_->u, pf_->x, pf_->n, pf_->u, !pf_->distributed);
}

void ParticleFluid::spread()
{
    // eqn:fsi4: the fluid receives -F^H_p w(r, r_p) per fluid node (lattice force density: dx^3 = 1),
    // summed per node in (particle id, corner) order (core/lattice_map.hpp).
    map_.spread(pf_->x, pf_->reaction, pf_->id, pf_->n, pf_->distributed, force_.f);
}

void ParticleFluid::report(Report& r) const
{
    r.text(name(), "mode", two_way_ ? "two_way" : "one_way");
    r.text(name(), "solid_stencil", "wall velocity 0 at solid corners; spreading gives solid corners' share to "
                                    "the wall (the transpose of interpolation)");
}

} // namespace hemoscale::coupling

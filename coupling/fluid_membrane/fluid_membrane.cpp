// hemoscale — coupling/fluid_membrane/fluid_membrane.cpp
#include "fluid_membrane.hpp"

#include "link_search.hpp"

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/log.hpp"
#include "core/registry.hpp"

#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace hemoscale {

void register_fluid_membrane(Registry& r)
{
    r.add("fluid_membrane",
          {"coupling",
           "Fluid-membrane coupling: link bounce-back on the moving cells (eqn:fsi1, eqn:fsi2) or an immersed boundary",
           &coupling::FluidMembrane::schema,
           [](const std::string& name, const Parameters& p, const Domain& d, const Physics&) {
               return std::make_unique<coupling::FluidMembrane>(name, p, d);
           }});
}

} // namespace hemoscale

namespace hemoscale::coupling {

namespace {
/// Fixed-point scale of the vertex sums: 2^-50 dx-momentum units (8.9e-16, below the round-off of
/// a link's momentum, |m| < 1), |sum| < 2^12 per vertex. Integer sums are exact, so the vertex
/// forces are the same bits for any order of the terms: any thread count, any number of ranks.
constexpr double kFix = 1125899906842624.0; // 2^50
constexpr double kMaxTerm = 1.0;            // |m| per component of one link (lattice units; ~0.1 at rest); larger: the fluid diverged
/// std::llround (halves away from zero), inline, for |x| < 2^52 (callers bound it): the conversion
/// truncates toward zero, and x - r is then exact.
KOKKOS_INLINE_FUNCTION std::int64_t round_fix(double x)
{
    const std::int64_t r = std::int64_t(x);
    const double f = x - double(r);
    return r + std::int64_t(f >= 0.5) - std::int64_t(f <= -0.5); // branch-free
}
} // namespace

ParameterSchema FluidMembrane::schema()
{
    ParameterSchema s("fluid_membrane",
                      "Couples spectrin-link cells to the lattice-Boltzmann fluid, with fluid inside and outside every "
                      "cell. method ald (the paper's): the lattice links cut by the membrane are bounced back with the "
                      "membrane velocity at the crossing (eqn:fsi1) and their momentum (eqn:fsi2) goes to the crossed "
                      "triangle's vertices. method ibm: immersed boundary, the membrane forces spread onto the fluid and "
                      "the vertices moved with the interpolated fluid velocity.");
    s.string("membrane", "Name of the membrane module (its `<name>.mesh`).").default_value("cells");
    s.string("fluid", "Name of the fluid module (its `<name>.lattice`).").default_value("fluid");
    s.choice("method", {"ald", "ibm"},
             "ald: link bounce-back (Aidun-Lu-Ding, the paper); ibm: immersed boundary with a regularised delta kernel.")
        .default_value("ald");
    s.choice("links", {"halfway", "interpolated"},
             "ald: half-way bounce-back at the link midpoint (the paper's eqn:fsi1; first order in the membrane "
             "position) or linear interpolated bounce-back with the crossing fraction (second order).")
        .default_value("halfway");
    s.choice("momentum_exchange", {"standard", "galilean"},
             "ald: eqn:fsi2, c_q (f*_q + f_opp), or the Galilean-invariant form of Wen et al. 2014, "
             "(c_q - u_w) f*_q - (c_opp - u_w) f_opp (half-way links only).")
        .default_value("standard");
    s.choice("vertex_drag", {"implicit", "explicit"},
             "ald: the link force on a vertex is linear in its velocity (drag matrix Z = sum of 6 w_q c_q c_q^T over its "
             "links); implicit takes that part at the new velocity in eqn:sl2 (stable for any vertex mass), explicit "
             "uses the exchanged momentum as it is (exact momentum balance per step, stable only for a heavy membrane, "
             "dt zeta/M well below 1).")
        .default_value("implicit");
    s.real("ibm_stability_max",
           "ibm: the largest stability number B = dt^2 m omega_max^2 sum(phi^2)/(rho dx^3) accepted (the membrane's "
           "stiffest mode against the fluid mass its kernel reaches; the explicit step needs B < 4 in this model; "
           "measured divergence at 3.4 with peskin4, docs/fluid-membrane.md \"IBM and stiff membranes\"); the run is "
           "refused before its first step. 0 turns the check off (experiments).")
        .default_value("2.5")
        .min(0.0, true, "a stability bound is not negative");
    s.real("viscosity_ratio", "Cytoplasm over plasma viscosity (per-node relaxation time inside cells, "
                              "tau_in = ratio (tau - 1/2) + 1/2). The paper gives none; physiological is about 5 "
                              "(6 vs 1.2 mPa s). Default 1: a single relaxation time everywhere, as the paper's BGK.")
        .default_value("1")
        .min(0.0, false, "a viscosity ratio is positive")
        .max(100.0, true, "beyond 100 the inner relaxation time is outside the lattice's accurate range");
    s.choice("kernel", {"peskin2", "peskin3", "peskin4"},
             "ibm: the regularised delta kernel (peskin2 = trilinear, 2 points per axis; peskin4 = Peskin 2002's "
             "4-point kernel).")
        .default_value("peskin4");
    return s;
}

FluidMembrane::FluidMembrane(const std::string& name, const Parameters& p, const Domain& domain)
    : Module(name), params_(p), domain_(domain)
{
    membrane_ = p.string("membrane");
    fluid_ = p.string("fluid");
    method_ = p.string("method") == "ibm" ? Method::Ibm : Method::Ald;
    interpolated_ = p.string("links") == "interpolated";
    galilean_ = p.string("momentum_exchange") == "galilean";
    implicit_ = p.string("vertex_drag") == "implicit";
    ratio_ = p.real("viscosity_ratio");
    ibm_max_ = p.real("ibm_stability_max");
    const std::string k = p.string("kernel");
    kernel_ = k == "peskin2" ? MapKernel::trilinear : (k == "peskin3" ? MapKernel::peskin3 : MapKernel::peskin4);
    if (method_ == Method::Ibm) {
        if (p.given("links")) p.fail("links", "is an ald option; method ibm has no links (remove the key)");
        if (p.given("momentum_exchange")) p.fail("momentum_exchange", "is an ald option (remove the key)");
    } else if (p.given("kernel")) {
        p.fail("kernel", "is an ibm option; method ald bounces links back (remove the key)");
    } else if (p.given("ibm_stability_max")) {
        p.fail("ibm_stability_max", "is an ibm option (remove the key)");
    }
    if (galilean_ && interpolated_)
        p.fail("momentum_exchange", "galilean is implemented for half-way links (links: halfway)");
}

std::vector<FieldDecl> FluidMembrane::provides() const
{
    std::vector<FieldDecl> p{{name() + ".velocity_nodes", "nodes whose fluid velocity the coupler reads"}};
    if (method_ == Method::Ald) p.push_back({name() + ".links", "lattice links cut by the membranes (LinkSet)"});
    if (method_ == Method::Ibm) p.push_back({name() + ".node_force", "membrane forces spread onto the fluid"});
    if (ratio_ != 1.0) p.push_back({name() + ".viscosity", "viscosity ratio inside the cells (NodeViscosity)"});
    return p;
}

std::vector<FieldDecl> FluidMembrane::needs() const
{
    return {{membrane_ + ".mesh", "the cells to couple"}, {fluid_ + ".lattice", "the fluid's slab and fields"}};
}

std::vector<Access> FluidMembrane::access() const
{
    // Spread takes the vertices of the step's start (the membrane moves them in Integrate).
    const std::string m = membrane_ + ".mesh";
    std::vector<Access> a{Access::reads_lagged(Phase::Spread, m + ":x"),
                          Access::writes(Phase::Spread, name() + ".velocity_nodes")};
    if (ratio_ != 1.0) a.push_back(Access::writes(Phase::Spread, name() + ".viscosity"));
    if (method_ == Method::Ald) {
        a.push_back(Access::writes(Phase::Spread, name() + ".links"));
        a.push_back(Access::writes(Phase::Interpolate, m + ":f_coupling"));
        if (implicit_) {
            a.push_back(Access::reads(Phase::Correct, m + ":v"));
            a.push_back(Access::writes(Phase::Correct, name() + ".links:uw_new"));
        }
    } else {
        a.push_back(Access::reads(Phase::Spread, m + ":f"));
        a.push_back(Access::writes(Phase::Spread, name() + ".node_force"));
        a.push_back(Access::reads(Phase::Interpolate, fluid_ + ".lattice"));
        a.push_back(Access::writes(Phase::Interpolate, m + ":u_fluid"));
    }
    return a;
}

void FluidMembrane::setup(Context& ctx)
{
    dec_ = SlabDecomposition(ctx.comm(), domain_.nodes()[0]);
    ctx.fields().publish<NodeList*>(name() + ".velocity_nodes", &velocity_nodes_, name());
    links_.interpolated = interpolated_;
    if (method_ == Method::Ald) ctx.fields().publish<LinkSet*>(name() + ".links", &links_, name());
    const long nodes = dec_.count() * domain_.nodes()[1] * domain_.nodes()[2];
    if (method_ == Method::Ibm) {
        force_.f = Vec3View("fluid_membrane::node_force", nodes);
        ctx.fields().publish<NodeForce*>(name() + ".node_force", &force_, name());
    }
    if (ratio_ != 1.0) {
        visc_.ratio = ScalarView("fluid_membrane::viscosity_ratio", nodes);
        Kokkos::deep_copy(visc_.ratio, 1.0);
        ctx.fields().publish<NodeViscosity*>(name() + ".viscosity", &visc_, name());
    }
}

void FluidMembrane::connect(Context& ctx)
{
    mesh_ = ctx.fields().get<SurfaceMesh*>(membrane_ + ".mesh");
    ff_ = ctx.fields().get<LatticeFields*>(fluid_ + ".lattice");
    if (mesh_->distributed)
        throw Error("module '" + name() + "': the membrane's cells are distributed over ranks; this coupler needs "
                    "every cell on every rank (replicated cells)");
    const LatticeLayout& lay = ff_->layout;
    if (lay.n[0] != dec_.count() || lay.x_offset != dec_.offset())
        throw Error("module '" + name() + "': the fluid's slab differs from the coupler's decomposition");
    // Claim the mesh's slot: the membrane sees it sized and takes the coupling from it.
    if (method_ == Method::Ald) {
        if (mesh_->f_coupling.extent(0) > 0 || mesh_->u_fluid.extent(0) > 0)
            throw Error("module '" + name() + "': membrane '" + membrane_ + "' is already coupled to a fluid by "
                        "another coupler; one coupler per membrane");
        mesh_->f_coupling = Vec3View("fluid_membrane::f_coupling", mesh_->nv);
        acc_ = Kokkos::View<std::int64_t* [9]>("fluid_membrane::vertex_sums", mesh_->nv);
        if (implicit_) mesh_->z_coupling = Kokkos::View<double* [6]>("fluid_membrane::z_coupling", mesh_->nv);
    } else {
        if (mesh_->f_coupling.extent(0) > 0 || mesh_->u_fluid.extent(0) > 0)
            throw Error("module '" + name() + "': membrane '" + membrane_ + "' is already coupled to a fluid by "
                        "another coupler; one coupler per membrane");
        mesh_->u_fluid = Vec3View("fluid_membrane::u_fluid", mesh_->nv);
        map_ = LatticeMap(lay, dec_, kernel_);
        check_ibm_step();
    }
    inside_ = Kokkos::View<int*>("fluid_membrane::inside", lay.nodes());
    inside_old_ = Kokkos::View<int*>("fluid_membrane::inside_old", lay.nodes());
    refresh_inside();
    Kokkos::deep_copy(inside_old_, inside_);
    swept_total_ = 0; // the first flags are not a sweep
}

double FluidMembrane::ibm_stability_number() const
{
    // A vertex's force F spread with weights phi_i (sum 1) accelerates the nodes' fluid (mass 1 each)
    // by phi_i F per step; interpolated back, the vertex moves by sum phi_i^2 F per step: in the
    // explicit immersed boundary it behaves as a mass 1/sum phi_i^2 on the membrane's spring
    // K = m omega_max^2, so the step is stable for omega_eff dt < 2, i.e. B = K sum phi^2 < 4.
    // sum phi^2 per axis: 3/8 (Peskin's 4-point, any position), 1/2 (3-point), 2/3 (linear, mean).
    const double s1 = kernel_ == MapKernel::peskin4 ? 0.375 : (kernel_ == MapKernel::peskin3 ? 0.5 : 2.0 / 3.0);
    if (mesh_->mass.extent(0) == 0 || !(mesh_->omega_dt > 0.0)) return 0.0;
    const auto hm = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), mesh_->mass);
    double mmax = 0.0;
    for (long v = 0; v < long(hm.extent(0)); ++v) mmax = std::max(mmax, hm(v));
    return mmax * mesh_->omega_dt * mesh_->omega_dt * s1 * s1 * s1;
}

void FluidMembrane::check_ibm_step() const
{
    // Measured on inputs/capsule_shear.yaml raising G_s (docs/fluid-membrane.md, "IBM and stiff
    // membranes"): peskin4 runs at B = 2.88 and diverges at 3.38; peskin2 runs at 4.0 (its mean
    // sum phi^2 overstates a vertex's response) and diverges at 8.1. Refused above ibm_stability_max (2.5).
    const double B = ibm_stability_number();
    if (ibm_max_ <= 0.0 || B <= ibm_max_) return;
    throw Error(log::fmt("module '", name(), "': the immersed boundary's explicit step is unstable for membrane '",
                         membrane_, "': the stability number B = dt^2 m omega_max^2 sum(phi^2) / (rho dx^3) is ", B,
                         ", above ibm_stability_max = ", ibm_max_, " (the membrane's stiffest mode against the fluid mass its kernel "
                         "reaches; measured divergence at 3.4 with peskin4). Lower time.dt (B goes with dt^2: by a factor "
                         "of at least ", std::sqrt(B / ibm_max_), "), soften the membrane, or use method: ald, "
                         "which takes the link drag implicitly"));
}

void FluidMembrane::refresh_inside()
{
    // The vertices snapped once for the flags and (ald) the links of this step; the previous flags
    // go to inside_old_ in the same pass.
    if (!search_) search_ = std::make_shared<fluid_membrane::LinkSearch>();
    search_->snap(*mesh_, ff_->layout);
    long swept = 0;
    search_->inside_flags(*mesh_, ff_->layout, inside_, inside_old_, &swept);
    // Swept nodes (the membrane passed them): the rule is "keep" (Aidun group, validation-data.md
    // section 7): the populations stay and the node changes side. Counted for the mass diagnostics.
    swept_total_ += swept;
    if (ratio_ != 1.0 && (swept > 0 || visc_.version == 0)) set_viscosity_ratio();
}

void FluidMembrane::set_viscosity_ratio()
{
    // The cytoplasm's viscosity ratio on the nodes inside a cell, 1 outside, from the flags.
    const auto a = inside_;
    const auto r = visc_.ratio;
    const double lam = ratio_;
    Kokkos::parallel_for("fluid_membrane::viscosity", Kokkos::RangePolicy<ExecSpace>(0, long(a.extent(0))),
                         KOKKOS_LAMBDA(const long i) { r(i) = a(i) >= 0 ? lam : 1.0; });
    Kokkos::fence();
    ++visc_.version;
}

void FluidMembrane::run(Phase phase, const StepInfo& step)
{
    step_ = step.step;
    if (phase == Phase::Spread) {
        build();
        return;
    }
    if (phase == Phase::Interpolate) gather();
    if (phase == Phase::Correct && correction_) correct();
}

void FluidMembrane::wrap_positions()
{
    // The mapping takes node coordinates wrapped into the periodic box; the membrane keeps its
    // cells unwrapped (whole), so wrap a copy.
    if (long(xw_.extent(0)) != mesh_->nv) xw_ = Vec3View("fluid_membrane::x_wrapped", mesh_->nv);
    const auto x = mesh_->x, w = xw_;
    const LatticeLayout& lay = ff_->layout;
    const double L[3] = {double(lay.nx_global), double(lay.n[1]), double(lay.n[2])};
    const bool per[3] = {lay.periodic[0], lay.periodic[1], lay.periodic[2]};
    Kokkos::parallel_for("fluid_membrane::wrap", Kokkos::RangePolicy<ExecSpace>(0, mesh_->nv), KOKKOS_LAMBDA(const long v) {
        for (int k = 0; k < 3; ++k) {
            double y = x(v, k);
            if (per[k]) {
                y -= L[k] * std::floor(y / L[k]);
                if (y >= L[k]) y -= L[k];
            }
            w(v, k) = y;
        }
    });
    Kokkos::fence();
}

void FluidMembrane::correct()
{
    if (long(links_.uw_new.extent(0)) < links_.n)
        links_.uw_new = Vec3View("fluid_membrane::link_uw_new", links_.node.extent(0));
    refresh_wall_velocity(links_.uw_new);
    links_.uw_new_step = links_.step;
    add_wall_mass(links_.uw_new);
}

void FluidMembrane::refresh_wall_velocity(const Vec3View& un)
{
    const auto vert = links_.vert;
    const auto wgt = links_.wgt;
    const auto vf = links_.vert_far;
    const auto wf = links_.wgt_far;
    const auto V = mesh_->v;
    // the same mean of the nearest and farthest crossings as the build (LinkSet::vert_far); where
    // they are one crossing (all but the links through two sheets) the mean 0.5 (u + u) is u exactly
    Kokkos::parallel_for("fluid_membrane::uw_new", Kokkos::RangePolicy<ExecSpace>(0, links_.n), KOKKOS_LAMBDA(const long l) {
        const int va[3] = {vert(l, 0), vert(l, 1), vert(l, 2)};
        const double wa[3] = {wgt(l, 0), wgt(l, 1), wgt(l, 2)};
        double u[3] = {0.0, 0.0, 0.0};
        for (int a = 0; a < 3; ++a)
            for (int k = 0; k < 3; ++k) u[k] += wa[a] * V(va[a], k);
        const int vb[3] = {vf(l, 0), vf(l, 1), vf(l, 2)};
        const double wb[3] = {wf(l, 0), wf(l, 1), wf(l, 2)};
        if (va[0] == vb[0] && va[1] == vb[1] && va[2] == vb[2] && wa[0] == wb[0] && wa[1] == wb[1] && wa[2] == wb[2]) {
            for (int k = 0; k < 3; ++k) un(l, k) = u[k];
            return;
        }
        double uf[3] = {0.0, 0.0, 0.0};
        for (int a = 0; a < 3; ++a)
            for (int k = 0; k < 3; ++k) uf[k] += wb[a] * V(vb[a], k);
        for (int k = 0; k < 3; ++k) un(l, k) = 0.5 * (u[k] + uf[k]);
    });
    Kokkos::fence();
}

void FluidMembrane::add_wall_mass(const Vec3View& uw)
{
    // fixed-point terms (2^-40: |term| < 0.34 and up to ~1e7 links stay below 2^63) summed exactly:
    // the same bits for any thread count and rank split; a link and its reverse round to opposite
    // integers, so paired links cancel exactly
    constexpr double kMassFix = 1099511627776.0; // 2^40
    const auto q = links_.q;
    long long s = 0;
    Kokkos::parallel_reduce(
        "fluid_membrane::wall_mass", Kokkos::RangePolicy<ExecSpace>(0, links_.n),
        KOKKOS_LAMBDA(const long l, long long& acc) {
            const int d = q(l);
            const double eu = d3q19::cx[d] * uw(l, 0) + d3q19::cy[d] * uw(l, 1) + d3q19::cz[d] * uw(l, 2);
            acc += round_fix(-6.0 * d3q19::w[d] * eu * kMassFix);
        },
        s);
    wall_mass_total_ += double(dec_.sum(long(s))) / kMassFix;
}

void FluidMembrane::build()
{
    if (method_ == Method::Ald && links_.step >= 0 && built_version_ == mesh_->position_version) {
        // The membrane has not moved its published positions since the last build (its
        // update_interval): the same links and flags serve this step; only the wall velocities
        // change, from the vertex velocities of every step.
        search_->relabel(links_, step_);
        reused_ = true;
        if (!correction_) { // with the correction uw already holds them (the fluid copied uw_new)
            refresh_wall_velocity(links_.uw);
            add_wall_mass(links_.uw);
        }
        return;
    }
    built_version_ = mesh_->position_version;
    reused_ = false;
    // A rebuild after a restart that only restores the link set the checkpoint lacks is not a new
    // search: its searches and skipped wall links were counted before the checkpoint.
    const bool restored = rebuild_after_restart_;
    rebuild_after_restart_ = false;
    if (!restored) ++searches_;
    refresh_inside();
    if (method_ == Method::Ald) {
        // eqn:fsi1's links from the vertices of the step's start; the fluid applies them in its step.
        search_->build_links(*mesh_, ff_->layout, links_, step_);
        const long skipped = dec_.sum(search_->wall_links_skipped()); // collective on every rank
        if (!restored) wall_skipped_total_ += skipped;
        links_.interpolated = interpolated_;
        if (!correction_) add_wall_mass(links_.uw);
        velocity_nodes_.n = 0; // the link exchange reads no macroscopic field
        ++velocity_nodes_.version;
        return;
    }
    // Immersed boundary: the membrane's force (internal + load + contact) onto the fluid, with the
    // kernel's weights (core/lattice_map.hpp, the transposes of the interpolation below).
    wrap_positions();
    map_.stencil_nodes(xw_, mesh_->nv, velocity_nodes_);
    map_.spread(xw_, mesh_->f, mesh_->vertex_id, mesh_->nv, false, force_.f);
}

void FluidMembrane::gather()
{
    if (method_ == Method::Ibm) {
        // u(X_v): the vertices move with the fluid (the membrane's Integrate, x += dt u).
        map_.interpolate(ff_->u, xw_, mesh_->nv, mesh_->u_fluid, true);
        return;
    }
    // eqn:fsi2: vertex v receives sum over links l of wgt(l, v) momentum(l). Each term is rounded to
    // the fixed-point grid and summed exactly (integer sums are associative), then over ranks.
    // A gather in two passes, no atomics: per triangle, the sums of its own crossings' links for
    // each of its corners (the link data read once, in crossing order); then per vertex over its
    // incident (triangle, corner) pairs (LinkSearch::Gather). Integer sums: the bits of any order.
    const auto acc = acc_;
    const auto q = links_.q;
    const auto m = links_.momentum;
    const auto uw = links_.uw;
    const auto wgt = links_.wgt;
    const bool gal = galilean_;
    const bool implicit = implicit_;
    const bool interp = interpolated_;
    const bool sub = subtract_p0_;
    const auto qd = links_.qd;
    if (!search_) search_ = std::make_shared<fluid_membrane::LinkSearch>();
    const auto& G = search_->gather();
    if (links_.n > 0 && G.step != links_.step)
        throw Error("module '" + name() + "': the link set was not built by this coupler's search (gather without build)");
    const bool none = links_.n == 0;
    // The drag matrices and the node coverage depend on the links' geometry only: a reused link set
    // (update_interval) keeps the last ones (z_coupling is this coupler's slot), bit for bit.
    const bool geom = !reused_;
    const long nt = mesh_->nt;
    if (long(tri_acc_.extent(0)) < nt) tri_acc_ = Kokkos::View<std::int64_t* [27]>(Kokkos::view_alloc("fluid_membrane::triangle_sums", Kokkos::WithoutInitializing), nt);
    const auto ta = tri_acc_;
    const auto vts = G.vt_start, vtl = G.vt_list, toff = G.tri_offset, el = G.entry_link, le = G.link_entry;
    const auto lf = G.link_far, efl = G.entry_far;
    const auto cw = G.crossing;
    // Pass 0, in link order (the link arrays read sequentially): each link's momentum less the
    // reference pressure's share (and the Galilean term), its direction and its drag factor, put
    // at its entry, so that the triangle pass reads entries and weights in crossing order.
    const long nl = links_.n;
    if (long(ent_rec_.extent(0)) < long(el.extent(0))) ent_rec_ = Kokkos::View<double* [5]>(Kokkos::view_alloc("fluid_membrane::entry_terms", Kokkos::WithoutInitializing), el.extent(0));
    const auto er = ent_rec_;
    // The bound is checked here, once per link: |wgt m| <= |m| (weights in [0, 1]), so every term of
    // the triangle pass is then finite and below 2^50 on the fixed-point grid (round_fix's range).
    int bad = 0;
    Kokkos::parallel_reduce(
        "fluid_membrane::link_terms", Kokkos::RangePolicy<ExecSpace>(0, nl), KOKKOS_LAMBDA(const long l, int& err) {
            const int d = q(l);
            const double c[3] = {double(d3q19::cx[d]), double(d3q19::cy[d]), double(d3q19::cz[d])};
            // The reference pressure's share, 2 w_q rho0 c_q (rho0 = 1): a uniform pressure exerts no
            // net force on a closed membrane, but a link crossed twice near tangency (a chord of the
            // cell, both ends outside) gives its two crossings opposite pushes of 2 w_q c_q p0/c_s^2
            // on different triangles, a spurious squeeze of the absolute pressure. Both directed
            // links of every crossed link are in the set, so these terms cancel in any total.
            const double p0 = sub ? 2.0 * d3q19::w[d] : 0.0;
            double mom[3] = {m(l, 0) - p0 * c[0], m(l, 1) - p0 * c[1], m(l, 2) - p0 * c[2]};
            if (gal) {
                // Wen et al. 2014: the extra term -u_w (f*_q - f_opp) = -u_w 6 w_q c_q.u_w (half-way).
                const double cu = c[0] * uw(l, 0) + c[1] * uw(l, 1) + c[2] * uw(l, 2);
                for (int kk = 0; kk < 3; ++kk) mom[kk] -= uw(l, kk) * 6.0 * d3q19::w[d] * cu;
            }
            for (int kk = 0; kk < 3; ++kk) err += std::abs(mom[kk]) < kMaxTerm ? 0 : 1;
            const long e = le(l), ef = lf(l);
            for (int kk = 0; kk < 3; ++kk) er(e, kk) = mom[kk];
            er(e, 3) = double(d);
            const double fac = interp && qd(l) >= 0.5 ? 0.5 / qd(l) : 1.0;
            // uw is the mean over the nearest and farthest crossings (LinkSet::vert_far): where they
            // differ, each carries half of d uw / d u (the drag), the momentum goes to the nearest;
            // so the implicit drag matches the fluid's correction exactly (momentum kept)
            er(e, 4) = ef != e ? 0.5 * fac : fac;
            if (ef != e) {
                for (int kk = 0; kk < 3; ++kk) er(ef, kk) = 0.0;
                er(ef, 3) = double(d);
                er(ef, 4) = 0.5 * fac;
            }
        },
        bad);
    Kokkos::fence();
    int bad_all = bad;
    MPI_Allreduce(&bad, &bad_all, 1, MPI_INT, MPI_SUM, dec_.comm());
    if (bad_all) {
        throw Error(log::fmt("module '", name(), "' (step ", step_, "): a link's momentum is not finite or above 1 "
                             "in lattice units: the fluid diverged near a membrane. Lower the shear rate or the "
                             "membrane's stiffness per step (smaller time.dt or dx), check the capillary number, or "
                             "look for a membrane that crossed another or the wall (coupling.wall_links_skipped)"));
    }
    Kokkos::parallel_for(
        "fluid_membrane::triangle_force", Kokkos::RangePolicy<ExecSpace>(0, nt), KOKKOS_LAMBDA(const long t) {
            // A triangle without crossings on this rank (most of them on several ranks) adds zeros:
            // it writes nothing, and the vertex pass skips it (the sums' bits are the same).
            if (none || toff(t) == toff(t + 1)) return;
            std::int64_t s[27];
            for (int kk = 0; kk < 27; ++kk) s[kk] = 0;
            for (long k = 2 * toff(t); k < 2 * toff(t + 1); ++k) {
                if (el(k) < 0 && efl(k) < 0) continue; // neither a link's nearest nor its farthest crossing
                const double mom[3] = {er(k, 0), er(k, 1), er(k, 2)};
                const double wa[3] = {cw(k / 2, 1), cw(k / 2, 2), cw(k / 2, 3)}; // = links' wgt(l, a)
                for (int a = 0; a < 3; ++a)
                    for (int kk = 0; kk < 3; ++kk) s[9 * a + kk] += round_fix(wa[a] * mom[kk] * kFix);
                // Drag matrix Z_v = sum_l wgt(l, v) 6 w_q c_q c_q^T (d mom / d u_w = -6 w_q c_q c_q^T; lumped
                // over the triangle's vertices: exact for a uniform motion of the vertices). The entries
                // of c c^T are 0 or +-1 and the rounding is odd: one rounding per term.
                if (!geom) continue;
                const int d = int(er(k, 3));
                const int ci[3] = {d3q19::cx[d], d3q19::cy[d], d3q19::cz[d]};
                const std::int64_t zz[6] = {ci[0] * ci[0], ci[1] * ci[1], ci[2] * ci[2], ci[0] * ci[1], ci[0] * ci[2], ci[1] * ci[2]};
                const double fac = er(k, 4);
                for (int a = 0; a < 3; ++a) {
                    const std::int64_t r6 = round_fix(wa[a] * 6.0 * d3q19::w[d] * fac * kFix);
                    for (int kk = 0; kk < 6; ++kk) s[9 * a + 3 + kk] += zz[kk] * r6; // entries 0, +-1
                }
            }
            for (int kk = 0; kk < 27; ++kk) ta(t, kk) = s[kk];
        });
    Kokkos::parallel_for(
        "fluid_membrane::vertex_force", Kokkos::RangePolicy<ExecSpace>(0, mesh_->nv), KOKKOS_LAMBDA(const long v) {
            std::int64_t s[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
            for (long e = none ? 0 : vts(v); !none && e < vts(v + 1); ++e) {
                const long t = vtl(e) / 3, a = vtl(e) % 3;
                if (toff(t) == toff(t + 1)) continue;
                for (int kk = 0; kk < 9; ++kk) s[kk] += ta(t, 9 * a + kk);
            }
            for (int kk = 0; kk < 9; ++kk) acc(v, kk) = s[kk];
        });
    Kokkos::fence();
    if (dec_.size() > 1) {
        Kokkos::fence();
        if (geom) {
            MPI_Allreduce(MPI_IN_PLACE, acc.data(), int(acc.span()), MPI_INT64_T, MPI_SUM, dec_.comm());
        } else {
            // A reused link set (update_interval) keeps its drag matrices: only the 3 force columns
            // change, so only they are summed over ranks (a third of the bytes; integers: same bits).
            const long nv = mesh_->nv;
            acc_force_.resize(std::size_t(3 * nv));
            for (long v = 0; v < nv; ++v)
                for (int k = 0; k < 3; ++k) acc_force_[std::size_t(3 * v + k)] = acc(v, k);
            MPI_Allreduce(MPI_IN_PLACE, acc_force_.data(), int(3 * nv), MPI_INT64_T, MPI_SUM, dec_.comm());
            for (long v = 0; v < nv; ++v)
                for (int k = 0; k < 3; ++k) acc(v, k) = acc_force_[std::size_t(3 * v + k)];
        }
    }
    const auto f = mesh_->f_coupling;
    const auto Z = mesh_->z_coupling;
    const auto mass = mesh_->mass;
    double rate = 0.0; // Max's identity is -inf: clamp below by 0
    Kokkos::parallel_reduce(
        "fluid_membrane::vertex_force_to_double", Kokkos::RangePolicy<ExecSpace>(0, mesh_->nv),
        KOKKOS_LAMBDA(const long v, double& r) {
            for (int k = 0; k < 3; ++k) f(v, k) = double(acc(v, k)) / kFix;
            if (!geom) return;
            double z[6];
            for (int k = 0; k < 6; ++k) z[k] = double(acc(v, 3 + k)) / kFix;
            if (implicit)
                for (int k = 0; k < 6; ++k) Z(v, k) = z[k];
            // lambda_max(Z_v) <= its largest row sum (Gershgorin; Z_v is positive semidefinite)
            const double r0 = z[0] + std::abs(z[3]) + std::abs(z[4]), r1 = std::abs(z[3]) + z[1] + std::abs(z[5]),
                         r2 = std::abs(z[4]) + std::abs(z[5]) + z[2];
            const double g = std::fmax(r0, std::fmax(r1, r2)) / mass(v);
            if (g > r) r = g;
        },
        Kokkos::Max<double>(rate));
    if (mesh_->nv > 0 && rate > drag_rate_max_) drag_rate_max_ = rate;
    // Node coverage beta_x = lambda_max(sum over the node's links of 6 w_q c_q c_q^T): the fraction
    // of a node's velocity the bounce-back replaces by the wall's in one step (links sorted by node).
    const auto node = links_.node;
    double beta = 0.0;
    if (geom) Kokkos::parallel_reduce(
        "fluid_membrane::node_coverage", Kokkos::RangePolicy<ExecSpace>(0, nl),
        KOKKOS_LAMBDA(const long l, double& bmax) {
            if (l > 0 && node(l - 1) == node(l)) return; // the first link of each node sums its run
            double a[6] = {0, 0, 0, 0, 0, 0};
            for (long e = l; e < nl && node(e) == node(l); ++e) {
                const int d = q(e);
                const double c[3] = {double(d3q19::cx[d]), double(d3q19::cy[d]), double(d3q19::cz[d])};
                const double s6 = 6.0 * d3q19::w[d];
                a[0] += s6 * c[0] * c[0]; a[1] += s6 * c[1] * c[1]; a[2] += s6 * c[2] * c[2];
                a[3] += s6 * c[0] * c[1]; a[4] += s6 * c[0] * c[2]; a[5] += s6 * c[1] * c[2];
            }
            const double r0 = a[0] + std::abs(a[3]) + std::abs(a[4]), r1 = std::abs(a[3]) + a[1] + std::abs(a[5]),
                         r2 = std::abs(a[4]) + std::abs(a[5]) + a[2];
            const double b = std::fmax(r0, std::fmax(r1, r2));
            if (b > bmax) bmax = b;
        },
        Kokkos::Max<double>(beta));
    if (nl > 0 && beta > coverage_max_) coverage_max_ = beta;
    if (dec_.size() > 1) coverage_max_ = dec_.max(coverage_max_);
    check_drag(step_);
}

void FluidMembrane::check_drag(long step)
{
    // Stability of the exchange (docs/fluid-membrane.md, "Stability"): per step the bounce-back
    // moves a node's velocity toward the membrane's by beta (node coverage, <= 2) and the link force
    // moves the vertex toward the fluid by g = zeta/M (vertex drag rate, dt = 1). Explicit (Jacobi)
    // exchange: the relative velocity is multiplied by 1 - beta - g, stable while beta + g < 2.
    // Implicit drag with the Gauss-Seidel correction (the fluid's wall term at the new vertex
    // velocity): by (1 - beta)/(1 + g), stable for beta < 2 + g, i.e. always. Both are bounds.
    margin_ = implicit_ ? 2.0 + drag_rate_max_ - coverage_max_ : 2.0 - coverage_max_ - drag_rate_max_;
    if (margin_ > 0.0) return;
    throw Error(log::fmt("module '", name(), "' (step ", step, "): the explicit link exchange is unstable: node "
                         "coverage beta = ", coverage_max_, " plus the vertex drag rate g = zeta_v dt/M_v = ",
                         drag_rate_max_, " must stay below 2. Use vertex_drag: implicit (stable for any vertex mass), "
                         "or raise the membrane's cell_density (M = cell_density V0/Nv; g falls as 1/M)"));
}

std::vector<double> FluidMembrane::inside_mass() const
{
    if (ff_->step < 0)
        throw Error("module '" + name() + "': the fluid's density is not current (LatticeFields::step < 0)");
    std::vector<double> out(mesh_->ncells, 0.0);
    // Per cell, in node order: a fixed order on each rank, then gathered by rank.
    auto flag = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), inside_);
    auto rho = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ff_->rho);
    std::vector<double> mine;
    for (long i = 0; i < long(flag.extent(0)); ++i)
        if (flag(i) >= 0) out[flag(i)] += rho(i);
    for (long c = 0; c < mesh_->ncells; ++c) mine.insert(mine.end(), {double(c) * dec_.size() + dec_.rank(), out[c]});
    const auto all = dec_.gather_by_id(mine, 2, true);
    std::fill(out.begin(), out.end(), 0.0);
    for (std::size_t k = 0; k + 1 < all.size(); k += 2) out[long(all[k]) / dec_.size()] += all[k + 1];
    return out;
}

std::vector<long> FluidMembrane::inside_nodes() const
{
    std::vector<long> out(mesh_->ncells, 0);
    auto flag = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), inside_);
    for (long i = 0; i < long(flag.extent(0)); ++i)
        if (flag(i) >= 0) ++out[flag(i)];
    for (auto& n : out) n = dec_.sum(n);
    return out;
}

void FluidMembrane::diagnostics(std::vector<std::pair<std::string, double>>& values, std::vector<std::string>& units)
{
    values.push_back({name() + ".links", double(dec_.sum(links_.n))});
    units.push_back("1");
    values.push_back({name() + ".drag_rate_max", drag_rate_max_});
    units.push_back("1/dt");
    values.push_back({name() + ".coverage_max", coverage_max_});
    units.push_back("1");
    values.push_back({name() + ".stability_margin", margin_});
    units.push_back("1");
    values.push_back({name() + ".swept_nodes", double(dec_.sum(swept_total_))});
    units.push_back("1");
    if (method_ == Method::Ald) {
        values.push_back({name() + ".wall_links_skipped", double(wall_skipped_total_)});
        units.push_back("1");
        values.push_back({name() + ".link_mass_source", wall_mass_total_});
        units.push_back("rho dx^3");
        values.push_back({name() + ".link_searches", double(searches_)}); // fewer than steps with update_interval
        units.push_back("1");
    }
}

void FluidMembrane::report(Report& r) const
{
    r.text(name(), "method", method_ == Method::Ald ? "ald (link bounce-back, eqn:fsi1/fsi2)" : "ibm (immersed boundary)");
    if (method_ == Method::Ald) {
        r.text(name(), "links", interpolated_ ? "interpolated (linear, with the crossing fraction)" : "halfway");
        r.text(name(), "momentum_exchange", galilean_ ? "galilean (Wen et al. 2014)" : "standard (eqn:fsi2)");
    }
    r.add(name(), "viscosity_ratio", ratio_, "", "cytoplasm / plasma");
    if (method_ == Method::Ibm && mesh_)
        r.add(name(), "ibm_stability_number", ibm_stability_number(), "",
              "dt^2 m omega_max^2 sum(phi^2)/(rho dx^3): refused above ibm_stability_max (explicit step)");
    r.text(name(), "swept_nodes", "keep (the populations stay; the node changes side)");
    if (method_ == Method::Ald)
        r.add(name(), "wall_links_skipped", double(wall_skipped_total_), "",
              "crossed fluid-wall links, left to the wall's bounce-back (a membrane within a spacing of the wall)");
}

namespace {
/// The owned nodes' inside flags as int64: the compact node index (LatticeLayout::index, x fastest)
/// is already the [nz][ny][nx_owned] order of the checkpoint's slab.
std::vector<std::int64_t> pack_flags(const Kokkos::View<int*>& flags)
{
    auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), flags);
    return std::vector<std::int64_t>(f.data(), f.data() + f.extent(0));
}
} // namespace

void FluidMembrane::write_checkpoint(CheckpointWriter& w)
{
    // The links are rebuilt from the vertices; what the next step needs of the last one is the
    // inside flags (the swept nodes are those that change side), global [nz][ny][nx] so that any
    // rank count reads them. Then the running diagnostics (maxima, totals).
    const LatticeLayout& lay = ff_->layout;
    const long nxg = dec_.nx_global();
    Kokkos::fence();
    const auto flags = pack_flags(inside_);
    w.slab(name(), "inside", flags.data(), {lay.n[2], lay.n[1], nxg}, {0, 0, lay.x_offset}, {lay.n[2], lay.n[1], lay.n[0]});
    w.attribute(name(), "links_current", method_ == Method::Ald && built_version_ == mesh_->position_version ? 1.0 : 0.0);
    w.attribute(name(), "drag_rate_max", drag_rate_max_);
    w.attribute(name(), "coverage_max", coverage_max_);
    w.attribute(name(), "stability_margin", margin_);
    w.attribute(name(), "swept_nodes", double(dec_.sum(swept_total_))); // over ranks: any rank count reads it
    w.attribute(name(), "wall_links_skipped", double(wall_skipped_total_));
    w.attribute(name(), "link_mass_source", wall_mass_total_);
    w.attribute(name(), "link_searches", double(searches_));
}

void FluidMembrane::read_checkpoint(const CheckpointReader& r)
{
    // Checkpoints before 2026-12-18 have none of these: the flags then come from the restored
    // vertices at the first step (continuing bitwise; only the first step's swept count differs),
    // and the diagnostics start again.
    if (r.has(name(), "inside")) {
        const LatticeLayout& lay = ff_->layout;
        std::vector<std::int64_t> flags(std::size_t(lay.n[0]) * lay.n[1] * lay.n[2]);
        r.slab(name(), "inside", flags.data(), {lay.n[2], lay.n[1], dec_.nx_global()}, {0, 0, lay.x_offset},
               {lay.n[2], lay.n[1], lay.n[0]});
        auto f = Kokkos::create_mirror_view(inside_);
        for (std::size_t c = 0; c < flags.size(); ++c) f(long(c)) = int(flags[c]);
        Kokkos::deep_copy(inside_, f);
        Kokkos::deep_copy(inside_old_, inside_);
        // connect() set the cytoplasm's viscosity from the deck's initial cells: now from the flags
        // of the checkpoint (the field the uninterrupted run has at this step).
        if (ratio_ != 1.0) set_viscosity_ratio();
    }
    if (!r.has(name(), "link_searches")) {
        log::warn("module '" + name() + "': checkpoint '" + r.path() +
                  "' holds no running diagnostics of the coupler (written before 2026-12-18); its maxima and "
                  "totals in the series start again at the restart");
        return;
    }
    rebuild_after_restart_ = r.attribute_real(name(), "links_current") != 0.0;
    drag_rate_max_ = r.attribute_real(name(), "drag_rate_max");
    coverage_max_ = r.attribute_real(name(), "coverage_max");
    margin_ = r.attribute_real(name(), "stability_margin");
    swept_total_ = dec_.rank() == 0 ? long(r.attribute_real(name(), "swept_nodes")) : 0;
    wall_skipped_total_ = long(r.attribute_real(name(), "wall_links_skipped"));
    wall_mass_total_ = r.attribute_real(name(), "link_mass_source");
    searches_ = long(r.attribute_real(name(), "link_searches"));
}

std::uint64_t FluidMembrane::state_hash()
{
    // What the coupler carries between steps, the inside flags (in the checkpoint), acts through
    // the swept count and the viscosity field only: the fluid's and the membrane's hashes see it.
    // The links are rebuilt from the vertices.
    return 0;
}

} // namespace hemoscale::coupling

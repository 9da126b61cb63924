// hemoscale — modules/contact_morse/contact_morse.cpp
#include "contact_morse.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/work_split.hpp"
#include "core/registry.hpp"

#include <algorithm>
#include <cmath>

namespace hemoscale {

void register_contact_morse(Registry& r)
{
    r.add("contact_morse",
          {"contact",
           "Morse contact (eqn:Morse, repulsive branch) of particles and membranes with walls and membranes",
           &contact_morse::ContactMorse::schema,
           [](const std::string& name, const Parameters& p, const Domain& d, const Physics&) {
               return std::make_unique<contact_morse::ContactMorse>(name, p, d);
           }});
}

} // namespace hemoscale

namespace hemoscale::contact_morse {

namespace {
constexpr Dimension drag_dim{0, 1, -1, 0}; // N s/m
const char* pair_key[4] = {"particle_wall", "particle_cell", "cell_cell", "cell_wall"};

/// Every contact of one point p (SI): the wall pair when wall_on, and the nearest triangle of each
/// cell but skip_cell when cell_on (recorded as contact k of point i in L, for the reactions); with
/// self (a vertex, i its index, skip_cell its cell), also the nearest triangle of its own membrane's
/// opposite sheet, at the unsigned distance (the sheets may meet through the cell or through the
/// outside, and which side a crossed sheet is on is not known locally). Adds the force F (N), stiffness Ks (N/m) and energy E (J); rw, rc: wall and
/// nearest-other-cell distances.
template <class List>
KOKKOS_INLINE_FUNCTION int point_contacts(const double p[3], long i, bool wall_on, const Wall& wall, const Morse& mw,
                                          bool cell_on, const SurfaceQuery& q, const Morse& mc, int skip_cell,
                                          const List& L, double F[3], double Ks[6], double& E, double& rw, double& rc,
                                          bool self = false)
{
    constexpr int C = ContactMorse::max_cells_per_point;
    if (wall_on) {
        double r, nn[3];
        if (wall_distance(wall, p, r, nn)) {
            rw = r;
            if (r <= mw.r0) {
                const MorseValue v = morse(mw, r);
                E += v.U;
                for (int d = 0; d < 3; ++d) F[d] += v.Fn * nn[d];
                add_outer(Ks, v.k > 0.0 ? v.k : 0.0, nn);
            }
        }
    }
    int cnt = 0;
    if (cell_on) {
        q.for_each_cell(p, skip_cell, [&](const Hit& h) {
            if (h.r < rc) rc = h.r;
            if (!(h.r <= mc.r0)) return;
            const MorseValue v = morse(mc, h.r);
            E += v.U;
            const double kn = v.k > 0.0 ? v.k : 0.0;
            for (int d = 0; d < 3; ++d) F[d] += v.Fn * h.m[d];
            add_outer(Ks, kn, h.m);
            if (cnt < C) {
                L.tri(i, cnt) = h.tri;
                L.k(i, cnt) = kn;
                for (int d = 0; d < 3; ++d) {
                    L.w(i, cnt, d) = h.c.w[d];
                    L.F(i, cnt, d) = v.Fn * h.m[d];
                    L.m(i, cnt, d) = h.m[d];
                }
            }
            ++cnt;
        });
        Hit h;
        if (self && q.nearest_self(p, int(i), skip_cell, h) && h.dist <= mc.r0) {
            // Unsigned: the sheets may approach through the cytoplasm (squeezed) or through the
            // outside (a cup closing, a fold); either way the vertex is pushed away from the sheet.
            const double sg = h.r < 0.0 ? -1.0 : 1.0;
            const double m[3] = {sg * h.m[0], sg * h.m[1], sg * h.m[2]};
            const MorseValue v = morse(mc, h.dist);
            E += v.U;
            const double kn = v.k > 0.0 ? v.k : 0.0;
            for (int d = 0; d < 3; ++d) F[d] += v.Fn * m[d];
            add_outer(Ks, kn, m);
            if (cnt < C) {
                L.tri(i, cnt) = h.tri;
                L.k(i, cnt) = kn;
                for (int d = 0; d < 3; ++d) {
                    L.w(i, cnt, d) = h.c.w[d];
                    L.F(i, cnt, d) = v.Fn * m[d];
                    L.m(i, cnt, d) = m[d];
                }
            }
            ++cnt;
        }
        L.count(i) = cnt;
    }
    return cnt;
}
} // namespace

ParameterSchema ContactMorse::schema()
{
    ParameterSchema s("contact_morse",
                      "Morse contact of the paper's eqn:Morse on its repulsive branch, U = D_e[e^{-2 beta (r - r0)} - "
                      "2 e^{-beta (r - r0)}] + D_e for r <= r0 (zero and continuous at r0), between particles and the "
                      "walls, particles and RBC membranes, membranes and membranes, membranes and the walls. The particle "
                      "and membrane modules add its forces in their own Forces phase, after it.");
    s.string("particles", "Name of the particle module (brownian_ld) whose particles take part; omit for none.");
    s.string("membrane", "Name of the membrane module (membrane_sl) whose cells take part; omit for none.");
    // The paper's set (Contact modeling section) for particles, with the wall and the cells alike.
    for (int k = 0; k < 2; ++k) {
        const std::string g = pair_key[k];
        const std::string what = k == 0 ? "particle-wall" : "particle-RBC";
        s.boolean(g + ".enabled", "Build the " + what + " pair (when the scene has both sides).").default_value("true");
        s.real(g + ".depth", "Well depth D_e in units of k_B T at physics.temperature (paper: 1e7).")
            .default_value("1e7")
            .min(0.0, false, "a repulsion needs a positive depth");
        s.quantity(g + ".beta", dim::inverse_length, "1/um", "Scaling factor beta (paper: 2 um^-1).")
            .default_value("2 1/um")
            .min(0.0, false, "must be positive");
        s.quantity(g + ".gap", dim::length, "nm", "r0 = d_p/2 + gap, r the distance from the particle centre to the "
                                                  "surface (paper: 10 nm).")
            .default_value("10 nm")
            .min(0.0, false, "must be positive");
    }
    // Membranes: the paper does not give f_CC's form. The same Morse form with a range of half the
    // paper's lattice spacing (0.25 um: closer cells share fluid nodes the fluid cannot resolve), beta r0 = 2,
    // and D_e = 100 kT: 32 pN at r0/2, about 100x the viscous load on one vertex at the paper's wall shear
    // (1.2 Pa x 0.22 um^2 = 0.26 pN), while 2 beta^2 D_e = 5.5e-5 N/m keeps the explicit vertex update far
    // inside its bound (docs/contact.md).
    for (int k = 2; k < 4; ++k) {
        const std::string g = pair_key[k];
        const std::string what = k == 2 ? "cell-cell (vertices of one cell against another's surface)"
                                        : "cell-wall (membrane vertices against the wall)";
        s.boolean(g + ".enabled", "Build the " + what + " pair (when the scene has it).").default_value("true");
        s.real(g + ".depth", "Well depth D_e in units of k_B T (default 100: see docs/contact.md).")
            .default_value("100")
            .min(0.0, false, "a repulsion needs a positive depth");
        s.quantity(g + ".beta", dim::inverse_length, "1/um", "Scaling factor beta (default 8 um^-1: beta r0 = 2).")
            .default_value("8 1/um")
            .min(0.0, false, "must be positive");
        s.quantity(g + ".r0", dim::length, "um", "Range r0, from the vertex to the surface (default 0.25 um = dx/2 "
                                                 "at the paper's 0.5 um lattice).")
            .default_value("0.25 um")
            .min(0.0, false, "must be positive");
    }
    s.boolean("cell_cell.self",
              "Also each vertex against the opposite sheet of its own membrane (the nearest triangle not incident to "
              "it and facing it), with the cell-cell Morse at the unsigned distance: squeezed between neighbours or "
              "folded, the two sheets of a cell otherwise pass through each other (the cytoplasm between them is "
              "below the lattice's resolution; docs/contact.md).")
        .default_value("true");
    s.choice("particle_cell.reaction", {"transmitted", "instantaneous"},
             "What the membrane receives from an overdamped particle's contact: transmitted, the force the "
             "particle's linearly implicit step passes on over the step, (I + h K/zeta)^-1 (C - h K u), which is "
             "what the fluid's reaction also takes and keeps the momentum of particle, fluid and membrane; or "
             "instantaneous, -C at the step's start (the Morse force's gradient; its thermal fluctuation and the "
             "entry overshoot, up to nN at the paper's depth, kick the vertices; docs/contact.md).")
        .default_value("transmitted");
    s.quantity("search.depth", dim::length, "nm",
               "How far inside a cell a point that crossed its membrane is still found (and pushed out by the Morse "
               "branch continued to r < 0): the search radius is the largest r0 plus this. A point moving farther than "
               "r0 - d_p/2 + depth in one step can pass a membrane unseen (docs/contact.md).")
        .default_value("100 nm")
        .min(0.0, true, "cannot be negative");
    s.quantity("search.bin_size", dim::length, "um",
               "Cell-list bin edge; 0: half the largest triangle extent plus twice the search radius (each triangle "
               "in at most 27 bins; a query then reads about 0.42 of the triangles it reads with bins twice as large).")
        .default_value("0 um")
        .min(0.0, true, "cannot be negative");
    return s;
}

ContactMorse::ContactMorse(const std::string& name, const Parameters& p, const Domain& domain)
    : Module(name), params_(p), domain_(domain)
{
    if (p.has("particles")) particles_ = p.string("particles");
    if (p.has("membrane")) membrane_ = p.string("membrane");
    if (particles_.empty() && membrane_.empty())
        p.fail("particles", "a contact module needs particles, a membrane or both (set particles: <name> and/or "
                            "membrane: <name>)");
    const bool walls = has_walls();
    on_pw_ = !particles_.empty() && walls && p.boolean("particle_wall.enabled");
    on_pc_ = !particles_.empty() && !membrane_.empty() && p.boolean("particle_cell.enabled");
    on_cc_ = !membrane_.empty() && p.boolean("cell_cell.enabled");
    on_cw_ = !membrane_.empty() && walls && p.boolean("cell_wall.enabled");
    Morse* m[4] = {&pw_, &pc_, &cc_, &cw_};
    for (int k = 0; k < 4; ++k) {
        depth_[k] = p.real(std::string(pair_key[k]) + ".depth");
        m[k]->beta = p.real(std::string(pair_key[k]) + ".beta");
    }
    gap_pw_ = p.real("particle_wall.gap");
    gap_pc_ = p.real("particle_cell.gap");
    transmitted_ = p.string("particle_cell.reaction") == "transmitted";
    cc_.r0 = p.real("cell_cell.r0");
    self_ = p.boolean("cell_cell.self");
    cw_.r0 = p.real("cell_wall.r0");
    bin_size_ = p.real("search.bin_size");
    depth_in_ = p.real("search.depth");
    wall_ = domain.wall();
    if (on_cw_ && cw_.r0 >= 0.5 * domain.width())
        p.fail("cell_wall.r0", "the range reaches across the vessel (width " + log::fmt(domain.width()) + " m)");
}

std::vector<FieldDecl> ContactMorse::provides() const
{
    std::vector<FieldDecl> out;
    if (!particles_.empty())
        out.push_back({name() + ".particle_force", "Morse contact forces and stiffness on the particles (EntityForces*)"});
    if (!membrane_.empty())
        out.push_back({name() + ".vertex_force", "Morse contact forces and stiffness on membrane vertices (EntityForces*)"});
    return out;
}

std::vector<FieldDecl> ContactMorse::needs() const
{
    std::vector<FieldDecl> out;
    if (!particles_.empty()) out.push_back({particles_ + ".points", "particles in contact"});
    if (!membrane_.empty()) out.push_back({membrane_ + ".mesh", "membrane vertices and triangles in contact"});
    return out;
}

std::vector<std::string> ContactMorse::active_pairs() const
{
    std::vector<std::string> out;
    const bool several = !setup_done_ || (sm_ && int(sm_->vert_off.size()) > 2);
    if (on_pw_) out.push_back("particle-wall");
    if (on_pc_) out.push_back("particle-cell");
    if (on_cc_ && several) out.push_back("cell-cell");
    if (on_cc_ && self_) out.push_back("cell-self");
    if (on_cw_) out.push_back("cell-wall");
    return out;
}

void ContactMorse::ContactList::resize(long n)
{
    const int c = max_cells_per_point;
    count = Kokkos::View<int*>("contact::count", n);
    tri = Kokkos::View<int**>("contact::tri", n, c);
    w = Kokkos::View<double** [3]>("contact::w", n, c);
    F = Kokkos::View<double** [3]>("contact::F", n, c);
    m = Kokkos::View<double** [3]>("contact::m", n, c);
    k = Kokkos::View<double**>("contact::k", n, c);
    s = Kokkos::View<double**>("contact::s", n, c);
}

void ContactMorse::setup(Context& ctx)
{
    dec_ = SlabDecomposition(ctx.comm(), domain_.nodes()[0]);
    kT_ = ctx.physics().kT();
    dx_ = domain_.dx();
    dt_ = ctx.units().dt();
    origin_ = domain_.origin();
    fscale_ = ctx.units().scale(dim::force);
    kscale_ = ctx.units().scale(dim::tension);
    Morse* m[4] = {&pw_, &pc_, &cc_, &cw_};
    for (int k = 0; k < 4; ++k) m[k]->De = depth_[k] * kT_;
    // Published now (the targets look them up in their connect()), filled in connect().
    if (!particles_.empty()) {
        pforce_.target = particles_;
        ctx.fields().publish(name() + ".particle_force", &pforce_, name());
    }
    if (!membrane_.empty()) {
        vforce_.target = membrane_;
        ctx.fields().publish(name() + ".vertex_force", &vforce_, name());
    }
}

std::vector<Access> ContactMorse::access() const
{
    // The contact of this step is evaluated at the positions of its start, which the particles
    // and membranes move later in the step (Integrate): a lag, declared.
    std::vector<Access> a;
    if (!particles_.empty()) {
        a.push_back(Access::reads_lagged(Phase::Forces, particles_ + ".points:x"));
        // the transmitted reactions take u of the last interpolation, as the particles' own reaction does
        if (!membrane_.empty() && transmitted_) a.push_back(Access::reads_lagged(Phase::Forces, particles_ + ".points:u"));
        a.push_back(Access::writes(Phase::Forces, name() + ".particle_force"));
    }
    if (!membrane_.empty()) {
        a.push_back(Access::reads_lagged(Phase::Forces, membrane_ + ".mesh:x"));
        a.push_back(Access::writes(Phase::Forces, name() + ".vertex_force"));
    }
    return a;
}

void ContactMorse::connect(Context& ctx)
{
    if (!particles_.empty()) {
        pf_ = ctx.fields().get<PointSet*>(particles_ + ".points");
        radius_si_ = pf_->radius * dx_;
        zeta_si_ = pf_->zeta * ctx.units().scale(drag_dim);
        pw_.r0 = radius_si_ + gap_pw_;
        pc_.r0 = radius_si_ + gap_pc_;
        if (on_pw_ && pw_.r0 >= 0.5 * domain_.width())
            params_.fail("particle_wall.gap", "r0 = d_p/2 + gap reaches across the vessel");
        pforce_.f = Kokkos::View<double* [3]>("contact::particle_force", pf_->n);
        pforce_.K = Kokkos::View<double* [6]>("contact::particle_stiffness", pf_->n);
        pe_ = Kokkos::View<double*>("contact::particle_energy", pf_->n);
        if (on_pc_) pcl_.resize(pf_->n);
    }
    if (!membrane_.empty()) {
        sm_ = ctx.fields().get<SurfaceMesh*>(membrane_ + ".mesh");
        if (sm_->tri.extent(0) == 0 || sm_->tri_off.size() != sm_->vert_off.size())
            throw Error("module '" + name() + "': membrane '" + membrane_ + "' publishes no triangles");
        have_cells_ = true;
        const long nv = long(sm_->x.extent(0));
        xsi_ = Vec3View("contact::vertex_x_si", nv);
        update_cell_positions();
        vforce_.f = Kokkos::View<double* [3]>("contact::vertex_force", nv);
        vforce_.K = Kokkos::View<double* [6]>("contact::vertex_stiffness", nv);
        if (on_cc_ || (pf_ && on_pc_)) vforce_.Ku = Kokkos::View<double* [3]>("contact::vertex_partner_ku", nv);
        if (pf_ && on_pc_) pforce_.Ku = Kokkos::View<double* [3]>("contact::particle_partner_ku", pf_->n);
        ve_ = Kokkos::View<double*>("contact::vertex_energy", nv);
        const int ncells = int(sm_->vert_off.size()) - 1;
        if (ncells < 2 && !self_) on_cc_ = false; // one cell: nothing to touch but its own opposite sheet
        share_cells_ = even_share(ncells, dec_.rank(), dec_.size());
        if (on_cc_) vcl_.resize(nv);
    }
    setup_done_ = true;
    if (on_pc_ || on_cc_) {
        BinBox box;
        const auto n = domain_.nodes();
        const auto per = domain_.periodic();
        for (int a = 0; a < 3; ++a) {
            box.lo[a] = origin_[a];
            box.len[a] = n[a] * dx_;
            box.periodic[a] = per[a];
        }
        const double radius = std::max(on_pc_ ? pc_.r0 : 0.0, on_cc_ ? cc_.r0 : 0.0) + depth_in_;
        surface_ = std::make_unique<Surface>(sm_->tri, sm_->tri_off, int(xsi_.extent(0)), box, radius, bin_size_);
        surface_->update(xsi_);
    }
    // A particle seeded inside a cell would be pushed out only from within r0 of the surface.
    if (on_pc_) {
        const long in = dec_.sum(particles_inside()); // collective: every rank refuses alike
        if (in > 0)
            throw Error(log::fmt("module '", name(), "': ", in, " particles of '", particles_, "' start inside cells of '",
                                 membrane_, "'; place them outside (placement.file, or a region that avoids the cells)"));
    }
    if (on_cw_) {
        for (long v = 0; v < long(xsi_.extent(0)); ++v) {
            double p[3] = {xsi_(v, 0), xsi_(v, 1), xsi_(v, 2)}, r, nn[3];
            if (wall_distance(wall_, p, r, nn) && r < 0.0)
                throw Error(log::fmt("module '", name(), "': vertex ", v, " of '", membrane_, "' starts beyond the wall (",
                                     -r, " m); move the cells inside the vessel"));
        }
    }
    // The inertial integrator adds the contact force explicitly (it has no use for K): explicit
    // Euler in the stiffness is stable only for dt k/zeta < 2, i.e. explicit_ratio < 1 at r0 (k
    // grows inward, so this is the least it needs). Refused before the first step, with the bound.
    if (pf_ && zeta_si_ > 0 && dec_.sum(long(pf_->v.extent(0) > 0)) > 0)
        for (int k = 0; k < 2; ++k) {
            const Morse& mm = k == 0 ? pw_ : pc_;
            const double ratio = dt_ * morse_stiffness_r0(mm) / (2.0 * zeta_si_);
            if ((k == 0 ? on_pw_ : on_pc_) && !(ratio < 1.0))
                params_.fail(std::string(pair_key[k]) + ".depth",
                             log::fmt("the inertial particles of '", particles_, "' take the Morse force explicitly, "
                                      "stable only for dt k/(2 zeta) < 1; here dt k(r0)/(2 zeta) = ", ratio, " (k(r0) = 2 beta^2 D_e = ",
                                      morse_stiffness_r0(mm), " N/m, zeta = ", zeta_si_, " N s/m, dt = ", dt_,
                                      " s); use integrator: overdamped (linearly implicit in the stiffness), or lower the "
                                      "depth, beta or dt by a factor ", ratio));
        }
    std::string pairs;
    for (const auto& s : active_pairs()) pairs += (pairs.empty() ? "" : ", ") + s;
    std::string margin;
    if (pf_ && zeta_si_ > 0)
        for (int k = 0; k < 2; ++k) {
            const Morse& mm = k == 0 ? pw_ : pc_;
            if (k == 0 ? on_pw_ : on_pc_)
                margin += log::fmt("; ", pair_key[k], ": k(r0) = ", morse_stiffness_r0(mm), " N/m, explicit ratio dt k/(2 zeta) = ",
                                   dt_ * morse_stiffness_r0(mm) / (2.0 * zeta_si_), " (linearly implicit particle step)");
        }
    log::info("contact '" + name() + "': pairs " + (pairs.empty() ? std::string("none") : pairs) + margin);
    evaluate(-1);
}

void ContactMorse::run(Phase phase, const StepInfo& step)
{
    if (phase == Phase::Forces) evaluate(step.step);
}

namespace {
/// The reaction of one point-triangle contact on the triangle's vertices, with the closest
/// point's barycentric weights w (action + reaction = 0): force -w_j Fp, stiffness w_j^2 k m m^T.
/// SI. Host, called in a fixed (point id, contact) order: the same bits whatever the thread count.
template <class FV, class KV>
void react_on_triangle(const FV& f, const KV& K, const SurfaceQuery& q, int t, const double w[3], const double Fp[3],
                       double k, const double m[3])
{
    for (int j = 0; j < 3; ++j) {
        const int v = q.tri(t, j);
        for (int d = 0; d < 3; ++d) f(v, d) -= w[j] * Fp[d];
        double Kv[6] = {0, 0, 0, 0, 0, 0};
        add_outer(Kv, w[j] * w[j] * k, m);
        for (int e = 0; e < 6; ++e) K(v, e) += Kv[e];
    }
}
} // namespace

void ContactMorse::update_cell_positions()
{
    // The mesh is published in lattice units (node coordinates); the contact geometry is SI.
    const auto X = sm_->x, x = xsi_;
    const double o0 = origin_[0], o1 = origin_[1], o2 = origin_[2], dx = dx_;
    Kokkos::parallel_for("contact::vertex_si", Kokkos::RangePolicy<>(0, long(x.extent(0))), KOKKOS_LAMBDA(const long v) {
        x(v, 0) = o0 + X(v, 0) * dx;
        x(v, 1) = o1 + X(v, 1) * dx;
        x(v, 2) = o2 + X(v, 2) * dx;
    });
    Kokkos::fence();
}

void ContactMorse::merge_vertex_stats()
{
    stats_.cell_cell += vstats_.cell_cell;
    stats_.cell_self += vstats_.cell_self;
    stats_.cell_wall += vstats_.cell_wall;
    stats_.energy += vstats_.energy;
    stats_.min_cell_wall = std::min(stats_.min_cell_wall, vstats_.min_cell_wall);
    stats_.min_cell_cell = std::min(stats_.min_cell_cell, vstats_.min_cell_cell);
}

void ContactMorse::evaluate(long step)
{
    Kokkos::fence();
    // The membrane publishes new positions every update_interval steps only: while they stand, the
    // surface (bins, normals) stands, and so do the cells' own contacts unless particles react on them.
    const bool moved = !have_cells_ || sm_->position_version != seen_version_;
    if (have_cells_) seen_version_ = sm_->position_version;
    if (have_cells_ && moved) update_cell_positions();
    if (surface_ && moved) surface_->update(xsi_);
    const SurfaceQuery q = surface_ ? surface_->query() : SurfaceQuery();
    stats_ = ContactStats{};
    evaluations_ = 0;
    bool overflow = false;
    if (pf_) overflow = evaluate_particles(q, step) || overflow;
    if (have_cells_ && (moved || (pf_ && on_pc_))) overflow = evaluate_vertices(q, step, moved) || overflow;
    else if (have_cells_) merge_vertex_stats(); // forces and stiffnesses kept from the last evaluation
    if (pf_ && pf_->distributed) overflow = dec_.sum(long(overflow)) > 0; // every rank throws alike
    if (overflow)
        throw Error(log::fmt("module '", name(), "': a point touches more than ", max_cells_per_point,
                             " cells at once (cells overlap: the state is broken or the cells are packed tighter "
                             "than the contact range allows)"));
}

bool ContactMorse::evaluate_particles(const SurfaceQuery& q, long /*step*/)
{
    constexpr int C = max_cells_per_point;
    bool overflow = false;
    const long n = pf_->n;
    if (long(pforce_.f.extent(0)) != n) {
        Kokkos::resize(pforce_.f, n);
        Kokkos::resize(pforce_.K, n);
        if (pforce_.Ku.extent(0) > 0 || (have_cells_ && on_pc_)) Kokkos::resize(pforce_.Ku, n);
        Kokkos::resize(pe_, n);
        if (on_pc_) pcl_.resize(n);
    }
    // No particle pair in this scene (a box without cells): the forces stay the zeros of the
    // allocation and nothing is evaluated, so an absent pair costs nothing per step.
    if (!on_pw_ && !on_pc_) {
        particle_stats_pending_ = false;
        return false;
    }
    const auto x = pf_->x;
    const auto f = pforce_.f;
    const auto K = pforce_.K;
    const auto pe = pe_;
    const auto cl = pcl_;
    const bool pw = on_pw_, pc = on_pc_;
    const Morse mw = pw_, mc = pc_;
    const Wall wall = wall_;
    const double o0 = origin_[0], o1 = origin_[1], o2 = origin_[2], dx = dx_;
    const double fs = 1.0 / fscale_, ks = 1.0 / kscale_;
    if (long(prmin_.extent(0)) != n) prmin_ = Kokkos::View<double* [2]>("contact::rmin", n);
    const auto rmin = prmin_;
    // The particles' side of the relative-motion linearisation (core/entity_forces.hpp): a particle
    // steps implicitly in F(x') = F - K (x' - x - V_t h), V_t the touched triangle's velocity, so the
    // particle gets Ku = sum_j k_j m_j (m_j . V_tj), and each contact records the particle's
    // noise-free normal velocity s_j = m_j . v_p, v_p = (I + h K/zeta)^-1 (u + (C + h Ku)/zeta) (C the
    // contact force alone; inertial particles: their velocity), the partner velocity of its corners.
    const bool gal = pc && galilean_contact_ && pforce_.Ku.extent(0) > 0;
    const auto Ku = pforce_.Ku;
    const auto V = pc ? sm_->v : Vec3View();
    const auto u = pf_->u, vel = pf_->v;
    const bool has_u = long(u.extent(0)) >= n, inertial = long(vel.extent(0)) >= n && n > 0;
    const double hz = pf_->zeta > 0.0 ? pf_->step_h / pf_->zeta : 0.0, zinv = pf_->zeta > 0.0 ? 1.0 / pf_->zeta : 0.0;
    const double hs = pf_->step_h;
    Kokkos::parallel_for("contact::particles", Kokkos::RangePolicy<>(0, n), KOKKOS_LAMBDA(const long i) {
        const double p[3] = {o0 + x(i, 0) * dx, o1 + x(i, 1) * dx, o2 + x(i, 2) * dx};
        double F[3] = {0, 0, 0}, Ks[6] = {0, 0, 0, 0, 0, 0}, E = 0.0, rw = 1e300, rc = 1e300;
        point_contacts(p, i, pw, wall, mw, pc, q, mc, -1, cl, F, Ks, E, rw, rc);
        for (int d = 0; d < 3; ++d) f(i, d) = F[d] * fs;
        for (int c = 0; c < 6; ++c) K(i, c) = Ks[c] * ks;
        if (gal) {
            const int cnt = cl.count(i) < C ? cl.count(i) : C;
            double ku[3] = {0, 0, 0};
            for (int j = 0; j < cnt; ++j) {
                const int t = cl.tri(i, j);
                double mv = 0.0;
                for (int a = 0; a < 3; ++a)
                    for (int d = 0; d < 3; ++d) mv += cl.w(i, j, a) * cl.m(i, j, d) * V(q.tri(t, a), d);
                for (int d = 0; d < 3; ++d) ku[d] += cl.k(i, j) * ks * cl.m(i, j, d) * mv;
            }
            for (int d = 0; d < 3; ++d) Ku(i, d) = ku[d];
            double vp[3] = {0, 0, 0};
            if (inertial)
                for (int d = 0; d < 3; ++d) vp[d] = vel(i, d);
            else {
                double b[3];
                for (int d = 0; d < 3; ++d) b[d] = (has_u ? u(i, d) : 0.0) + (f(i, d) + hs * ku[d]) * zinv;
                double Kl[6];
                for (int c = 0; c < 6; ++c) Kl[c] = K(i, c);
                solve_i_plus_k(Kl, hz, b, vp);
            }
            for (int j = 0; j < cnt; ++j)
                cl.s(i, j) = cl.m(i, j, 0) * vp[0] + cl.m(i, j, 1) * vp[1] + cl.m(i, j, 2) * vp[2];
        } else if (pc) {
            for (int d = 0; d < 3 && Ku.extent(0) > 0; ++d) Ku(i, d) = 0.0;
            for (int j = 0; j < C; ++j) cl.s(i, j) = 0.0;
        }
        pe(i) = E;
        rmin(i, 0) = rw;
        rmin(i, 1) = rc;
    });
    Kokkos::fence();
    if (pc)
        for (long i = 0; i < n; ++i)
            if (cl.count(i) > C) overflow = true;
    if (pc && transmitted_) transmit_particle_reactions(q);
    // Stats over particles: recorded now (migration reorders the particles before the output),
    // reduced in id order over all ranks when asked for (stats(), diagnostics).
    prec_.resize(5 * n);
    for (long i = 0; i < n; ++i) {
        const double r[5] = {double(pf_->id(i)), pe(i), rmin(i, 0), rmin(i, 1), pc ? double(cl.count(i)) : 0.0};
        std::copy(r, r + 5, prec_.begin() + 5 * i);
    }
    particle_stats_pending_ = true;
    evaluations_ += n;
    return overflow;
}

void ContactMorse::transmit_particle_reactions(const SurfaceQuery& q)
{
    // An overdamped particle steps linearly implicitly (brownian_ld), dx = (I + h K/zeta)^-1 [(u + C/zeta) h
    // + noise]: over the step it feels zeta (v_p - u) = (I + h K/zeta)^-1 (C - h K u) (noise-free part), the
    // force its reaction on the fluid also takes. Contact j passes on T (C_j - h k_j m_j (m_j . u)), T = (I +
    // h K/zeta)^-1; these sum to it (C = sum C_j, K = sum k_j m_j m_j^T), and the membrane gets -w of each, so
    // particle, fluid and membrane keep their momentum. At the paper's depth h k/zeta ~ 300: the instantaneous
    // C_j, a sample of a force that relaxes in zeta/k << h, is up to 1e3 times larger and kicks the vertices
    // (docs/contact.md, "Particle reactions on membranes"). The vertices' stiffness: k_j/(1 + h m^T K m/zeta).
    // In the relative motion (core/entity_forces.hpp): u - V_tj, V_tj the triangle's velocity at the contact.
    if (pf_->v.extent(0) > 0 || !(pf_->zeta > 0.0)) return; // inertial: the explicit force, -C_j, is exact
    constexpr int C = max_cells_per_point;
    const auto cl = pcl_;
    const auto K = pforce_.K; // lattice units, summed over the particle's contacts (the wall's too)
    const auto u = pf_->u;
    const bool has_u = long(u.extent(0)) >= pf_->n;
    const double c = pf_->step_h / pf_->zeta, h = pf_->step_h, dx = dx_;
    const bool gal = galilean_contact_;
    const auto V = sm_->v; // dx/dt
    Kokkos::parallel_for("contact::transmit", Kokkos::RangePolicy<>(0, pf_->n), KOKKOS_LAMBDA(const long i) {
        const int cnt = cl.count(i) < C ? cl.count(i) : C;
        if (cnt == 0) return;
        const double Ki[6] = {K(i, 0), K(i, 1), K(i, 2), K(i, 3), K(i, 4), K(i, 5)};
        const double ui[3] = {has_u ? u(i, 0) : 0.0, has_u ? u(i, 1) : 0.0, has_u ? u(i, 2) : 0.0};
        for (int j = 0; j < cnt; ++j) {
            const double m[3] = {cl.m(i, j, 0), cl.m(i, j, 1), cl.m(i, j, 2)};
            const double kj = cl.k(i, j);                                  // N/m
            double mu = m[0] * ui[0] + m[1] * ui[1] + m[2] * ui[2];
            if (gal)
                for (int a = 0; a < 3; ++a)
                    for (int d = 0; d < 3; ++d) mu -= cl.w(i, j, a) * m[d] * V(q.tri(cl.tri(i, j), a), d);
            mu *= dx; // (u - V_t)_n dt (m), velocities in dx/dt
            double b[3], y[3];
            for (int d = 0; d < 3; ++d) b[d] = cl.F(i, j, d) - h * kj * m[d] * mu; // N
            solve_i_plus_k(Ki, c, b, y);
            for (int d = 0; d < 3; ++d) cl.F(i, j, d) = y[d];
            const double mKm = Ki[0] * m[0] * m[0] + Ki[1] * m[1] * m[1] + Ki[2] * m[2] * m[2] +
                               2.0 * (Ki[3] * m[0] * m[1] + Ki[4] * m[0] * m[2] + Ki[5] * m[1] * m[2]);
            cl.k(i, j) = kj / (1.0 + c * mKm);
        }
    });
    Kokkos::fence();
}

void ContactMorse::react_list(const SurfaceQuery& q, const ContactList& L, long i)
{
    const auto f = vforce_.f;
    const auto K = vforce_.K;
    for (int c = 0; c < std::min(L.count(i), max_cells_per_point); ++c) {
        const double w[3] = {L.w(i, c, 0), L.w(i, c, 1), L.w(i, c, 2)};
        const double F[3] = {L.F(i, c, 0), L.F(i, c, 1), L.F(i, c, 2)};
        const double m[3] = {L.m(i, c, 0), L.m(i, c, 1), L.m(i, c, 2)};
        react_on_triangle(f, K, q, L.tri(i, c), w, F, L.k(i, c), m);
    }
}

void ContactMorse::particle_partner_ku(const SurfaceQuery& q, int t, const double w[3], double k, const double m[3],
                                       double s)
{
    // As partner_velocities for a vertex: corner j's other side moves at (v_p - sum_{l != j} w_l V_l)/w_j
    // along m, so Ku_j += w_j k m (s - sum_{l != j} w_l m . V_l).
    const auto Ku = vforce_.Ku;
    const auto V = sm_->v;
    int tv[3];
    double mV[3];
    for (int j = 0; j < 3; ++j) {
        tv[j] = q.tri(t, j);
        mV[j] = m[0] * V(tv[j], 0) + m[1] * V(tv[j], 1) + m[2] * V(tv[j], 2);
    }
    for (int j = 0; j < 3; ++j) {
        double r = s;
        for (int l = 0; l < 3; ++l)
            if (l != j) r -= w[l] * mV[l];
        for (int d = 0; d < 3; ++d) Ku(tv[j], d) += w[j] * k * m[d] * r;
    }
}

void ContactMorse::partner_velocities(const SurfaceQuery& q, const ContactList& L, long i)
{
    // The contact force of vertex i against triangle t depends on r = x_i - sum_j w_j x_j. Each side
    // is implicit in its own velocity (the stiffness K = k m m^T on i, w_j^2 K on corner j) and
    // explicit in the others': i's other side moves at u_t = sum_j w_j V_j, corner j's at
    // (V_i - sum_{l != j} w_l V_l)/w_j, so Ku_i += K u_t and Ku_j += w_j K (V_i - sum_{l != j} w_l V_l).
    // A pair translating at V then gets K V - K V = 0 on every vertex (Galilean).
    const auto Ku = vforce_.Ku;
    const auto V = sm_->v; // lattice units (dx/dt), the velocities the membrane last published
    for (int c = 0; c < std::min(L.count(i), max_cells_per_point); ++c) {
        const int t = L.tri(i, c);
        const double w[3] = {L.w(i, c, 0), L.w(i, c, 1), L.w(i, c, 2)};
        const double m[3] = {L.m(i, c, 0), L.m(i, c, 1), L.m(i, c, 2)};
        const double k = L.k(i, c);
        int tv[3];
        for (int j = 0; j < 3; ++j) tv[j] = q.tri(t, j);
        double ut[3] = {0, 0, 0};
        for (int j = 0; j < 3; ++j)
            for (int d = 0; d < 3; ++d) ut[d] += w[j] * V(tv[j], d);
        double mu = m[0] * ut[0] + m[1] * ut[1] + m[2] * ut[2];
        for (int d = 0; d < 3; ++d) Ku(i, d) += k * m[d] * mu;
        for (int j = 0; j < 3; ++j) {
            double r[3] = {V(i, 0), V(i, 1), V(i, 2)};
            for (int l = 0; l < 3; ++l)
                if (l != j)
                    for (int d = 0; d < 3; ++d) r[d] -= w[l] * V(tv[l], d);
            mu = m[0] * r[0] + m[1] * r[1] + m[2] * r[2];
            for (int d = 0; d < 3; ++d) Ku(tv[j], d) += w[j] * k * m[d] * mu;
        }
    }
}

void ContactMorse::particle_cell_reactions(const SurfaceQuery& q, bool ku)
{
    if (!pf_->distributed) {
        for (long i = 0; i < pf_->n; ++i) {
            react_list(q, pcl_, i);
            if (ku)
                for (int c = 0; c < std::min(pcl_.count(i), max_cells_per_point); ++c) {
                    const double w[3] = {pcl_.w(i, c, 0), pcl_.w(i, c, 1), pcl_.w(i, c, 2)};
                    const double m[3] = {pcl_.m(i, c, 0), pcl_.m(i, c, 1), pcl_.m(i, c, 2)};
                    particle_partner_ku(q, pcl_.tri(i, c), w, pcl_.k(i, c), m, pcl_.s(i, c));
                }
        }
        return;
    }
    // Particles live on the rank of their slab, the cells on every rank: every rank gathers all
    // particle-triangle contacts and applies them in (particle id, contact) order, the same order
    // and bits as one rank (no cross-rank sums of forces).
    constexpr int C = max_cells_per_point;
    constexpr int R = 14; // id, contact, triangle, w[3], F[3], k, m[3], s
    std::vector<double> mine;
    for (long i = 0; i < pf_->n; ++i)
        for (int c = 0; c < std::min(pcl_.count(i), C); ++c) {
            mine.insert(mine.end(), {double(pf_->id(i)), double(c), double(pcl_.tri(i, c))});
            for (int j = 0; j < 3; ++j) mine.push_back(pcl_.w(i, c, j));
            for (int d = 0; d < 3; ++d) mine.push_back(pcl_.F(i, c, d));
            mine.push_back(pcl_.k(i, c));
            for (int d = 0; d < 3; ++d) mine.push_back(pcl_.m(i, c, d));
            mine.push_back(pcl_.s(i, c));
        }
    const std::vector<double> all = dec_.gather_by_id(mine, R, true, 2); // by (id, contact)
    for (std::size_t r = 0; r < all.size() / R; ++r) {
        const double* e = &all[R * r];
        react_on_triangle(vforce_.f, vforce_.K, q, int(e[2]), e + 3, e + 6, e[9], e + 10);
        if (ku) particle_partner_ku(q, int(e[2]), e + 3, e[9], e + 10, e[13]);
    }
}

bool ContactMorse::evaluate_vertices(const SurfaceQuery& q, long /*step*/, bool moved)
{
    constexpr int C = max_cells_per_point;
    bool overflow = false;
    const long nv = long(xsi_.extent(0));
    const auto x = xsi_;
    const auto f = vforce_.f;
    const auto K = vforce_.K;
    const auto ve = ve_;
    const auto cl = vcl_;
    const bool cw = on_cw_, cc = on_cc_, self = on_cc_ && self_;
    const Morse mw = cw_, mc = cc_;
    const Wall wall = wall_;
    if (vcell_.extent(0) == 0) { // owning cell of each vertex (fixed connectivity)
        vcell_ = Kokkos::View<int*>("contact::vcell", nv);
        vrmin_ = Kokkos::View<double* [2]>("contact::vrmin", nv);
        for (std::size_t c = 0; c + 1 < sm_->vert_off.size(); ++c)
            for (int v = sm_->vert_off[c]; v < sm_->vert_off[c + 1]; ++v) vcell_(v) = int(c);
    }
    const auto rmin = vrmin_;
    const auto vcell = vcell_;
    if (long(vf_own_.extent(0)) != nv) {
        vf_own_ = Kokkos::View<double* [3]>("contact::vertex_own_force", nv);
        vk_own_ = Kokkos::View<double* [6]>("contact::vertex_own_stiffness", nv);
    }
    const auto fo = vf_own_;
    const auto ko = vk_own_;
    if (moved) {
        // Each vertex's own contacts (cell-cell list, cell-wall) from its position; kept while the
        // membrane's published positions stand (update_interval), with the list, energies and
        // distances, so that a step without motion repeats only the particles' reactions.
        // The cells are on every rank: each rank queries the vertices of its share of the cells
        // (the membrane's split, core/work_split.hpp) and the results are gathered in vertex order.
        const int c0 = int(share_cells_.first), c1 = int(share_cells_.second);
        const long v0 = sm_->vert_off[c0], v1 = sm_->vert_off[c1];
        Kokkos::parallel_for("contact::vertices", Kokkos::RangePolicy<>(v0, v1), KOKKOS_LAMBDA(const long v) {
            const double p[3] = {x(v, 0), x(v, 1), x(v, 2)};
            double F[3] = {0, 0, 0}, Ks[6] = {0, 0, 0, 0, 0, 0}, E = 0.0, rw = 1e300, rc = 1e300;
            point_contacts(p, v, cw, wall, mw, cc, q, mc, vcell(v), cl, F, Ks, E, rw, rc, self);
            for (int d = 0; d < 3; ++d) fo(v, d) = F[d];
            for (int c = 0; c < 6; ++c) ko(v, c) = Ks[c];
            ve(v) = E;
            rmin(v, 0) = rw;
            rmin(v, 1) = rc;
        });
        Kokkos::fence();
        gather_vertex_contacts(v0, v1);
    }
    Kokkos::parallel_for("contact::vertex_start", Kokkos::RangePolicy<>(0, nv), KOKKOS_LAMBDA(const long v) {
        for (int d = 0; d < 3; ++d) f(v, d) = fo(v, d);
        for (int c = 0; c < 6; ++c) K(v, c) = ko(v, c);
    });
    Kokkos::fence();
    // Reactions on the triangles' vertices (SI), added sequentially in (particle id, contact) then
    // (vertex, contact) order: the same bits whatever the thread count, no atomics.
    // Ku (core/entity_forces.hpp): the contacts' other sides' motion, particles' then cells'.
    const bool ku = vforce_.Ku.extent(0) > 0 && galilean_contact_;
    if (vforce_.Ku.extent(0) > 0) Kokkos::deep_copy(vforce_.Ku, 0.0);
    if (pf_ && on_pc_) particle_cell_reactions(q, ku);
    vstats_ = ContactStats{};
    for (long v = 0; v < nv; ++v) {
        if (cc) {
            react_list(q, cl, v);
            if (ku) partner_velocities(q, cl, v);
            if (cl.count(v) > C) overflow = true;
            vstats_.cell_cell += cl.count(v);
            for (int c = 0; c < std::min(cl.count(v), C); ++c)
                if (q.tri_cell(cl.tri(v, c)) == vcell(v)) ++vstats_.cell_self;
        }
        vstats_.energy += ve(v); // in vertex order; zero for a vertex without contacts
    }
    vstats_.min_cell_wall = share_stats_.min_cell_wall; // a min and a count: exact over ranks
    vstats_.min_cell_cell = share_stats_.min_cell_cell;
    vstats_.cell_wall = share_stats_.cell_wall;
    merge_vertex_stats();
    // Published in lattice units like every seam (core/entity_forces.hpp); the membrane converts back.
    const double fs = 1.0 / fscale_, ks = 1.0 / kscale_;
    const auto Ku = vforce_.Ku;
    Kokkos::parallel_for("contact::vertex_units", Kokkos::RangePolicy<>(0, nv), KOKKOS_LAMBDA(const long v) {
        for (int d = 0; d < 3; ++d) f(v, d) = f(v, d) * fs;
        for (int c = 0; c < 6; ++c) K(v, c) = K(v, c) * ks;
        if (ku)
            for (int d = 0; d < 3; ++d) Ku(v, d) = Ku(v, d) * ks; // K_SI u_lattice -> m_u dx/dt^3
    });
    Kokkos::fence();
    if (moved) evaluations_ += long(sm_->vert_off[share_cells_.second] - sm_->vert_off[share_cells_.first]); // this rank's share
    return overflow;
}

void ContactMorse::gather_vertex_contacts(long v0, long v1)
{
    constexpr int C = max_cells_per_point;
    const auto fo = vf_own_;
    const auto ko = vk_own_;
    const auto ve = ve_;
    const auto rmin = vrmin_;
    const auto cl = vcl_;
    const bool cc = on_cc_;
    // The distance minima and the wall count of the share: a min and an integer sum are exact in
    // any order, so they are reduced over ranks without records.
    ContactStats s;
    for (long v = v0; v < v1; ++v) {
        s.min_cell_wall = std::min(s.min_cell_wall, rmin(v, 0));
        s.min_cell_cell = std::min(s.min_cell_cell, rmin(v, 1));
        if (rmin(v, 0) <= cw_.r0) ++s.cell_wall;
    }
    if (dec_.size() > 1) {
        double m[2] = {s.min_cell_wall, s.min_cell_cell};
        MPI_Allreduce(MPI_IN_PLACE, m, 2, MPI_DOUBLE, MPI_MIN, dec_.comm());
        s.min_cell_wall = m[0];
        s.min_cell_cell = m[1];
        s.cell_wall = dec_.sum(s.cell_wall);
    }
    share_stats_ = s;
    if (dec_.size() == 1) return;
    // A record per vertex of the share that has any contact (a bit of force, stiffness or energy
    // set, or a cell-cell contact): vertex, force[3], stiffness[6], energy, count, then per contact
    // triangle, w[3], F[3], k, m[3]. The shares are consecutive vertex ranges in rank order, so the
    // concatenation in rank order is in vertex order; every vertex not in a record has all zeros.
    const auto set = [](double a) { return a != 0.0 || std::signbit(a); };
    std::vector<double> mine;
    for (long v = v0; v < v1; ++v) {
        const int n = cc ? cl.count(v) : 0;
        bool any = n > 0 || set(ve(v));
        for (int d = 0; d < 3 && !any; ++d) any = set(fo(v, d));
        for (int e = 0; e < 6 && !any; ++e) any = set(ko(v, e));
        if (!any) continue;
        mine.push_back(double(v));
        for (int d = 0; d < 3; ++d) mine.push_back(fo(v, d));
        for (int e = 0; e < 6; ++e) mine.push_back(ko(v, e));
        mine.push_back(ve(v));
        mine.push_back(double(n));
        for (int c = 0; c < std::min(n, C); ++c) {
            mine.push_back(double(cl.tri(v, c)));
            for (int j = 0; j < 3; ++j) mine.push_back(cl.w(v, c, j));
            for (int d = 0; d < 3; ++d) mine.push_back(cl.F(v, c, d));
            mine.push_back(cl.k(v, c));
            for (int d = 0; d < 3; ++d) mine.push_back(cl.m(v, c, d));
        }
    }
    const std::vector<double> all = dec_.gather(mine, true);
    // Every vertex outside the share starts from zero, then takes its record.
    const long nv = long(fo.extent(0));
    for (long v = 0; v < nv; ++v) {
        if (v == v0) v = v1;
        if (v >= nv) break;
        for (int d = 0; d < 3; ++d) fo(v, d) = 0.0;
        for (int e = 0; e < 6; ++e) ko(v, e) = 0.0;
        ve(v) = 0.0;
        if (cc) cl.count(v) = 0;
    }
    for (std::size_t p = 0; p < all.size();) {
        const long v = long(all[p]);
        const int n = int(all[p + 11]);
        const std::size_t next = p + 12 + 11 * std::size_t(std::min(n, C));
        if (v < v0 || v >= v1) {
            for (int d = 0; d < 3; ++d) fo(v, d) = all[p + 1 + d];
            for (int e = 0; e < 6; ++e) ko(v, e) = all[p + 4 + e];
            ve(v) = all[p + 10];
            if (cc) cl.count(v) = n;
            const double* e = &all[p + 12];
            for (int c = 0; c < std::min(n, C); ++c, e += 11) {
                cl.tri(v, c) = int(e[0]);
                for (int j = 0; j < 3; ++j) cl.w(v, c, j) = e[1 + j];
                for (int d = 0; d < 3; ++d) cl.F(v, c, d) = e[4 + d];
                cl.k(v, c) = e[7];
                for (int d = 0; d < 3; ++d) cl.m(v, c, d) = e[8 + d];
            }
        }
        p = next;
    }
}

long ContactMorse::particles_inside() const
{
    if (!pf_ || !surface_) return 0;
    const auto n = domain_.nodes();
    const auto per = domain_.periodic();
    long count = 0;
    for (int c = 0; c < surface_->cells(); ++c) {
        double lo[3], hi[3];
        surface_->cell_box(c, lo, hi);
        for (long i = 0; i < pf_->n; ++i) {
            double p[3];
            bool in_box = true;
            for (int a = 0; a < 3; ++a) {
                p[a] = origin_[a] + pf_->x(i, a) * dx_;
                if (per[a]) { // the image nearest the box centre
                    const double L = n[a] * dx_, mid = 0.5 * (lo[a] + hi[a]);
                    p[a] -= L * std::nearbyint((p[a] - mid) / L);
                }
                if (p[a] < lo[a] || p[a] > hi[a]) in_box = false;
            }
            if (in_box && surface_->winding_number(p, c) > 0.5) ++count;
        }
    }
    return count;
}

void ContactMorse::report(Report& r) const
{
    const std::string& m = name();
    std::string pairs;
    for (const auto& s : active_pairs()) pairs += (pairs.empty() ? "" : ", ") + s;
    r.text(m, "pairs", pairs.empty() ? "none (the scene lacks the other side of every pair)" : pairs);
    const Morse* mm[4] = {&pw_, &pc_, &cc_, &cw_};
    const bool on[4] = {on_pw_, on_pc_, on_cc_, on_cw_};
    for (int k = 0; k < 4; ++k) {
        if (!on[k]) continue;
        const std::string g = pair_key[k];
        r.add(m, g + ".depth", depth_[k], "kT", "D_e");
        r.add(m, g + ".beta", mm[k]->beta, "1/m");
        if (k >= 2 || setup_done_) r.add(m, g + ".r0", mm[k]->r0, "m", k < 2 ? "d_p/2 + gap" : "");
        if (setup_done_) r.add(m, g + ".stiffness_r0", morse_stiffness_r0(*mm[k]), "N/m", "2 beta^2 D_e, grows inside");
    }
    if (setup_done_ && pf_ && zeta_si_ > 0) {
        // Explicit overdamped Euler is stable for dt k/zeta < 2: the margin at the step, at r0.
        for (int k = 0; k < 2; ++k)
            if (on[k]) {
                const double k0 = morse_stiffness_r0(*mm[k]);
                r.add(m, std::string(pair_key[k]) + ".explicit_ratio", dt_ * k0 / (2.0 * zeta_si_), "",
                      "dt k/(2 zeta) at r0; > 1: explicit Euler unstable; the particles use the linearly implicit step");
                r.add(m, std::string(pair_key[k]) + ".thermal_layer", std::sqrt(kT_ / k0), "m", "sqrt(kT/k) at r0");
            }
        r.text(m, "particle_update", "linearly implicit (I + dt K/zeta)^-1 in the particle module: stable for any "
                                     "stiffness of the repulsive branch");
        if (on_pc_)
            r.text(m, "particle_cell.reaction", transmitted_ ? "transmitted: what the particle's implicit step passes on, "
                                                               "(I + h K/zeta)^-1 (C - h K u)"
                                                             : "instantaneous: -C at the step's start");
    }
    if (setup_done_ && surface_) {
        r.add(m, "bins", double(surface_->bins()));
        r.add(m, "bin_size", surface_->bin_size(0), "m", "along x");
    }
}

const ContactStats& ContactMorse::stats()
{
    if (particle_stats_pending_) gather_particle_stats();
    return stats_;
}

void ContactMorse::gather_particle_stats()
{
    // Per particle (id, energy, wall distance, cell distance, cell contacts), in id order over
    // all ranks; added to the vertices' part kept in stats_.
    particle_stats_pending_ = false;
    const std::vector<double>& mine = prec_;
    const std::vector<double> all = pf_->distributed ? dec_.gather_by_id(mine, 5, true) : sort_records(mine, 5);
    double e = 0.0;
    for (std::size_t r = 0; r < all.size() / 5; ++r) {
        const double* v = &all[5 * r];
        e += v[1];
        stats_.min_particle_wall = std::min(stats_.min_particle_wall, v[2]);
        stats_.min_particle_cell = std::min(stats_.min_particle_cell, v[3]);
        if (v[2] <= pw_.r0) ++stats_.particle_wall;
        stats_.particle_cell += long(v[4]);
    }
    stats_.energy += e;
}

void ContactMorse::diagnostics(std::vector<std::pair<std::string, double>>& values, std::vector<std::string>& units)
{
    const std::string m = name();
    auto add = [&](const std::string& k, double v, const char* u) {
        values.push_back({m + "." + k, v});
        units.push_back(u);
    };
    stats(); // gathers the particles' part (collective)
    add("energy", stats_.energy, "J");
    if (on_pw_) add("min_particle_wall", stats_.min_particle_wall, "m");
    if (on_pc_) add("min_particle_cell", stats_.min_particle_cell, "m");
    if (on_cc_) add("min_cell_cell", stats_.min_cell_cell, "m");
    if (on_cc_ && self_) add("cell_self", double(stats_.cell_self), "1");
    if (on_cw_) add("min_cell_wall", stats_.min_cell_wall, "m");
    add("pairs", double(stats_.particle_wall + stats_.particle_cell + stats_.cell_cell + stats_.cell_wall), "1");
}

} // namespace hemoscale::contact_morse

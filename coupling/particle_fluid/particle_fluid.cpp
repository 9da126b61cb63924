// hemoscale — coupling/particle_fluid.cpp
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

namespace {

/// The 8 corners of the trilinear stencil of a particle at node coordinates X: global node index
/// per axis (-1: outside a non-periodic axis) and the weights (eqn:fsi4's w(r, r_p)).
struct Stencil {
    long i[2], j[2], k[2];
    double wx[2], wy[2], wz[2];
};

KOKKOS_INLINE_FUNCTION long wrap_index(long a, long n, bool periodic)
{
    if (periodic) return ((a % n) + n) % n;
    return (a < 0 || a >= n) ? -1 : a;
}

KOKKOS_INLINE_FUNCTION Stencil stencil(double X, double Y, double Z, const long n[3], const bool per[3])
{
    Stencil s{};
    const double c[3] = {X, Y, Z};
    long* idx[3] = {s.i, s.j, s.k};
    double* w[3] = {s.wx, s.wy, s.wz};
    for (int d = 0; d < 3; ++d) {
        const double fl = std::floor(c[d]), fr = c[d] - fl;
        const long a = long(fl);
        idx[d][0] = wrap_index(a, n[d], per[d]);
        idx[d][1] = wrap_index(a + 1, n[d], per[d]);
        w[d][0] = 1.0 - fr;
        w[d][1] = fr;
    }
    return s;
}

} // namespace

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
    if (!two_way_) return {};
    return {{name() + ".node_force", "particle reaction forces spread onto the fluid nodes (eqn:fsi4)"}};
}

std::vector<FieldDecl> ParticleFluid::needs() const
{
    return {{particles_ + ".points", "Langevin particles to couple"},
            {fluid_ + ".lattice", "fluid velocity to interpolate at the particles"}};
}

std::vector<Phase> ParticleFluid::phases() const
{
    if (two_way_) return {Phase::Spread, Phase::Interpolate};
    return {Phase::Interpolate};
}

void ParticleFluid::setup(Context& ctx)
{
    dec_ = SlabDecomposition(ctx.comm(), domain_.nodes()[0]);
    nxg_ = domain_.nodes()[0];
    n_ = {dec_.count(), domain_.nodes()[1], domain_.nodes()[2]};
    const long nodes = n_[0] * n_[1] * n_[2];
    solid_ = Kokkos::View<unsigned char*>("particle_fluid::solid", nxg_ * n_[1] * n_[2]);
    for (long k = 0; k < n_[2]; ++k)
        for (long j = 0; j < n_[1]; ++j)
            for (long i = 0; i < nxg_; ++i) solid_((k * n_[1] + j) * nxg_ + i) = domain_.solid(i, j, k) ? 1 : 0;
    ghost_ = Kokkos::View<double*>("particle_fluid::ghost", 3 * n_[1] * n_[2]);
    if (two_way_) {
        force_.f = Vec3View("particle_fluid::node_force", nodes);
        ctx.fields().publish(name() + ".node_force", &force_, name());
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
                          Access::writes(Phase::Interpolate, pts + ":u")};
    if (two_way_) {
        a.push_back(Access::reads(Phase::Spread, pts + ":reaction"));
        a.push_back(Access::reads_lagged(Phase::Spread, pts + ":x"));
        a.push_back(Access::writes(Phase::Spread, name() + ".node_force"));
    }
    return a;
}

void ParticleFluid::run(Phase phase, const StepInfo&)
{
    if (phase == Phase::Spread) spread();
    if (phase == Phase::Interpolate) interpolate();
}

void ParticleFluid::interpolate()
{
    const auto x = pf_->x, u = pf_->u;
    const long np = pf_->n;
    const auto uf = ff_->u;
    const auto solid = solid_;
    const long n[3] = {n_[0], n_[1], n_[2]}, ng[3] = {nxg_, n_[1], n_[2]};
    const long off = dec_.offset();
    const auto p = domain_.periodic();
    const bool per[3] = {p[0], p[1], p[2]};
    // The right neighbour's first plane (its left face) for stencils based on our last plane.
    {
        const long plane = n[1] * n[2];
        std::vector<double> first(3 * plane), last(3 * plane), from_left(3 * plane), from_right(3 * plane);
        for (long c = 0; c < plane; ++c)
            for (int d = 0; d < 3; ++d) {
                first[3 * c + d] = uf(c * n[0], d);
                last[3 * c + d] = uf(c * n[0] + n[0] - 1, d);
            }
        dec_.exchange(first.data(), last.data(), from_left.data(), from_right.data(), 3 * plane);
        for (long c = 0; c < 3 * plane; ++c) ghost_(c) = from_right[c];
    }
    const auto ghost = ghost_;
    // eqn:fsi3's u(r_p, t): trilinear; solid (or outside) corners carry the wall velocity 0 (no slip).
    // A rank interpolates the particles whose lower stencil plane it owns: with distributed
    // particles that is every particle it holds (the owner of floor(X)).
    Kokkos::parallel_for("particle_fluid::interpolate", Kokkos::RangePolicy<>(0, np), KOKKOS_LAMBDA(const long q) {
        const Stencil s = stencil(x(q, 0), x(q, 1), x(q, 2), ng, per);
        double acc[3] = {0, 0, 0};
        const long base = s.i[0] - off;
        if (s.i[0] >= 0 && base >= 0 && base < n[0]) { // this rank owns the stencil's lower plane
            for (int c = 0; c < 8; ++c) {
                const int a = c & 1, b = (c >> 1) & 1, e = c >> 2;
                if (s.i[a] < 0 || s.j[b] < 0 || s.k[e] < 0) continue;
                if (solid((s.k[e] * ng[1] + s.j[b]) * ng[0] + s.i[a])) continue;
                const double w = s.wx[a] * s.wy[b] * s.wz[e];
                const long li = s.i[a] - off;
                if (li >= 0 && li < n[0]) {
                    const long node = (s.k[e] * n[1] + s.j[b]) * n[0] + li;
                    for (int d = 0; d < 3; ++d) acc[d] += w * uf(node, d);
                } else {
                    const long g = s.k[e] * n[1] + s.j[b];
                    for (int d = 0; d < 3; ++d) acc[d] += w * ghost(3 * g + d);
                }
            }
        }
        for (int d = 0; d < 3; ++d) u(q, d) = acc[d];
    });
    Kokkos::fence();
    // Replicated particles: exactly one rank holds a particle's value, the others 0, so the sum
    // is exact in any order.
    if (!pf_->distributed) dec_.sum(u.data(), 3 * np);
}

namespace {
/// Shell sort (Ciura's gaps; plain insertion for short runs) of the run [b, e) of (key, value)
/// pairs by key, in place: the contiguous run of one node. Keys are unique, so the order is unique
/// whatever order the run was filled in.
template <class Keys, class Vals>
KOKKOS_INLINE_FUNCTION void sort_run(const Keys& key, const Vals& val, long b, long e)
{
    const long gaps[8] = {701, 301, 132, 57, 23, 10, 4, 1};
    for (int g = 0; g < 8; ++g) {
        const long gap = gaps[g];
        for (long i = b + gap; i < e; ++i) {
            const std::int64_t k = key(i);
            const double v0 = val(i, 0), v1 = val(i, 1), v2 = val(i, 2);
            long j = i;
            for (; j >= b + gap && key(j - gap) > k; j -= gap) {
                key(j) = key(j - gap);
                for (int d = 0; d < 3; ++d) val(j, d) = val(j - gap, d);
            }
            key(j) = k;
            val(j, 0) = v0;
            val(j, 1) = v1;
            val(j, 2) = v2;
        }
    }
}
} // namespace

void ParticleFluid::spread()
{
    // eqn:fsi4: the fluid receives -F^H_p w(r, r_p) per node (lattice force density: dx^3 = 1).
    // A parallel gather: each particle's 8 (node, weight F) contributions keyed by (particle id,
    // corner); contributions to a neighbour's nodes are sent to it; each node then sums its
    // contributions in key order, so the bits do not depend on thread or rank count.
    const auto f = force_.f;
    const long nodes = n_[0] * n_[1] * n_[2];
    const long n[3] = {nxg_, n_[1], n_[2]}; // global: every rank sees the whole stencil
    const long off = dec_.offset(), nxl = n_[0];
    const auto p = domain_.periodic();
    const bool per[3] = {p[0], p[1], p[2]};
    const auto x = pf_->x, r = pf_->reaction;
    const auto ids = pf_->id;
    const long np = pf_->n;
    const bool dist = pf_->distributed;
    const long ne = 8 * np;
    if (long(e_node_.extent(0)) < ne) {
        e_node_ = Kokkos::View<long*>("particle_fluid::entry_node", ne);
        e_key_ = Kokkos::View<std::int64_t*>("particle_fluid::entry_key", ne);
        e_val_ = Kokkos::View<double* [3]>("particle_fluid::entry_value", ne);
    }
    const auto enode = e_node_;
    const auto ekey = e_key_;
    const auto eval = e_val_;
    const auto solid = solid_;
    Kokkos::View<int> err("particle_fluid::error");
    long fallbacks = 0;
    Kokkos::parallel_reduce("particle_fluid::spread_entries", Kokkos::RangePolicy<>(0, np),
                            KOKKOS_LAMBDA(const long q, long& nfb) {
        const double F[3] = {r(q, 0), r(q, 1), r(q, 2)};
        const std::int64_t key0 = 8 * ids(q);
        for (int c = 0; c < 8; ++c) {
            enode(8 * q + c) = -1;
            ekey(8 * q + c) = key0 + c;
        }
        if (F[0] == 0.0 && F[1] == 0.0 && F[2] == 0.0) return; // a free overdamped particle gives nothing
        const Stencil s = stencil(x(q, 0), x(q, 1), x(q, 2), n, per);
        long node[8];
        double w[8], wsum = 0.0;
        for (int c = 0; c < 8; ++c) {
            const int a = c & 1, b = (c >> 1) & 1, e = c >> 2;
            node[c] = -1;
            w[c] = 0.0;
            if (s.i[a] < 0 || s.j[b] < 0 || s.k[e] < 0) continue;
            const long id = (s.k[e] * n[1] + s.j[b]) * n[0] + s.i[a];
            if (solid(id)) continue;
            node[c] = id;
            w[c] = s.wx[a] * s.wy[b] * s.wz[e];
            wsum += w[c];
        }
        if (wsum > 0.0) {
            // Solid corners' share goes to the fluid corners (weights renormalised): no momentum is lost.
            for (int c = 0; c < 8; ++c)
                if (node[c] >= 0) {
                    enode(8 * q + c) = node[c];
                    for (int d = 0; d < 3; ++d) eval(8 * q + c, d) = F[d] * (w[c] / wsum);
                }
            return;
        }
        // Every corner solid (the particle sits in a staircase notch): the nearest fluid node of the
        // 4x4x4 block around the stencil takes the whole force (first in index order on ties).
        ++nfb;
        long best = -1;
        double bd = INFINITY;
        const long i0 = long(std::floor(x(q, 0))), j0 = long(std::floor(x(q, 1))), k0 = long(std::floor(x(q, 2)));
        for (long dk = -1; dk <= 2; ++dk)
            for (long dj = -1; dj <= 2; ++dj)
                for (long di = -1; di <= 2; ++di) {
                    const long ii = wrap_index(i0 + di, n[0], per[0]), jj = wrap_index(j0 + dj, n[1], per[1]),
                               kk = wrap_index(k0 + dk, n[2], per[2]);
                    if (ii < 0 || jj < 0 || kk < 0) continue;
                    const long id = (kk * n[1] + jj) * n[0] + ii;
                    if (solid(id)) continue;
                    const double ddx = x(q, 0) - double(i0 + di), ddy = x(q, 1) - double(j0 + dj),
                                 ddz = x(q, 2) - double(k0 + dk), d2 = ddx * ddx + ddy * ddy + ddz * ddz;
                    if (d2 < bd) { bd = d2; best = id; }
                }
        if (best < 0) {
            err() = 1;
            return;
        }
        enode(8 * q) = best;
        for (int d = 0; d < 3; ++d) eval(8 * q, d) = F[d];
    }, fallbacks);
    Kokkos::fence();
    fallbacks_ += fallbacks;
    if (dec_.max(double(err())) > 0)
        throw Error(log::fmt("module '", name(), "': a particle has no fluid node within two nodes of its stencil"));
    // Global node -> local entry (or -1 on another rank); entries for other ranks' nodes: sent to
    // their owner (distributed particles) or dropped (replicated: the owner spreads them itself).
    Kokkos::View<long*> remote("particle_fluid::remote", 0);
    long nremote = 0;
    if (dist && dec_.size() > 1) {
        Kokkos::parallel_reduce("particle_fluid::count_remote", Kokkos::RangePolicy<>(0, ne),
                                KOKKOS_LAMBDA(const long e, long& c) {
            const long g = enode(e);
            if (g < 0) return;
            const long li = g % n[0] - off;
            if (li < 0 || li >= nxl) ++c;
        }, nremote);
        remote = Kokkos::View<long*>("particle_fluid::remote", nremote);
        Kokkos::parallel_scan("particle_fluid::list_remote", Kokkos::RangePolicy<>(0, ne),
                              KOKKOS_LAMBDA(const long e, long& k, const bool final) {
            const long g = enode(e);
            if (g < 0) return;
            const long li = g % n[0] - off;
            if (li < 0 || li >= nxl) {
                if (final) remote(k) = e;
                ++k;
            }
        });
        Kokkos::fence();
    }
    std::vector<double> to_left, to_right, from_left, from_right;
    for (long k = 0; k < nremote; ++k) {
        const long e = remote(k);
        const int dest = dec_.owner(enode(e) % n[0]);
        auto& buf = dest == dec_.left() ? to_left : to_right;
        if (dest != dec_.left() && dest != dec_.right())
            throw Error(log::fmt("module '", name(), "': a stencil reaches beyond the neighbouring slab"));
        buf.insert(buf.end(), {double(enode(e)), double(ekey(e)), eval(e, 0), eval(e, 1), eval(e, 2)});
    }
    if (dist && dec_.size() > 1) dec_.exchange(to_left, to_right, from_left, from_right);
    // Received entries (global node, key, value[3]) follow ours at indices [ne, ne + nr).
    from_left.insert(from_left.end(), from_right.begin(), from_right.end());
    const long nr = long(from_left.size()) / 5;
    Kokkos::View<long*> rnode("particle_fluid::recv_node", nr);
    Kokkos::View<std::int64_t*> rkey("particle_fluid::recv_key", nr);
    Kokkos::View<double* [3]> rval("particle_fluid::recv_value", nr);
    for (long k = 0; k < nr; ++k) {
        rnode(k) = long(from_left[5 * k]);
        rkey(k) = std::int64_t(from_left[5 * k + 1]);
        for (int d = 0; d < 3; ++d) rval(k, d) = from_left[5 * k + 2 + d];
    }
    auto local_of = KOKKOS_LAMBDA(const long e)->long {
        const long g = e < ne ? enode(e) : rnode(e - ne);
        if (g < 0) return -1;
        const long i = g % n[0], jk = g / n[0];
        return (i - off >= 0 && i - off < nxl) ? jk * nxl + (i - off) : -1L;
    };
    auto key_of = KOKKOS_LAMBDA(const long e)->std::int64_t { return e < ne ? ekey(e) : rkey(e - ne); };
    // Counting sort of the entries by local node (integer atomics: the counts are exact), then each
    // node's run sorted by key and summed in that order.
    const long nall = ne + nr;
    if (long(start_.extent(0)) != nodes + 1) {
        start_ = Kokkos::View<long*>("particle_fluid::start", nodes + 1);
        fill_ = Kokkos::View<long*>("particle_fluid::fill", nodes);
    }
    if (long(skey_.extent(0)) < nall) {
        skey_ = Kokkos::View<std::int64_t*>("particle_fluid::sorted_key", nall);
        sval_ = Kokkos::View<double* [3]>("particle_fluid::sorted_value", nall);
    }
    const auto start = start_, fill = fill_;
    const auto skey = skey_;
    const auto sval = sval_;
    Kokkos::deep_copy(fill, 0L);
    Kokkos::parallel_for("particle_fluid::count", Kokkos::RangePolicy<>(0, nall), KOKKOS_LAMBDA(const long e) {
        const long c = local_of(e);
        if (c >= 0) Kokkos::atomic_fetch_add(&fill(c), 1L);
    });
    Kokkos::parallel_scan("particle_fluid::offsets", Kokkos::RangePolicy<>(0, nodes),
                          KOKKOS_LAMBDA(const long c, long& acc, const bool final) {
        const long k = fill(c);
        if (final) {
            start(c) = acc;
            if (c == nodes - 1) start(nodes) = acc + k;
        }
        acc += k;
    });
    Kokkos::deep_copy(fill, 0L);
    Kokkos::parallel_for("particle_fluid::bin", Kokkos::RangePolicy<>(0, nall), KOKKOS_LAMBDA(const long e) {
        const long c = local_of(e);
        if (c < 0) return;
        // Each node's entries contiguous (in arrival order, sorted next).
        const long slot = start(c) + Kokkos::atomic_fetch_add(&fill(c), 1L);
        skey(slot) = key_of(e);
        for (int d = 0; d < 3; ++d) sval(slot, d) = e < ne ? eval(e, d) : rval(e - ne, d);
    });
    Kokkos::parallel_for("particle_fluid::gather", Kokkos::RangePolicy<>(0, nodes), KOKKOS_LAMBDA(const long c) {
        const long b = start(c), e = start(c + 1);
        sort_run(skey, sval, b, e);
        double acc[3] = {0.0, 0.0, 0.0};
        for (long k = b; k < e; ++k)
            for (int d = 0; d < 3; ++d) acc[d] += sval(k, d);
        for (int d = 0; d < 3; ++d) f(c, d) = acc[d];
    });
    Kokkos::fence();
}

void ParticleFluid::report(Report& r) const
{
    r.text(name(), "mode", two_way_ ? "two_way" : "one_way");
    r.text(name(), "solid_stencil", "interpolation: wall velocity 0 at solid corners; spreading: weights "
                                    "renormalised over fluid corners");
}

} // namespace hemoscale::coupling

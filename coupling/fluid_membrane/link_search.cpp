// hemoscale — coupling/fluid_membrane/link_search.cpp
#include "link_search.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hemoscale::fluid_membrane {

namespace {

using i128 = __int128;
constexpr int kBits = 16;                      ///< fixed point: 2^-16 node spacings
constexpr long long kOne = 1LL << kBits;
constexpr double kMaxCoord = double(1L << 14);  ///< |X| bound: keeps every determinant below 2^110

KOKKOS_INLINE_FUNCTION int sgn(i128 v) { return (v > 0) - (v < 0); }
/// Sign of v . delta for delta = eps (1, eps, eps^2): the first non-zero component decides.
KOKKOS_INLINE_FUNCTION int lex(i128 x, i128 y, i128 z) { return x != 0 ? sgn(x) : (y != 0 ? sgn(y) : sgn(z)); }
KOKKOS_INLINE_FUNCTION long long floor_fp(long long v) { return v >= 0 ? v / kOne : -((-v + kOne - 1) / kOne); }
KOKKOS_INLINE_FUNCTION long long ceil_fp(long long v) { return -floor_fp(-v); }

/// Exact test of the segment from fixed-point lattice node P along c (length one link) against the
/// triangle (A, B, C) (fixed point). On a hit: fraction t along the segment and barycentric weights.
/// Edge function of edge u -> v (relative to P): E = c . (u x v); the translation of the lattice by
/// delta adds delta . (c x (v - u)) (exactly linear), whose sign breaks a tie E = 0.
KOKKOS_INLINE_FUNCTION bool segment_hits(const long long* A, const long long* B, const long long* C,
                                         const long long* P, const int* c, bool ties, double& t, double* w)
{
    i128 a[3], b[3], d[3];
    for (int k = 0; k < 3; ++k) {
        a[k] = i128(A[k]) - P[k];
        b[k] = i128(B[k]) - P[k];
        d[k] = i128(C[k]) - P[k];
    }
    const i128 e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const i128 e2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const i128 n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const i128 cn = c[0] * n[0] + c[1] * n[1] + c[2] * n[2];
    if (cn == 0) return false; // triangle parallel to the link (or degenerate): the translated line misses it
    i128 E[3];
    int s[3];
    const i128* u[3] = {a, b, d};
    for (int e = 0; e < 3; ++e) {
        const i128* p = u[e];
        const i128* q = u[(e + 1) % 3];
        E[e] = c[0] * (p[1] * q[2] - p[2] * q[1]) + c[1] * (p[2] * q[0] - p[0] * q[2]) + c[2] * (p[0] * q[1] - p[1] * q[0]);
        s[e] = sgn(E[e]);
        if (s[e] == 0 && ties) {
            const i128 g[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
            s[e] = lex(c[1] * g[2] - c[2] * g[1], c[2] * g[0] - c[0] * g[2], c[0] * g[1] - c[1] * g[0]);
        }
    }
    if (ties) {
        if (!(s[0] == s[1] && s[1] == s[2])) return false;
    } else if (!((s[0] >= 0 && s[1] >= 0 && s[2] >= 0) || (s[0] <= 0 && s[1] <= 0 && s[2] <= 0))) {
        return false;
    }
    // Sides of the end nodes: D = n . (X - A); a node on the plane takes the side of delta.
    const i128 na = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
    const i128 ncs = cn * kOne; // n . (c in fixed point)
    const i128 D0 = -na, D1 = ncs - na;
    const int tie = lex(n[0], n[1], n[2]);
    const int s0 = D0 != 0 ? sgn(D0) : tie, s1 = D1 != 0 ? sgn(D1) : tie;
    if (s0 == s1) return false;
    t = double(na) / double(ncs);
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    // Weight of a vertex: the edge function of the opposite edge (E[1]: B->C for A, ...).
    const double inv = 1.0 / double(cn);
    w[0] = double(E[1]) * inv;
    w[1] = double(E[2]) * inv;
    w[2] = double(E[0]) * inv;
    return true;
}

/// Vertex positions snapped to fixed point, each cell unwrapped along periodic axes by walking its
/// triangle edges from its first vertex (each vertex at the minimum image of a neighbour already
/// placed), so a connected cell is one piece in unwrapped node coordinates whatever its size, as
/// long as every edge is shorter than half the box.
Kokkos::View<long long* [3]> snap_vertices(const SurfaceMesh& mesh, const LatticeLayout& L)
{
    Kokkos::View<long long* [3]> xs(Kokkos::view_alloc("fluid_membrane::snapped", Kokkos::WithoutInitializing), mesh.nv);
    const double ext[3] = {double(L.nx_global), double(L.n[1]), double(L.n[2])};
    auto x = Kokkos::create_mirror_view_and_copy(HostSpace(), mesh.x);
    auto tri = Kokkos::create_mirror_view_and_copy(HostSpace(), mesh.tri);
    std::vector<double> u(3 * std::size_t(mesh.nv));
    std::vector<char> placed(mesh.nv, 0);
    std::vector<long> start, adj, queue;
    for (long c = 0; c < mesh.ncells; ++c) {
        const long v0 = mesh.vert_off[c], v1 = mesh.vert_off[c + 1];
        // vertex -> neighbours over the cell's triangle edges (CSR)
        start.assign(v1 - v0 + 1, 0);
        for (long t = mesh.tri_off[c]; t < mesh.tri_off[c + 1]; ++t)
            for (int k = 0; k < 3; ++k) {
                const long v = tri(t, k);
                if (v >= v0 && v < v1) start[v - v0 + 1] += 2;
            }
        for (long v = 0; v < v1 - v0; ++v) start[v + 1] += start[v];
        adj.assign(start.back(), 0);
        std::vector<long> fill(start.begin(), start.end() - 1);
        for (long t = mesh.tri_off[c]; t < mesh.tri_off[c + 1]; ++t)
            for (int k = 0; k < 3; ++k) {
                const long v = tri(t, k);
                if (v < v0 || v >= v1) continue;
                adj[fill[v - v0]++] = tri(t, (k + 1) % 3);
                adj[fill[v - v0]++] = tri(t, (k + 2) % 3);
            }
        for (long r = v0; r < v1; ++r) {
            if (placed[r]) continue;
            placed[r] = 1; // a new piece (the first vertex, or a vertex on no triangle): as stored
            for (int d = 0; d < 3; ++d) u[3 * r + d] = x(r, d);
            queue.assign(1, r);
            for (std::size_t h = 0; h < queue.size(); ++h) {
                const long v = queue[h];
                for (long e = start[v - v0]; e < start[v - v0 + 1]; ++e) {
                    const long w = adj[e];
                    if (w < v0 || w >= v1 || placed[w]) continue;
                    for (int d = 0; d < 3; ++d) {
                        double p = x(w, d);
                        if (L.periodic[d] && ext[d] > 0) p -= ext[d] * std::round((p - u[3 * v + d]) / ext[d]);
                        u[3 * w + d] = p;
                    }
                    placed[w] = 1;
                    queue.push_back(w);
                }
            }
        }
        for (long v = v0; v < v1; ++v)
            for (int d = 0; d < 3; ++d) {
                const double p = u[3 * v + d];
                if (!std::isfinite(p))
                    throw Error("fluid_membrane: vertex " + std::to_string(v) + " has a non-finite coordinate");
                if (std::abs(p) >= kMaxCoord)
                    throw Error("fluid_membrane: vertex " + std::to_string(v) + " at node coordinate " +
                                std::to_string(p) + " is beyond the link search's fixed-point range (|X| < " +
                                std::to_string(long(kMaxCoord)) + " node spacings); the lattice is too large for it");
                xs(v, d) = std::llround(p * double(kOne));
            }
    }
    return xs;
}

void check_mesh(const SurfaceMesh& mesh)
{
    if (long(mesh.vert_off.size()) != mesh.ncells + 1 || long(mesh.tri_off.size()) != mesh.ncells + 1)
        throw Error("fluid_membrane: the surface mesh needs ncells + 1 vertex and triangle offsets");
    if (mesh.ncells > 0 && (mesh.vert_off.back() != mesh.nv || mesh.tri_off.back() != mesh.nt))
        throw Error("fluid_membrane: the surface mesh offsets do not end at nv and nt");
    for (long t = 0; t < mesh.nt; ++t)
        for (int k = 0; k < 3; ++k)
            if (mesh.tri(t, k) < 0 || mesh.tri(t, k) >= mesh.nv)
                throw Error("fluid_membrane: triangle " + std::to_string(t) + " refers to vertex " +
                            std::to_string(mesh.tri(t, k)) + " outside [0, " + std::to_string(mesh.nv) + ")");
}

/// Compact local index of unwrapped global node (gx, gy, gz): -1 outside the lattice or solid, -2
/// owned by another rank.
struct NodeMap {
    long nxg, x0, n0, n1, n2;
    bool px, py, pz;
    MaskView solid;
    KOKKOS_INLINE_FUNCTION long operator()(long gx, long gy, long gz) const
    {
        if (px) gx = ((gx % nxg) + nxg) % nxg;
        else if (gx < 0 || gx >= nxg) return -1;
        if (py) gy = ((gy % n1) + n1) % n1;
        else if (gy < 0 || gy >= n1) return -1;
        if (pz) gz = ((gz % n2) + n2) % n2;
        else if (gz < 0 || gz >= n2) return -1;
        const long i = gx - x0;
        if (i < 0 || i >= n0) return -2;
        const long c = (gz * n1 + gy) * n0 + i;
        if (solid.extent(0) > 0 && solid(c)) return -1;
        return c;
    }
};

NodeMap node_map(const LatticeLayout& L)
{
    if (L.n[0] <= 0 || L.n[1] <= 0 || L.n[2] <= 0 || L.nx_global < L.n[0])
        throw Error("fluid_membrane: the lattice layout is empty or inconsistent (n = " + std::to_string(L.n[0]) + " x " +
                    std::to_string(L.n[1]) + " x " + std::to_string(L.n[2]) + ", nx_global " +
                    std::to_string(L.nx_global) + ")");
    if (L.solid.extent(0) != 0 && long(L.solid.extent(0)) != L.nodes())
        throw Error("fluid_membrane: the layout's solid mask does not cover its nodes");
    return {L.nx_global, L.x_offset, L.n[0], L.n[1], L.n[2], L.periodic[0], L.periodic[1], L.periodic[2], L.solid};
}

/// Per-triangle link crossings: Fill = false counts, Fill = true writes at the triangle's offset.
template <bool Fill>
struct LinkKernel {
    TriView tri;
    Kokkos::View<long long* [3]> xs;
    NodeMap map;
    bool ties;
    Kokkos::View<long*> count, offset;
    Kokkos::View<long* [3]> out_i; ///< a, b, q
    Kokkos::View<double* [4]> out_d; ///< t, w0, w1, w2

    KOKKOS_INLINE_FUNCTION void operator()(const long t) const
    {
        long long V[3][3];
        for (int k = 0; k < 3; ++k)
            for (int d = 0; d < 3; ++d) V[k][d] = xs(tri(t, k), d);
        long long lo[3], hi[3];
        for (int d = 0; d < 3; ++d) {
            lo[d] = V[0][d] < V[1][d] ? V[0][d] : V[1][d];
            lo[d] = lo[d] < V[2][d] ? lo[d] : V[2][d];
            hi[d] = V[0][d] > V[1][d] ? V[0][d] : V[1][d];
            hi[d] = hi[d] > V[2][d] ? hi[d] : V[2][d];
        }
        long m = 0, pos = Fill ? offset(t) : 0;
        for (int q = 1; q <= 9; ++q) {
            const int c[3] = {d3q19::cx[q], d3q19::cy[q], d3q19::cz[q]};
            long r0[3], r1[3];
            for (int d = 0; d < 3; ++d) {
                // start nodes whose link [X, X + c] can reach the box: X_d in [lo - max(c,0), hi - min(c,0)]
                r0[d] = ceil_fp(lo[d] - (c[d] > 0 ? kOne : 0));
                r1[d] = floor_fp(hi[d] - (c[d] < 0 ? -kOne : 0));
            }
            for (long gz = r0[2]; gz <= r1[2]; ++gz)
                for (long gy = r0[1]; gy <= r1[1]; ++gy)
                    for (long gx = r0[0]; gx <= r1[0]; ++gx) {
                        const long long P[3] = {gx * kOne, gy * kOne, gz * kOne};
                        double f, w[3];
                        if (!segment_hits(V[0], V[1], V[2], P, c, ties, f, w)) continue;
                        const long a = map(gx, gy, gz), b = map(gx + c[0], gy + c[1], gz + c[2]);
                        if (a == -1 || b == -1 || (a == -2 && b == -2)) continue;
                        if constexpr (Fill) {
                            out_i(pos, 0) = a;
                            out_i(pos, 1) = b;
                            out_i(pos, 2) = q;
                            out_d(pos, 0) = f;
                            for (int k = 0; k < 3; ++k) out_d(pos, 1 + k) = w[k];
                            ++pos;
                        }
                        ++m;
                    }
        }
        if constexpr (!Fill) count(t) = m;
    }
};

bool crossing_less(const Crossing& x, const Crossing& y)
{
    if (x.a != y.a) return x.a < y.a;
    if (x.b != y.b) return x.b < y.b;
    if (x.q != y.q) return x.q < y.q;
    if (x.t != y.t) return x.t < y.t;
    return x.tri < y.tri;
}

} // namespace

std::vector<Crossing> find_crossings(const SurfaceMesh& mesh, const LatticeLayout& layout, const SearchOptions& opt)
{
    check_mesh(mesh);
    const NodeMap map = node_map(layout);
    const auto xs = snap_vertices(mesh, layout);
    const long nt = mesh.nt;
    Kokkos::View<long*> count(Kokkos::view_alloc("fluid_membrane::count", Kokkos::WithoutInitializing), nt),
        offset(Kokkos::view_alloc("fluid_membrane::offset", Kokkos::WithoutInitializing), nt + 1);
    LinkKernel<false> k0{mesh.tri, xs, map, opt.symbolic_ties, count, offset, {}, {}};
    Kokkos::parallel_for("fluid_membrane::count_links", Kokkos::RangePolicy<ExecSpace>(0, nt), k0);
    Kokkos::fence();
    long total = 0;
    for (long t = 0; t < nt; ++t) {
        offset(t) = total;
        total += count(t);
    }
    offset(nt) = total;
    Kokkos::View<long* [3]> oi(Kokkos::view_alloc("fluid_membrane::crossings_i", Kokkos::WithoutInitializing), total);
    Kokkos::View<double* [4]> od(Kokkos::view_alloc("fluid_membrane::crossings_d", Kokkos::WithoutInitializing), total);
    LinkKernel<true> k1{mesh.tri, xs, map, opt.symbolic_ties, count, offset, oi, od};
    Kokkos::parallel_for("fluid_membrane::fill_links", Kokkos::RangePolicy<ExecSpace>(0, nt), k1);
    Kokkos::fence();
    std::vector<Crossing> out(total);
    for (long t = 0; t < nt; ++t)
        for (long p = offset(t); p < offset(t + 1); ++p) {
            Crossing& c = out[p];
            c.a = oi(p, 0);
            c.b = oi(p, 1);
            c.q = int(oi(p, 2));
            c.t = od(p, 0);
            c.tri = t;
            for (int k = 0; k < 3; ++k) c.w[k] = od(p, 1 + k);
        }
    std::sort(out.begin(), out.end(), crossing_less);
    return out;
}

long build_links(const SurfaceMesh& mesh, const LatticeLayout& layout, LinkSet& links, long step)
{
    return build_links(find_crossings(mesh, layout), mesh, links, step);
}

long build_links(const std::vector<Crossing>& cr, const SurfaceMesh& mesh, LinkSet& links, long step)
{
    struct Directed {
        long node;
        int q;
        double qd;
        long k; ///< crossing index
    };
    std::vector<Directed> d;
    d.reserve(2 * cr.size());
    for (long k = 0; k < long(cr.size()); ++k) {
        if (cr[k].a >= 0) d.push_back({cr[k].a, cr[k].q, cr[k].t, k});
        if (cr[k].b >= 0) d.push_back({cr[k].b, d3q19::opposite(cr[k].q), 1.0 - cr[k].t, k});
    }
    std::sort(d.begin(), d.end(), [&](const Directed& x, const Directed& y) {
        if (x.node != y.node) return x.node < y.node;
        if (x.q != y.q) return x.q < y.q;
        if (x.qd != y.qd) return x.qd < y.qd;
        return cr[x.k].tri < cr[y.k].tri;
    });
    // nearest crossing per (node, q): the first of each group
    std::vector<long> keep;
    for (long i = 0; i < long(d.size()); ++i)
        if (i == 0 || d[i].node != d[i - 1].node || d[i].q != d[i - 1].q) keep.push_back(i);
    const long n = long(keep.size());
    if (long(links.node.extent(0)) < n) {
        const long cap = std::max<long>(n, long(1.25 * n) + 16);
        links.node = Kokkos::View<long*>("fluid_membrane::link_node", cap);
        links.q = Kokkos::View<int*>("fluid_membrane::link_q", cap);
        links.qd = Kokkos::View<double*>("fluid_membrane::link_qd", cap);
        links.uw = Vec3View("fluid_membrane::link_uw", cap);
        links.momentum = Vec3View("fluid_membrane::link_momentum", cap);
        links.vert = Kokkos::View<int* [3]>("fluid_membrane::link_vert", cap);
        links.wgt = Vec3View("fluid_membrane::link_wgt", cap);
    }
    const bool vel = mesh.v.extent(0) > 0;
    for (long l = 0; l < n; ++l) {
        const Directed& e = d[keep[l]];
        const Crossing& c = cr[e.k];
        links.node(l) = e.node;
        links.q(l) = e.q;
        links.qd(l) = e.qd;
        double u[3] = {0, 0, 0};
        for (int k = 0; k < 3; ++k) {
            const int v = mesh.tri(c.tri, k);
            links.vert(l, k) = v;
            links.wgt(l, k) = c.w[k];
            if (vel)
                for (int x = 0; x < 3; ++x) u[x] += c.w[k] * mesh.v(v, x);
        }
        for (int x = 0; x < 3; ++x) {
            links.uw(l, x) = u[x];
            links.momentum(l, x) = 0.0;
        }
    }
    links.n = n;
    links.step = step;
    return n;
}

long inside_flags(const SurfaceMesh& mesh, const LatticeLayout& layout, Kokkos::View<int*> flag)
{
    check_mesh(mesh);
    const NodeMap map = node_map(layout);
    if (long(flag.extent(0)) != layout.nodes())
        throw Error("fluid_membrane::inside_flags: the flag view has " + std::to_string(flag.extent(0)) +
                    " entries, the layout " + std::to_string(layout.nodes()) + " nodes");
    const auto xs = snap_vertices(mesh, layout);
    // x-line crossings per triangle: line (J, K) in unwrapped node coordinates and the first node
    // beyond the crossing, i0 = ceil(x_c) (a node exactly on the plane lies beyond: delta_x > 0).
    struct Rec {
        long cell, j, k, i0;
    };
    std::vector<long> tri_cell(mesh.nt);
    for (long c = 0; c < mesh.ncells; ++c)
        for (long t = mesh.tri_off[c]; t < mesh.tri_off[c + 1]; ++t) tri_cell[t] = c;
    const long nt = mesh.nt;
    Kokkos::View<long*> count(Kokkos::view_alloc("fluid_membrane::line_count", Kokkos::WithoutInitializing), nt),
        offset(Kokkos::view_alloc("fluid_membrane::line_offset", Kokkos::WithoutInitializing), nt + 1);
    Kokkos::View<long* [3]> rec("fluid_membrane::line_rec", 0);
    auto tri = mesh.tri;
    auto pass = [&](bool fill) {
        Kokkos::parallel_for(
            "fluid_membrane::line_crossings", Kokkos::RangePolicy<ExecSpace>(0, nt), KOKKOS_LAMBDA(const long t) {
                long long V[3][3];
                for (int k = 0; k < 3; ++k)
                    for (int d = 0; d < 3; ++d) V[k][d] = xs(tri(t, k), d);
                long long lo[3], hi[3];
                for (int d = 1; d < 3; ++d) {
                    lo[d] = V[0][d] < V[1][d] ? V[0][d] : V[1][d];
                    lo[d] = lo[d] < V[2][d] ? lo[d] : V[2][d];
                    hi[d] = V[0][d] > V[1][d] ? V[0][d] : V[1][d];
                    hi[d] = hi[d] > V[2][d] ? hi[d] : V[2][d];
                }
                const int c[3] = {1, 0, 0};
                long m = 0, pos = fill ? offset(t) : 0;
                for (long k = ceil_fp(lo[2]); k <= floor_fp(hi[2]); ++k)
                    for (long j = ceil_fp(lo[1]); j <= floor_fp(hi[1]); ++j) {
                        const long long P[3] = {0, j * kOne, k * kOne};
                        // the line test only (edge functions); where along the line is i0 below
                        i128 a[3], b[3], d[3];
                        for (int e = 0; e < 3; ++e) {
                            a[e] = i128(V[0][e]) - P[e];
                            b[e] = i128(V[1][e]) - P[e];
                            d[e] = i128(V[2][e]) - P[e];
                        }
                        const i128 e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
                        const i128 e2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
                        const i128 n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                                           e1[0] * e2[1] - e1[1] * e2[0]};
                        if (n[0] == 0) continue; // parallel to x
                        const i128* u[3] = {a, b, d};
                        int s[3];
                        for (int e = 0; e < 3; ++e) {
                            const i128* p = u[e];
                            const i128* q = u[(e + 1) % 3];
                            const i128 E = p[1] * q[2] - p[2] * q[1]; // c . (p x q) with c = e_x
                            s[e] = sgn(E);
                            if (s[e] == 0) {
                                const i128 g[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
                                s[e] = lex(c[1] * g[2] - c[2] * g[1], c[2] * g[0] - c[0] * g[2], c[0] * g[1] - c[1] * g[0]);
                            }
                        }
                        if (!(s[0] == s[1] && s[1] == s[2])) continue;
                        if (fill) {
                            // D(i) = n . (i e_x - a) in fixed point = n_x kOne i - n . a; beyond: D / n_x >= 0
                            i128 num = n[0] * a[0] + n[1] * a[1] + n[2] * a[2], den = n[0] * kOne;
                            if (den < 0) {
                                num = -num;
                                den = -den;
                            }
                            i128 q0 = num / den;
                            if (num % den != 0 && num > 0) q0 += 1;
                            rec(pos, 0) = j;
                            rec(pos, 1) = k;
                            rec(pos, 2) = long(q0);
                            ++pos;
                        }
                        ++m;
                    }
                if (!fill) count(t) = m;
            });
        Kokkos::fence();
    };
    pass(false);
    long total = 0;
    for (long t = 0; t < nt; ++t) {
        offset(t) = total;
        total += count(t);
    }
    offset(nt) = total;
    rec = Kokkos::View<long* [3]>(Kokkos::view_alloc("fluid_membrane::line_rec", Kokkos::WithoutInitializing), total);
    pass(true);
    std::vector<Rec> r(total);
    for (long t = 0; t < nt; ++t)
        for (long p = offset(t); p < offset(t + 1); ++p) r[p] = {tri_cell[t], rec(p, 0), rec(p, 1), rec(p, 2)};
    std::sort(r.begin(), r.end(), [](const Rec& x, const Rec& y) {
        if (x.cell != y.cell) return x.cell < y.cell;
        if (x.k != y.k) return x.k < y.k;
        if (x.j != y.j) return x.j < y.j;
        return x.i0 < y.i0;
    });
    Kokkos::deep_copy(flag, -1);
    long overlaps = 0;
    for (std::size_t g = 0; g < r.size();) {
        std::size_t e = g;
        while (e < r.size() && r[e].cell == r[g].cell && r[e].j == r[g].j && r[e].k == r[g].k) ++e;
        if ((e - g) % 2 != 0)
            throw Error("fluid_membrane: cell " + std::to_string(r[g].cell) + " is not closed (the lattice line y = " +
                        std::to_string(r[g].j) + ", z = " + std::to_string(r[g].k) + " crosses it " +
                        std::to_string(e - g) + " times); every cell must be a closed triangulated surface");
        for (std::size_t p = g; p < e; p += 2)
            for (long i = r[p].i0; i < r[p + 1].i0; ++i) {
                const long c = map(i, r[g].j, r[g].k);
                if (c < 0) continue;
                const int cell = int(r[g].cell);
                if (flag(c) >= 0 && flag(c) != cell) ++overlaps;
                else if (flag(c) < 0) flag(c) = cell;
            }
        g = e;
    }
    return overlaps;
}

} // namespace hemoscale::fluid_membrane

// hemoscale — coupling/fluid_membrane/link_search.cpp
#include "link_search_impl.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace hemoscale::fluid_membrane {

namespace detail {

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

/// Exclusive prefix sum of count[0, n) into offset[0, n]; returns the total.
long prefix_sum(const Kokkos::View<long*>& count, const Kokkos::View<long*>& offset, long n)
{
    long total = 0;
    Kokkos::parallel_scan("fluid_membrane::prefix_sum", Kokkos::RangePolicy<ExecSpace>(0, n),
                          KOKKOS_LAMBDA(const long i, long& acc, const bool final) {
                              if (final) offset(i) = acc;
                              acc += count(i);
                          },
                          total);
    Kokkos::fence();
    offset(n) = total;
    return total;
}

} // namespace detail

using namespace detail;

namespace {


/// One pass: each work item is a fixed chunk of kChunk triangles, written in triangle order into
/// the chunk's staging range [chunk_off(c), chunk_off(c + 1)) (capacity kept from the last step);
/// hits beyond it are counted only (chunk_need), and the caller grows the range and runs again.
constexpr long kChunk = 128;

struct LinkKernel {
    TriView tri;
    Kokkos::View<long long* [3]> xs;
    NodeMap map;
    bool ties, walk;
    long nt;
    Kokkos::View<long*> count, chunk_off, chunk_need;
    Kokkos::View<long* [3]> out_i; ///< a, b, q
    Kokkos::View<double* [4]> out_d; ///< t, w0, w1, w2
    Kokkos::View<long*> out_t;       ///< triangle
    Kokkos::View<long*> wall_count;  ///< per triangle: crossed links from a fluid node into a wall node

    KOKKOS_INLINE_FUNCTION void operator()(const long ch) const
    {
        long pos = chunk_off(ch);
        const long lim = chunk_off(ch + 1);
        const long t1 = (ch + 1) * kChunk < nt ? (ch + 1) * kChunk : nt;
        for (long t = ch * kChunk; t < t1; ++t) triangle(t, pos, lim);
        chunk_need(ch) = pos - chunk_off(ch);
    }

    KOKKOS_INLINE_FUNCTION void emit(long t, long gx, long gy, long gz, int q, const int* c, double f, const double* w,
                                     long& pos, long& m, long& ws, long lim) const
    {
        const long a = map(gx, gy, gz), b = map(gx + c[0], gy + c[1], gz + c[2]);
        // A crossed link between an owned fluid node and a wall node has no second fluid end to
        // bounce between: skipped, and counted (the fluid's own wall treatment keeps that link).
        if ((a == -1 && b >= 0) || (b == -1 && a >= 0)) ++ws;
        if (a == -1 || b == -1 || (a == -2 && b == -2)) return;
        if (pos < lim) {
            out_i(pos, 0) = a;
            out_i(pos, 1) = b;
            out_i(pos, 2) = q;
            out_d(pos, 0) = f;
            for (int k = 0; k < 3; ++k) out_d(pos, 1 + k) = w[k];
            out_t(pos) = t;
        }
        ++pos;
        ++m;
    }

    KOKKOS_INLINE_FUNCTION void triangle(const long t, long& pos, const long lim) const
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
        // Links start at nodes [ceil(lo) - 1, floor(hi) + 1] along x and end within one plane of it.
        if (!map.reaches_slab(floor_fp(lo[0]) - 1, ceil_fp(hi[0]) + 1)) {
            count(t) = 0;
            wall_count(t) = 0;
            return;
        }
        const bool fast = ties && walk && hi[0] - lo[0] < kFastExtent && hi[1] - lo[1] < kFastExtent && hi[2] - lo[2] < kFastExtent;
        // fast path: vertices relative to the node O below the box (|R| < 2^27), the plane normal n
        // (|n| < 2^55) and the cross products X_e = R_e x R_e+1 of the edges' ends (|X| < 2^55)
        long O[3] = {0, 0, 0};
        long long R[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, n[3] = {0, 0, 0}, X[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
        bool narrow = false; // below 4 spacings and |n| < 2^40: locate() exact in 64 bits (|n.a| < 2^63)
        if (fast) {
            for (int d = 0; d < 3; ++d) O[d] = floor_fp(lo[d]);
            for (int k = 0; k < 3; ++k)
                for (int d = 0; d < 3; ++d) R[k][d] = V[k][d] - O[d] * kOne;
            const long long e1[3] = {R[1][0] - R[0][0], R[1][1] - R[0][1], R[1][2] - R[0][2]};
            const long long e2[3] = {R[2][0] - R[0][0], R[2][1] - R[0][1], R[2][2] - R[0][2]};
            n[0] = e1[1] * e2[2] - e1[2] * e2[1];
            n[1] = e1[2] * e2[0] - e1[0] * e2[2];
            n[2] = e1[0] * e2[1] - e1[1] * e2[0];
            narrow = hi[0] - lo[0] < (1LL << 18) && hi[1] - lo[1] < (1LL << 18) && hi[2] - lo[2] < (1LL << 18);
            for (int k = 0; k < 3; ++k) narrow = narrow && n[k] < (1LL << 40) && n[k] > -(1LL << 40);
            for (int e = 0; e < 3; ++e) {
                const long long* u = R[e];
                const long long* w2 = R[(e + 1) % 3];
                X[e][0] = u[1] * w2[2] - u[2] * w2[1];
                X[e][1] = u[2] * w2[0] - u[0] * w2[2];
                X[e][2] = u[0] * w2[1] - u[1] * w2[0];
            }
        }
        long m = 0, ws = 0;
        for (int q = 1; q <= 9; ++q) {
            const int c[3] = {d3q19::cx[q], d3q19::cy[q], d3q19::cz[q]};
            long r0[3], r1[3];
            for (int d = 0; d < 3; ++d) {
                // start nodes whose link [X, X + c] can reach the box: X_d in [lo - max(c,0), hi - min(c,0)]
                r0[d] = ceil_fp(lo[d] - (c[d] > 0 ? kOne : 0));
                r1[d] = floor_fp(hi[d] - (c[d] < 0 ? -kOne : 0));
            }
            if (!fast) {
                for (long gz = r0[2]; gz <= r1[2]; ++gz)
                    for (long gy = r0[1]; gy <= r1[1]; ++gy)
                        for (long gx = r0[0]; gx <= r1[0]; ++gx) {
                            const long long P[3] = {gx * kOne, gy * kOne, gz * kOne};
                            double f, w[3];
                            if (!segment_hits(V[0], V[1], V[2], P, c, ties, f, w)) continue;
                            emit(t, gx, gy, gz, q, c, f, w, pos, m, ws, lim);
                        }
                continue;
            }
            if (r0[0] > r1[0] || r0[1] > r1[1] || r0[2] > r1[2]) continue;
            const long long cn = c[0] * n[0] + c[1] * n[1] + c[2] * n[2];
            if (cn == 0) continue; // parallel to the link: the translated line misses it
            const int d0 = c[0] != 0 ? 0 : (c[1] != 0 ? 1 : 2), d1 = (d0 + 1) % 3, d2 = (d0 + 2) % 3;
            const long span = r1[d0] - r0[d0];
            // Representatives: X_d0 = base, the box's first plane along c. Along a line the
            // invariant I_d = X_d - c_d c_d0 X_d0 (d = d1, d2) is fixed; the triangle's points span
            // [min, max] of its vertices' values, so only lines with I_d there can meet it.
            long P0[3];
            P0[d0] = c[d0] > 0 ? r0[d0] : r1[d0];
            long lo12[2], hi12[2];
            for (int h = 0; h < 2; ++h) {
                const int d = h ? d2 : d1;
                const long long k = c[d] * c[d0];
                long long imin = V[0][d] - k * V[0][d0], imax = imin;
                for (int v = 1; v < 3; ++v) {
                    const long long I = V[v][d] - k * V[v][d0];
                    imin = I < imin ? I : imin;
                    imax = I > imax ? I : imax;
                }
                lo12[h] = ceil_fp(imin) + k * P0[d0];
                hi12[h] = floor_fp(imax) + k * P0[d0];
            }
            // Edge function of edge u -> w at node P (relative to O): E(P) = c . (u x w) + P . (c x (w - u)),
            // exact in 64 bits here; a zero takes the sign of the perturbation, lex(c x (w - u)).
            long long E0[3], G[3][3];
            int tie[3];
            for (int e = 0; e < 3; ++e) {
                const long long* u = R[e];
                const long long* w2 = R[(e + 1) % 3];
                const long long g[3] = {w2[0] - u[0], w2[1] - u[1], w2[2] - u[2]};
                E0[e] = c[0] * X[e][0] + c[1] * X[e][1] + c[2] * X[e][2];
                G[e][0] = c[1] * g[2] - c[2] * g[1];
                G[e][1] = c[2] * g[0] - c[0] * g[2];
                G[e][2] = c[0] * g[1] - c[1] * g[0];
                tie[e] = lex64(G[e][0], G[e][1], G[e][2]);
            }
            const int tie_side = lex64(n[0], n[1], n[2]);
            const double inv = 1.0 / double(cn), dncs = double(i128(cn) * kOne);
            for (long p2 = lo12[1]; p2 <= hi12[1]; ++p2)
                for (long p1 = lo12[0]; p1 <= hi12[0]; ++p1) {
                    P0[d1] = p1;
                    P0[d2] = p2;
                    const long long Pr[3] = {(P0[0] - O[0]) * kOne, (P0[1] - O[1]) * kOne, (P0[2] - O[2]) * kOne};
                    long long E[3];
                    int sg[3];
                    for (int e = 0; e < 3; ++e) {
                        E[e] = E0[e] + Pr[0] * G[e][0] + Pr[1] * G[e][1] + Pr[2] * G[e][2];
                        sg[e] = sgn64(E[e]) + int(E[e] == 0) * tie[e]; // branch-free
                    }
                    if ((sg[0] != sg[1]) | (sg[1] != sg[2])) continue;
                    long fl;
                    double f;
                    if (!(narrow ? locate<long long>(n, R[0], Pr, cn, tie_side, dncs, span, fl, f)
                                 : locate<i128>(n, R[0], Pr, cn, tie_side, dncs, span, fl, f)))
                        continue;
                    const long mm = fl;
                    const long P[3] = {P0[0] + mm * c[0], P0[1] + mm * c[1], P0[2] + mm * c[2]};
                    if (P[0] < r0[0] || P[0] > r1[0] || P[1] < r0[1] || P[1] > r1[1] || P[2] < r0[2] || P[2] > r1[2])
                        continue;
                    // segment_hits' weights from the (line-invariant) edge functions
                    const double w[3] = {double(E[1]) * inv, double(E[2]) * inv, double(E[0]) * inv};
                    emit(t, P[0], P[1], P[2], q, c, f, w, pos, m, ws, lim);
                }
        }
        count(t) = m;
        wall_count(t) = ws;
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


void LinkSearch::Impl::topology(const SurfaceMesh& mesh, Gather& g)
{
    if (tri_data == mesh.tri.data() && nv == mesh.nv && nt == mesh.nt && ncells == mesh.ncells &&
        vert_off == mesh.vert_off && tri_off == mesh.tri_off)
        return;
    check_mesh(mesh);
    tri_data = mesh.tri.data();
    nv = mesh.nv;
    nt = mesh.nt;
    ncells = mesh.ncells;
    vert_off = mesh.vert_off;
    tri_off = mesh.tri_off;
    // The unwrapping order of snap(): per cell, breadth-first over triangle edges from the first
    // unplaced vertex; each vertex is placed at the minimum image of its parent.
    order = Kokkos::View<long*>("fluid_membrane::unwrap_order", nv);
    parent = Kokkos::View<long*>("fluid_membrane::unwrap_parent", nv);
    cell_v = Kokkos::View<long*>("fluid_membrane::cell_vertices", ncells + 1);
    tri_cell = Kokkos::View<long*>("fluid_membrane::tri_cell", nt);
    auto tri = mesh.tri;
    std::vector<char> placed(nv, 0);
    std::vector<long> start, adj, queue;
    long pos = 0;
    for (long c = 0; c < ncells; ++c) {
        const long v0 = mesh.vert_off[c], v1 = mesh.vert_off[c + 1];
        cell_v(c) = pos;
        start.assign(v1 - v0 + 1, 0);
        for (long t = mesh.tri_off[c]; t < mesh.tri_off[c + 1]; ++t) {
            tri_cell(t) = c;
            for (int k = 0; k < 3; ++k) {
                const long v = tri(t, k);
                if (v >= v0 && v < v1) start[v - v0 + 1] += 2;
            }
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
            placed[r] = 1;
            parent(r) = -1;
            order(pos++) = r;
            queue.assign(1, r);
            for (std::size_t h = 0; h < queue.size(); ++h) {
                const long v = queue[h];
                for (long e = start[v - v0]; e < start[v - v0 + 1]; ++e) {
                    const long w = adj[e];
                    if (w < v0 || w >= v1 || placed[w]) continue;
                    placed[w] = 1;
                    parent(w) = v;
                    order(pos++) = w;
                    queue.push_back(w);
                }
            }
        }
    }
    cell_v(ncells) = pos;
    // vertex -> (triangle, corner), for the coupler's gather by vertex
    g.vt_start = Kokkos::View<long*>("fluid_membrane::vt_start", nv + 1);
    g.vt_list = Kokkos::View<long*>("fluid_membrane::vt_list", 3 * nt);
    for (long t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) ++g.vt_start(tri(t, k) + 1);
    for (long v = 0; v < nv; ++v) g.vt_start(v + 1) += g.vt_start(v);
    std::vector<long> fill(g.vt_start.data(), g.vt_start.data() + nv);
    for (long t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) g.vt_list(fill[tri(t, k)]++) = 3 * t + k;
    unwrapped = Kokkos::View<double* [3]>("fluid_membrane::unwrapped", nv);
    xs = Kokkos::View<long long* [3]>("fluid_membrane::snapped", nv);
    count = Kokkos::View<long*>("fluid_membrane::count", nt);
    offset = Kokkos::View<long*>("fluid_membrane::offset", nt + 1);
    lcount = Kokkos::View<long*>("fluid_membrane::line_count", nt);
    loffset = Kokkos::View<long*>("fluid_membrane::line_offset", nt + 1);
    g.tri_offset = offset;
    g.step = -2;
}

void LinkSearch::Impl::radix_sort(long n, long maxkey)
{
    // (key, src) pairs sorted in place of ent_key/ent_src (tmp_key/tmp_src the other buffers)
    grow(tmp_key, n, "fluid_membrane::entry_key_tmp");
    grow(tmp_src, n, "fluid_membrane::entry_src_tmp");
    grow(tmp_qd, n, "fluid_membrane::entry_qd_tmp");
    if (n < 2) return;
    int bits = 1;
    while (bits < 62 && (maxkey >> bits) != 0) ++bits;
    const int passes = (bits + 11) / 12, B = (bits + passes - 1) / passes;
    const long R = 1L << B;
    const long chunks = std::max(1L, std::min(64L, n / 8192));
    if (long(hist.extent(0)) < chunks || long(hist.extent(1)) < R)
        hist = Kokkos::View<long**>("fluid_membrane::radix_hist", std::max<long>(chunks, hist.extent(0)),
                                    std::max<long>(R, hist.extent(1)));
    for (int pass = 0; pass < passes; ++pass) {
        const int shift = pass * B;
        const auto ik = ent_key, is = ent_src, ok = tmp_key, os = tmp_src;
        const auto iq = ent_qd, oq = tmp_qd;
        const auto h = hist;
        Kokkos::parallel_for("fluid_membrane::radix_count", Kokkos::RangePolicy<ExecSpace>(0, chunks), KOKKOS_LAMBDA(const long c) {
            for (long d = 0; d < R; ++d) h(c, d) = 0;
            const long b = c * n / chunks, e = (c + 1) * n / chunks;
            for (long i = b; i < e; ++i) ++h(c, (ik(i) >> shift) & (R - 1));
        });
        Kokkos::fence();
        long acc = 0;
        for (long d = 0; d < R; ++d)
            for (long c = 0; c < chunks; ++c) {
                const long t = h(c, d);
                h(c, d) = acc;
                acc += t;
            }
        Kokkos::parallel_for("fluid_membrane::radix_scatter", Kokkos::RangePolicy<ExecSpace>(0, chunks), KOKKOS_LAMBDA(const long c) {
            const long b = c * n / chunks, e = (c + 1) * n / chunks;
            for (long i = b; i < e; ++i) {
                const long p = h(c, (ik(i) >> shift) & (R - 1))++;
                ok(p) = ik(i);
                os(p) = is(i);
                oq(p) = iq(i);
            }
        });
        Kokkos::fence();
        std::swap(ent_key, tmp_key);
        std::swap(ent_src, tmp_src);
        std::swap(ent_qd, tmp_qd);
    }
}

long LinkSearch::Impl::find(const SurfaceMesh& mesh, const LatticeLayout& layout, bool ties, bool walk)
{
    const NodeMap map = node_map(layout);
    const long nch = (nt + kChunk - 1) / kChunk;
    if (long(chunk_cap.size()) != nch) {
        chunk_cap.assign(nch, 8 * kChunk); // about 2.5 crossings per triangle at 0.4 dx^2 each
        chunk_off = Kokkos::View<long*>("fluid_membrane::chunk_offset", nch + 1);
        chunk_need = Kokkos::View<long*>("fluid_membrane::chunk_need", nch);
        chunk_off(0) = -1; // not laid out yet
    }
    for (int attempt = 0;; ++attempt) {
        if (chunk_off(0) != 0 || attempt > 0) {
            long acc = 0;
            for (long c = 0; c < nch; ++c) {
                chunk_off(c) = acc;
                acc += chunk_cap[c];
            }
            chunk_off(nch) = acc;
            if (long(st_i.extent(0)) < acc) {
                const long cap = acc + acc / 4;
                st_i = Kokkos::View<long* [3]>(Kokkos::view_alloc("fluid_membrane::staging_i", Kokkos::WithoutInitializing), cap);
                st_d = Kokkos::View<double* [4]>(Kokkos::view_alloc("fluid_membrane::staging_d", Kokkos::WithoutInitializing), cap);
                st_t = Kokkos::View<long*>(Kokkos::view_alloc("fluid_membrane::staging_t", Kokkos::WithoutInitializing), cap);
            }
        }
        if (long(wall_count.extent(0)) != nt) wall_count = Kokkos::View<long*>("fluid_membrane::wall_count", nt);
        LinkKernel k{mesh.tri, xs, map, ties, walk, nt, count, chunk_off, chunk_need, st_i, st_d, st_t, wall_count};
        Kokkos::parallel_for("fluid_membrane::find_links", Kokkos::RangePolicy<ExecSpace>(0, nch), k);
        Kokkos::fence();
        bool over = false;
        for (long c = 0; c < nch; ++c)
            if (chunk_need(c) > chunk_cap[c]) {
                chunk_cap[c] = chunk_need(c) + chunk_need(c) / 4 + 64;
                over = true;
            }
        if (!over) break;
    }
    const long total = prefix_sum(count, offset, nt);
    wall_skipped = 0; // an integer sum: the same for any order
    for (long t = 0; t < nt; ++t) wall_skipped += wall_count(t);
    if (long(cr_i.extent(0)) < total) {
        const long cap = total + total / 4 + 64;
        cr_i = Kokkos::View<long* [3]>(Kokkos::view_alloc("fluid_membrane::crossings_i", Kokkos::WithoutInitializing), cap);
        cr_d = Kokkos::View<double* [4]>(Kokkos::view_alloc("fluid_membrane::crossings_d", Kokkos::WithoutInitializing), cap);
        cr_t = Kokkos::View<long*>(Kokkos::view_alloc("fluid_membrane::crossings_t", Kokkos::WithoutInitializing), cap);
    }
    // the chunks' records, already in triangle order, side by side
    const auto co = chunk_off, cn = chunk_need, off = offset;
    const auto si = st_i, ci = cr_i;
    const auto sd = st_d, cd = cr_d;
    const auto stt = st_t, ct = cr_t;
    Kokkos::parallel_for("fluid_membrane::compact_links", Kokkos::RangePolicy<ExecSpace>(0, nch), KOKKOS_LAMBDA(const long c) {
        const long dst = off(c * kChunk);
        for (long p = 0; p < cn(c); ++p) {
            for (int k = 0; k < 3; ++k) ci(dst + p, k) = si(co(c) + p, k);
            for (int k = 0; k < 4; ++k) cd(dst + p, k) = sd(co(c) + p, k);
            ct(dst + p) = stt(co(c) + p);
        }
    });
    Kokkos::fence();
    return total;
}

LinkSearch::LinkSearch() : impl_(new Impl) {}
long LinkSearch::wall_links_skipped() const { return impl_->wall_skipped; }
LinkSearch::~LinkSearch() = default;

void LinkSearch::snap(const SurfaceMesh& mesh, const LatticeLayout& L)
{
    Impl& I = *impl_;
    I.topology(mesh, gather_);
    const double ext[3] = {double(L.nx_global), double(L.n[1]), double(L.n[2])};
    const bool per[3] = {L.periodic[0] && ext[0] > 0, L.periodic[1] && ext[1] > 0, L.periodic[2] && ext[2] > 0};
    const auto x = mesh.x;
    const auto u = I.unwrapped;
    const auto xs = I.xs;
    const auto order = I.order, parent = I.parent, cv = I.cell_v;
    const long nv = I.nv;
    long bad = nv; // lowest vertex with a bad coordinate
    Kokkos::parallel_reduce(
        "fluid_membrane::snap", Kokkos::RangePolicy<ExecSpace>(0, I.ncells),
        KOKKOS_LAMBDA(const long c, long& first) {
            // each vertex at the minimum image of its parent (placed before it in the order); the
            // cell's root wrapped into the box, so that a cell's travel along a periodic axis (the
            // membrane's positions are unwrapped) never leaves the fixed-point range. The shift is a
            // whole number of periods, exact in the fixed point: the same crossings.
            for (long i = cv(c); i < cv(c + 1); ++i) {
                const long w = order(i), p = parent(w);
                for (int d = 0; d < 3; ++d) {
                    double y = x(w, d);
                    if (per[d]) y -= ext[d] * (p >= 0 ? std::round((y - u(p, d)) / ext[d]) : std::floor(y / ext[d]));
                    u(w, d) = y;
                }
            }
            for (long i = cv(c); i < cv(c + 1); ++i) {
                const long v = order(i);
                for (int d = 0; d < 3; ++d) {
                    const double y = u(v, d);
                    if (!std::isfinite(y) || std::abs(y) >= kMaxCoord) {
                        if (v < first) first = v;
                        break;
                    }
                    xs(v, d) = std::llround(y * double(kOne));
                }
            }
        },
        Kokkos::Min<long>(bad));
    if (bad < nv)
        for (int d = 0; d < 3; ++d) {
            const double p = u(bad, d);
            if (!std::isfinite(p))
                throw Error("fluid_membrane: vertex " + std::to_string(bad) + " has a non-finite coordinate");
            if (std::abs(p) >= kMaxCoord)
                throw Error("fluid_membrane: vertex " + std::to_string(bad) + " at node coordinate " + std::to_string(p) +
                            " is beyond the link search's fixed-point range (|X| < " + std::to_string(long(kMaxCoord)) +
                            " node spacings, cells wrapped into the box along periodic axes); the lattice is too large for it");
        }
    I.snapped = true;
}

std::vector<Crossing> LinkSearch::crossings(const SurfaceMesh& mesh, const LatticeLayout& layout, const SearchOptions& opt)
{
    Impl& I = *impl_;
    if (!I.snapped) snap(mesh, layout);
    const long total = I.find(mesh, layout, opt.symbolic_ties, opt.line_walk);
    std::vector<Crossing> out(total);
    for (long p = 0; p < total; ++p) {
        Crossing& c = out[p];
        c.a = I.cr_i(p, 0);
        c.b = I.cr_i(p, 1);
        c.q = int(I.cr_i(p, 2));
        c.t = I.cr_d(p, 0);
        c.tri = I.cr_t(p);
        for (int k = 0; k < 3; ++k) c.w[k] = I.cr_d(p, 1 + k);
    }
    return out;
}

long LinkSearch::build_links(const SurfaceMesh& mesh, const LatticeLayout& layout, LinkSet& links, long step)
{
    Impl& I = *impl_;
    if (!I.snapped) snap(mesh, layout);
    const long total = I.find(mesh, layout, true);
    // Directed links: crossing k gives (a, q) as entry 2k and (b, opp q) as entry 2k + 1, where owned.
    grow(I.ent_key, 2 * total, "fluid_membrane::entry_key");
    grow(I.ent_src, 2 * total, "fluid_membrane::entry_src");
    grow(I.ent_qd, 2 * total, "fluid_membrane::entry_qd");
    grow(gather_.entry_link, 2 * total, "fluid_membrane::entry_link");
    grow(gather_.entry_far, 2 * total, "fluid_membrane::entry_far");
    const auto cri = I.cr_i;
    const auto crd = I.cr_d;
    const auto crt = I.cr_t;
    const auto key = I.ent_key, src = I.ent_src, el = gather_.entry_link, efar = gather_.entry_far;
    const auto eqd = I.ent_qd;
    long ne = 0;
    Kokkos::parallel_scan("fluid_membrane::directed", Kokkos::RangePolicy<ExecSpace>(0, 2 * total),
                          KOKKOS_LAMBDA(const long e, long& acc, const bool final) {
                              const long k = e / 2;
                              const long node = cri(k, e % 2);
                              if (final) {
                                  el(e) = -1;
                                  efar(e) = -1;
                              }
                              if (node < 0) return;
                              if (final) {
                                  const int q = int(cri(k, 2));
                                  key(acc) = node * 32 + (e % 2 ? d3q19::opposite(q) : q);
                                  src(acc) = e;
                                  eqd(acc) = e % 2 ? 1.0 - crd(k, 0) : crd(k, 0);
                              }
                              ++acc;
                          },
                          ne);
    Kokkos::fence();
    I.radix_sort(ne, std::max(1L, layout.nodes()) * 32);
    const auto skey = I.ent_key, ssrc = I.ent_src;
    const auto sqd = I.ent_qd;
    // nearest crossing per (node, q): the smallest (fraction, triangle) of each run of equal keys
    if (long(links.node.extent(0)) < ne) {
        const long cap = std::max<long>(ne, long(1.25 * ne) + 16);
        links.node = Kokkos::View<long*>("fluid_membrane::link_node", cap);
        links.q = Kokkos::View<int*>("fluid_membrane::link_q", cap);
        links.qd = Kokkos::View<double*>("fluid_membrane::link_qd", cap);
        links.uw = Vec3View("fluid_membrane::link_uw", cap);
        links.momentum = Vec3View("fluid_membrane::link_momentum", cap);
        links.vert = Kokkos::View<int* [3]>("fluid_membrane::link_vert", cap);
        links.wgt = Vec3View("fluid_membrane::link_wgt", cap);
        links.vert_far = Kokkos::View<int* [3]>("fluid_membrane::link_vert_far", cap);
        links.wgt_far = Vec3View("fluid_membrane::link_wgt_far", cap);
    }
    const auto tri = mesh.tri;
    const auto V = mesh.v;
    const bool vel = mesh.v.extent(0) > 0;
    const auto lnode = links.node;
    const auto lq = links.q;
    const auto lqd = links.qd;
    const auto luw = links.uw;
    const auto lm = links.momentum;
    const auto lv = links.vert;
    const auto lw = links.wgt;
    const auto lvf = links.vert_far;
    const auto lwf = links.wgt_far;
    grow(gather_.link_entry, ne, "fluid_membrane::link_entry");
    grow(gather_.link_far, ne, "fluid_membrane::link_far");
    const auto le = gather_.link_entry;
    const auto lfar = gather_.link_far;
    const auto ef = gather_.entry_far;
    long n = 0;
    Kokkos::parallel_scan(
        "fluid_membrane::nearest", Kokkos::RangePolicy<ExecSpace>(0, ne), KOKKOS_LAMBDA(const long i, long& acc, const bool final) {
            const long kk = skey(i);
            if (i > 0 && skey(i - 1) == kk) return;
            if (final) {
                // reads in key order only (the fraction travels with the key); a tie of fractions
                // is decided by the triangle
                long best = ssrc(i);
                double bq = sqd(i);
                // the farthest crossing: the one the reverse link (x + c_q, opp q) takes as its
                // nearest, chosen by the same rule on the fraction seen from x + c_q
                long far = best;
                double fq = best % 2 ? crd(best / 2, 0) : 1.0 - crd(best / 2, 0);
                for (long j = i + 1; j < ne && skey(j) == kk; ++j) {
                    const long e = ssrc(j);
                    const double qd = sqd(j);
                    if (qd < bq || (qd == bq && crt(e / 2) < crt(best / 2))) {
                        best = e;
                        bq = qd;
                    }
                    const double oq = e % 2 ? crd(e / 2, 0) : 1.0 - crd(e / 2, 0);
                    if (oq < fq || (oq == fq && crt(e / 2) < crt(far / 2))) {
                        far = e;
                        fq = oq;
                    }
                }
                const long l = acc;
                el(best) = l;
                le(l) = best;
                lfar(l) = far;
                if (far != best) ef(far) = l;
                lnode(l) = kk >> 5;
                lq(l) = int(kk & 31);
                lqd(l) = bq;
            }
            ++acc;
        },
        n);
    Kokkos::fence();
    // the rest of each link from its crossing, in link order: the 18 values of a link written
    // sequentially, the crossing's (one record of 4 doubles) read where it lies (reads overlap;
    // scattered writes, in crossing order, cost a cache line each)
    Kokkos::parallel_for(
        "fluid_membrane::link_fill", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const long l) {
            const long c = le(l) / 2, t = crt(c);
            const long cf = lfar(l) / 2, tf = crt(cf);
            double u[3] = {0, 0, 0}, uf[3] = {0, 0, 0};
            for (int k = 0; k < 3; ++k) {
                const int v = tri(t, k), vf = tri(tf, k);
                lv(l, k) = v;
                lw(l, k) = crd(c, 1 + k);
                lvf(l, k) = vf;
                lwf(l, k) = crd(cf, 1 + k);
                if (vel)
                    for (int x = 0; x < 3; ++x) {
                        u[x] += crd(c, 1 + k) * V(v, x);
                        uf[x] += crd(cf, 1 + k) * V(vf, x);
                    }
            }
            for (int x = 0; x < 3; ++x) {
                luw(l, x) = 0.5 * (u[x] + uf[x]); // = u[x] exactly for one sheet
                lm(l, x) = 0.0;
            }
        });
    Kokkos::fence();
    links.n = n;
    links.step = step;
    gather_.crossing = I.cr_d;
    gather_.step = step;
    return n;
}


std::vector<Crossing> find_crossings(const SurfaceMesh& mesh, const LatticeLayout& layout, const SearchOptions& opt)
{
    check_mesh(mesh);
    node_map(layout);
    LinkSearch s;
    s.snap(mesh, layout);
    std::vector<Crossing> out = s.crossings(mesh, layout, opt);
    std::sort(out.begin(), out.end(), crossing_less);
    return out;
}

long build_links(const SurfaceMesh& mesh, const LatticeLayout& layout, LinkSet& links, long step)
{
    check_mesh(mesh);
    node_map(layout);
    LinkSearch s;
    s.snap(mesh, layout);
    return s.build_links(mesh, layout, links, step);
}

long build_links(const std::vector<Crossing>& cr, const SurfaceMesh& mesh, LinkSet& links, long step)
{
    struct Directed {
        long node;
        int q;
        double qd;
        long k; ///< crossing index
        bool from_a; ///< the directed link starts at the crossing's node a
    };
    std::vector<Directed> d;
    d.reserve(2 * cr.size());
    for (long k = 0; k < long(cr.size()); ++k) {
        if (cr[k].a >= 0) d.push_back({cr[k].a, cr[k].q, cr[k].t, k, true});
        if (cr[k].b >= 0) d.push_back({cr[k].b, d3q19::opposite(cr[k].q), 1.0 - cr[k].t, k, false});
    }
    std::sort(d.begin(), d.end(), [&](const Directed& x, const Directed& y) {
        if (x.node != y.node) return x.node < y.node;
        if (x.q != y.q) return x.q < y.q;
        if (x.qd != y.qd) return x.qd < y.qd;
        return cr[x.k].tri < cr[y.k].tri;
    });
    // nearest crossing per (node, q): the first of each group; the farthest: the nearest seen from
    // the other end (fraction 1 - qd, then triangle), which the reverse link takes
    std::vector<long> keep, far;
    for (long i = 0; i < long(d.size()); ++i) {
        if (i == 0 || d[i].node != d[i - 1].node || d[i].q != d[i - 1].q) {
            keep.push_back(i);
            far.push_back(i);
        }
        long& f = far.back();
        const double oq = d[i].from_a ? 1.0 - cr[d[i].k].t : cr[d[i].k].t;
        const double of = d[f].from_a ? 1.0 - cr[d[f].k].t : cr[d[f].k].t;
        if (oq < of || (oq == of && cr[d[i].k].tri < cr[d[f].k].tri)) f = i;
    }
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
        links.vert_far = Kokkos::View<int* [3]>("fluid_membrane::link_vert_far", cap);
        links.wgt_far = Vec3View("fluid_membrane::link_wgt_far", cap);
    }
    const bool vel = mesh.v.extent(0) > 0;
    for (long l = 0; l < n; ++l) {
        const Directed& e = d[keep[l]];
        const Crossing& c = cr[e.k];
        const Crossing& cf = cr[d[far[l]].k];
        links.node(l) = e.node;
        links.q(l) = e.q;
        links.qd(l) = e.qd;
        double u[3] = {0, 0, 0}, uf[3] = {0, 0, 0};
        for (int k = 0; k < 3; ++k) {
            const int v = mesh.tri(c.tri, k), vf = mesh.tri(cf.tri, k);
            links.vert(l, k) = v;
            links.wgt(l, k) = c.w[k];
            links.vert_far(l, k) = vf;
            links.wgt_far(l, k) = cf.w[k];
            if (vel)
                for (int x = 0; x < 3; ++x) {
                    u[x] += c.w[k] * mesh.v(v, x);
                    uf[x] += cf.w[k] * mesh.v(vf, x);
                }
        }
        for (int x = 0; x < 3; ++x) {
            links.uw(l, x) = 0.5 * (u[x] + uf[x]);
            links.momentum(l, x) = 0.0;
        }
    }
    links.n = n;
    links.step = step;
    return n;
}


} // namespace hemoscale::fluid_membrane

// hemoscale — coupling/fluid_membrane/inside_flags.cpp
/// \file
/// \brief The inside/outside flag of every node (which cell's interior holds it, -1 outside), from
/// the crossings of the lattice's x-lines with the cells' triangles: exact, as the link search.
#include "link_search_impl.hpp"

#include <algorithm>

namespace hemoscale::fluid_membrane {

using namespace detail;

long LinkSearch::inside_flags(const SurfaceMesh& mesh, const LatticeLayout& layout, Kokkos::View<int*> flag,
                              Kokkos::View<int*> old, long* swept)
{
    Impl& I = *impl_;
    if (!I.snapped) snap(mesh, layout);
    const NodeMap map = node_map(layout);
    if (long(flag.extent(0)) != layout.nodes())
        throw Error("fluid_membrane::inside_flags: the flag view has " + std::to_string(flag.extent(0)) +
                    " entries, the layout " + std::to_string(layout.nodes()) + " nodes");
    const bool keep_old = old.extent(0) > 0;
    if (keep_old && old.extent(0) != flag.extent(0))
        throw Error("fluid_membrane::inside_flags: the previous flags' view differs in size from the flags'");
    const auto xs = I.xs;
    const auto tri = mesh.tri;
    const auto tcell = I.tri_cell;
    const long nt = I.nt;
    // x-line crossings per triangle: line (J, K) in unwrapped node coordinates and the first node
    // beyond the crossing, i0 = ceil(x_c) (a node exactly on the plane lies beyond: delta_x > 0).
    const auto count = I.lcount, offset = I.loffset;
    auto pass = [&](bool fill, Kokkos::View<long* [4]> rec) {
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
                            rec(pos, 0) = tcell(t);
                            rec(pos, 1) = j;
                            rec(pos, 2) = k;
                            rec(pos, 3) = long(q0);
                            ++pos;
                        }
                        ++m;
                    }
                if (!fill) count(t) = m;
            });
        Kokkos::fence();
    };
    pass(false, {});
    const long total = prefix_sum(count, offset, nt);
    if (long(I.lrec.extent(0)) < total)
        I.lrec = Kokkos::View<long* [4]>(Kokkos::view_alloc("fluid_membrane::line_rec", Kokkos::WithoutInitializing),
                                         total + total / 4 + 64);
    pass(true, I.lrec);
    // Bucket the records by the lattice line they lie on (wrapped along periodic axes; lines outside
    // the lattice go to the last bucket, checked for closure only), sorted within each line by
    // (cell, k, j, i0): the order the flags are filled in is that of the records' values alone.
    const long n0 = layout.n[0], n1 = layout.n[1], n2 = layout.n[2], nl = n1 * n2;
    const bool py = layout.periodic[1], pz = layout.periodic[2];
    grow(I.bcount, nl + 2, "fluid_membrane::line_bucket_count");
    grow(I.bstart, nl + 2, "fluid_membrane::line_bucket_start");
    grow(I.bcursor, nl + 2, "fluid_membrane::line_bucket_cursor");
    grow(I.brec, total, "fluid_membrane::line_bucket_rec");
    const auto rec = I.lrec;
    const auto bc = I.bcount, bs = I.bstart, cur = I.bcursor, br = I.brec;
    auto line_of = [=] KOKKOS_FUNCTION(const long p) -> long {
        long j = rec(p, 1), k = rec(p, 2);
        if (py) j = ((j % n1) + n1) % n1;
        else if (j < 0 || j >= n1) return nl;
        if (pz) k = ((k % n2) + n2) % n2;
        else if (k < 0 || k >= n2) return nl;
        return k * n1 + j;
    };
    Kokkos::parallel_for("fluid_membrane::line_bucket_zero", Kokkos::RangePolicy<ExecSpace>(0, nl + 1),
                         KOKKOS_LAMBDA(const long b) { bc(b) = 0; });
    Kokkos::fence();
    Kokkos::parallel_for("fluid_membrane::line_bucket_count", Kokkos::RangePolicy<ExecSpace>(0, total),
                         KOKKOS_LAMBDA(const long p) { Kokkos::atomic_increment(&bc(line_of(p))); });
    Kokkos::fence();
    prefix_sum(I.bcount, I.bstart, nl + 1);
    Kokkos::deep_copy(Kokkos::subview(I.bcursor, std::make_pair(0L, nl + 1)), Kokkos::subview(I.bstart, std::make_pair(0L, nl + 1)));
    Kokkos::parallel_for("fluid_membrane::line_bucket_fill", Kokkos::RangePolicy<ExecSpace>(0, total),
                         KOKKOS_LAMBDA(const long p) { br(Kokkos::atomic_fetch_add(&cur(line_of(p)), 1L)) = p; });
    Kokkos::fence();
    auto less = [=] KOKKOS_FUNCTION(const long x, const long y) {
        for (int f = 0; f < 4; ++f) {
            const int g = f == 0 ? 0 : (f == 1 ? 2 : (f == 2 ? 1 : 3)); // cell, k, j, i0
            if (rec(x, g) != rec(y, g)) return rec(x, g) < rec(y, g);
        }
        return false;
    };
    Kokkos::parallel_for("fluid_membrane::line_bucket_sort", Kokkos::RangePolicy<ExecSpace>(0, nl),
                         KOKKOS_LAMBDA(const long b) {
                             for (long i = bs(b) + 1; i < bs(b + 1); ++i) {
                                 const long v = br(i);
                                 long j = i;
                                 for (; j > bs(b) && less(v, br(j - 1)); --j) br(j) = br(j - 1);
                                 br(j) = v;
                             }
                         });
    Kokkos::fence();
    // Per line: the previous flags, the spans between pairs of crossings of each cell, the overlaps
    // (a node inside a cell of higher index than its flag's), the nodes that changed side.
    long overlaps = 0, odd = 0, nswept = 0;
    Kokkos::parallel_reduce(
        "fluid_membrane::line_flags", Kokkos::RangePolicy<ExecSpace>(0, nl),
        KOKKOS_LAMBDA(const long b, long& ov, long& od, long& sw) {
            const long base = b * n0;
            if (keep_old)
                for (long i = 0; i < n0; ++i) old(base + i) = flag(base + i);
            for (long i = 0; i < n0; ++i) flag(base + i) = -1;
            for (long g = bs(b); g < bs(b + 1);) {
                const long r0 = br(g);
                long e = g;
                while (e < bs(b + 1) && rec(br(e), 0) == rec(r0, 0) && rec(br(e), 1) == rec(r0, 1) &&
                       rec(br(e), 2) == rec(r0, 2))
                    ++e;
                if ((e - g) % 2 != 0) {
                    ++od;
                    g = e;
                    continue;
                }
                const int cell = int(rec(r0, 0));
                for (long p = g; p < e; p += 2)
                    for (long i = rec(br(p), 3); i < rec(br(p + 1), 3); ++i) {
                        const long c = map(i, rec(r0, 1), rec(r0, 2));
                        if (c < 0) continue;
                        if (flag(c) >= 0 && flag(c) != cell) ++ov;
                        else if (flag(c) < 0) flag(c) = cell;
                    }
                g = e;
            }
            if (keep_old)
                for (long i = 0; i < n0; ++i) sw += old(base + i) != flag(base + i) ? 1 : 0;
        },
        overlaps, odd, nswept);
    Kokkos::fence();
    // lines outside the lattice: closure only
    {
        std::vector<std::array<long, 4>> out;
        for (long i = I.bstart(nl); i < I.bstart(nl + 1); ++i) {
            const long p = I.brec(i);
            out.push_back({rec(p, 0), rec(p, 2), rec(p, 1), rec(p, 3)});
        }
        std::sort(out.begin(), out.end());
        for (std::size_t g = 0; g < out.size();) {
            std::size_t e = g;
            while (e < out.size() && out[e][0] == out[g][0] && out[e][1] == out[g][1] && out[e][2] == out[g][2]) ++e;
            odd += (e - g) % 2;
            g = e;
        }
    }
    if (odd > 0) {
        // the first open line in (cell, k, j) order, named as before
        std::vector<std::array<long, 4>> all(total);
        for (long p = 0; p < total; ++p) all[p] = {rec(p, 0), rec(p, 2), rec(p, 1), rec(p, 3)};
        std::sort(all.begin(), all.end());
        for (std::size_t g = 0; g < all.size();) {
            std::size_t e = g;
            while (e < all.size() && all[e][0] == all[g][0] && all[e][1] == all[g][1] && all[e][2] == all[g][2]) ++e;
            if ((e - g) % 2 != 0)
                throw Error("fluid_membrane: cell " + std::to_string(all[g][0]) + " is not closed (the lattice line y = " +
                            std::to_string(all[g][2]) + ", z = " + std::to_string(all[g][1]) + " crosses it " +
                            std::to_string(e - g) + " times); every cell must be a closed triangulated surface");
            g = e;
        }
    }
    if (swept) *swept = keep_old ? nswept : 0;
    return overlaps;
}

long inside_flags(const SurfaceMesh& mesh, const LatticeLayout& layout, Kokkos::View<int*> flag)
{
    check_mesh(mesh);
    node_map(layout);
    if (long(flag.extent(0)) != layout.nodes())
        throw Error("fluid_membrane::inside_flags: the flag view has " + std::to_string(flag.extent(0)) +
                    " entries, the layout " + std::to_string(layout.nodes()) + " nodes");
    LinkSearch s;
    s.snap(mesh, layout);
    return s.inside_flags(mesh, layout, flag);
}

} // namespace hemoscale::fluid_membrane

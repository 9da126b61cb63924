// hemoscale — coupling/fluid_membrane/link_search_impl.hpp
/// \file
/// \brief The link search's state and the helpers its two halves share: link_search.cpp (the
/// crossings and the link set) and inside_flags.cpp (the inside/outside flags). Internal to
/// coupling/fluid_membrane.
#pragma once

#include "link_search.hpp"
#include "exact_geometry.hpp"

#include "core/error.hpp"

#include <string>
#include <vector>

namespace hemoscale::fluid_membrane {

namespace detail {

using namespace exact;

void check_mesh(const SurfaceMesh& mesh);

/// Compact local index of unwrapped global node (gx, gy, gz): -1 outside the lattice or solid, -2
/// owned by another rank.
struct NodeMap {
    long nxg, x0, n0, n1, n2;
    bool px, py, pz;
    MaskView solid;
    KOKKOS_INLINE_FUNCTION long operator()(long gx, long gy, long gz) const
    {
        // (the remainders only off the lattice: a node inside needs none)
        if (gx < 0 || gx >= nxg) {
            if (!px) return -1;
            gx = ((gx % nxg) + nxg) % nxg;
        }
        if (gy < 0 || gy >= n1) {
            if (!py) return -1;
            gy = ((gy % n1) + n1) % n1;
        }
        if (gz < 0 || gz >= n2) {
            if (!pz) return -1;
            gz = ((gz % n2) + n2) % n2;
        }
        const long i = gx - x0;
        if (i < 0 || i >= n0) return -2;
        const long c = (gz * n1 + gy) * n0 + i;
        if (solid.extent(0) > 0 && solid(c)) return -1;
        return c;
    }

    /// Whether unwrapped node planes [a, b] along x hold a plane of this rank's slab: a triangle whose
    /// links reach none of them emits nothing (every end -2 or -1), so its search is skipped.
    KOKKOS_INLINE_FUNCTION bool reaches_slab(long a, long b) const
    {
        if (n0 >= nxg || b - a + 1 >= nxg) return true;
        if (px) {
            const long s = ((a % nxg) + nxg) % nxg;
            b = s + (b - a);
            a = s;
        }
        // the slab [x0, x0 + n0) and its periodic image one lattice length up
        return (a < x0 + n0 && b >= x0) || (px && a < x0 + n0 + nxg && b >= x0 + nxg);
    }
};

inline NodeMap node_map(const LatticeLayout& L)
{
    if (L.n[0] <= 0 || L.n[1] <= 0 || L.n[2] <= 0 || L.nx_global < L.n[0])
        throw Error("fluid_membrane: the lattice layout is empty or inconsistent (n = " + std::to_string(L.n[0]) + " x " +
                    std::to_string(L.n[1]) + " x " + std::to_string(L.n[2]) + ", nx_global " +
                    std::to_string(L.nx_global) + ")");
    if (L.solid.extent(0) != 0 && long(L.solid.extent(0)) != L.nodes())
        throw Error("fluid_membrane: the layout's solid mask does not cover its nodes");
    return {L.nx_global, L.x_offset, L.n[0], L.n[1], L.n[2], L.periodic[0], L.periodic[1], L.periodic[2], L.solid};
}

/// Grow a view (contents not kept) to at least n entries.
template <class V>
void grow(V& v, long n, const char* label)
{
    if (long(v.extent(0)) >= n) return;
    v = V(Kokkos::view_alloc(std::string(label), Kokkos::WithoutInitializing), n + n / 4 + 64);
}

/// Exclusive prefix sum of count[0, n) into offset[0, n]; returns the total.
long prefix_sum(const Kokkos::View<long*>& count, const Kokkos::View<long*>& offset, long n);

} // namespace detail

struct LinkSearch::Impl {
    // topology (cached)
    const int* tri_data = nullptr;
    long nv = -1, nt = -1, ncells = -1;
    std::vector<int> vert_off, tri_off;
    Kokkos::View<long*> order, parent, tri_cell, cell_v; ///< cell_v: each cell's range in order
    // per step
    Kokkos::View<double* [3]> unwrapped;
    Kokkos::View<long long* [3]> xs;
    bool snapped = false;
    // links
    Kokkos::View<long*> count, offset, wall_count;
    long wall_skipped = 0; ///< crossed fluid-wall links of the last find (this rank's fluid ends)
    Kokkos::View<long* [3]> cr_i;
    Kokkos::View<double* [4]> cr_d;
    Kokkos::View<long*> cr_t;
    Kokkos::View<long*> ent_key, ent_src, tmp_key, tmp_src;
    Kokkos::View<double*> ent_qd, tmp_qd; ///< the entry's fraction from its node, carried by the sort
    std::vector<long> chunk_cap;            ///< staging capacity per chunk of triangles
    Kokkos::View<long*> chunk_off, chunk_need;
    Kokkos::View<long* [3]> st_i;
    Kokkos::View<double* [4]> st_d;
    Kokkos::View<long*> st_t;
    Kokkos::View<long**> hist;
    // inside flags
    Kokkos::View<long*> lcount, loffset;
    Kokkos::View<long* [4]> lrec; ///< cell, j, k, i0
    Kokkos::View<long*> bcount, bstart, bcursor, brec;

    void topology(const SurfaceMesh& mesh, Gather& g);
    /// Stable LSD radix sort of the records (ent_key, ent_src, ent_qd)[0, n) by key (fixed chunking: the
    /// result is unique).
    void radix_sort(long n, long maxkey);
    long find(const SurfaceMesh& mesh, const LatticeLayout& layout, bool ties, bool walk = true);
};

} // namespace hemoscale::fluid_membrane

// hemoscale — coupling/fluid_membrane/link_search.hpp
/// \file
/// \brief Lattice links cut by closed triangulated surfaces (the link set of the paper's Fluid-RBC
/// coupling, eqn:fsi1, eqn:fsi2) and the inside/outside flag of every node.
///
/// **Exact, watertight predicates.** Vertex positions (node coordinates) are snapped to a fixed-point
/// grid of 2^-16 lattice spacings; every decision (does the line of a link pass through a triangle,
/// are the link's two end nodes on opposite sides of its plane, on which side of a cell is a node) is
/// a sign of an integer determinant evaluated exactly in 128-bit arithmetic. Ties (a line exactly
/// through an edge or a vertex, a node exactly on a plane) are broken by one symbolic perturbation
/// of the whole lattice, the translation by delta = eps (1, eps, eps^2) (eps -> 0+): the answer is
/// the exact answer for that translated lattice, so a link through a shared edge or vertex of a
/// closed mesh counts exactly once, every lattice line crosses a closed cell an even number of times,
/// and the inside flags agree with the link crossings (a flag changes along a link iff the link
/// crosses the cell an odd number of times). Triangles parallel to a link direction are never
/// crossed by it (the translated line misses them). The snapping moves vertices by at most 2^-17 dx;
/// the fractions qd and the weights are computed from the snapped positions, so all outputs agree.
///
/// **Binning.** Each triangle visits only the lattice nodes of its own bounding box (grown by one
/// link); no global search.
///
/// **Determinism.** Triangles are processed in parallel in fixed chunks (128 triangles, each chunk
/// in triangle order) and laid side by side in triangle order, then sorted by (node, q) with a
/// stable radix sort (fixed chunking) and the nearest crossing (fraction, then triangle) kept per
/// directed link: the same links in the same order for any thread count.
///
/// **Cost.** Per triangle and pair direction the search walks the lattice lines parallel to c_q
/// through the triangle's box (an exact 64-bit line test, the same sign decisions as the full
/// test), finds the one link of a hit line whose end nodes lie on opposite sides of the plane, and
/// runs the exact 128-bit test on that link only. `LinkSearch` keeps every buffer and the cells'
/// unwrapping order between steps (no per-step allocation once the capacity is reached).
#pragma once
#include "core/seams.hpp"

#include <memory>
#include <vector>

namespace hemoscale::fluid_membrane {

/// One crossing of an undirected lattice link (start node + c_q, q one of the pair heads 1..9) with
/// one triangle, before the nearest crossing is selected. Node indices are compact local indices
/// (LatticeLayout::index), -2 when the end node is owned by another rank.
struct Crossing {
    long a = -1, b = -1;   ///< start node x and end node x + c_q
    int q = 0;             ///< pair head 1..9
    double t = 0.0;        ///< fraction of the link from a to the crossing, in [0, 1]
    long tri = -1;         ///< triangle index
    double w[3] = {0, 0, 0}; ///< barycentric weights of the triangle's vertices at the crossing
};

struct SearchOptions {
    /// false: zero edge functions count as hits in every triangle (the naive inclusive test, which
    /// counts a link through a shared edge twice). For the negative control of the tests only.
    bool symbolic_ties = true;
    /// false: test every link of each triangle's box exactly (the reference the line walk must
    /// reproduce bit for bit; for the tests).
    bool line_walk = true;
};

/// Every crossing of a lattice link (both end nodes fluid, at least one owned) with a triangle of
/// `mesh`, sorted by (a, b, q, t, tri). Throws Error for vertex coordinates beyond the fixed-point
/// range (|X| >= 2^14 node spacings) or non-finite.
std::vector<Crossing> find_crossings(const SurfaceMesh& mesh, const LatticeLayout& layout,
                                     const SearchOptions& opt = {});

/// The link set: for each directed link (owned fluid node x, direction q) the nearest crossing from
/// x, with qd = its fraction, vert/wgt = the triangle's vertices and weights, vert_far/wgt_far the
/// crossing nearest x + c_q (the same unless the link crosses two or more sheets), uw = the mean of
/// the vertex velocities interpolated at the two (zero when mesh.v is empty): a link and its reverse
/// carry the same uw, so their wall terms cancel. Sorted by (node, q); views are grown when needed,
/// `momentum` is sized with them and zeroed. Returns the number of links (links.n).
long build_links(const SurfaceMesh& mesh, const LatticeLayout& layout, LinkSet& links, long step = -1);

/// The same from precomputed crossings (so a caller can inspect both).
long build_links(const std::vector<Crossing>& crossings, const SurfaceMesh& mesh, LinkSet& links, long step = -1);

/// Inside flag of every owned node: the index of the cell containing it, -1 outside every cell, by
/// the parity of the exact crossings along the x lattice line through the node (same predicates and
/// perturbation as the links). A node inside several (overlapping) cells gets the lowest index; the
/// return value counts such nodes. Throws Error when a cell is not closed (odd crossing count on a
/// line). Solid nodes get -1.
long inside_flags(const SurfaceMesh& mesh, const LatticeLayout& layout, Kokkos::View<int*> flag);

/// The search with its buffers kept between calls (the coupler holds one). Call snap() once per
/// set of vertex positions, then build_links() and/or inside_flags(); the results are those of the
/// free functions above, bit for bit.
class LinkSearch {
public:
    LinkSearch();
    ~LinkSearch();
    LinkSearch(const LinkSearch&) = delete;
    LinkSearch& operator=(const LinkSearch&) = delete;
    /// Snap the vertices (unwrapped per cell) to the fixed-point grid. The mesh's topology (cells,
    /// triangles) is checked and cached at the first call and whenever it changes.
    void snap(const SurfaceMesh& mesh, const LatticeLayout& layout);
    long build_links(const SurfaceMesh& mesh, const LatticeLayout& layout, LinkSet& links, long step = -1);
    /// Crossed links of the last build between a fluid node of this rank and a wall node: no second
    /// fluid end, so not in the link set (the fluid's wall treatment bounces them off the wall).
    long wall_links_skipped() const;
    /// As the free function; with `old` (same extent) the previous flags are copied there first and
    /// `*swept` receives the number of nodes whose flag changed.
    long inside_flags(const SurfaceMesh& mesh, const LatticeLayout& layout, Kokkos::View<int*> flag,
                      Kokkos::View<int*> old = {}, long* swept = nullptr);
    /// Crossings of the snapped vertices, unsorted (triangle order), for find_crossings.
    std::vector<Crossing> crossings(const SurfaceMesh& mesh, const LatticeLayout& layout, const SearchOptions& opt);

    /// For a gather by vertex after build_links(): vertex v's incident (triangle t, corner a) pairs
    /// are vt_list[vt_start[v], vt_start[v+1]) as 3 t + a; triangle t's crossings are
    /// [tri_offset[t], tri_offset[t+1]) and crossing k's directed links 2k (from a) and 2k+1 (from
    /// b) are links entry_link[2k], entry_link[2k+1] (-1: not a link of the set).
    struct Gather {
        Kokkos::View<long*> vt_start, vt_list, tri_offset, entry_link;
        Kokkos::View<long*> link_entry;     ///< the inverse: link l's entry (2k or 2k + 1)
        /// link l's farthest crossing's entry (= link_entry unless the link crosses two sheets), and
        /// per entry the link whose farthest crossing it is where that differs from its nearest (-1)
        Kokkos::View<long*> link_far, entry_far;
        Kokkos::View<double* [4]> crossing; ///< crossing k's fraction and weights (t, w0, w1, w2)
        long step = -2; ///< LinkSet::step of the build they describe
    };
    const Gather& gather() const { return gather_; }
    /// The last build's links serve `step` too (the vertices did not move): LinkSet::step and the
    /// gather's step move on together.
    void relabel(LinkSet& links, long step)
    {
        links.step = step;
        gather_.step = step;
    }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    Gather gather_;
};

} // namespace hemoscale::fluid_membrane

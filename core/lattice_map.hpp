// hemoscale — core/lattice_map.hpp
/// \file
/// \brief The mapping between the lattice and points: interpolation of a node field at points and
/// spreading of point forces onto nodes (the paper's eqn:fsi3, eqn:fsi4), through one kernel, as
/// exact transposes of each other; the deterministic keyed scatter behind spreading, with routing
/// to the neighbouring slab; the ghost exchange of a node field with a width.
///
/// **Kernels** (`MapKernel`): a tensor product of a 1-D weight phi over a support of S nodes per
/// axis, starting at `base(X)`:
///   - `trilinear` (S = 2): phi(r) = 1 - |r| (the paper's; Peskin's 2-point hat);
///   - `peskin3` (S = 3, Roma et al. 1999): (1 + sqrt(1 - 3r^2))/3 for |r| <= 1/2,
///     (5 - 3|r| - sqrt(1 - 3(1 - |r|)^2))/6 for 1/2 <= |r| <= 3/2;
///   - `peskin4` (S = 4, Peskin 2002): (3 - 2|r| + sqrt(1 + 4|r| - 4r^2))/8 for |r| <= 1,
///     (5 - 2|r| - sqrt(-7 + 12|r| - 4r^2))/8 for 1 <= |r| <= 2.
/// All three have partition of unity (sum_m phi(X - m) = 1) and zero first moment
/// (sum_m (X - m) phi(X - m) = 0) for every X; tests/unit/core/test_lattice_map.cpp checks both.
/// The immersed-boundary coupler (issue 14) takes `peskin3` / `peskin4` by name.
///
/// **The wall rule (one for both directions): solid nodes are part of the kernel and carry the
/// wall velocity 0.** Interpolation U(p) = sum_n w(n, p) u(n) over every stencil node, a solid one
/// (or one beyond a non-periodic face) contributing 0; spreading f(n) = sum_p w(n, p) F_p at the
/// fluid nodes only, the share of solid nodes going to the wall. So
///   sum_p U(p).F_p = sum_{fluid n} u(n).f(n)      (exactly, to round-off; tested)
/// for any fields and points: the coupling does no spurious work, at walls too. Why this rule and
/// not renormalising over the fluid nodes (which also transposes): it keeps no-slip in what the
/// points see (U -> 0 as a point approaches a stationary wall; a renormalised stencil would give a
/// point at the wall the velocity of the first fluid layer), it needs nothing kernel-specific (the
/// wide IB kernels near a wall work the same), and it leaves the interpolated velocity of every
/// earlier run unchanged. Its price: near a wall the fluid receives sum_p W_p F_p (W_p the fluid
/// weight of p's stencil) and the wall the rest, the force by which the wall holds the particle
/// through the fluid; away from walls (W_p = 1) the fluid receives every force exactly, and a point
/// whose stencil is all solid gives nothing and sees 0. Spreading divides the weights by their
/// computed total (1 to round-off), so the force total is conserved to the last bit pattern it can
/// be, and earlier runs' bits are kept; the transpose then holds to round-off.
///
/// **Determinism.** Interpolation is independent per point. Spreading is a gather: every point
/// emits its S^3 (node, key = S^3 id + corner, w F) entries in id order; entries on a neighbour's
/// planes go to that neighbour (distributed points) or are left to it (replicated points, which
/// every rank holds); each rank sorts its entries by (local node, key) with a stable LSD radix
/// sort (keys are unique, so the order is unique) and sums each node's run in key order. A node's
/// sum has the same terms in the same order for any thread and rank count.
///
/// **Cost grows with the points, not the nodes.** No pass touches every node: spreading writes the
/// nodes it touches and clears only those it touched the time before; interpolation reads the S^3
/// nodes of each point; the ghost exchange moves gl + gr planes.
///
/// **Ownership.** A point is interpolated by the rank owning plane floor(X) (a distributed point
/// lives there), which needs `ghost_left()` planes of the left neighbour and `ghost_right()` of
/// the right one (trilinear: 0 and 1; peskin3, peskin4: 1 and 2): every slab must have at least
/// that many planes.
#pragma once
#include "decomposition.hpp"
#include "kokkos_types.hpp"
#include "seams.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace hemoscale {

enum class MapKernel { trilinear, peskin3, peskin4 };

/// "trilinear", "peskin3", "peskin4" (throws hemoscale::Error for anything else, listing these).
MapKernel map_kernel_from_string(const std::string& s);
std::string to_string(MapKernel k);

namespace kernel1d {
/// Support width (nodes per axis).
KOKKOS_INLINE_FUNCTION constexpr int support(MapKernel k) { return k == MapKernel::trilinear ? 2 : (k == MapKernel::peskin3 ? 3 : 4); }
/// First node of the support of a point at coordinate X, and the S weights phi(X - (base + m)).
KOKKOS_INLINE_FUNCTION long weights(MapKernel k, double X, double* w)
{
    if (k == MapKernel::trilinear) {
        const double fl = std::floor(X), fr = X - fl;
        w[0] = 1.0 - fr;
        w[1] = fr;
        return long(fl);
    }
    if (k == MapKernel::peskin3) {
        const double c = std::floor(X + 0.5); // nearest node
        const double r = X - c;               // in [-1/2, 1/2)
        // nodes c - 1, c, c + 1 at distances 1 + r, r, 1 - r
        const double a = 1.0 - r, b = 1.0 + r;
        w[1] = (1.0 + std::sqrt(1.0 - 3.0 * r * r)) / 3.0;
        w[0] = (5.0 - 3.0 * b - std::sqrt(std::fmax(0.0, 1.0 - 3.0 * (1.0 - b) * (1.0 - b)))) / 6.0;
        w[2] = (5.0 - 3.0 * a - std::sqrt(std::fmax(0.0, 1.0 - 3.0 * (1.0 - a) * (1.0 - a)))) / 6.0;
        return long(c) - 1;
    }
    const double fl = std::floor(X), fr = X - fl; // nodes fl-1 .. fl+2 at distances 1+fr, fr, 1-fr, 2-fr
    const double r1 = fr, r2 = 1.0 - fr;
    w[1] = (3.0 - 2.0 * r1 + std::sqrt(std::fmax(0.0, 1.0 + 4.0 * r1 - 4.0 * r1 * r1))) / 8.0;
    w[2] = (3.0 - 2.0 * r2 + std::sqrt(std::fmax(0.0, 1.0 + 4.0 * r2 - 4.0 * r2 * r2))) / 8.0;
    const double r0 = 1.0 + fr, r3 = 2.0 - fr;
    w[0] = (5.0 - 2.0 * r0 - std::sqrt(std::fmax(0.0, -7.0 + 12.0 * r0 - 4.0 * r0 * r0))) / 8.0;
    w[3] = (5.0 - 2.0 * r3 - std::sqrt(std::fmax(0.0, -7.0 + 12.0 * r3 - 4.0 * r3 * r3))) / 8.0;
    return long(fl) - 1;
}
} // namespace kernel1d

/// `<consumer>.velocity_nodes` (published as NodeList*): the owned nodes (compact indices, sorted,
/// unique) at which a consumer will read the fluid's velocity and density after the coming Fluid
/// phase, set before it (phase Spread). A fluid that finds such lists refreshes its published
/// fields every step only at those nodes (the same arithmetic, so the same bits), on output steps
/// everywhere: the cost of the every-step refresh then grows with the points, not the nodes.
/// Contract: a module that reads the whole field every step must not rely on such a fluid.
struct NodeList {
    Kokkos::View<long*> nodes;
    long n = 0;
    long version = 0;  ///< bumped at every update
};

/// Interpolation and spreading between the nodes of one rank's slab and points, for one kernel.
/// Construct once (collective: it exchanges the solid mask of the ghost planes); the layout must
/// carry the solid mask of the owned planes.
class LatticeMap {
public:
    LatticeMap() = default;
    LatticeMap(const LatticeLayout& layout, const SlabDecomposition& dec, MapKernel kernel);

    MapKernel kernel() const { return kernel_; }
    int support() const { return kernel1d::support(kernel_); }
    int ghost_left() const { return gl_; }
    int ghost_right() const { return gr_; }
    const LatticeLayout& layout() const { return layout_; }

    /// U(p) for points [0, n) of x (node coordinates, x wrapped into [0, nx_global)) from the node
    /// field u [node][3] of the owned planes (collective: exchanges the ghost planes). A rank
    /// computes the points whose plane floor(X) it owns and writes 0 for the others; with
    /// `replicated` (every rank holds every point) the result is then summed over ranks (exact: one
    /// non-zero term per point).
    void interpolate(const Vec3View& u, const Vec3View& x, long n, const Vec3View& out, bool replicated);

    /// f(n) = sum_p w(n, p) F_p over the fluid nodes (collective with `distributed` points on
    /// several ranks: entries for a neighbour's planes are sent to it). `id` gives the keys (global
    /// ids, unique); points with F = 0 emit nothing. Writes f only at the nodes it touches and
    /// clears the nodes touched by the previous call on the same f (f must start zeroed and be
    /// written by nothing else). Replicated points (every rank holds all): each rank adds only the
    /// entries of its own planes.
    void spread(const Vec3View& x, const Vec3View& F, const IdView& id, long n, bool distributed, const Vec3View& f);

    /// The owned nodes interpolate() reads for these points (their stencils' local nodes) and the
    /// face planes the neighbours' interpolation reads as ghosts (first ghost_right() planes, last
    /// ghost_left()), sorted and unique, into `list`. Not collective.
    void stencil_nodes(const Vec3View& x, long n, NodeList& list);

    /// Nodes written by the last spread (sorted local indices) and their count.
    long touched() const { return ntouched_; }
    Kokkos::View<long*> touched_nodes() const { return Kokkos::subview(touched_, std::make_pair(0L, ntouched_)); }
    /// Entries the last spread received from neighbours.
    long received() const { return nreceived_; }

    /// The ghost planes of a node field [node][3] over the owned planes: `left` gets the
    /// neighbour's last wl planes as [plane][k][j][3] (plane 0 the farthest), `right` the right
    /// neighbour's first wr planes (plane 0 the nearest). Collective; one rank: periodic images.
    void exchange_ghosts(const Vec3View& field, int wl, int wr, Kokkos::View<double*>& left,
                         Kokkos::View<double*>& right) const;

private:
    LatticeLayout layout_;
    SlabDecomposition dec_;
    MapKernel kernel_ = MapKernel::trilinear;
    int gl_ = 0, gr_ = 1;
    Kokkos::View<double*> mask_left_, mask_right_;  ///< ghost-plane solid flags (component 0)
    Kokkos::View<double*> ghost_left_, ghost_right_; ///< interpolation scratch
    // Spreading scratch.
    Kokkos::View<long*> count_, enode_, touched_;
    Kokkos::View<std::int64_t*> ekey_;
    Kokkos::View<double* [3]> eval_;
    Kokkos::View<long*> sorted_, tmp_, head_;
    Kokkos::View<long*> sn_all_, sn_valid_, sn_perm_, sn_tmp_;  ///< stencil_nodes scratch (reused: no per-step allocation)
    Kokkos::View<std::int64_t*> sn_zero_;
    long ntouched_ = 0, nreceived_ = 0;
};

/// Sorts perm[0, n) (initially any permutation of the entries) by (node(e), key(e)) ascending
/// with a stable LSD radix sort (11-bit digits, a fixed chunking independent of the thread
/// count). node and key must be >= 0. `key_sorted`: the keys already ascend in index order (the
/// key passes are skipped).
void sort_by_node_key(const Kokkos::View<long*>& node, const Kokkos::View<std::int64_t*>& key, long n,
                      Kokkos::View<long*>& perm, Kokkos::View<long*>& scratch, bool key_sorted);

} // namespace hemoscale

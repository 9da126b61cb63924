// hemoscale — modules/fluid_lbm/lattice.hpp
/// \file
/// \brief D3Q19 populations stored in place with the AA pattern, on a grid padded by one ghost layer.
///
/// Storage: structure of arrays, f[q * padded + node], node = (i+1) + Px ((j+1) + Py (k+1)),
/// in 2 MiB-aligned memory advised for transparent huge pages. One array only: the AA pattern
/// (Bailey et al. 2009) streams in place, so no write-allocate traffic and half the memory.
///   even step: at x, read slot i, collide, write f*_i to slot opp(i) at x (purely local);
///   odd step:  at x, read f_i from slot opp(i) at x - e_i, collide, write to slot i at x + e_i.
/// Half-way bounce-back is local in both: a population that would come from (go into) a solid
/// node is read from (written to) the node's own opposite slot. Periodic images: before an odd
/// step ghosts are filled from their images; after it, what was streamed into a ghost is folded
/// back into its image. The state is "natural" (slot i holds f_i) after an even number of steps.
///
/// Work is split in whole x-rows (fixed lists of (j,k) rows, RangePolicy over rows): every node is
/// computed by the same code path whatever the thread count, so fields are bitwise reproducible.
#pragma once
#include "d3q19.hpp"

#include "core/decomposition.hpp"
#include "core/domain.hpp"
#include "core/seams.hpp"

#include <Kokkos_Core.hpp>

#include <array>
#include <functional>
#include <stdexcept>
#include <cstdint>
#include <vector>

namespace hemoscale::fluid_lbm {

using ExecSpace = Kokkos::DefaultExecutionSpace;
using Unmanaged = Kokkos::MemoryTraits<Kokkos::Unmanaged>;
using PopView = Kokkos::View<double*, Kokkos::HostSpace, Unmanaged>;

/// A lattice link from fluid node `x` (padded index) in direction q to a solid node, cut by the
/// wall at fraction qd of its length (0 < qd <= 1; half-way walls have qd = 1/2).
struct WallLink {
    long x;
    int q;
    double qd;
};

class AALattice {
public:
    /// The slab of `decomp` (the whole domain without one) of `domain`, at rest at density rho0.
    AALattice(const Domain& domain, double rho0, std::array<double, 3> u0 = {0, 0, 0},
              const SlabDecomposition* decomp = nullptr);
    ~AALattice();
    AALattice(const AALattice&) = delete;
    AALattice& operator=(const AALattice&) = delete;

    /// One step (even or odd by the step count) with a uniform body force and an optional node
    /// force density field (lattice units, compact [nz][ny][nx][3] x fastest; empty = none).
    void step(const Collision& c, std::array<double, 3> body_force, const Kokkos::View<double* [3]>& node_force);
    long steps() const { return steps_; }
    void set_steps(long s) { steps_ = s; links_ready_ = -1; ghosts_at_ = -1; }

    /// Moving walls: u(global i, j, k) in lattice units for every solid node (ghosts included, j and
    /// k may be -1 or n); the half-way bounce-back off those nodes adds the wall's momentum
    /// (eqn:fsi1, with the reference density 1).
    void set_wall_velocity(const std::function<std::array<double, 3>(long, long, long)>& u);
    /// Interpolated (Bouzidi) bounce-back on these links; the other wall links stay half-way.
    /// With `mass_correction` the mass the interpolation adds or removes at a node is taken back
    /// from that node's rest population (local, so exact and independent of threads and ranks).
    void set_wall_links(const std::vector<WallLink>& links, bool mass_correction = true);
    /// Links of set_wall_links with q < 1/2 whose node behind is solid (a one-node gap), taken
    /// half-way (q = 1/2) instead: a first-order fallback, counted so that it is reported.
    long wall_link_fallbacks() const { return wall_link_fallbacks_; }
    long wall_link_count() const { return long(link_x_.extent(0)); }
    long wall_links() const { return long(link_x_.extent(0)); }
    /// Moving-surface links between fluid nodes (a fluid-membrane coupler's `<coupler>.links`,
    /// eqn:fsi1, eqn:fsi2), applied in every step() until set to nullptr: half-way bounce-back
    /// f_opp(q)(x, t+1) = f*_q(x, t) - 6 w_q rho0 c_q.u_w (rho0 = 1, as for the moving walls) in both
    /// AA parities, and links->momentum(l) = c_q (f*_q + f_opp(q)(t+1)), the momentum the surface
    /// receives, written in the same step. The set is read at each step through the pointer, so its
    /// owner may rebuild it between steps. `interpolated`: linear (Bouzidi-Firdaouss-Lallemand)
    /// interpolation with qd instead of half-way, falling back to half-way where qd < 1/2 and the node
    /// behind x is solid or across the surface; the mass it adds or removes at a node is taken from
    /// the node's rest population (momentum unchanged, mass exact). link_bounce.cpp.
    void set_surface_links(LinkSet* links, bool interpolated = false)
    {
        surface_links_ = links;
        surface_interpolated_ = interpolated;
    }

    /// Per-node viscosity (the cytoplasm inside cells, a coupler's `<coupler>.viscosity`): on node c
    /// nu = v->ratio(c) nu, applied by every step() until set to nullptr. `tau` and `lambda` are those
    /// of the Collision passed to step() (lambda: TRT's Lambda, kept fixed on every node; 0: BGK). The
    /// collision evaluates the node's rates scaled_collision(tau, lambda, ratio) (d3q19.hpp) from the
    /// ratio it reads; the ratios are checked against tau_bounds at the first step after `v->version`
    /// changes or the view is replaced (an Error naming the first node outside, in compact order), so
    /// the owner must change `version` whenever it writes `ratio`. Nodes with ratio == 1 relax
    /// bitwise as without a field; without one the collision is the uniform code path.
    void set_viscosity(const NodeViscosity* v, double tau, double lambda);
    const NodeViscosity* viscosity() const { return viscosity_; }
    /// The range of tau_n = 1/2 + ratio (tau - 1/2) accepted on nodes with ratio != 1: [lo, hi].
    static std::array<double, 2> tau_bounds(double lambda);

    /// Density and half-force velocity at every node (solid nodes: rho = 0, u = 0), compact arrays
    /// rho[nz][ny][nx] and u[nz][ny][nx][3], valid for the current parity.
    /// `clear` false: the entries of solid rows (in no row list) are left as they are, for views
    /// that already hold zeros there (saves a pass over the views).
    void macroscopic(std::array<double, 3> body_force, const Kokkos::View<double* [3]>& node_force,
                     Kokkos::View<double*> rho, Kokkos::View<double*> u, bool clear = true);
    /// The same values as macroscopic() at the compact nodes nodes[0, count) only (bitwise: the same
    /// arithmetic per node); the other entries of rho and u are left as they are.
    void macroscopic_at(std::array<double, 3> body_force, const Kokkos::View<double* [3]>& node_force,
                        Kokkos::View<double*> rho, Kokkos::View<double*> u, const Kokkos::View<long*>& nodes, long count);
    /// Without a node force (older callers' signature; `none` must be empty).
    void macroscopic(std::array<double, 3> body_force, const Kokkos::View<double*>& none, Kokkos::View<double*> rho,
                     Kokkos::View<double*> u)
    {
        if (none.extent(0) != 0) throw std::invalid_argument("AALattice::macroscopic: node forces are [node][3] views");
        macroscopic(body_force, Kokkos::View<double* [3]>(), rho, u);
    }
    /// Set every fluid node to equilibrium at (rho, u) (natural state, steps = 0).
    void initialise(double rho, std::array<double, 3> u);
    /// Set node (i,j,k) to a given population set (natural state); for tests and restarts.
    void set_populations(long i, long j, long k, const double (&f)[Q]);

    std::array<long, 3> n() const { return n_; }       ///< owned nodes (x: this slab's planes)
    long x_offset() const { return x0_; }              ///< global index of the first owned plane
    const SlabDecomposition& decomposition() const { return decomp_; }
    /// The per-population stride: px py pz nodes, padded to an odd number of cache lines (the
    /// nodes beyond px py pz are never indexed and hold zeros).
    long padded() const { return padded_; }
    long fluid_nodes() const { return fluid_nodes_; }
    long rows_total() const { return long(rows_bulk_.extent(0) + rows_boundary_.extent(0)); }
    long rows_bulk() const { return long(rows_bulk_.extent(0)); }
    bool solid(long i, long j, long k) const { return mask_h_(index(i, j, k)) != 0; }
    const Kokkos::View<std::uint8_t*, Kokkos::HostSpace>& mask() const { return mask_h_; }
    /// Population storage (AA layout) for checkpoints and tests.
    /// (Writing through it invalidates the ghost copies: the next odd step fills them again.)
    PopView populations() const
    {
        ghosts_at_ = -1;
        return f_;
    }
    double bytes() const;
    /// Owned populations as a compact block [Q][nz][ny][nx_owned] (checkpoints), and back.
    std::vector<double> pack_state() const;
    void unpack_state(const std::vector<double>& block);
    bool links_ready() const { return links_ready_ == steps_; }
    void set_links_ready(bool ready) { links_ready_ = ready ? steps_ : -1; }
    /// FNV-1a hash of the populations of every fluid node (bit patterns) and the step count.
    std::uint64_t hash() const;

    long index(long i, long j, long k) const { return (i + 1) + px_ * ((j + 1) + py_ * (k + 1)); }

private:
    void fill_ghosts();
    /// fill_ghosts unless it already ran at this step count with no population written since (a
    /// moments pass before an odd step fills them; the step then need not fill them again).
    void fill_ghosts_once()
    {
        if (ghosts_at_ == steps_) return;
        fill_ghosts();
        ghosts_at_ = steps_;
    }
    void fold_ghosts();
    void pack_plane(long i, int sign, double* buf) const;
    void unpack_plane(long i, int sign, const double* buf);
    void interpolate_links(bool before_odd);
    void prepare_links();
    void apply_surface_links(bool after_odd);  ///< end of step(): the bounce-back of this step's links
    void apply_pending_surface();              ///< after fill_ghosts: destinations on x-ghost planes
public:
    /// The links' wall term at the wall velocity links->uw_new (see LinkSet): after step(), before
    /// the next one. Changes the reflected populations, the momentum and the interpolation's mass
    /// correction by exactly the difference to a bounce-back with uw_new; sets uw = uw_new.
    void correct_surface_links();
    /// Pending surface values (after an even step on several ranks: destinations on x-ghost planes)
    /// written into the owning neighbour's slots, so that the owned populations alone are the state
    /// a single rank would hold (for checkpoints). Collective; the pending list stays in force.
    void flush_pending_to_owners();
private:

    void check_viscosity(const Collision& c); ///< the ratios against tau_bounds when the version changed

    std::array<long, 3> n_;
    long x0_ = 0;
    SlabDecomposition decomp_;
    Kokkos::View<long* [3]> xfold_;                    ///< (padded j,k index, slot q, packed slot) of the x fold
    std::vector<double> xbuf_;                         ///< x-plane exchange buffers
    long px_, py_, pz_, padded_;
    long fluid_nodes_ = 0;
    double* mem_ = nullptr;
    std::size_t mem_bytes_ = 0;
    PopView f_;
    Kokkos::View<std::uint8_t*, Kokkos::HostSpace> mask_h_;
    Kokkos::View<long* [2]> rows_bulk_, rows_boundary_; ///< (padded index, compact index) of node (0, j, k)
    Kokkos::View<long* [2]> ghost_pairs_;              ///< (ghost, image) for the fill
    Kokkos::View<long* [3]> fold_triples_;             ///< (ghost, image, slot) for the fold
    std::array<long, Q> offset_;                       ///< padded-index offset of e_q
    Kokkos::View<double*> wall_u_;                     ///< [padded][3], empty without moving walls
    Kokkos::View<long*> link_x_;                       ///< interpolated wall links
    Kokkos::View<int*> link_q_;
    Kokkos::View<double*> link_qd_, link_tmp_;
    Kokkos::View<long* [2]> link_nodes_;               ///< [first, last) link range per node
    bool mass_correction_ = true;
    long wall_link_fallbacks_ = 0;
    long links_ready_ = -1;                            ///< step count at which links were interpolated
    LinkSet* surface_links_ = nullptr;                 ///< moving-surface links (not owned)
    bool surface_interpolated_ = false;
    Kokkos::View<double*> surface_dm_;                 ///< mass change of the interpolation per link
    Kokkos::View<double*> surface_val_;                ///< bounced value per link
    Kokkos::View<long*> surface_dst_;                  ///< padded slot index each value goes to
    Kokkos::View<double*> surface_cw_;                 ///< coefficient of -6 w_q c_q.u_w in the reflected value
    Kokkos::View<long*> surface_pidx_;                 ///< index into pending_val_ (-1: none), set where dst < 0
    Kokkos::View<long*> surface_node_;                 ///< (node, q) each link's cached addresses are for
    Kokkos::View<int*> surface_q_;
    Kokkos::View<long*> surface_x_;                    ///< padded index of each link's node
    Kokkos::View<long*> surface_de_;                   ///< destination after an even step (-1 - slot: x-ghost)
    long surface_applied_n_ = 0, surface_applied_step_ = -1;
    Kokkos::View<long*> pending_dst_;                  ///< x-ghost destinations (several ranks), re-applied
    Kokkos::View<double*> pending_val_;                ///<   after every fill_ghosts until the odd step
    long pending_step_ = -1;                           ///< step count the pending values are for
    long steps_ = 0;
    mutable long ghosts_at_ = -1;                      ///< step count of the last fill, -1 after a write
    const NodeViscosity* viscosity_ = nullptr;         ///< per-node viscosity (not owned); null: uniform
    double visc_tau_ = 1.0, visc_lambda_ = 0.0;
    long visc_version_ = 0;                            ///< version the ratios were checked at
    const double* visc_data_ = nullptr;                ///<   and the view they were checked in
};

} // namespace hemoscale::fluid_lbm

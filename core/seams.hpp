// hemoscale — core/seams.hpp
/// \file
/// \brief The data that crosses between modules: the only types one module may read from another.
///
/// **One unit convention for every seam type: lattice units.** Positions are node coordinates
/// (node (i,j,k) of the global lattice at X = (i,j,k), so X = (x - origin)/dx with x in metres);
/// velocities in dx/dt; forces in m_u dx/dt^2 with m_u = rho_ref dx^3 (UnitSystem); stiffnesses in
/// m_u/dt^2; force densities on nodes in m_u/(dx^2 dt^2) (per node volume dx^3 = 1). A module whose
/// internal state is in SI (membrane_sl) keeps a lattice-unit copy for publication and converts
/// what it receives.
///
/// **Published and looked up the same way:** the owner publishes a pointer to its own struct under
/// "<instance>.<what>" (`ctx.fields().publish<T*>(name, &member, provider)`), in Module::setup
/// (the publish stage); consumers look it up in Module::connect with `get<T*>` and read the views
/// through the pointer at each use, since an owner may resize them (migration bumps
/// `layout_version`). Nothing is copied at publication.
///
/// | type | name | owner | typical consumers |
/// |---|---|---|---|
/// | PointSet | `<particles>.points` | brownian_ld | particle_fluid, contact_morse, radial_analysis |
/// | SurfaceMesh | `<membrane>.mesh` | membrane_sl | contact_morse, fluid-membrane couplers, radial_analysis |
/// | LatticeFields | `<fluid>.lattice` | fluid_lbm | couplers, radial_analysis (u on sampling steps) |
/// | NodeForce | `<coupler>.node_force` | a coupler | fluid_lbm (every `*.node_force`) |
/// | LinkSet | `<coupler>.links` | a fluid-membrane coupler | fluid_lbm (every `*.links`) |
/// | NodeViscosity | `<coupler>.viscosity` | a fluid-membrane coupler | fluid_lbm (at most one) |
/// | EntityForces | `<provider>.particle_force`, `.vertex_force` | contact_morse | brownian_ld, membrane_sl |
#pragma once
#include "kokkos_types.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace hemoscale {

/// Point particles (brownian_ld). A rank holds points [0, n) of the views, in ascending global id.
/// `distributed` false: every rank holds every point (n == n_global, index == id); true: each point
/// is held by exactly one rank (the owner of its slab) and any sum over points must gather by id.
struct PointSet {
    Vec3View x;         ///< positions (node coordinates, wrapped into the periodic box)
    Vec3View v;         ///< velocities (dx/dt); extent 0 when the integrator has none (overdamped)
    Vec3View f;         ///< conservative force on each point (eqn:ld2's C_p), set in Forces by the owner
    Vec3View u;         ///< fluid velocity at each point (eqn:ld3), written by a coupler in Interpolate
    Vec3View reaction;  ///< force the fluid receives, -F^H (eqn:fsi3, eqn:fsi4), set in Forces by the owner
    IdView id;          ///< global ids, ascending over [0, n)
    long n = 0;         ///< points held by this rank
    long n_global = 0;  ///< points in the scene
    bool distributed = false;
    double radius = 0.0;  ///< hydrodynamic radius (dx)
    double zeta = 0.0;    ///< friction of the drift (m_u/dt): Stokes' 3 pi mu d, or the input friction
                          ///< of a corrected two-way coupling once the owner resolved it (Module::connected)
    double step_h = 1.0;  ///< length of the owner's (sub-)step in lattice time (1/substeps)
    long layout_version = 0; ///< changes whenever indices are permuted or the views resized
    /// Set by a two-way coupler in its connect(): the coupled fluid's TRT Lambda (LatticeFields::
    /// lambda), from which the owner takes the Ahlrichs-Duenweg g; 0: not coupled two-way.
    double coupled_lambda = 0.0;
};

/// Closed triangulated surfaces (membrane_sl's cells). Cells are contiguous vertex ranges
/// vert_off[c]..vert_off[c+1] and triangle ranges tri_off[c]..tri_off[c+1]; triangles are outward
/// (counter-clockwise seen from outside) and index vertices globally.
struct SurfaceMesh {
    Vec3View x;         ///< vertex positions (node coordinates)
    Vec3View v;         ///< vertex velocities (dx/dt)
    /// Slot: fluid velocity at the vertices (dx/dt), written by a fluid-membrane coupler in
    /// Interpolate (immersed boundary); extent 0 when no coupler fills it.
    Vec3View u_fluid;
    /// Slot: force on the vertices from the fluid coupling (m_u dx/dt^2), written by exactly one
    /// coupler (link momentum exchange or the IB reaction) before the owner's Integrate; extent 0
    /// when none. Contact forces come separately, as EntityForces with their stiffness.
    Vec3View f_coupling;
    /// Optional with f_coupling: its linearization in the vertex's own velocity, f(v') = f_coupling
    /// - Z (v' - v) with Z symmetric (xx, yy, zz, xy, xz, yz; m_u/dt), so the owner can take the
    /// link drag implicitly (extent 0: explicit).
    Kokkos::View<double* [6]> z_coupling;
    /// The owner's own force on each vertex (internal + external load + contact), refreshed after
    /// its Forces phase (m_u dx/dt^2): what an immersed-boundary coupler spreads onto the fluid.
    Vec3View f;
    /// Vertex mass (m_u), for a coupler's stability check of the explicit momentum exchange.
    ScalarView mass;
    /// Largest angular frequency of the owner's linearised forces at these masses, times dt
    /// (omega_max dt, 1): with the mass, the stiffest mode's stiffness per vertex, m omega^2 (m_u/dt^2),
    /// for an immersed-boundary coupler's check of its explicit step. 0: not known.
    double omega_dt = 0.0;
    TriView tri;
    std::vector<int> vert_off, tri_off;  ///< host, ncells + 1 entries each
    IdView vertex_id;   ///< global vertex ids (replicated cells: index == id)
    long nv = 0, nt = 0, ncells = 0;
    bool distributed = false;  ///< false: every rank holds every cell
    long layout_version = 0;
    /// Changes whenever the owner moves the vertices (x or v): a coupler may keep what it derived
    /// from them (links, inside flags) while it is unchanged (the membrane's update_interval).
    long position_version = 0;
};

/// The D3Q19 velocity set (eqn:lb2), shared so that a link direction means the same to the fluid
/// and to the coupler that builds the links. Directions 1..9 and 10..18 are opposite pairs.
namespace d3q19 {
constexpr int Q = 19;
constexpr int cx[Q] = {0, 1, 0, 0, 1, 1, 1, 1, 0, 0, -1, 0, 0, -1, -1, -1, -1, 0, 0};
constexpr int cy[Q] = {0, 0, 1, 0, 1, -1, 0, 0, 1, 1, 0, -1, 0, -1, 1, 0, 0, -1, -1};
constexpr int cz[Q] = {0, 0, 0, 1, 0, 0, 1, -1, 1, -1, 0, 0, -1, 0, 0, -1, 1, -1, 1};
constexpr double w[Q] = {1.0 / 3,  1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36, 1.0 / 36, 1.0 / 36,
                         1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36,
                         1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};
KOKKOS_INLINE_FUNCTION constexpr int opposite(int i) { return i == 0 ? 0 : (i <= 9 ? i + 9 : i - 9); }
constexpr double cs2 = 1.0 / 3.0;
} // namespace d3q19

/// The lattice of this rank (the fluid's slab) and the fields on it. Compact node index
/// c = (k * n[1] + j) * n[0] + i over the owned planes (x fastest); every node-vector field is
/// laid out [node][3] (Vec3View), every node scalar [node].
struct LatticeLayout {
    std::array<long, 3> n{0, 0, 0};  ///< local extents (x: owned planes)
    long nx_global = 0;
    long x_offset = 0;               ///< global index of the first owned plane
    int ghost = 1;                   ///< ghost width of the fluid's own padded storage (planes)
    std::array<bool, 3> periodic{true, false, false};
    MaskView solid;                  ///< [node] over the owned planes, 1 = solid (walls), fixed
    long nodes() const { return n[0] * n[1] * n[2]; }
    KOKKOS_INLINE_FUNCTION long index(long i, long j, long k) const { return (k * n[1] + j) * n[0] + i; }
};

/// `<fluid>.lattice`: the layout and the macroscopic fields, refreshed after each Fluid phase when a
/// consumer needs them every step (otherwise on output steps).
struct LatticeFields {
    LatticeLayout layout;
    ScalarView rho;   ///< density [node] (rho_ref = 1)
    Vec3View u;       ///< half-force (Guo) velocity [node][3]
    /// TRT Lambda = (1/w+ - 1/2)(1/w- - 1/2) of the collision (BGK: (tau - 1/2)^2): with the
    /// viscosity it fixes the steady Stokes response, e.g. a point force's self-mobility.
    double lambda = 0.0;
    /// The uniform body force density driving the flow (lattice force density, dx^3 = 1): the
    /// pressure gradient G of drive.wall_shear_rate / drive.pressure_gradient, for the apparent
    /// viscosity of an analysis.
    std::array<double, 3> body_force{0.0, 0.0, 0.0};
    long step = -1;   ///< step the fields belong to (-1: not yet computed)
};

/// `<coupler>.node_force`: a force density on the owned nodes [node][3], gathered by the fluid
/// over every provider in name order before collision.
struct NodeForce {
    Vec3View f;
};

/// `<coupler>.links`: lattice links cut by a moving surface, for the link bounce-back of the
/// paper's Fluid-RBC coupling (eqn:fsi1, eqn:fsi2). Link l goes from fluid node `node(l)` (compact
/// local index) along direction `q(l)` and crosses the surface at fraction `qd(l)` of its length;
/// the population leaving along q is reflected into opposite(q) at `node` with the wall velocity
/// `uw(l)`. The fluid writes the momentum the surface receives on each link into `momentum(l)` in
/// the same step; the coupler gives it to the owning triangle's vertices `vert(l)` with weights
/// `wgt(l)` (barycentric at the crossing), so what the fluid loses the surface gains. The fluid
/// knows nothing of membranes: it only applies links. Rebuilt by the coupler every step.
struct LinkSet {
    Kokkos::View<long*> node;
    Kokkos::View<int*> q;
    Kokkos::View<double*> qd;
    Vec3View uw;                    ///< wall velocity at the crossing (dx/dt)
    Vec3View momentum;              ///< written by the fluid: momentum to the surface (m_u dx/dt)
    Kokkos::View<int* [3]> vert;    ///< owning vertices (SurfaceMesh indices)
    Vec3View wgt;                   ///< barycentric weights of vert
    /// The link's crossing farthest from its node (the nearest from the other end, where the reverse
    /// link starts): the same as vert/wgt unless the link crosses two or more sheets. The wall
    /// velocity is the mean of the two, uw = (u(vert, wgt) + u(vert_far, wgt_far)) / 2, so that a link
    /// and its reverse carry the same uw and their wall terms cancel (mass conserved to round-off).
    Kokkos::View<int* [3]> vert_far;
    Vec3View wgt_far;
    long n = 0;                     ///< links in use ([0, n) of the views)
    long step = -1;                 ///< step the links were built for
    /// false: half-way bounce-back (eqn:fsi1, qd ignored); true: linear interpolated (BFL) with qd.
    bool interpolated = false;
    /// Gauss-Seidel exchange: in phase Correct the coupler sets the wall velocity at the crossings
    /// from the vertex velocities just integrated and `uw_new_step = step`; the fluid then re-applies
    /// the wall term of eqn:fsi1 with it (the reflected populations and `momentum` change by the
    /// difference) and copies uw_new into uw. Otherwise (uw_new_step != step) nothing changes.
    Vec3View uw_new;
    long uw_new_step = -1;
};

/// `<coupler>.viscosity`: the local viscosity over physics.viscosity on each owned node [node]
/// (1 in the plasma, the viscosity ratio inside cells); the fluid takes its relaxation rates per
/// node from it. Refreshed by the owner as cells move (before the Fluid phase); `version` changes
/// whenever `ratio` does, so the fluid recomputes per-node rates only then. No provider: uniform.
struct NodeViscosity {
    ScalarView ratio;
    long version = 0;
};

} // namespace hemoscale

// hemoscale — modules/radial_analysis/tube_stats.hpp
/// \file
/// \brief The tube statistics of a run with cells (issue 16), a pure host library (no Kokkos, no
/// MPI) beside radial_stats.hpp: local hematocrit phi(r), axial velocity u(r) and local shear rate
/// gamma(r) (the paper's Fig. ht2 a, b), flow rate and apparent viscosity, tube and discharge
/// hematocrit, the cell-free-layer thickness from cell vertices and the margination ratio
/// C_n^CFL/<C_n>^non-CFL (Fig. size2 b), each averaged over the window with a block error.
///
/// Coordinates in metres with the tube axis at y = z = 0 and x along the axis (periodic, length L);
/// velocities in m/s. Definitions: docs/analysis.md, "Tube statistics".
#pragma once
#include "radial_stats.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace hemoscale::radial {

/// Closed triangulated cells (SurfaceMesh layout: cell c owns vertices vert_off[c]..vert_off[c+1]
/// and triangles tri_off[c]..tri_off[c+1], outward, indexing vertices globally). Positions need
/// not be wrapped into the periodic box: a cell's vertices must be contiguous in space (the
/// membrane's unwrapped positions), which is all the line integrals and volumes need.
struct HostMesh {
    std::vector<double> x, v; ///< [nv][3], m and m/s (v may be empty)
    std::vector<int> tri;     ///< [nt][3]
    std::vector<int> vert_off, tri_off;
    int ncells() const { return vert_off.empty() ? 0 : int(vert_off.size()) - 1; }
};

/// Enclosed volume of cell c (m^3): (1/6) sum over its triangles of a.(b x c), relative to its
/// first vertex (the divergence theorem; exact for the polyhedron, negative if inward).
double cell_volume(const HostMesh& m, int c);
/// Mean axial (x) vertex velocity of cell c (m/s).
double cell_axial_velocity(const HostMesh& m, int c);

/// Local hematocrit by exact integration along x-lines (docs/analysis.md): a square grid of lines
/// parallel to the axis with spacing dr / lines_per_bin at (y, z) = -R + (j + 1/2) h, those with
/// r < R kept and assigned to the radial bin of their r. For a line, the length inside the cells is
/// sum over the triangles it crosses of sign(n_x) x_crossing (exits minus entries), computed per
/// cell relative to the cell's first vertex (translation invariant, so wrapping in x does not
/// matter). A line through an edge or a vertex is assigned to exactly one triangle by a simulated
/// perturbation of the line, (y, z) + (eps, eps^2), with every edge function evaluated in one
/// canonical vertex order (so the two triangles of an edge agree bitwise).
class HematocritLines {
public:
    HematocritLines(double radius, int bins, int lines_per_bin);
    /// Sum of the inside lengths (m) over the lines of each bin.
    std::vector<double> inside_length(const HostMesh& m) const;
    /// phi_b = inside length of bin b / (L x lines of bin b); *lumen (if given): over every line.
    std::vector<double> phi(const HostMesh& m, double length, double* lumen = nullptr) const;
    const std::vector<long>& lines_in_bin() const { return per_bin_; }
    long lines() const { return long(line_bin_.size()); }
    double spacing() const { return h_; }
    /// The y (or z) of grid line j: -R + (j + 1/2) h (out of line: the same bits everywhere).
    double coordinate(int j) const;

private:
    double R_ = 0.0, dr_ = 0.0, h_ = 0.0;
    int nb_ = 0, M_ = 0;
    std::vector<int> grid_;      ///< [M][M] (j = y index major): line index or -1 outside the lumen
    std::vector<int> line_bin_;  ///< per line
    std::vector<long> per_bin_;
};

/// Cell-free layer from cell vertices: the tube cut into `slices` equal axial slices (x wrapped
/// into [0, L)) and `sectors` equal angular sectors; the outer edge of the cell core in each
/// slice x sector is the largest vertex radius there; returns the mean over the occupied ones
/// (empty slice x sectors carry no cell and are left out; NaN when no cell). *occupied: how many.
double cfl_core_edge(const HostMesh& m, double length, int slices, int sectors, long* occupied = nullptr);

/// The cells' part of one sample: phi(r) and phi over the lumen (lines), the tube hematocrit
/// H_T = sum V_c / (pi R^2 L), the cells' volume flux sum V_c U_c / L (m^3/s; U_c the mean axial
/// vertex velocity) and delta_CFL = R - cfl_core_edge.
struct MeshSample {
    std::vector<double> phi;
    double phi_lumen = 0, hematocrit_tube = 0, cell_flux = 0, cfl = 0;
};
MeshSample mesh_sample(const HostMesh& m, const HematocritLines& lines, double radius, double length, int slices,
                       int sectors);

/// Centred differences of bin means u_b at the bin centres r_b = (b + 1/2) dr: gamma_b = -du/dr;
/// bin 0 by the mirror image u_{-1} = u_0 (du/dr = 0 on the axis), the last bin by the one-sided
/// second-order difference. Exact at the bin centres for the bin means of a parabola
/// u = U (1 - r^2/R^2) (docs/analysis.md), so Poiseuille flow gives gamma_w r_b/R.
std::vector<double> shear_rate_profile(const std::vector<double>& u, double dr);

/// Q_Poiseuille = pi R^4 G / (8 mu) (m^3/s).
inline double poiseuille_flow_rate(double R, double G, double mu) { return 3.14159265358979323846 * R * R * R * R * G / (8.0 * mu); }

struct TubeConfig {
    double radius = 0.0, length = 0.0;
    int bins = 10, blocks = 10, lag = 1;
    double average_from = 0.0;
    double viscosity = 0.0;         ///< plasma viscosity mu (Pa s): the apparent viscosity's reference
    double pressure_gradient = 0.0; ///< G driving the fluid (Pa/m)
    bool mesh = false, fluid = false, particles = true;
};

/// One sample. Unavailable parts: empty vectors / NaN.
struct TubeSample {
    std::vector<double> phi;          ///< [bins]
    double phi_lumen = 0.0;           ///< phi over every lumen line
    double hematocrit_tube = 0.0;     ///< sum V_c / (pi R^2 L)
    double cell_flux = 0.0;           ///< sum V_c U_c / L (m^3/s)
    double cfl = 0.0;                 ///< delta_CFL (m); NaN: no cell
    std::vector<double> u;            ///< [bins] mean u_x over the fluid nodes of the bin (m/s)
    double flow_rate = 0.0;           ///< Q (m^3/s)
    std::vector<double> particle_r;   ///< radii of the particles by id (m)
};

/// The radial bins of a tube lattice's fluid nodes, shared by the in-run sample (a rank's slab of
/// the fluid's lattice) and `hemoscale analyze` (the whole lattice of a fields snapshot) so that
/// both sum the same nodes in the same order. Node (i, j, k) of n[0] x n[1] x n[2] has the compact
/// index (k n[1] + j) n[0] + i (LatticeLayout::index, and the [z][y][x] order of the snapshots'
/// grid datasets) and sits at y = y0 + j dx, z = z0 + k dx (m, axis at y = z = 0); its bin is
/// min(bins - 1, floor(r / dr)), dr = R / bins, or -1 where `solid(node)`.
class FluidBins {
public:
    FluidBins() = default;
    FluidBins(double radius, int bins, const std::array<long, 3>& n, double y0, double z0, double dx,
              const std::function<bool(long)>& solid);
    int bins() const { return nb_; }
    /// This lattice's fluid nodes per bin.
    const std::vector<long>& nodes_per_bin() const { return per_bin_; }
    /// Compact indices of the fluid nodes, ascending.
    std::vector<long> fluid_nodes() const;
    /// Per plane i (ascending) and bin, the sum of ux(node) (any velocity unit) over the plane's
    /// fluid nodes of the bin, in (k, j) order: [n[0]][bins]. A fixed order: the same bits for any
    /// thread count, and for a rank's slab as for those planes of the whole lattice.
    template <class U>
    std::vector<double> plane_sums(const U& ux) const
    {
        std::vector<double> sum(std::size_t(n_[0]) * nb_, 0.0);
        for (long i = 0; i < n_[0]; ++i) {
            double* row = sum.data() + i * nb_;
            for (long k = 0; k < n_[2]; ++k)
                for (long j = 0; j < n_[1]; ++j) {
                    const long c = (k * n_[1] + j) * n_[0] + i;
                    if (bin_[c] >= 0) row[bin_[c]] += ux(c);
                }
        }
        return sum;
    }

private:
    std::array<long, 3> n_{0, 0, 0};
    int nb_ = 0;
    std::vector<int> bin_;      ///< per node, -1: solid
    std::vector<long> per_bin_;
};

/// The fluid part of a sample (u, flow_rate) from FluidBins::plane_sums of every plane of the tube
/// ([planes][bins], planes in global order, added in that order) and the fluid nodes per bin over
/// the whole tube: u_b = sum_b / nodes_b x unit (m/s), Q = sum over the nodes x unit dx^3 / L
/// (m^3/s, the mean volume flux through a cross-section). `unit` turns the summed velocities into
/// m/s (dx/dt for lattice units, 1 for m/s); dx and L in m.
void fluid_sample(const std::vector<double>& plane_sums, const std::vector<long>& nodes_per_bin, double unit,
                  double dx, double length, TubeSample& s);

struct TubeResults {
    TubeConfig config;
    std::vector<double> time;                 ///< [samples]
    std::vector<double> phi;                  ///< [samples][bins]
    std::vector<double> phi_lumen, hematocrit_tube, hematocrit_discharge, cfl, flow_rate; ///< [samples]
    std::vector<double> u;                    ///< [samples][bins]
    long window_samples = 0;
    std::vector<double> phi_avg, phi_err, u_avg, u_err, gamma_avg, gamma_err; ///< [bins]
    double phi_tube = 0, phi_tube_err = 0, ht = 0, ht_err = 0, hd = 0, hd_err = 0, ht_hd = 0, ht_hd_err = 0;
    double q = 0, q_err = 0, q_poiseuille = 0, mu_app = 0, mu_app_err = 0, cfl_avg = 0, cfl_err = 0;
    double margination = 0, margination_err = 0;
    /// Bulk <D_rr> of the particles at the origin in r < R - delta_CFL (core) and beyond (CFL).
    double drr_core = 0, drr_core_err = 0, drr_cfl = 0, drr_cfl_err = 0;
    long core_particles = 0, cfl_particles = 0; ///< particle-samples in the window
};

class TubeAccumulator {
public:
    explicit TubeAccumulator(const TubeConfig& c);
    /// Times equally spaced as the radial accumulator's (which checks them).
    void add(double time, const TubeSample& s);
    long samples() const { return long(time_.size()); }
    void set_average_from(double t) { c_.average_from = t; }
    const TubeConfig& config() const { return c_; }
    TubeResults results() const;
    std::uint64_t hash() const;
    /// Checkpoint state, as RadialAccumulator::state().
    using State = std::vector<std::pair<std::string, std::vector<double>>>;
    State state() const;
    void restore(const State& s);

private:
    TubeConfig c_;
    std::vector<double> time_, phi_, phi_lumen_, ht_, flux_, cfl_, u_, q_;
    // Margination per sample: particle number densities in the CFL and in the core (1/m^2).
    std::vector<double> dens_cfl_, dens_core_;
    std::vector<long> n_cfl_, n_core_;
    // Region D_rr per origin: squared displacements and counts in the core and the CFL.
    std::vector<std::vector<double>> ring_r_;
    std::vector<double> ring_rc_;
    std::vector<double> origin_time_, msd_core_, msd_cfl_, cnt_core_, cnt_cfl_;
};

} // namespace hemoscale::radial

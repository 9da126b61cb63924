// hemoscale — modules/membrane_sl/forces.hpp
/// \file
/// \brief Energies and analytic forces of the spectrin-link membrane, f_n = -dE/dx_n (eqn:sl3),
/// for E = E_IP + E_B + E_A + E_Omega (eqn:sl1) in the forms of validation-data.md section 3:
///   in-plane    sum_links WLC + POW (model.hpp), stress-free per link
///   bending     sum_edges k_b [1 - cos(theta - theta0)]
///   area        k_a (A - A0)^2/(2 A0) per cell + sum_triangles k_d (A_j - A0_j)^2/(2 A0_j)
///   volume      k_v (V - V0)^2/(2 V0) per cell
///
/// Every element's contribution is computed once into a per-element array; each vertex then
/// gathers its contributions in the fixed order of its incidence lists (cells.hpp). No atomics,
/// no scatter: the result is bitwise the same for any thread count or execution space.
/// compute_forces runs as one kernel with a team of threads per cell (element passes, the cell's
/// area and volume, triangle forces, gather; docs/membrane.md, "Force evaluations per second").
#pragma once
#include "cells.hpp"

#include <cmath>

namespace hemoscale::membrane_sl {

/// Model constants in SI.
struct Moduli {
    double kT = 0.0;       ///< J
    double ks = 0.0;       ///< kT/p (N)
    double x0 = 1.0 / 2.2; ///< l0/l_m
    double m = 2.0;        ///< POW exponent
    double kb = 0.0;       ///< dihedral constant (J)
    double theta0 = 0.0;   ///< spontaneous dihedral angle (rad)
    bool theta0_reference = false; ///< per-edge spontaneous angle = the reference mesh's angle (stress-free bending)
    double ka = 0.0;       ///< global area (N/m)
    double kd = 0.0;       ///< local area (N/m)
    double kv = 0.0;       ///< global volume (Pa)
};

enum Term : unsigned {
    InPlane = 1u,
    Bending = 2u,
    AreaGlobal = 4u,
    AreaLocal = 8u,
    Volume = 16u,
    AllTerms = 31u
};

/// WLC + POW tension dU/dl (N, > 0 pulls the ends together) and energy (J) of one link of length
/// l with maximum length lm and POW coefficient kp (model.hpp). Extensions x >= 1 are evaluated at
/// x = 1 - 1e-9; callers refuse such states (ForceStats::max_extension).
KOKKOS_INLINE_FUNCTION void wlc_pow(double l, double lm, double kp, double ks, double m, bool m2, double& tension,
                                    double& energy)
{
    double x = l / lm;
    if (x > 1.0 - 1e-9) x = 1.0 - 1e-9;
    const double q = 1.0 - x;
    const double lpow = m2 ? l * l : std::pow(l, m); // l^m
    tension = ks * (0.25 / (q * q) - 0.25 + x) - kp / lpow;
    energy = ks * lm * (3.0 * x * x - 2.0 * x * x * x) / (4.0 * q) + kp * l / ((m - 1.0) * lpow);
}

/// Per-element scratch and per-link constants (l_m,i, k_p,i), sized for one Cells.
struct Workspace {
    Workspace() = default;
    /// `x_ref`: the reference positions, needed when mod.theta0_reference is set.
    Workspace(const Cells& c, const Moduli& mod, Positions x_ref = Positions());
    /// Cell-local connectivity for the force kernel: one section per distinct cell topology
    /// (link ends, triangle corners, dihedral roles, gather lists in incidence-list order; layout
    /// in forces.cpp), and per cell the start of its section. Cells of one mesh share a section.
    Kokkos::View<int*> topology, cell_topology;
    int topologies = 0;                              ///< distinct sections
    Kokkos::View<int*> cell_link_off, cell_dih_off; ///< device copies of Cells::link_off, dih_off
    bool uniform_theta0 = true;                      ///< one theta0 for every dihedral (not the reference's)
    double cos_theta0_uniform = 1.0, sin_theta0_uniform = 0.0;
    /// Threads per cell in compute_forces (0: one if there are >= 4 cells per thread, else all).
    /// The forces do not depend on it (bitwise); the unit test sets it to check that.
    int team_size = 0;
    /// compute_forces evaluates cells [cell_begin, cell_end) only (cell_end < 0: all): a rank's share
    /// of replicated cells (MembraneSL::compute_all_forces); the other cells' forces are untouched.
    int cell_begin = 0, cell_end = -1;
    Kokkos::View<double*> tri_area, tri_vol, e_link, e_tri, e_dih, theta; ///< compute_energy, cell_area_volume
    Kokkos::View<double*> cell_area, cell_vol;
    Kokkos::View<double*> lm, kp;       ///< per link: l0/x0 and the force-balance POW coefficient
    Kokkos::View<double*> theta0;       ///< per dihedral spontaneous angle (uniform or the reference's)
    Kokkos::View<double*> cos_theta0, sin_theta0;

private:
    void build_topologies(const Cells& c);
};

struct ForceStats {
    double max_extension = 0.0; ///< max over links of l/l_m (the WLC diverges at 1)
    double min_extension = 0.0; ///< min over links of l/l_m (the POW term stiffens as l -> 0)
};

struct Energy {
    double in_plane = 0, bending = 0, area_global = 0, area_local = 0, volume = 0; ///< J
    double total() const { return in_plane + bending + area_global + area_local + volume; }
};

/// f = f_ext (if given) + the selected terms' forces on every vertex. Also refreshes the cell
/// areas and volumes in the workspace.
template <class Exec = ExecSpace>
ForceStats compute_forces(const Cells& c, const Moduli& mod, Workspace& w, unsigned terms, Positions x,
                          Positions f, Positions f_ext = Positions(), const Exec& exec = Exec());

/// Cell areas and volumes into w.cell_area, w.cell_vol (fixed-order sums per cell).
template <class Exec = ExecSpace>
void cell_area_volume(const Cells& c, Workspace& w, Positions x, const Exec& exec = Exec());

/// Energy of the selected terms, summed in a fixed order.
template <class Exec = ExecSpace>
Energy compute_energy(const Cells& c, const Moduli& mod, Workspace& w, unsigned terms, Positions x,
                      const Exec& exec = Exec());

/// Largest eigenvalue of M^-1 H (H the Hessian of the selected terms at x, M the per-vertex mass,
/// kg), by power iteration on finite-difference Hessian-vector products. Returns omega_max^2 (1/s^2).
double max_frequency_squared(const Cells& c, const Moduli& mod, Workspace& w, unsigned terms, Positions x,
                             const std::vector<double>& cell_vertex_mass, int iterations = 200);

/// Triangles whose normal points against the mean normal of the triangles around its corners.
int count_inverted(const Cells& c, Positions x);

} // namespace hemoscale::membrane_sl

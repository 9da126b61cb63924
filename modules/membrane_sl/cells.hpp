// hemoscale — modules/membrane_sl/cells.hpp
/// \file
/// \brief Many membranes in one flat structure: vertices, links, triangles and dihedrals of all
/// cells in contiguous arrays with per-cell offsets, their reference (stress-free) geometry, and
/// per-vertex incidence lists (CSR, ascending element id) through which forces are gathered.
///
/// MPI-ready layout: a cell's elements are contiguous and reference only its own vertices, so a
/// later issue can hand whole cells to ranks (and ghost copies to neighbours) by offset ranges.
#pragma once
#include "mesh.hpp"

#include <Kokkos_Core.hpp>

#include <vector>

namespace hemoscale::membrane_sl {

using ExecSpace = Kokkos::DefaultExecutionSpace;
using Positions = Kokkos::View<double* [3]>;  ///< [vertex][xyz], SI (m, m/s or N)

struct Cells {
    int ncells = 0;
    int nv = 0, nt = 0, nl = 0, nd = 0;              ///< totals over all cells
    std::vector<int> vert_off, tri_off, link_off, dih_off; ///< host, ncells + 1 entries
    Kokkos::View<int*> cell_vert_off, cell_tri_off;  ///< device copies of the offsets
    Kokkos::View<int* [2]> link;                     ///< global vertex ids (a < b)
    Kokkos::View<int* [3]> tri;                      ///< outward (counter-clockwise) orientation
    Kokkos::View<int* [4]> dih;                      ///< edge a, b; c opposite in (a,b,c); d in (b,a,d)
    Kokkos::View<int*> tri_cell;                     ///< owning cell of each triangle
    // Incidence lists (CSR): entries 2*link+end, 3*tri+corner, 4*dihedral+role, ascending.
    Kokkos::View<int*> vl_off, vl, vt_off, vt, vd_off, vd;
    // Reference geometry (SI), taken from the meshes the cells were built from.
    Kokkos::View<double*> l0;   ///< per link (m)
    Kokkos::View<double*> A0;   ///< per triangle (m^2)
    Kokkos::View<double*> A0_cell, V0_cell; ///< per cell (m^2, m^3)
    Kokkos::View<double*> theta_ref;        ///< per dihedral, reference angle (rad), for information
    double mean_l0 = 0.0;       ///< mean reference link length over all cells (m)
    double sum_l0 = 0.0, sum_A0 = 0.0; ///< over all cells (m, m^2)
};

/// Build from closed meshes given in metres (each mesh's own geometry is its stress-free
/// reference). Throws Error if a mesh is not a closed oriented manifold.
Cells build_cells(const std::vector<TriMesh>& meshes_m);

/// Copy vertex positions of the meshes (metres) into a Positions view.
void positions_from_meshes(const std::vector<TriMesh>& meshes_m, Positions x);

/// Cell c of the current state as a TriMesh in micrometres (host), e.g. for shape metrics.
TriMesh cell_mesh_um(const Cells& cells, Positions::HostMirror x, int c);

} // namespace hemoscale::membrane_sl

// hemoscale — modules/radial_analysis/radial_io.hpp
/// \file
/// \brief Result files of the radial analysis (HDF5 + CSV, rank 0 / serial), and the reader of the
/// Langevin module's particle snapshots, the membrane's cell snapshots and the fluid's fields
/// snapshots for `hemoscale analyze`.
///
/// Files, for a stem such as `radial_analysis` (the module `radial` writes `<name>_analysis*`; the
/// fluid's own `radial_<step>.h5` are its velocity profiles):
///  - `<stem>.h5`: every array of RadialResults (datasets named as the members, [samples][bins]
///    matrices 2-D), SI units in a `units` attribute, the configuration as root attributes.
///  - `<stem>_profiles.csv`: one row per sample and bin: time, bin, r_in, r_out, count, n/N, its
///    error, C_n/<C_n>, its error (binomial).
///  - `<stem>_average.csv`: one row per bin: window averages of C_n/<C_n>, n/N and D_rr (and
///    D_rr/D_B) with block-average errors; the bulk <D_rr> in the header comment.
///  - `<stem>_drr_series.csv`: one row per time origin: the bulk <D_rr>(t) and D_rr(r, t) per bin
///    (empty where the bin held no particle at that origin).
/// Undefined values (no sample in a bin, fewer than two blocks) are written as NaN (HDF5) or
/// `nan` (CSV).
#pragma once
#include "radial_stats.hpp"
#include "tube_stats.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hemoscale::radial {

/// Writes the three CSV files and the HDF5 file; returns their paths (HDF5 first).
std::vector<std::string> write_results(const std::string& dir, const std::string& stem, const RadialResults& r,
                                       const std::string& note = "");

/// Adds the tube statistics (tube_stats.hpp) to the result file `h5` written by write_results:
/// datasets `phi` [samples][bins], `phi_average(_error)`, `u_axial_average(_error)`,
/// `shear_rate_average(_error)` [bins], series `tube_time`, `phi_lumen`, `flow_rate`,
/// `hematocrit_tube`, `hematocrit_discharge`, `cfl_thickness` [samples], `u_axial` [samples][bins];
/// attributes `phi_tube`, `hematocrit_tube_average`, `hematocrit_discharge_average`,
/// `hematocrit_ratio` (H_T/H_D), `flow_rate_average`, `flow_rate_poiseuille`, `apparent_viscosity`,
/// `cfl_thickness_average`, `margination_ratio`, `drr_core`, `drr_cfl` (each with `_error`).
/// Unavailable parts (no cells, no fluid) are NaN.
void write_tube_results(const std::string& h5, const TubeResults& t);

/// One particle snapshot written by brownian_ld::write_particle_output.
struct Snapshot {
    long step = 0;
    double time = 0.0;                 ///< s
    std::vector<std::int64_t> id;
    std::vector<double> position_um;   ///< [n][3], domain coordinates
};

/// The particle snapshot files `<dir>/<prefix>_<9-digit step>.h5`, in step order.
std::vector<std::string> snapshot_files(const std::string& dir, const std::string& prefix);
/// Prefixes of particle snapshot series in `dir` (files holding `id` and `position`).
std::vector<std::string> snapshot_prefixes(const std::string& dir);
Snapshot read_snapshot(const std::string& path);

/// One cell snapshot written by membrane_sl (`<membrane>_<step>.h5`: vertices in um, velocity in
/// m/s, triangles, triangle_cell, cell_offsets, time), as the tube statistics' HostMesh in metres.
struct CellSnapshot {
    long step = 0;
    double time = 0.0; ///< s
    HostMesh mesh;
};
CellSnapshot read_cell_snapshot(const std::string& path);

/// The fluid's part of a fields snapshot `fields_<step>.h5` (core/output.hpp; fluid_lbm writes its
/// grid datasets): the axial velocity u_x of every lattice node (m/s, the x component of
/// `velocity` [nz][ny][nx][3], which is 0 at solid nodes), compact index (k ny + j) nx + i, and
/// the driving pressure gradient G from the run attribute `<fluid>.pressure_gradient` (Pa/m, the
/// fluid module's report).
struct FluidSnapshot {
    long step = 0;
    double time = 0.0;                  ///< s
    std::array<long, 3> nodes{0, 0, 0}; ///< nx, ny, nz
    std::vector<double> ux;             ///< [nz][ny][nx], m/s
    double pressure_gradient = 0.0;     ///< Pa/m
};
FluidSnapshot read_fluid_snapshot(const std::string& path, const std::string& fluid);

} // namespace hemoscale::radial

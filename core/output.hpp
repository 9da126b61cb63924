// hemoscale — core/output.hpp
/// \file
/// \brief HDF5 output with XDMF companions that ParaView opens, and CSV/HDF5 time series.
///
/// One HDF5 file per output time: `<dir>/<prefix>_<step, 9 digits>.h5`, plus one XDMF file per
/// output time and a temporal collection `<dir>/<prefix>.xmf` that ParaView opens as a series.
/// Written with parallel HDF5 (MPI-IO): every rank writes its slab of a grid field with a
/// collective hyperslab write. Grid datasets are shaped [nz][ny][nx] (scalars) and
/// [nz][ny][nx][3] (vectors), x fastest, node-centred on a 3DCoRectMesh with origin and spacing
/// in micrometres.
/// \code
///   OutputWriter out(comm, "out/run", "fluid");
///   out.begin(step, time_si);
///   out.grid_field("velocity", u_local.data(), GridSlab{{nx, ny, nz}, {0, 0, 0}, {nx, ny, nz}}, 3, "m/s", g);
///   out.end();
/// \endcode
#pragma once
#include <mpi.h>

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hemoscale {

/// The part of a global grid (nodes nx*ny*nz) one rank owns: `count` nodes from `offset`.
struct GridSlab {
    std::array<long, 3> global{0, 0, 0}; ///< nx, ny, nz
    std::array<long, 3> offset{0, 0, 0};
    std::array<long, 3> count{0, 0, 0};
};

/// Node positions of the grid: origin (node 0,0,0) and spacing, in micrometres.
struct GridGeometry {
    std::array<double, 3> origin_um{0, 0, 0};
    double spacing_um = 1.0;
};

class OutputWriter {
public:
    /// Creates `dir` (and parents) if needed. `prefix` names the files.
    OutputWriter(MPI_Comm comm, std::string dir, std::string prefix);
    ~OutputWriter();
    OutputWriter(const OutputWriter&) = delete;
    OutputWriter& operator=(const OutputWriter&) = delete;

    /// Open the file of one output time (collective).
    void begin(long step, double time_si);
    /// A node-centred field; `data` holds this rank's slab, x fastest, `ncomp` values per node
    /// interleaved (x0y0z0c0, x0y0z0c1, ...). Collective: every rank calls it, possibly with count 0.
    void grid_field(const std::string& name, const double* data, const GridSlab& slab, int ncomp,
                    const std::string& units, const GridGeometry& geometry);
    /// Same for an 8-bit mask (solid flags); written as an integer attribute in the XDMF.
    void grid_mask(const std::string& name, const unsigned char* data, const GridSlab& slab,
                   const GridGeometry& geometry);
    /// File attributes (root group) for the current output time. Collective.
    void attribute(const std::string& name, double value);
    void attribute(const std::string& name, const std::string& value);
    /// Close the file; write its XDMF and rewrite the temporal collection. Collective.
    void end();

    /// Also write the scene XDMF `<dir>/<name>.xmf` (a temporal collection; every time a spatial
    /// collection of this writer's grid and the grids given to add_grid()) and `<name>_<step>.xmf`
    /// per time, so that one file opens the fluid, the cells and the particles together.
    void write_scene(const std::string& name);
    /// The XDMF `<Grid>` of another file of the current output time (a module's cells or particles,
    /// its HDF5 path relative to dir()), listed beside this writer's grid in the scene XDMF. Not
    /// collective: rank 0 writes the XDMF, so the grids rank 0 was given are listed. Between
    /// begin() and end().
    void add_grid(const std::string& grid_xml);

    /// Attributes written into every output file (the resolved deck, derived numbers).
    void set_run_attribute(const std::string& name, const std::string& value);
    void set_run_attribute(const std::string& name, double value);

    const std::string& dir() const;
    const std::string& series_path() const; ///< the temporal XDMF collection
    std::string scene_path() const;          ///< the scene XDMF, empty unless write_scene() was called
    std::string current_file() const;        ///< HDF5 file of the current/last output time

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Scalars over time, appended row by row to `<path>.csv` (header first) by rank 0, and to
/// an HDF5 file `<path>.h5` (one 1-D dataset per column, rewritten at close and every flush).
class TimeSeries {
public:
    TimeSeries(MPI_Comm comm, std::string path, std::vector<std::string> columns, std::vector<std::string> units);
    ~TimeSeries();
    void append(const std::vector<double>& row); ///< all ranks call with the same values
    void flush();
    const std::string& csv_path() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Writes `text` to `path` through `<path>.tmp` and a rename, so a reader (ParaView polling a
/// series) never sees a half-written file. Throws Error naming the file and the reason. `kind`
/// names the file in the message ("XDMF file").
void write_file_atomic(const std::string& path, const std::string& text, const std::string& kind);

/// Unstructured output that one process writes alone (cell meshes, particles): per output time
/// an HDF5 file `<dir>/<prefix>_<step, 9 digits>.h5`, written to `<file>.tmp` and renamed when it
/// is complete, its XDMF `<prefix>_<step>.xmf`, and the temporal collection `<prefix>.xmf` of every
/// time written so far, both through write_file_atomic. The caller describes its grid in XDMF
/// (topology, geometry, attributes) pointing at file_name(); a crash leaves no half-written file.
/// \code
///   SerialSeriesWriter out(dir, "particles", grids);     // grids: the module's list, kept across times
///   out.begin(step);
///   out.dataset("position", x.data(), n, 3, "um");
///   out.end(grid_xml_naming(out.file_name()));
/// \endcode
class SerialSeriesWriter {
public:
    /// `grids` holds the XDMF grid of every time written so far (owned by the caller, appended by end()).
    SerialSeriesWriter(std::string dir, std::string prefix, std::vector<std::string>& grids);
    ~SerialSeriesWriter();
    SerialSeriesWriter(const SerialSeriesWriter&) = delete;
    SerialSeriesWriter& operator=(const SerialSeriesWriter&) = delete;

    /// Creates `<prefix>_<step>.h5.tmp` (and the folder).
    void begin(long step);
    /// A [rows][cols] dataset (1-D when cols is 1) with a string attribute `units`.
    void dataset(const std::string& name, const double* data, long rows, int cols, const std::string& units);
    void dataset(const std::string& name, const std::int64_t* data, long rows, int cols, const std::string& units);
    void dataset(const std::string& name, const int* data, long rows, int cols, const std::string& units);
    /// `<prefix>_<step>.h5`: the name XDMF DataItems refer to (relative to the folder).
    const std::string& file_name() const;
    /// Closes the HDF5 file and renames it into place, then writes this time's XDMF (`grid_xml`, a
    /// `<Grid>` element) and the temporal collection of every grid so far.
    void end(const std::string& grid_xml);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace hemoscale

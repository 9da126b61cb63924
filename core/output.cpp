// hemoscale — core/output.cpp
// HDF5 output (parallel, MPI-IO, collective hyperslab writes), XDMF companions, time series.
//
// Error policy: every HDF5 call is checked. A failure becomes a hemoscale::Error that names the
// file and the step that failed, followed by HDF5's own reason (innermost message of its error
// stack). Every public collective call ends with collective_check(): when any rank failed, all
// ranks throw the same message (the lowest failing rank's), so no rank is left waiting in the
// next collective call. The helpers are shared with core/checkpoint.cpp (core/h5_support.hpp).
#include "core/output.hpp"

#include "core/error.hpp"
#include "core/h5_support.hpp"
#include "core/log.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <variant>

namespace hemoscale {

namespace fs = std::filesystem;

namespace {

using h5support::attempt;
using h5support::create_and_write_block;
using h5support::check;
using h5support::check_id;
using h5support::check_name;
using h5support::collective_check;
using h5support::h5_fail;
using h5support::h5_init;
using h5support::H5Id;
using h5support::make_directory;
using h5support::make_plist;
using h5support::mpi_finalized;
using h5support::mpio_create_fapl;

// ---------------------------------------------------------------------------------------------
// Small helpers
// ---------------------------------------------------------------------------------------------

/// Shortest of %.15g, %.16g, %.17g that reads back to the same double (lossless, readable).
std::string num(double v)
{
    char buf[40];
    for (int prec = 15; prec <= 17; ++prec) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (prec == 17 || std::strtod(buf, nullptr) == v || std::isnan(v)) break;
    }
    return buf;
}

std::string xml_escape(const std::string& s)
{
    std::string r;
    r.reserve(s.size());
    for (char c : s) {
        switch (c) {
        case '&': r += "&amp;"; break;
        case '<': r += "&lt;"; break;
        case '>': r += "&gt;"; break;
        case '"': r += "&quot;"; break;
        case '\'': r += "&apos;"; break;
        default: r += c;
        }
    }
    return r;
}

std::string step_name(const std::string& prefix, long step)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%09ld", step);
    return prefix + buf;
}

/// Output names the replace step in its messages (query, replace); the shared writer then finds
/// no attribute of that name.
template <class T>
void write_attribute(hid_t loc, const std::string& name, const T& v, const std::string& where)
{
    const htri_t exists = H5Aexists(loc, name.c_str());
    if (exists < 0) h5_fail(where + ": cannot query attribute '" + name + "'");
    if (exists > 0) check(H5Adelete(loc, name.c_str()), where + ": cannot replace attribute '" + name + "'");
    h5support::write_attribute(loc, name, v, where);
}

/// Writes `text` to `path` through a temporary file and a rename, so a reader (ParaView polling
/// the series) never sees a half-written file.
void write_text_atomic(const fs::path& path, const std::string& text, const std::string& kind)
{
    const fs::path tmp = path.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error("cannot write " + kind + " " + path.string() + ": " + std::strerror(errno));
        out << text;
        out.flush();
        if (!out) throw Error("cannot write " + kind + " " + path.string() + ": write failed (disk full?)");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error("cannot write " + kind + " " + path.string() + ": rename failed: " + ec.message());
    }
}

// ---------------------------------------------------------------------------------------------
// XDMF text
// ---------------------------------------------------------------------------------------------

struct FieldInfo {
    std::string name;
    std::string units;
    int ncomp = 1;
    bool mask = false;
};

struct TimeEntry {
    long step = 0;
    double time = 0.0;
    std::string h5_name; ///< file name relative to the writer's directory
    std::string grid_name;
    bool has_grid = false;
    std::array<long, 3> global{0, 0, 0};
    GridGeometry geometry;
    std::vector<FieldInfo> fields;
    std::vector<std::string> extra; ///< add_grid(): other files' grids of this time, for the scene
};

const char* attribute_type(int ncomp)
{
    switch (ncomp) {
    case 1: return "Scalar";
    case 3: return "Vector";
    case 6: return "Tensor6";
    case 9: return "Tensor";
    default: return "Matrix";
    }
}

/// The <Grid> of one output time, indented by `indent` spaces.
std::string xdmf_grid(const TimeEntry& t, int indent)
{
    const std::string i0(static_cast<size_t>(indent), ' ');
    const std::string i1 = i0 + "  ", i2 = i1 + "  ";
    const auto& g = t.global;
    const std::string dims = std::to_string(g[2]) + " " + std::to_string(g[1]) + " " + std::to_string(g[0]);
    const auto& o = t.geometry.origin_um;
    const double h = t.geometry.spacing_um;
    std::ostringstream s;
    s << i0 << "<Grid Name=\"" << xml_escape(t.grid_name) << "\" GridType=\"Uniform\">\n";
    s << i1 << "<Time Value=\"" << num(t.time) << "\"/>\n";
    s << i1 << "<Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << dims << "\"/>\n";
    s << i1 << "<Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n";
    s << i2 << "<DataItem Name=\"Origin\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">"
      << num(o[2]) << " " << num(o[1]) << " " << num(o[0]) << "</DataItem>\n";
    s << i2 << "<DataItem Name=\"Spacing\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">"
      << num(h) << " " << num(h) << " " << num(h) << "</DataItem>\n";
    s << i1 << "</Geometry>\n";
    for (const auto& f : t.fields) {
        const std::string fdims = f.ncomp == 1 ? dims : dims + " " + std::to_string(f.ncomp);
        s << i1 << "<Attribute Name=\"" << xml_escape(f.name) << "\" AttributeType=\""
          << (f.mask ? "Scalar" : attribute_type(f.ncomp)) << "\" Center=\"Node\">\n";
        if (!f.units.empty())
            s << i2 << "<Information Name=\"units\" Value=\"" << xml_escape(f.units) << "\"/>\n";
        s << i2 << "<DataItem Dimensions=\"" << fdims << "\" NumberType=\"" << (f.mask ? "UChar" : "Float")
          << "\" Precision=\"" << (f.mask ? 1 : 8) << "\" Format=\"HDF\">" << xml_escape(t.h5_name) << ":/"
          << xml_escape(f.name) << "</DataItem>\n";
        s << i1 << "</Attribute>\n";
    }
    s << i0 << "</Grid>\n";
    return s.str();
}

/// A grid given to add_grid(), for a spatial collection: its own <Time> dropped (the collection
/// carries the time), every line indented by `indent` spaces more.
std::string nested_grid(const std::string& xml, int indent)
{
    std::istringstream in(xml);
    std::ostringstream s;
    const std::string pad(static_cast<size_t>(indent), ' ');
    for (std::string line; std::getline(in, line);) {
        const auto first = line.find_first_not_of(' ');
        if (first == std::string::npos) continue;
        if (line.compare(first, 6, "<Time ") == 0) continue;
        s << pad << line << "\n";
    }
    return s.str();
}

/// The scene of one time: a spatial collection of the writer's grid (if any) and the added grids.
std::string scene_grid(const std::string& name, const std::string& prefix, const TimeEntry& t, int indent)
{
    const std::string i0(static_cast<size_t>(indent), ' ');
    std::ostringstream s;
    s << i0 << "<Grid Name=\"" << xml_escape(step_name(name, t.step)) << "\" GridType=\"Collection\" "
      << "CollectionType=\"Spatial\">\n";
    s << i0 << "  <Time Value=\"" << num(t.time) << "\"/>\n";
    if (t.has_grid) { // named by the prefix, as the modules' grids are: one block name over time
        TimeEntry named = t;
        named.grid_name = prefix;
        s << nested_grid(xdmf_grid(named, 0), indent + 2);
    }
    for (const auto& g : t.extra) s << nested_grid(g, indent - 2); // module grids come indented by 4
    s << i0 << "</Grid>\n";
    return s.str();
}

const char* xdmf_head = "<?xml version=\"1.0\" ?>\n"
                        "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
                        "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
                        "  <Domain>\n";
const char* xdmf_tail = "  </Domain>\n"
                        "</Xdmf>\n";

} // namespace

// =============================================================================================
// OutputWriter
// =============================================================================================

struct OutputWriter::Impl {
    MPI_Comm comm = MPI_COMM_NULL;
    int rank = 0, size = 1;
    std::string dir, prefix, series, scene; ///< scene: name of the scene XDMF, empty for none
    std::map<std::string, std::variant<double, std::string>> run_attributes;
    std::vector<TimeEntry> times; ///< completed output times with a grid, by step
    bool open = false;
    TimeEntry current;
    std::string current_path, last_path;
    H5Id file;

    std::string where() const { return "output file " + current_path; }

    std::string not_open(const std::string& call) const
    {
        return open ? std::string()
                    : "OutputWriter " + prefix + ": " + call + " called outside begin()/end()";
    }

    void write_grid(const std::string& name, const void* data, hid_t file_type, hid_t mem_type,
                    const GridSlab& slab, int ncomp, const std::string& units, const GridGeometry& geometry,
                    bool mask);
    void write_xdmf();
};

OutputWriter::OutputWriter(MPI_Comm comm, std::string dir, std::string prefix) : impl_(std::make_unique<Impl>())
{
    h5_init();
    auto& m = *impl_;
    m.comm = comm;
    MPI_Comm_rank(comm, &m.rank);
    MPI_Comm_size(comm, &m.size);
    m.dir = dir.empty() ? std::string(".") : std::move(dir);
    m.prefix = std::move(prefix);
    std::string err = check_name(m.prefix, "OutputWriter: file prefix");
    collective_check(comm, err);
    m.series = (fs::path(m.dir) / (m.prefix + ".xmf")).string();
    make_directory(comm, m.dir, "output");
}

OutputWriter::~OutputWriter()
{
    if (!impl_ || !impl_->open || mpi_finalized()) return;
    // An output time left open (exception between begin and end): close the file so the data
    // written so far are readable; no XDMF, so the series does not list it.
    impl_->file.reset();
    impl_->open = false;
}

void OutputWriter::begin(long step, double time_si)
{
    auto& m = *impl_;
    std::string err;
    if (m.open)
        err = "OutputWriter " + m.prefix + ": begin(" + std::to_string(step) + ") while output step " +
              std::to_string(m.current.step) + " is open (call end() first)";
    else if (step < 0)
        err = "OutputWriter " + m.prefix + ": negative step " + std::to_string(step);
    else if (!std::isfinite(time_si))
        err = "OutputWriter " + m.prefix + ": time of step " + std::to_string(step) + " is not finite";
    collective_check(m.comm, err);

    long range[2] = {-step, step};
    MPI_Allreduce(MPI_IN_PLACE, range, 2, MPI_LONG, MPI_MAX, m.comm);
    if (-range[0] != range[1])
        throw Error("OutputWriter " + m.prefix + ": ranks disagree on the output step (" +
                    std::to_string(-range[0]) + " to " + std::to_string(range[1]) + ")");

    TimeEntry t;
    t.step = step;
    t.time = time_si;
    t.grid_name = step_name(m.prefix, step);
    t.h5_name = t.grid_name + ".h5";
    const std::string path = (fs::path(m.dir) / t.h5_name).string();

    H5Id file;
    err = attempt([&] {
        const std::string what = "cannot create HDF5 file " + path;
        H5Id fapl = mpio_create_fapl(m.comm, what);
        file = H5Id(check_id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), what), H5Fclose);
        const std::string where = "output file " + path;
        write_attribute(file.get(), "step", static_cast<std::int64_t>(step), where);
        write_attribute(file.get(), "time", time_si, where);
        for (const auto& [name, value] : m.run_attributes) {
            if (const double* d = std::get_if<double>(&value))
                write_attribute(file.get(), name, *d, where);
            else
                write_attribute(file.get(), name, std::get<std::string>(value), where);
        }
    });
    if (!err.empty()) file.reset();
    collective_check(m.comm, err);

    m.file = std::move(file);
    m.current = std::move(t);
    m.current_path = path;
    m.last_path = path;
    m.open = true;
}

void OutputWriter::Impl::write_grid(const std::string& name, const void* data, hid_t file_type, hid_t mem_type,
                                    const GridSlab& slab, int ncomp, const std::string& units,
                                    const GridGeometry& geometry, bool mask)
{
    // --- validate (locally, then agree) ---------------------------------------------------
    const std::string field = "output " + (open ? current.h5_name : prefix) + ": field '" + name + "'";
    std::string err = not_open(mask ? "grid_mask" : "grid_field");
    if (err.empty()) err = check_name(name, "output " + current.h5_name + ": field");
    if (err.empty()) {
        for (const auto& f : current.fields)
            if (f.name == name) err = field + " written twice in one output time";
    }
    static const char axis[3] = {'x', 'y', 'z'};
    for (int d = 0; d < 3 && err.empty(); ++d) {
        const long g = slab.global[d], o = slab.offset[d], c = slab.count[d];
        if (g <= 0)
            err = field + ": global grid size in " + axis[d] + " is " + std::to_string(g) + " (must be > 0)";
        else if (o < 0 || c < 0 || o + c > g)
            err = field + ": slab offset " + std::to_string(o) + " + count " + std::to_string(c) +
                  " is outside the global grid (" + std::to_string(g) + " nodes) in " + axis[d];
    }
    const long local_nodes = slab.count[0] * slab.count[1] * slab.count[2];
    if (err.empty() && ncomp < 1) err = field + ": ncomp is " + std::to_string(ncomp) + " (must be >= 1)";
    if (err.empty() && local_nodes > 0 && data == nullptr) err = field + ": null data pointer for a non-empty slab";
    if (err.empty() && !(geometry.spacing_um > 0.0 && std::isfinite(geometry.spacing_um)))
        err = field + ": grid spacing " + num(geometry.spacing_um) + " um is not positive";
    if (err.empty()) {
        for (double o : geometry.origin_um)
            if (!std::isfinite(o)) err = field + ": grid origin is not finite";
    }
    if (err.empty() && current.has_grid) {
        if (slab.global != current.global || geometry.origin_um != current.geometry.origin_um ||
            geometry.spacing_um != current.geometry.spacing_um)
            err = field + ": its grid (size or geometry) differs from the earlier fields of this output time; "
                          "use one OutputWriter (prefix) per grid";
    }
    collective_check(comm, err);

    // Every rank must describe the same dataset and the slabs must cover the grid exactly once.
    const long name_hash = static_cast<long>(std::hash<std::string>{}(name) & 0x3fffffffffffffffUL);
    long agree[10] = {slab.global[0], -slab.global[0], slab.global[1], -slab.global[1], slab.global[2],
                      -slab.global[2], ncomp, -ncomp, name_hash, -name_hash};
    MPI_Allreduce(MPI_IN_PLACE, agree, 10, MPI_LONG, MPI_MIN, comm);
    for (int k = 0; k < 10; k += 2)
        if (agree[k] != -agree[k + 1])
            throw Error(field + ": ranks disagree on the field name, the global grid size or ncomp");
    long covered = local_nodes;
    MPI_Allreduce(MPI_IN_PLACE, &covered, 1, MPI_LONG, MPI_SUM, comm);
    const long total = slab.global[0] * slab.global[1] * slab.global[2];
    if (covered != total)
        throw Error(field + ": the ranks' slabs hold " + std::to_string(covered) + " nodes, the grid has " +
                    std::to_string(total) + " (slabs must tile the grid)");

    // --- write (collective) ----------------------------------------------------------------
    err = attempt([&] {
        const std::string what = "cannot write dataset '" + name + "' to HDF5 file " + current_path;
        const int rank_n = ncomp == 1 ? 3 : 4;
        const hsize_t gdims[4] = {static_cast<hsize_t>(slab.global[2]), static_cast<hsize_t>(slab.global[1]),
                                  static_cast<hsize_t>(slab.global[0]), static_cast<hsize_t>(ncomp)};
        const hsize_t off[4] = {static_cast<hsize_t>(slab.offset[2]), static_cast<hsize_t>(slab.offset[1]),
                                static_cast<hsize_t>(slab.offset[0]), 0};
        const hsize_t cnt[4] = {static_cast<hsize_t>(slab.count[2]), static_cast<hsize_t>(slab.count[1]),
                                static_cast<hsize_t>(slab.count[0]), static_cast<hsize_t>(ncomp)};
        H5Id dset = create_and_write_block(file.get(), name, file_type, mem_type, rank_n, gdims, off, cnt,
                                           local_nodes > 0, data, what);
        write_attribute(dset.get(), "units", units, where());
        dset.close(what);
    });
    collective_check(comm, err);

    if (!current.has_grid) {
        current.has_grid = true;
        current.global = slab.global;
        current.geometry = geometry;
    }
    current.fields.push_back(FieldInfo{name, units, ncomp, mask});
}

void OutputWriter::grid_field(const std::string& name, const double* data, const GridSlab& slab, int ncomp,
                              const std::string& units, const GridGeometry& geometry)
{
    impl_->write_grid(name, data, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, slab, ncomp, units, geometry, false);
}

void OutputWriter::grid_mask(const std::string& name, const unsigned char* data, const GridSlab& slab,
                             const GridGeometry& geometry)
{
    impl_->write_grid(name, data, H5T_STD_U8LE, H5T_NATIVE_UCHAR, slab, 1, "1", geometry, true);
}

void OutputWriter::attribute(const std::string& name, double value)
{
    auto& m = *impl_;
    std::string err = m.not_open("attribute");
    if (err.empty()) err = check_name(name, "output " + m.current.h5_name + ": attribute");
    collective_check(m.comm, err);
    err = attempt([&] { write_attribute(m.file.get(), name, value, m.where()); });
    collective_check(m.comm, err);
}

void OutputWriter::attribute(const std::string& name, const std::string& value)
{
    auto& m = *impl_;
    std::string err = m.not_open("attribute");
    if (err.empty()) err = check_name(name, "output " + m.current.h5_name + ": attribute");
    collective_check(m.comm, err);
    err = attempt([&] { write_attribute(m.file.get(), name, value, m.where()); });
    collective_check(m.comm, err);
}

void OutputWriter::Impl::write_xdmf()
{
    if (!scene.empty()) {
        // The scene: per time a spatial collection of the fluid's grid and the modules' grids.
        // Written first, so a time in the fields' series is in the scene too.
        const fs::path one = fs::path(dir) / (step_name(scene, current.step) + ".xmf");
        write_text_atomic(one, std::string(xdmf_head) + scene_grid(scene, prefix, current, 4) + xdmf_tail, "XDMF file");
        std::ostringstream s;
        s << xdmf_head;
        s << "    <Grid Name=\"" << xml_escape(scene) << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
        for (const auto& t : times) s << scene_grid(scene, prefix, t, 6);
        s << "    </Grid>\n" << xdmf_tail;
        write_text_atomic(fs::path(dir) / (scene + ".xmf"), s.str(), "XDMF scene");
    }
    if (!current.has_grid) return; // module grids only: in the scene, no fields file
    // The per-time file.
    const fs::path one = fs::path(dir) / (current.grid_name + ".xmf");
    write_text_atomic(one, std::string(xdmf_head) + xdmf_grid(current, 4) + xdmf_tail, "XDMF file");
    // The temporal collection, with inline copies of every time's grid.
    std::ostringstream s;
    s << xdmf_head;
    s << "    <Grid Name=\"" << xml_escape(prefix) << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& t : times)
        if (t.has_grid) s << xdmf_grid(t, 6);
    s << "    </Grid>\n" << xdmf_tail;
    write_text_atomic(series, s.str(), "XDMF series");
}

void OutputWriter::end()
{
    auto& m = *impl_;
    collective_check(m.comm, m.not_open("end"));
    m.open = false;
    std::string err = attempt([&] { m.file.close("cannot close HDF5 file " + m.current_path); });
    m.file.reset();
    collective_check(m.comm, err);

    // Attributes only: nothing for ParaView (a scene lists a time that has a module's grid). The
    // added grids are rank 0's, so only rank 0 knows whether such a time is listed; every rank
    // reaches the collective check.
    const bool listed = m.current.has_grid || (!m.scene.empty() && !m.current.extra.empty());
    if (listed) {
        // Same step again replaces its entry; keep the series ordered by step.
        m.times.erase(std::remove_if(m.times.begin(), m.times.end(),
                                     [&](const TimeEntry& t) { return t.step == m.current.step; }),
                      m.times.end());
        auto pos = std::upper_bound(m.times.begin(), m.times.end(), m.current.step,
                                    [](long step, const TimeEntry& t) { return step < t.step; });
        m.times.insert(pos, m.current);
    }
    err.clear();
    if (m.rank == 0 && listed) err = attempt([&] { m.write_xdmf(); });
    collective_check(m.comm, err);
}

void OutputWriter::set_run_attribute(const std::string& name, const std::string& value)
{
    const std::string err = check_name(name, "OutputWriter: run attribute");
    if (!err.empty()) throw Error(err);
    impl_->run_attributes[name] = value;
}

void OutputWriter::set_run_attribute(const std::string& name, double value)
{
    const std::string err = check_name(name, "OutputWriter: run attribute");
    if (!err.empty()) throw Error(err);
    impl_->run_attributes[name] = value;
}

void OutputWriter::write_scene(const std::string& name)
{
    std::string err = check_name(name, "OutputWriter: scene name");
    if (err.empty() && name == impl_->prefix)
        err = "OutputWriter: the scene name '" + name + "' is the writer's prefix; its files would collide";
    if (!err.empty()) throw Error(err);
    impl_->scene = name;
}

void OutputWriter::add_grid(const std::string& grid_xml)
{
    auto& m = *impl_;
    if (!m.open) throw Error(m.not_open("add_grid"));
    if (grid_xml.find("<Grid") == std::string::npos)
        throw Error("OutputWriter " + m.prefix + ": add_grid() was given no <Grid> element");
    m.current.extra.push_back(grid_xml);
}

std::string OutputWriter::scene_path() const
{
    return impl_->scene.empty() ? std::string() : (fs::path(impl_->dir) / (impl_->scene + ".xmf")).string();
}

const std::string& OutputWriter::dir() const { return impl_->dir; }
const std::string& OutputWriter::series_path() const { return impl_->series; }
std::string OutputWriter::current_file() const { return impl_->last_path; }

// =============================================================================================
// TimeSeries
// =============================================================================================

struct TimeSeries::Impl {
    MPI_Comm comm = MPI_COMM_NULL;
    int rank = 0;
    std::string path, csv, h5;
    std::vector<std::string> columns, units;
    std::vector<std::vector<double>> data; ///< per column
    std::FILE* out = nullptr;              ///< rank 0
    bool dirty = false;

    void write_h5() const;
};

TimeSeries::TimeSeries(MPI_Comm comm, std::string path, std::vector<std::string> columns,
                       std::vector<std::string> units)
    : impl_(std::make_unique<Impl>())
{
    h5_init();
    auto& m = *impl_;
    m.comm = comm;
    MPI_Comm_rank(comm, &m.rank);
    m.path = std::move(path);
    m.csv = m.path + ".csv";
    m.h5 = m.path + ".h5";
    m.columns = std::move(columns);
    m.units = std::move(units);

    std::string err;
    const std::string what = "time series " + m.csv;
    if (m.path.empty())
        err = "TimeSeries: empty path";
    else if (m.columns.empty())
        err = what + ": no columns";
    else if (m.units.size() != m.columns.size())
        err = what + ": " + std::to_string(m.columns.size()) + " columns but " + std::to_string(m.units.size()) +
              " units";
    for (size_t i = 0; i < m.columns.size() && err.empty(); ++i) {
        const std::string& c = m.columns[i];
        err = check_name(c, what + ": column");
        if (err.empty() && c.find_first_of(",\"\n\r") != std::string::npos)
            err = what + ": column '" + c + "' contains a comma, quote or newline";
        if (err.empty() && m.units[i].find_first_of(",\"\n\r[]") != std::string::npos)
            err = what + ": unit '" + m.units[i] + "' of column '" + c + "' contains one of , \" [ ] or a newline";
        for (size_t j = 0; j < i && err.empty(); ++j)
            if (m.columns[j] == c) err = what + ": column '" + c + "' appears twice";
    }
    collective_check(comm, err);
    m.data.resize(m.columns.size());

    const fs::path parent = fs::path(m.path).parent_path();
    make_directory(comm, parent, "time-series");
    err.clear();
    if (m.rank == 0) {
        m.out = std::fopen(m.csv.c_str(), "w");
        if (!m.out) {
            err = "cannot create time series " + m.csv + ": " + std::strerror(errno);
        } else {
            std::string header;
            for (size_t i = 0; i < m.columns.size(); ++i) {
                if (i) header += ',';
                header += m.columns[i];
                if (!m.units[i].empty()) header += " [" + m.units[i] + "]";
            }
            header += '\n';
            if (std::fputs(header.c_str(), m.out) < 0 || std::fflush(m.out) != 0)
                err = "cannot write time series " + m.csv + ": " + std::strerror(errno);
        }
    }
    collective_check(comm, err);
}

TimeSeries::~TimeSeries()
{
    if (!impl_) return;
    auto& m = *impl_;
    if (m.rank != 0) return;
    if (m.out) std::fclose(m.out);
    m.out = nullptr;
    if (!m.dirty) return;
    if (mpi_finalized()) {
        // HDF5 (parallel build) shut down with MPI; the CSV is complete.
        log::warn("time series " + m.h5 + " not written: TimeSeries outlived MPI (the CSV is complete)");
        return;
    }
    const std::string err = attempt([&] { m.write_h5(); });
    if (!err.empty()) log::warn(err);
}

void TimeSeries::append(const std::vector<double>& row)
{
    auto& m = *impl_;
    if (row.size() != m.columns.size())
        throw Error("time series " + m.csv + ": row of " + std::to_string(row.size()) + " values, expected " +
                    std::to_string(m.columns.size()) + " (one per column)");
    for (size_t i = 0; i < row.size(); ++i) m.data[i].push_back(row[i]);
    m.dirty = true;
    std::string err;
    if (m.rank == 0) {
        std::string line;
        for (size_t i = 0; i < row.size(); ++i) {
            if (i) line += ',';
            line += num(row[i]);
        }
        line += '\n';
        // Flushed every row: a crash leaves a complete CSV up to the last row.
        if (!m.out || std::fputs(line.c_str(), m.out) < 0 || std::fflush(m.out) != 0)
            err = "cannot write time series " + m.csv + ": " + std::strerror(errno);
    }
    collective_check(m.comm, err);
}

void TimeSeries::Impl::write_h5() const
{
    const std::string tmp = h5 + ".tmp";
    const std::string what = "cannot write HDF5 time series " + h5;
    {
        H5Id file(check_id(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), what), H5Fclose);
        const hsize_t n = data.empty() ? 0 : data.front().size();
        for (size_t i = 0; i < columns.size(); ++i) {
            const std::string dwhat = what + ": dataset '" + columns[i] + "'";
            H5Id space(check_id(H5Screate_simple(1, &n, nullptr), dwhat), H5Sclose);
            H5Id dset(check_id(H5Dcreate2(file.get(), columns[i].c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                          H5P_DEFAULT, H5P_DEFAULT),
                               dwhat),
                      H5Dclose);
            if (n > 0)
                check(H5Dwrite(dset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data[i].data()), dwhat);
            write_attribute(dset.get(), "units", units[i], "time series " + h5);
            dset.close(dwhat);
        }
        file.close(what);
    }
    std::error_code ec;
    fs::rename(tmp, h5, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(what + ": rename failed: " + ec.message());
    }
}

void TimeSeries::flush()
{
    auto& m = *impl_;
    std::string err;
    if (m.rank == 0) {
        err = attempt([&] { m.write_h5(); });
        if (err.empty()) m.dirty = false;
    }
    collective_check(m.comm, err);
}

const std::string& TimeSeries::csv_path() const { return impl_->csv; }

// =============================================================================================
// Serial series (meshes, particles)
// =============================================================================================

void write_file_atomic(const std::string& path, const std::string& text, const std::string& kind)
{
    write_text_atomic(path, text, kind);
}

struct SerialSeriesWriter::Impl {
    std::string dir, prefix, name, path, tmp, what;
    std::vector<std::string>* grids = nullptr;
    H5Id file;
    template <class T>
    void dataset(const std::string& ds, hid_t type, const T* data, long rows, int cols, const std::string& units)
    {
        if (!file.valid()) throw Error("output " + prefix + ": dataset '" + ds + "' written outside begin()/end()");
        const std::string w = what + ": dataset '" + ds + "'";
        const hsize_t dims[2] = {hsize_t(rows), hsize_t(cols)};
        H5Id space(check_id(H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr), w), H5Sclose);
        H5Id set(check_id(H5Dcreate2(file.get(), ds.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                          w),
                 H5Dclose);
        if (rows > 0) check(H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), w);
        h5support::write_attribute(set.get(), "units", units, w);
        set.close(w);
    }
};

SerialSeriesWriter::SerialSeriesWriter(std::string dir, std::string prefix, std::vector<std::string>& grids)
    : impl_(std::make_unique<Impl>())
{
    impl_->dir = std::move(dir);
    impl_->prefix = std::move(prefix);
    impl_->grids = &grids;
}

SerialSeriesWriter::~SerialSeriesWriter()
{
    // An output time left unfinished (an exception between begin and end): drop its temporary.
    if (impl_->file.valid()) {
        impl_->file = H5Id();
        std::error_code ec;
        fs::remove(impl_->tmp, ec);
    }
}

void SerialSeriesWriter::begin(long step)
{
    h5_init();
    std::error_code ec;
    fs::create_directories(impl_->dir, ec);
    if (ec) throw Error("cannot create the output folder '" + impl_->dir + "': " + ec.message());
    impl_->name = step_name(impl_->prefix, step) + ".h5";
    impl_->path = impl_->dir + "/" + impl_->name;
    impl_->tmp = impl_->path + ".tmp";
    impl_->what = "output '" + impl_->path + "'";
    impl_->file = H5Id(check_id(H5Fcreate(impl_->tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                                "cannot create " + impl_->what),
                       H5Fclose);
}

void SerialSeriesWriter::dataset(const std::string& name, const double* data, long rows, int cols,
                                 const std::string& units)
{
    impl_->dataset(name, H5T_NATIVE_DOUBLE, data, rows, cols, units);
}

void SerialSeriesWriter::dataset(const std::string& name, const std::int64_t* data, long rows, int cols,
                                 const std::string& units)
{
    impl_->dataset(name, H5T_NATIVE_INT64, data, rows, cols, units);
}

void SerialSeriesWriter::dataset(const std::string& name, const int* data, long rows, int cols,
                                 const std::string& units)
{
    impl_->dataset(name, H5T_NATIVE_INT, data, rows, cols, units);
}

const std::string& SerialSeriesWriter::file_name() const { return impl_->name; }

void SerialSeriesWriter::end(const std::string& grid_xml)
{
    if (!impl_->file.valid()) throw Error("output " + impl_->prefix + ": end() without begin()");
    impl_->file.close("cannot close " + impl_->what);
    std::error_code ec;
    fs::rename(impl_->tmp, impl_->path, ec);
    if (ec) {
        fs::remove(impl_->tmp, ec);
        throw Error("cannot create " + impl_->what + ": renaming its temporary file into place failed: " + ec.message());
    }
    const std::string stem = impl_->path.substr(0, impl_->path.size() - 3);
    write_text_atomic(stem + ".xmf", std::string(xdmf_head) + grid_xml + xdmf_tail, "XDMF file");
    impl_->grids->push_back(grid_xml);
    std::string all = std::string(xdmf_head) + "    <Grid Name=\"" + impl_->prefix +
                      "_series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& g : *impl_->grids) all += g;
    write_text_atomic(impl_->dir + "/" + impl_->prefix + ".xmf", all + "    </Grid>\n" + xdmf_tail, "XDMF series");
}

} // namespace hemoscale

// hemoscale — tests/unit/core/test_output.cpp: OutputWriter (parallel HDF5 + XDMF) and TimeSeries.
// Runs on any number of ranks: each test computes its slabs from the communicator size.
#include "core/output.hpp"

#include "core/error.hpp"

#include "tests/support/scene.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using hemoscale::GridGeometry;
using hemoscale::GridSlab;
using hemoscale::OutputWriter;
using hemoscale::TimeSeries;

namespace {

int comm_rank()
{
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int comm_size()
{
    int s = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
}

/// A fresh folder, the same on every rank, removed at the end of the test.
class OutputTest : public ::testing::Test {
protected:
    void SetUp() override { dir = hemoscale::test_support::shared_temp_dir("hemoscale_test_output"); }
    void TearDown() override
    {
        MPI_Barrier(MPI_COMM_WORLD);
        if (comm_rank() == 0 && !::testing::Test::HasFailure()) fs::remove_all(dir);
    }
    std::string dir;
};

// --- reading back with the HDF5 C API (serial driver, read-only) -------------------------------

struct File {
    explicit File(const std::string& path) : id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {}
    ~File()
    {
        if (id >= 0) H5Fclose(id);
    }
    hid_t id;
};

std::vector<hsize_t> dataset_shape(hid_t file, const std::string& name)
{
    hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    if (d < 0) return {};
    hid_t s = H5Dget_space(d);
    std::vector<hsize_t> dims(static_cast<size_t>(H5Sget_simple_extent_ndims(s)));
    H5Sget_simple_extent_dims(s, dims.data(), nullptr);
    H5Sclose(s);
    H5Dclose(d);
    return dims;
}

template <class T>
std::vector<T> read_dataset(hid_t file, const std::string& name, hid_t mem_type)
{
    std::vector<T> out;
    hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    if (d < 0) return out;
    hid_t s = H5Dget_space(d);
    out.resize(static_cast<size_t>(H5Sget_simple_extent_npoints(s)));
    if (!out.empty()) H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
    H5Sclose(s);
    H5Dclose(d);
    return out;
}

H5T_class_t dataset_class(hid_t file, const std::string& name, size_t* size)
{
    hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
    hid_t t = H5Dget_type(d);
    const H5T_class_t c = H5Tget_class(t);
    *size = H5Tget_size(t);
    H5Tclose(t);
    H5Dclose(d);
    return c;
}

/// Attribute `name` of object `obj` ("/" for the root group).
std::string string_attribute(hid_t file, const std::string& obj, const std::string& name)
{
    hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return "<missing>";
    hid_t ft = H5Aget_type(a);
    std::string out;
    if (H5Tget_class(ft) == H5T_STRING) {
        if (H5Tis_variable_str(ft) > 0) {
            hid_t mt = H5Tcopy(H5T_C_S1);
            H5Tset_size(mt, H5T_VARIABLE);
            H5Tset_cset(mt, H5Tget_cset(ft));
            char* p = nullptr;
            H5Aread(a, mt, &p);
            if (p) out = p;
            hid_t sp = H5Aget_space(a);
            H5Dvlen_reclaim(mt, sp, H5P_DEFAULT, &p);
            H5Sclose(sp);
            H5Tclose(mt);
        } else {
            std::vector<char> buf(H5Tget_size(ft) + 1, '\0');
            H5Aread(a, ft, buf.data());
            out = buf.data();
        }
    } else {
        out = "<not a string>";
    }
    H5Tclose(ft);
    H5Aclose(a);
    return out;
}

template <class T>
T numeric_attribute(hid_t file, const std::string& obj, const std::string& name, hid_t mem_type,
                    H5T_class_t* cls = nullptr)
{
    T v{};
    hid_t a = H5Aopen_by_name(file, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return v;
    if (cls) {
        hid_t ft = H5Aget_type(a);
        *cls = H5Tget_class(ft);
        H5Tclose(ft);
    }
    H5Aread(a, mem_type, &v);
    H5Aclose(a);
    return v;
}

std::string slurp(const fs::path& p)
{
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

int count(const std::string& text, const std::string& what)
{
    int n = 0;
    for (size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
    return n;
}

// --- the grid and its known values ---------------------------------------------------------------

constexpr long NX = 5, NY = 4, NZ = 3;

double value(long x, long y, long z, int c) { return x + 10.0 * y + 100.0 * z + 1000.0 * c + 0.25; }
unsigned char mask_value(long x, long y, long z) { return static_cast<unsigned char>((x + y + z) % 2); }

/// Block distribution of n nodes over `size` ranks; ranks beyond n own nothing.
void split(long n, int rank, int size, long& offset, long& cnt)
{
    const long base = n / size, extra = n % size;
    cnt = base + (rank < extra ? 1 : 0);
    offset = rank * base + std::min<long>(rank, extra);
}

enum class Split { z, x, rank0 };

GridSlab make_slab(Split how)
{
    GridSlab s;
    s.global = {NX, NY, NZ};
    s.offset = {0, 0, 0};
    s.count = {NX, NY, NZ};
    const int r = comm_rank(), n = comm_size();
    switch (how) {
    case Split::z: split(NZ, r, n, s.offset[2], s.count[2]); break;
    case Split::x: split(NX, r, n, s.offset[0], s.count[0]); break;
    case Split::rank0:
        if (r != 0) s.count = {0, 0, 0};
        break;
    }
    return s;
}

template <class T, class F>
std::vector<T> slab_data(const GridSlab& s, int ncomp, F f)
{
    std::vector<T> v;
    for (long z = 0; z < s.count[2]; ++z)
        for (long y = 0; y < s.count[1]; ++y)
            for (long x = 0; x < s.count[0]; ++x)
                for (int c = 0; c < ncomp; ++c) v.push_back(f(x + s.offset[0], y + s.offset[1], z + s.offset[2], c));
    return v;
}

const GridGeometry geometry{{1.0, 2.0, 3.0}, 0.5};

/// Writes two output times of density (scalar), velocity (vector) and solid (mask); checks them.
void write_and_check(const std::string& dir, Split how)
{
    const GridSlab slab = make_slab(how);
    const auto rho = slab_data<double>(slab, 1, value);
    const auto u = slab_data<double>(slab, 3, value);
    const auto solid = slab_data<unsigned char>(slab, 1, [](long x, long y, long z, int) { return mask_value(x, y, z); });

    std::string deck = "fluid:\n  tau: 0.8\n";
    while (deck.size() < 100000) deck += "  # padding line so the deck is larger than an object header\n";

    OutputWriter out(MPI_COMM_WORLD, dir + "/nested/out", "fluid");
    out.set_run_attribute("deck", deck);
    out.set_run_attribute("fluid.tau", 0.8);
    EXPECT_EQ(out.series_path(), dir + "/nested/out/fluid.xmf");
    for (long step : {0L, 10L}) {
        out.begin(step, step * 1.5e-7);
        out.grid_field("density", rho.data(), slab, 1, "kg/m^3", geometry);
        out.grid_field("velocity", u.data(), slab, 3, "m/s", geometry);
        out.grid_mask("solid", solid.data(), slab, geometry);
        out.attribute("fluid.mass", 1.25e-12);
        out.attribute("note", std::string("written at step ") + std::to_string(step));
        out.end();
    }
    EXPECT_EQ(out.current_file(), dir + "/nested/out/fluid_000000010.h5");
    MPI_Barrier(MPI_COMM_WORLD);

    // --- HDF5 contents ------------------------------------------------------------------------
    File f(out.current_file());
    ASSERT_GE(f.id, 0) << out.current_file();
    EXPECT_EQ(dataset_shape(f.id, "density"), (std::vector<hsize_t>{NZ, NY, NX}));
    EXPECT_EQ(dataset_shape(f.id, "velocity"), (std::vector<hsize_t>{NZ, NY, NX, 3}));
    EXPECT_EQ(dataset_shape(f.id, "solid"), (std::vector<hsize_t>{NZ, NY, NX}));
    size_t size = 0;
    EXPECT_EQ(dataset_class(f.id, "density", &size), H5T_FLOAT);
    EXPECT_EQ(size, 8u);
    EXPECT_EQ(dataset_class(f.id, "solid", &size), H5T_INTEGER);
    EXPECT_EQ(size, 1u);

    const auto rho_r = read_dataset<double>(f.id, "density", H5T_NATIVE_DOUBLE);
    const auto u_r = read_dataset<double>(f.id, "velocity", H5T_NATIVE_DOUBLE);
    const auto m_r = read_dataset<unsigned char>(f.id, "solid", H5T_NATIVE_UCHAR);
    ASSERT_EQ(rho_r.size(), static_cast<size_t>(NX * NY * NZ));
    ASSERT_EQ(u_r.size(), static_cast<size_t>(NX * NY * NZ * 3));
    ASSERT_EQ(m_r.size(), static_cast<size_t>(NX * NY * NZ));
    int bad = 0;
    for (long z = 0; z < NZ; ++z)
        for (long y = 0; y < NY; ++y)
            for (long x = 0; x < NX; ++x) {
                const size_t n = static_cast<size_t>((z * NY + y) * NX + x);
                bad += rho_r[n] != value(x, y, z, 0);
                bad += m_r[n] != mask_value(x, y, z);
                for (int c = 0; c < 3; ++c) bad += u_r[3 * n + static_cast<size_t>(c)] != value(x, y, z, c);
            }
    EXPECT_EQ(bad, 0) << "values differ from the written ones";

    EXPECT_EQ(string_attribute(f.id, "density", "units"), "kg/m^3");
    EXPECT_EQ(string_attribute(f.id, "velocity", "units"), "m/s");
    H5T_class_t cls{};
    EXPECT_EQ(numeric_attribute<std::int64_t>(f.id, "/", "step", H5T_NATIVE_INT64, &cls), 10);
    EXPECT_EQ(cls, H5T_INTEGER);
    EXPECT_DOUBLE_EQ(numeric_attribute<double>(f.id, "/", "time", H5T_NATIVE_DOUBLE, &cls), 1.5e-6);
    EXPECT_EQ(cls, H5T_FLOAT);
    EXPECT_EQ(numeric_attribute<double>(f.id, "/", "fluid.tau", H5T_NATIVE_DOUBLE, &cls), 0.8);
    EXPECT_EQ(cls, H5T_FLOAT);
    EXPECT_EQ(numeric_attribute<double>(f.id, "/", "fluid.mass", H5T_NATIVE_DOUBLE), 1.25e-12);
    EXPECT_EQ(string_attribute(f.id, "/", "deck"), deck);
    EXPECT_EQ(string_attribute(f.id, "/", "note"), "written at step 10");

    // --- XDMF ---------------------------------------------------------------------------------
    const fs::path xdir = fs::path(dir) / "nested/out";
    const std::string one = slurp(xdir / "fluid_000000010.xmf");
    ASSERT_FALSE(one.empty());
    EXPECT_NE(one.find("TopologyType=\"3DCoRectMesh\" Dimensions=\"3 4 5\""), std::string::npos) << one;
    EXPECT_NE(one.find("GeometryType=\"ORIGIN_DXDYDZ\""), std::string::npos);
    EXPECT_NE(one.find("Format=\"XML\">3 2 1</DataItem>"), std::string::npos) << "origin must be z y x";
    EXPECT_NE(one.find("Format=\"XML\">0.5 0.5 0.5</DataItem>"), std::string::npos);
    EXPECT_NE(one.find("<Attribute Name=\"density\" AttributeType=\"Scalar\" Center=\"Node\">"), std::string::npos);
    EXPECT_NE(one.find("<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">"), std::string::npos);
    EXPECT_NE(one.find("Dimensions=\"3 4 5 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
                       "fluid_000000010.h5:/velocity</DataItem>"),
              std::string::npos);
    EXPECT_NE(one.find("NumberType=\"UChar\" Precision=\"1\" Format=\"HDF\">fluid_000000010.h5:/solid"),
              std::string::npos);
    EXPECT_NE(one.find("<Time Value=\"1.5e-06\"/>"), std::string::npos);

    const std::string series = slurp(out.series_path());
    EXPECT_NE(series.find("GridType=\"Collection\" CollectionType=\"Temporal\""), std::string::npos) << series;
    EXPECT_EQ(count(series, "<Grid Name=\"fluid_"), 2);
    EXPECT_NE(series.find("<Time Value=\"0\"/>"), std::string::npos);
    EXPECT_NE(series.find("<Time Value=\"1.5e-06\"/>"), std::string::npos);
    EXPECT_LT(series.find("fluid_000000000.h5:/density"), series.find("fluid_000000010.h5:/density"));

    // Every HDF data item resolves, relative to the xmf's folder, to an existing dataset.
    const std::regex item("Format=\"HDF\">([^:<]+):(/[^<]+)</DataItem>");
    int items = 0;
    for (const std::string* text : {&one, &series}) {
        for (std::sregex_iterator it(text->begin(), text->end(), item), e; it != e; ++it) {
            ++items;
            const fs::path h5 = xdir / (*it)[1].str();
            ASSERT_TRUE(fs::exists(h5)) << h5;
            File g(h5.string());
            EXPECT_GT(H5Lexists(g.id, (*it)[2].str().c_str(), H5P_DEFAULT), 0) << h5 << (*it)[2];
        }
    }
    EXPECT_EQ(items, 3 + 6);
    EXPECT_FALSE(fs::exists(xdir / "fluid.xmf.tmp"));
}

} // namespace

TEST_F(OutputTest, SlabsSplitAlongZ) { write_and_check(dir, Split::z); }
TEST_F(OutputTest, SlabsSplitAlongX) { write_and_check(dir, Split::x); }
TEST_F(OutputTest, EmptySlabsOnAllButRankZero) { write_and_check(dir, Split::rank0); }

TEST_F(OutputTest, SameStepTwiceReplacesItsSeriesEntry)
{
    const GridSlab slab = make_slab(Split::z);
    const auto rho = slab_data<double>(slab, 1, value);
    OutputWriter out(MPI_COMM_WORLD, dir, "p");
    for (long step : {5L, 5L, 7L}) {
        out.begin(step, 1.0 * step);
        out.grid_field("density", rho.data(), slab, 1, "kg/m^3", geometry);
        out.end();
    }
    const std::string series = slurp(out.series_path());
    EXPECT_EQ(count(series, "<Grid Name=\"p_"), 2);
    // An output time with attributes only has no grid: no xmf, not in the series.
    out.begin(9, 9.0);
    out.attribute("x", 1.0);
    out.end();
    EXPECT_TRUE(fs::exists(out.current_file()));
    EXPECT_FALSE(fs::exists(dir + "/p_000000009.xmf"));
    EXPECT_EQ(count(slurp(out.series_path()), "<Grid Name=\"p_"), 2);
}

TEST_F(OutputTest, MisuseGivesErrorsOnEveryRank)
{
    const GridSlab slab = make_slab(Split::z);
    const auto rho = slab_data<double>(slab, 1, value);
    OutputWriter out(MPI_COMM_WORLD, dir, "m");
    EXPECT_THROW(out.grid_field("density", rho.data(), slab, 1, "kg/m^3", geometry), hemoscale::Error);
    EXPECT_THROW(out.end(), hemoscale::Error);
    out.begin(1, 0.0);
    EXPECT_THROW(out.begin(2, 0.0), hemoscale::Error);
    // Slabs that do not tile the grid.
    GridSlab wrong = slab;
    wrong.count[1] = comm_rank() == 0 ? NY - 1 : wrong.count[1];
    try {
        out.grid_field("density", rho.data(), wrong, 1, "kg/m^3", geometry);
        ADD_FAILURE() << "no error for slabs that do not tile the grid";
    } catch (const hemoscale::Error& e) {
        EXPECT_NE(std::string(e.what()).find("tile"), std::string::npos) << e.what();
    }
    // Out of range on one rank only: every rank throws.
    GridSlab outside = slab;
    if (comm_rank() == comm_size() - 1) outside.offset[0] = 3;
    EXPECT_THROW(out.grid_field("density", rho.data(), outside, 1, "kg/m^3", geometry), hemoscale::Error);
    out.grid_field("density", rho.data(), slab, 1, "kg/m^3", geometry);
    EXPECT_THROW(out.grid_field("density", rho.data(), slab, 1, "kg/m^3", geometry), hemoscale::Error);
    GridGeometry other = geometry;
    other.spacing_um = 2.0;
    EXPECT_THROW(out.grid_field("pressure", rho.data(), slab, 1, "Pa", other), hemoscale::Error);
    EXPECT_THROW(out.grid_field("a/b", rho.data(), slab, 1, "Pa", geometry), hemoscale::Error);
    out.end();
    File f(out.current_file());
    EXPECT_EQ(dataset_shape(f.id, "density"), (std::vector<hsize_t>{NZ, NY, NX}));
}

TEST_F(OutputTest, UnwritableDirectoryGivesClearError)
{
    try {
        OutputWriter out(MPI_COMM_WORLD, "/proc/hemoscale_no_such/out", "fluid");
        ADD_FAILURE() << "no error for a directory under /proc";
    } catch (const hemoscale::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("cannot create output directory /proc/hemoscale_no_such/out"), std::string::npos) << msg;
    }
    // The directory exists but no file can be created in it: HDF5 fails, on every rank.
    OutputWriter out(MPI_COMM_WORLD, "/proc", "fluid");
    try {
        out.begin(3, 0.0);
        ADD_FAILURE() << "no error for an HDF5 file under /proc";
    } catch (const hemoscale::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("cannot create HDF5 file /proc/fluid_000000003.h5: "), std::string::npos) << msg;
    }
    try {
        TimeSeries ts(MPI_COMM_WORLD, "/proc/series", {"time"}, {"s"});
        ADD_FAILURE() << "no error for a time series under /proc";
    } catch (const hemoscale::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("cannot create time series /proc/series.csv: "), std::string::npos) << msg;
    }
    // A directory name taken by a file.
    if (comm_rank() == 0) {
        fs::create_directories(dir);
        std::ofstream(dir + "/file") << "x";
    }
    MPI_Barrier(MPI_COMM_WORLD);
    EXPECT_THROW(OutputWriter(MPI_COMM_WORLD, dir + "/file", "fluid"), hemoscale::Error);
}

TEST_F(OutputTest, TimeSeriesCsvAndHdf5)
{
    const std::string path = dir + "/run/series";
    const std::vector<std::vector<double>> rows = {{0.0, 1.0e-12, 0.01}, {1.5e-7, 0.1, 0.02}, {3e-7, 1.0 / 3.0, 0.03}};
    {
        TimeSeries ts(MPI_COMM_WORLD, path, {"time", "fluid.flow_rate", "fluid.max_mach"}, {"s", "m^3/s", ""});
        EXPECT_EQ(ts.csv_path(), path + ".csv");
        for (const auto& r : rows) ts.append(r);
        EXPECT_THROW(ts.append({1.0}), hemoscale::Error);
        ts.flush();
        MPI_Barrier(MPI_COMM_WORLD);

        std::ifstream csv(path + ".csv");
        std::string line;
        std::getline(csv, line);
        EXPECT_EQ(line, "time [s],fluid.flow_rate [m^3/s],fluid.max_mach");
        for (const auto& r : rows) {
            ASSERT_TRUE(std::getline(csv, line));
            std::stringstream s(line);
            std::string cell;
            for (double v : r) {
                ASSERT_TRUE(std::getline(s, cell, ','));
                EXPECT_EQ(std::strtod(cell.c_str(), nullptr), v) << line; // lossless
            }
        }
        EXPECT_FALSE(std::getline(csv, line));

        File f(path + ".h5");
        ASSERT_GE(f.id, 0);
        EXPECT_EQ(dataset_shape(f.id, "fluid.flow_rate"), (std::vector<hsize_t>{3}));
        const auto q = read_dataset<double>(f.id, "fluid.flow_rate", H5T_NATIVE_DOUBLE);
        ASSERT_EQ(q.size(), 3u);
        for (size_t i = 0; i < 3; ++i) EXPECT_EQ(q[i], rows[i][1]);
        EXPECT_EQ(string_attribute(f.id, "time", "units"), "s");
        EXPECT_EQ(string_attribute(f.id, "fluid.flow_rate", "units"), "m^3/s");
        EXPECT_EQ(string_attribute(f.id, "fluid.max_mach", "units"), "");

        MPI_Barrier(MPI_COMM_WORLD); // every rank has read the files before rank 0 appends
        ts.append({4.5e-7, 0.5, 0.04}); // written to series.h5 by the destructor
    }
    MPI_Barrier(MPI_COMM_WORLD);
    File f(path + ".h5");
    EXPECT_EQ(read_dataset<double>(f.id, "time", H5T_NATIVE_DOUBLE).size(), 4u);

    EXPECT_THROW(TimeSeries(MPI_COMM_WORLD, path, {"time", "a"}, {"s"}), hemoscale::Error);
    EXPECT_THROW(TimeSeries(MPI_COMM_WORLD, path, {"time", "a,b"}, {"s", ""}), hemoscale::Error);

    // An empty series still gives valid, empty datasets.
    {
        TimeSeries ts(MPI_COMM_WORLD, dir + "/empty", {"time"}, {"s"});
        ts.flush();
    }
    MPI_Barrier(MPI_COMM_WORLD);
    File e(dir + "/empty.h5");
    EXPECT_EQ(dataset_shape(e.id, "time"), (std::vector<hsize_t>{0}));
}

// hemoscale — tests/unit/core/test_checkpoint.cpp: CheckpointWriter/Reader, list_checkpoints.
// Runs on any number of ranks: each test splits its arrays from the communicator size.
#include "core/checkpoint.hpp"

#include "core/error.hpp"

#include "tests/support/scene.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using hemoscale::CheckpointReader;
using hemoscale::CheckpointWriter;
using hemoscale::list_checkpoints;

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

void barrier() { MPI_Barrier(MPI_COMM_WORLD); }

/// A fresh folder, the same on every rank (rank 0's pid), removed at the end of a passing test.
class CheckpointTest : public ::testing::Test {
protected:
    void SetUp() override { dir = hemoscale::test_support::shared_temp_dir("hemoscale_test_checkpoint"); }
    void TearDown() override
    {
        barrier();
        if (comm_rank() == 0 && !::testing::Test::HasFailure()) fs::remove_all(dir);
    }
    std::string path(long step) const
    {
        char buf[48];
        std::snprintf(buf, sizeof buf, "checkpoint_%09ld.h5", step);
        return (fs::path(dir) / buf).string();
    }
    std::string dir;
};

/// Message of the hemoscale::Error `f` throws ("" when it does not throw).
std::string error_of(const std::function<void()>& f)
{
    try {
        f();
    } catch (const hemoscale::Error& e) {
        return e.what();
    }
    return {};
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// The same message on every rank (compared with rank 0's).
bool same_on_all_ranks(const std::string& s)
{
    std::string r0 = s;
    int len = static_cast<int>(r0.size());
    MPI_Bcast(&len, 1, MPI_INT, 0, MPI_COMM_WORLD);
    r0.resize(static_cast<size_t>(len));
    MPI_Bcast(r0.data(), len, MPI_CHAR, 0, MPI_COMM_WORLD);
    int same = r0 == s ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &same, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    return same == 1;
}

// --- arrays and blocks -------------------------------------------------------------------------

long product(const std::vector<long>& d)
{
    long p = 1;
    for (long v : d) p *= v;
    return p;
}

/// Value at global linear index i, including awkward bit patterns.
double real_value(long i)
{
    switch (i % 11) {
    case 0: return -0.0;
    case 1: return std::numeric_limits<double>::denorm_min() * static_cast<double>(i);
    case 2: return std::numeric_limits<double>::infinity();
    case 3: return std::numeric_limits<double>::quiet_NaN();
    default: return std::sin(0.37 * static_cast<double>(i)) * 1e3 + static_cast<double>(i) / 7.0;
    }
}

std::int64_t int_value(long i)
{
    if (i % 13 == 0) return std::numeric_limits<std::int64_t>::min();
    if (i % 13 == 1) return std::numeric_limits<std::int64_t>::max();
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL);
}

template <class T>
T value(long i);
template <>
double value<double>(long i) { return real_value(i); }
template <>
std::int64_t value<std::int64_t>(long i) { return int_value(i); }

struct Block {
    std::vector<long> offset, count;
};

/// This rank's block: dimension `dim` split evenly (ranks beyond its extent own nothing).
Block split(const std::vector<long>& global, size_t dim = 0, int rank = comm_rank(), int size = comm_size())
{
    Block b{std::vector<long>(global.size(), 0), global};
    const long n = global[dim], base = n / size, extra = n % size;
    b.count[dim] = base + (rank < extra ? 1 : 0);
    b.offset[dim] = rank * base + std::min<long>(rank, extra);
    return b;
}

/// Everything on `owner`, nothing elsewhere.
Block on_one(const std::vector<long>& global, int owner = 0)
{
    Block b{std::vector<long>(global.size(), 0), global};
    if (comm_rank() != owner) b.count.assign(global.size(), 0);
    return b;
}

/// The block's values, row-major (last index fastest).
template <class T>
std::vector<T> block_values(const std::vector<long>& global, const Block& b)
{
    std::vector<T> out;
    out.reserve(static_cast<size_t>(product(b.count)));
    const size_t nd = global.size();
    std::vector<long> idx(nd, 0);
    const long n = product(b.count);
    for (long k = 0; k < n; ++k) {
        long rem = k, lin = 0;
        for (size_t d = nd; d-- > 0;) {
            idx[d] = b.offset[d] + rem % b.count[d];
            rem /= b.count[d];
        }
        for (size_t d = 0; d < nd; ++d) lin = lin * global[d] + idx[d];
        out.push_back(value<T>(lin));
    }
    return out;
}

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b)
{
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// FNV-1a 64 over the bytes of the whole array in row-major order (little-endian host).
template <class T>
std::uint64_t reference_hash(const std::vector<long>& global)
{
    std::uint64_t h = 14695981039346656037ULL;
    const std::vector<T> all = block_values<T>(global, Block{std::vector<long>(global.size(), 0), global});
    const auto* p = reinterpret_cast<const unsigned char*>(all.data());
    for (size_t i = 0; i < all.size() * sizeof(T); ++i) {
        h ^= p[i];
        h *= 1099511628211ULL;
    }
    return h;
}

// --- serial HDF5 access (rank 0) --------------------------------------------------------------------

std::uint64_t stored_hash(const std::string& file, const std::string& dataset)
{
    std::uint64_t h = 0;
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t a = H5Aopen_by_name(f, dataset.c_str(), "hash", H5P_DEFAULT, H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_UINT64, &h);
    H5Aclose(a);
    H5Fclose(f);
    return h;
}

/// Byte offset of a contiguous dataset's data in the file.
haddr_t data_offset(const std::string& file, const std::string& dataset)
{
    hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
    const haddr_t off = H5Dget_offset(d);
    H5Dclose(d);
    H5Fclose(f);
    return off;
}

void flip_byte(const std::string& file, std::streamoff at)
{
    std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
    io.seekg(at);
    char c = 0;
    io.get(c);
    c = static_cast<char>(c ^ 0x5a);
    io.seekp(at);
    io.put(c);
}

/// A hand-made HDF5 file with the given root attributes (format string, complete flag if >= 0).
void write_fake(const std::string& file, const std::string& format, long complete)
{
    hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    const char* p = format.c_str();
    hid_t a = H5Acreate2(f, "format", t, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, &p);
    H5Aclose(a);
    const std::int64_t step = 300;
    a = H5Acreate2(f, "step", H5T_STD_I64LE, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, &step);
    H5Aclose(a);
    const double time = 1.5;
    a = H5Acreate2(f, "time", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &time);
    H5Aclose(a);
    if (complete >= 0) {
        const std::int64_t c = complete;
        a = H5Acreate2(f, "complete", H5T_STD_I64LE, s, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, H5T_NATIVE_INT64, &c);
        H5Aclose(a);
    }
    H5Tclose(t);
    H5Sclose(s);
    H5Fclose(f);
}

/// A committed checkpoint with one real dataset "fluid/f" of `global`, split along the first dimension.
std::string write_simple(const std::string& dir, long step, const std::vector<long>& global = {64, 8})
{
    CheckpointWriter w(MPI_COMM_WORLD, dir, step, 0.5 * static_cast<double>(step));
    const Block b = split(global);
    const auto v = block_values<double>(global, b);
    w.slab("fluid", "f", v.data(), global, b.offset, b.count);
    return w.commit(10);
}

const std::vector<std::vector<long>> shapes = {{17}, {5, 3}, {4, 3, 2}, {3, 2, 2, 5}, {0, 3}, {1}};

// --- tests ----------------------------------------------------------------------------------------

TEST_F(CheckpointTest, RoundTripOneToFourDimensions)
{
    const std::string deck = "domain:\n  nx: 64\n" + std::string(300000, 'x') + "\n"; // larger than 64 KiB
    CheckpointWriter w(MPI_COMM_WORLD, dir, 1234, 2.5e-3);
    w.attribute("", "deck", deck);
    w.attribute("fluid", "tau", 0.8);
    w.attribute("fluid", "scheme", std::string("BGK"));
    for (size_t s = 0; s < shapes.size(); ++s) {
        const Block b = split(shapes[s]);
        const auto r = block_values<double>(shapes[s], b);
        const auto i = block_values<std::int64_t>(shapes[s], b);
        w.slab("fluid", "real" + std::to_string(s), r.data(), shapes[s], b.offset, b.count);
        w.slab("cells", "int" + std::to_string(s), i.data(), shapes[s], b.offset, b.count);
    }
    w.slab("", "at_root", block_values<double>({3}, on_one({3})).data(), {3}, on_one({3}).offset,
           on_one({3}).count);
    const std::string final_path = w.commit();
    EXPECT_EQ(final_path, path(1234));

    barrier();
    if (comm_rank() == 0) {
        EXPECT_TRUE(fs::exists(path(1234)));
        EXPECT_FALSE(fs::exists(path(1234) + ".tmp"));
    }
    CheckpointReader r(MPI_COMM_WORLD, final_path);
    EXPECT_EQ(r.step(), 1234);
    EXPECT_EQ(r.time(), 2.5e-3);
    EXPECT_EQ(r.deck(), deck);
    EXPECT_EQ(r.path(), final_path);
    EXPECT_EQ(r.attribute_real("fluid", "tau"), 0.8);
    EXPECT_EQ(r.attribute_string("fluid", "scheme"), "BGK");
    EXPECT_EQ(r.attribute_string("", "format"), "hemoscale-checkpoint-1");
    EXPECT_EQ(r.attribute_real("", "complete"), 1.0);
    EXPECT_TRUE(r.has("fluid", "tau"));
    EXPECT_TRUE(r.has("fluid", "real3"));
    EXPECT_TRUE(r.has("", "deck"));
    EXPECT_TRUE(r.has("", "at_root"));
    EXPECT_FALSE(r.has("fluid", "nothing"));
    EXPECT_FALSE(r.has("nogroup", "tau"));
    EXPECT_TRUE(contains(error_of([&] { r.attribute_real("fluid", "missing"); }), "fluid/missing is missing"));
    EXPECT_TRUE(contains(error_of([&] { r.attribute_real("fluid", "scheme"); }), "is not a number"));
    for (size_t s = 0; s < shapes.size(); ++s) {
        const Block b = split(shapes[s]);
        std::vector<double> rv(static_cast<size_t>(product(b.count)));
        std::vector<std::int64_t> iv(rv.size());
        r.slab("fluid", "real" + std::to_string(s), rv.data(), shapes[s], b.offset, b.count);
        r.slab("cells", "int" + std::to_string(s), iv.data(), shapes[s], b.offset, b.count);
        EXPECT_TRUE(bitwise_equal(rv, block_values<double>(shapes[s], b))) << "shape " << s;
        EXPECT_TRUE(bitwise_equal(iv, block_values<std::int64_t>(shapes[s], b))) << "shape " << s;
    }
}

TEST_F(CheckpointTest, ReadBackWithAnotherDecomposition)
{
    const std::vector<long> g = {6, 5, 4};
    {
        CheckpointWriter w(MPI_COMM_WORLD, dir, 7, 1.0);
        const Block b = split(g, 0);
        const auto v = block_values<double>(g, b);
        const auto iv = block_values<std::int64_t>(g, b);
        w.slab("m", "r", v.data(), g, b.offset, b.count);
        w.slab("m", "i", iv.data(), g, b.offset, b.count);
        w.commit();
    }
    CheckpointReader r(MPI_COMM_WORLD, path(7));
    for (const Block& b : {on_one(g, 0), on_one(g, comm_size() - 1), split(g, 1), split(g, 2)}) {
        std::vector<double> v(static_cast<size_t>(product(b.count)));
        std::vector<std::int64_t> iv(v.size());
        r.slab("m", "r", v.data(), g, b.offset, b.count);
        r.slab("m", "i", iv.data(), g, b.offset, b.count);
        EXPECT_TRUE(bitwise_equal(v, block_values<double>(g, b)));
        EXPECT_TRUE(bitwise_equal(iv, block_values<std::int64_t>(g, b)));
    }
    // Overlapping blocks (every rank reads all) are fine for reading.
    const Block all{{0, 0, 0}, g};
    std::vector<double> v(static_cast<size_t>(product(g)));
    r.slab("m", "r", v.data(), g, all.offset, all.count);
    EXPECT_TRUE(bitwise_equal(v, block_values<double>(g, all)));
}

TEST_F(CheckpointTest, HashIndependentOfDecomposition)
{
    const std::vector<long> g = {7, 3, 5};
    const std::vector<Block> ways = {split(g, 0), split(g, 1), split(g, 2), on_one(g, 0), on_one(g, comm_size() - 1)};
    for (size_t k = 0; k < ways.size(); ++k) {
        CheckpointWriter w(MPI_COMM_WORLD, dir, static_cast<long>(k), 0.0);
        const auto v = block_values<double>(g, ways[k]);
        const auto iv = block_values<std::int64_t>(g, ways[k]);
        w.slab("m", "r", v.data(), g, ways[k].offset, ways[k].count);
        w.slab("m", "i", iv.data(), g, ways[k].offset, ways[k].count);
        w.commit(10);
    }
    barrier();
    if (comm_rank() == 0) {
        const std::uint64_t hr = reference_hash<double>(g), hi = reference_hash<std::int64_t>(g);
        EXPECT_NE(hr, hi);
        for (size_t k = 0; k < ways.size(); ++k) {
            EXPECT_EQ(stored_hash(path(static_cast<long>(k)), "m/r"), hr) << "decomposition " << k;
            EXPECT_EQ(stored_hash(path(static_cast<long>(k)), "m/i"), hi) << "decomposition " << k;
        }
    }
}

TEST_F(CheckpointTest, HashOfLargeArrayOverManySlices)
{
    // 2 x 72 MiB: more than one 64 MiB slice of the hash gather.
    const std::vector<long> g = {2, 3, 1536 * 1024};
    const Block b = split(g, 2);
    std::vector<double> v(static_cast<size_t>(product(b.count)));
    for (size_t k = 0; k < v.size(); ++k) v[k] = static_cast<double>(k % 1000) + comm_rank();
    {
        CheckpointWriter w(MPI_COMM_WORLD, dir, 1, 0.0);
        w.slab("m", "big", v.data(), g, b.offset, b.count);
        w.commit();
    }
    CheckpointReader r(MPI_COMM_WORLD, path(1));
    std::vector<double> back(v.size());
    r.slab("m", "big", back.data(), g, b.offset, b.count); // verifies the hash
    EXPECT_TRUE(bitwise_equal(v, back));
}

TEST_F(CheckpointTest, KeepDeletesOlderNeverTheNewest)
{
    for (long step = 10; step <= 50; step += 10) {
        CheckpointWriter w(MPI_COMM_WORLD, dir, step, 0.0);
        w.attribute("m", "x", static_cast<double>(step));
        EXPECT_EQ(w.commit(2), path(step));
        barrier();
        if (comm_rank() == 0) {
            const auto list = list_checkpoints(dir);
            ASSERT_FALSE(list.empty());
            EXPECT_EQ(list.back(), path(step));
            EXPECT_EQ(list.size(), step == 10 ? 1u : 2u);
        }
        barrier();
    }
    if (comm_rank() == 0) {
        for (long step : {10, 20, 30}) EXPECT_FALSE(fs::exists(path(step)));
        EXPECT_TRUE(fs::exists(path(40)));
        EXPECT_TRUE(fs::exists(path(50)));
    }
    {
        CheckpointWriter w(MPI_COMM_WORLD, dir, 60, 0.0);
        w.commit(1);
    }
    barrier();
    if (comm_rank() == 0) {
        EXPECT_EQ(list_checkpoints(dir), std::vector<std::string>{path(60)});
    }
    CheckpointWriter w(MPI_COMM_WORLD, dir, 70, 0.0);
    EXPECT_TRUE(contains(error_of([&] { w.commit(0); }), "keep must be at least 1"));
}

TEST_F(CheckpointTest, WriterDestroyedWithoutCommitLeavesNothing)
{
    const std::vector<long> g = {8, 2};
    {
        CheckpointWriter w(MPI_COMM_WORLD, dir, 5, 0.0);
        const Block b = split(g);
        const auto v = block_values<double>(g, b);
        w.slab("m", "r", v.data(), g, b.offset, b.count);
    }
    {
        // An error (blocks not tiling the array) on every rank, then destruction.
        CheckpointWriter w(MPI_COMM_WORLD, dir, 6, 0.0);
        const Block b = on_one(g, 0);
        const auto v = block_values<double>(g, b);
        const std::vector<long> wrong = {9, 2};
        const std::string msg = error_of([&] { w.slab("m", "r", v.data(), wrong, b.offset, b.count); });
        EXPECT_TRUE(contains(msg, "blocks must tile it")) << msg;
        EXPECT_TRUE(same_on_all_ranks(msg));
    }
    barrier();
    if (comm_rank() == 0) {
        ASSERT_TRUE(fs::is_directory(dir));
        EXPECT_TRUE(fs::is_empty(dir));
        EXPECT_TRUE(list_checkpoints(dir).empty());
    }
}

TEST_F(CheckpointTest, WriterRefusesBadInput)
{
    CheckpointWriter w(MPI_COMM_WORLD, dir, 1, 0.0);
    const double x = 1.0;
    EXPECT_TRUE(contains(error_of([&] { w.slab("m", "r", &x, {1, 1, 1, 1, 1}, {0, 0, 0, 0, 0}, {1, 1, 1, 1, 1}); }),
                         "1 to 4 are supported"));
    EXPECT_TRUE(contains(error_of([&] { w.slab("m", "r", &x, {2}, {2}, {1}); }), "outside the global shape"));
    EXPECT_TRUE(contains(error_of([&] { w.slab("a/b", "r", &x, {1}, {0}, {1}); }), "must not contain '/'"));
    EXPECT_TRUE(contains(error_of([&] { w.attribute("", "complete", 1.0); }), "reserved name"));
    const Block b = on_one({1});
    w.slab("m", "r", &x, {1}, b.offset, b.count);
    EXPECT_TRUE(contains(error_of([&] { w.slab("m", "r", &x, {1}, b.offset, b.count); }), "written twice"));
    w.commit();
    EXPECT_TRUE(contains(error_of([&] { w.attribute("m", "y", 1.0); }), "after commit()"));
}

TEST_F(CheckpointTest, ReaderChecksShapeAndType)
{
    write_simple(dir, 1, {4, 3});
    CheckpointReader r(MPI_COMM_WORLD, path(1));
    std::vector<double> v(12);
    std::vector<std::int64_t> iv(12);
    const Block b = on_one({4, 4});
    std::string msg = error_of([&] { r.slab("fluid", "f", v.data(), {4, 4}, b.offset, b.count); });
    EXPECT_TRUE(contains(msg, "dataset fluid/f has shape [4, 3], expected [4, 4]")) << msg;
    const Block b2 = on_one({4, 3});
    msg = error_of([&] { r.slab("fluid", "f", iv.data(), {4, 3}, b2.offset, b2.count); });
    EXPECT_TRUE(contains(msg, "holds reals")) << msg;
    msg = error_of([&] { r.slab("fluid", "g", v.data(), {4, 3}, b2.offset, b2.count); });
    EXPECT_TRUE(contains(msg, "dataset fluid/g is missing")) << msg;
    // Still usable after refused calls.
    r.slab("fluid", "f", v.data(), {4, 3}, b2.offset, b2.count);
    EXPECT_TRUE(bitwise_equal(std::vector<double>(v.begin(), v.begin() + product(b2.count)),
                              block_values<double>({4, 3}, b2)));
}

TEST_F(CheckpointTest, TruncatedFileRefusedNamingThePrevious)
{
    write_simple(dir, 100);
    {
        const std::string only = write_simple(dir, 200);
        barrier();
        if (comm_rank() == 0) fs::resize_file(only, fs::file_size(only) / 2);
        barrier();
    }
    const std::string msg = error_of([&] { CheckpointReader r(MPI_COMM_WORLD, path(200)); });
    EXPECT_TRUE(contains(msg, "checkpoint " + path(200) + " is unreadable (truncated or corrupted: ")) << msg;
    EXPECT_TRUE(contains(msg, "; the previous checkpoint is " + path(100) + ": restart from it with --restart " +
                                  path(100)))
        << msg;
    EXPECT_TRUE(same_on_all_ranks(msg));
    if (comm_rank() == 0) {
        EXPECT_EQ(list_checkpoints(dir), std::vector<std::string>{path(100)});
    }
    barrier();

    // The oldest one truncated: no previous checkpoint.
    if (comm_rank() == 0) fs::resize_file(path(100), fs::file_size(path(100)) / 2);
    barrier();
    const std::string none = error_of([&] { CheckpointReader r(MPI_COMM_WORLD, path(100)); });
    EXPECT_TRUE(contains(none, "is unreadable")) << none;
    EXPECT_TRUE(contains(none, "; there is no previous checkpoint in " + dir)) << none;
}

TEST_F(CheckpointTest, FlippedByteRefusedAsCorrupted)
{
    write_simple(dir, 100);
    write_simple(dir, 200);
    barrier();
    if (comm_rank() == 0) {
        const haddr_t off = data_offset(path(200), "fluid/f");
        ASSERT_NE(off, HADDR_UNDEF);
        flip_byte(path(200), static_cast<std::streamoff>(off + 8 * 37 + 3));
    }
    barrier();
    CheckpointReader r(MPI_COMM_WORLD, path(200)); // metadata intact: opens
    const std::vector<long> g = {64, 8};
    const Block b = split(g);
    std::vector<double> v(static_cast<size_t>(product(b.count)));
    const std::string msg = error_of([&] { r.slab("fluid", "f", v.data(), g, b.offset, b.count); });
    EXPECT_TRUE(contains(msg, "checkpoint " + path(200) + ": dataset fluid/f is corrupted (hash mismatch)"))
        << msg;
    EXPECT_TRUE(contains(msg, "; the previous checkpoint is " + path(100))) << msg;
    EXPECT_TRUE(same_on_all_ranks(msg));
    CheckpointReader good(MPI_COMM_WORLD, path(100));
    good.slab("fluid", "f", v.data(), g, b.offset, b.count);
    EXPECT_TRUE(bitwise_equal(v, block_values<double>(g, b)));
}

TEST_F(CheckpointTest, IncompleteFileRefused)
{
    write_simple(dir, 100);
    {
        // Not committed, but renamed to the final name by hand (a copy of a half-written run).
        CheckpointWriter w(MPI_COMM_WORLD, dir, 200, 0.0);
        const std::vector<long> g = {8};
        const Block b = split(g);
        const auto v = block_values<double>(g, b);
        w.slab("m", "r", v.data(), g, b.offset, b.count);
        barrier();
        if (comm_rank() == 0) fs::rename(path(200) + ".tmp", path(200));
        barrier();
    }
    std::string msg = error_of([&] { CheckpointReader r(MPI_COMM_WORLD, path(200)); });
    EXPECT_TRUE(contains(msg, "checkpoint " + path(200) + " was not completely written")) << msg;
    EXPECT_TRUE(contains(msg, "; the previous checkpoint is " + path(100))) << msg;
    EXPECT_TRUE(same_on_all_ranks(msg));

    // Written with the low-level API, no complete flag; and complete = 0.
    if (comm_rank() == 0) {
        write_fake(path(300), "hemoscale-checkpoint-1", -1);
        write_fake(path(400), "hemoscale-checkpoint-1", 0);
    }
    barrier();
    for (long step : {300, 400}) {
        msg = error_of([&] { CheckpointReader r(MPI_COMM_WORLD, path(step)); });
        EXPECT_TRUE(contains(msg, "was not completely written")) << msg;
        EXPECT_TRUE(contains(msg, "; the previous checkpoint is " + path(100))) << msg;
    }
    if (comm_rank() == 0) {
        EXPECT_EQ(list_checkpoints(dir), std::vector<std::string>{path(100)});
    }
}

TEST_F(CheckpointTest, ForeignFilesRefused)
{
    std::string msg = error_of([&] { CheckpointReader r(MPI_COMM_WORLD, path(1)); });
    EXPECT_TRUE(contains(msg, "checkpoint " + path(1) + " does not exist")) << msg;
    EXPECT_TRUE(contains(msg, "there is no previous checkpoint")) << msg;

    write_simple(dir, 5);
    if (comm_rank() == 0) {
        std::ofstream(path(10)) << "domain:\n  nx: 64\n";
        write_fake(path(20), "someone-else-2", 1);
    }
    barrier();
    msg = error_of([&] { CheckpointReader r(MPI_COMM_WORLD, path(10)); });
    EXPECT_TRUE(contains(msg, "checkpoint " + path(10) + " is unreadable (truncated or corrupted: ")) << msg;
    EXPECT_TRUE(contains(msg, "; the previous checkpoint is " + path(5))) << msg;
    EXPECT_TRUE(same_on_all_ranks(msg));
    msg = error_of([&] { CheckpointReader r(MPI_COMM_WORLD, path(20)); });
    EXPECT_TRUE(contains(msg, "is not a hemoscale checkpoint (format 'someone-else-2', expected "
                              "'hemoscale-checkpoint-1')"))
        << msg;
    EXPECT_TRUE(contains(msg, "; the previous checkpoint is " + path(5))) << msg;
}

TEST_F(CheckpointTest, ListOnRankZeroAlone)
{
    for (long step : {30, 10, 20}) write_simple(dir, step);
    if (comm_rank() == 0) {
        std::ofstream(fs::path(dir) / "checkpoint_000000040.h5.tmp") << "half";
        std::ofstream(fs::path(dir) / "notes.txt") << "x";
        write_fake(path(50), "hemoscale-checkpoint-1", -1);
        // Other ranks do nothing meanwhile (no collective call inside).
        EXPECT_EQ(list_checkpoints(dir), (std::vector<std::string>{path(10), path(20), path(30)}));
        EXPECT_TRUE(list_checkpoints(dir + "/missing").empty());
    }
    barrier();
}

} // namespace

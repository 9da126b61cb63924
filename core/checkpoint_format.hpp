// hemoscale — core/checkpoint_format.hpp
/// \file
/// \brief The checkpoint file format shared by core/checkpoint_writer.cpp and checkpoint_reader.cpp
/// (private to core): its constants, attribute reads, block checks, the decomposition-independent
/// FNV-1a hash (gathered on write, read back on read) and the listing and validation of
/// checkpoint files (core/checkpoint_format.cpp). Format, hash and error policy: see
/// core/checkpoint_format.cpp's header comment.
#pragma once
#include "core/error.hpp"
#include "core/h5_support.hpp"

#include <hdf5.h>
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace hemoscale::checkpoint_format {

constexpr const char* format_name = "hemoscale-checkpoint-1";
constexpr std::uint64_t fnv_basis = 14695981039346656037ULL;
constexpr std::uint64_t fnv_prime = 1099511628211ULL;
constexpr long slice_bytes = 64L << 20; ///< hash gather / read-back slice
constexpr int hash_tag = 7301;

using h5support::attempt;
using h5support::bcast_string;
using h5support::check;
using h5support::check_id;
using h5support::check_name;
using h5support::collective_check;
using h5support::first_error;
using h5support::h5_fail;
using h5support::h5_init;
using h5support::h5_reason;
using h5support::H5Id;
using h5support::make_directory;
using h5support::make_plist;
using h5support::create_and_write_block;
using h5support::mpi_finalized;
using h5support::mpio_create_fapl;
using h5support::mpio_fapl;
using h5support::read_block;
using h5support::write_attribute;

// ---------------------------------------------------------------------------------------------
// Attributes
// ---------------------------------------------------------------------------------------------

enum class AttrKind { missing, number, string, other };

AttrKind attribute_kind(hid_t loc, const std::string& name);

/// A scalar numeric attribute, read as `mem_type` (HDF5 converts). Throws Error on failure.
template <class T>
T read_number(hid_t loc, const std::string& name, hid_t mem_type, const std::string& what)
{
    H5Id attr(check_id(H5Aopen(loc, name.c_str(), H5P_DEFAULT), what), H5Aclose);
    T v{};
    check(H5Aread(attr.get(), mem_type, &v), what);
    return v;
}

/// A scalar string attribute (variable or fixed length). Throws Error on failure.
std::string read_string(hid_t loc, const std::string& name, const std::string& what);

// ---------------------------------------------------------------------------------------------
// Names, shapes, types
// ---------------------------------------------------------------------------------------------

std::string label(const std::string& group, const std::string& name);

std::string check_names(const std::string& group, const std::string& name, const std::string& what);

std::string shape_str(const std::vector<long>& d);

long product(const std::vector<long>& d);

/// A block of a global array: 1 to 4 dimensions, inside the array, data present when not empty.
std::string check_block(const std::string& what, const std::vector<long>& global, const std::vector<long>& offset,
                        const std::vector<long>& count, const void* data);

std::vector<hsize_t> to_hsize(const std::vector<long>& v);

template <class T>
struct Type;
template <>
struct Type<double> {
    static hid_t file() { return H5T_IEEE_F64LE; }
    static hid_t mem() { return H5T_NATIVE_DOUBLE; }
    static MPI_Datatype mpi() { return MPI_DOUBLE; }
    static constexpr H5T_class_t cls = H5T_FLOAT;
    static constexpr const char* noun = "reals";
};
template <>
struct Type<std::int64_t> {
    static hid_t file() { return H5T_STD_I64LE; }
    static hid_t mem() { return H5T_NATIVE_INT64; }
    static MPI_Datatype mpi() { return MPI_INT64_T; }
    static constexpr H5T_class_t cls = H5T_INTEGER;
    static constexpr const char* noun = "integers";
};

// ---------------------------------------------------------------------------------------------
// Hash
// ---------------------------------------------------------------------------------------------

/// FNV-1a 64 over 8-byte values fed as little-endian bytes (the file's byte order).
struct Fnv {
    std::uint64_t h = fnv_basis;
    template <class T>
    void add(const T* v, long n)
    {
        static_assert(sizeof(T) == 8, "8-byte values only");
        for (long i = 0; i < n; ++i) {
            std::uint64_t bits;
            std::memcpy(&bits, v + i, 8);
            for (int k = 0; k < 8; ++k) {
                h ^= (bits >> (8 * k)) & 0xffu;
                h *= fnv_prime;
            }
        }
    }
};

/// Rows (indices of the first dimension) per slice of the hash passes.
long slice_rows(const std::vector<long>& global);

/// Hash of the global array whose blocks the ranks hold (they must tile it). Collective; every
/// rank gets the result. Rank 0 receives each slice of the first dimension, one at a time.
template <class T>
std::uint64_t gather_hash(MPI_Comm comm, const T* data, const std::vector<long>& global,
                          const std::vector<long>& offset, const std::vector<long>& count)
{
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    const size_t nd = global.size();
    if (product(global) == 0) return fnv_basis;
    // Blocks as 4-D (trailing extents 1); an empty block has all counts 0.
    std::array<long, 4> g{1, 1, 1, 1};
    std::array<long, 8> mine{0, 0, 0, 0, 1, 1, 1, 1};
    for (size_t d = 0; d < nd; ++d) {
        g[d] = global[d];
        mine[d] = offset[d];
        mine[4 + d] = count[d];
    }
    if (product(count) == 0) std::fill(mine.begin() + 4, mine.end(), 0L);
    std::vector<long> blocks(rank == 0 ? 8 * static_cast<size_t>(size) : 0);
    MPI_Gather(mine.data(), 8, MPI_LONG, blocks.data(), 8, MPI_LONG, 0, comm);

    const long row = g[1] * g[2] * g[3];
    const long rows = slice_rows(global);
    const long local_row = mine[5] * mine[6] * mine[7];
    std::vector<T> slice(rank == 0 ? static_cast<size_t>(std::min(rows, g[0]) * row) : 0);
    Fnv fnv;
    for (long s0 = 0; s0 < g[0]; s0 += rows) {
        const long s1 = std::min(g[0], s0 + rows);
        const long a = std::max(mine[0], s0), b = std::min(mine[0] + mine[4], s1);
        const T* piece = a < b ? data + (a - mine[0]) * local_row : nullptr;
        const int n = a < b ? static_cast<int>((b - a) * local_row) : 0;
        if (rank != 0 && n > 0) MPI_Send(piece, n, Type<T>::mpi(), 0, hash_tag, comm);
        if (rank != 0) continue;
        for (int r = 0; r < size; ++r) {
            const long* blk = &blocks[8 * static_cast<size_t>(r)];
            const long ra = std::max(blk[0], s0), rb = std::min(blk[0] + blk[4], s1);
            if (ra >= rb) continue;
            const int sizes[4] = {static_cast<int>(s1 - s0), static_cast<int>(g[1]), static_cast<int>(g[2]),
                                  static_cast<int>(g[3])};
            const int sub[4] = {static_cast<int>(rb - ra), static_cast<int>(blk[5]), static_cast<int>(blk[6]),
                                static_cast<int>(blk[7])};
            const int start[4] = {static_cast<int>(ra - s0), static_cast<int>(blk[1]), static_cast<int>(blk[2]),
                                  static_cast<int>(blk[3])};
            MPI_Datatype place;
            MPI_Type_create_subarray(4, sizes, sub, start, MPI_ORDER_C, Type<T>::mpi(), &place);
            MPI_Type_commit(&place);
            if (r == 0)
                MPI_Sendrecv(piece, n, Type<T>::mpi(), 0, hash_tag, slice.data(), 1, place, 0, hash_tag, comm,
                             MPI_STATUS_IGNORE);
            else
                MPI_Recv(slice.data(), 1, place, r, hash_tag, comm, MPI_STATUS_IGNORE);
            MPI_Type_free(&place);
        }
        fnv.add(slice.data(), (s1 - s0) * row);
    }
    std::uint64_t h = fnv.h;
    MPI_Bcast(&h, 1, MPI_UINT64_T, 0, comm);
    return h;
}

/// Hash of a dataset read back slice by slice (independent reads, calling rank only).
template <class T>
std::uint64_t read_hash(hid_t dset, const std::vector<long>& global, const std::string& what)
{
    if (product(global) == 0) return fnv_basis;
    const long rows = slice_rows(global);
    const long row = product(std::vector<long>(global.begin() + 1, global.end()));
    H5Id fspace(check_id(H5Dget_space(dset), what), H5Sclose);
    std::vector<T> buf(static_cast<size_t>(std::min(rows, global[0]) * row));
    Fnv fnv;
    for (long s0 = 0; s0 < global[0]; s0 += rows) {
        const long s1 = std::min(global[0], s0 + rows);
        std::vector<hsize_t> start(global.size(), 0), cnt = to_hsize(global);
        start[0] = static_cast<hsize_t>(s0);
        cnt[0] = static_cast<hsize_t>(s1 - s0);
        check(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr, cnt.data(), nullptr), what);
        H5Id mspace(check_id(H5Screate_simple(static_cast<int>(cnt.size()), cnt.data(), nullptr), what), H5Sclose);
        check(H5Dread(dset, Type<T>::mem(), mspace.get(), fspace.get(), H5P_DEFAULT, buf.data()), what);
        fnv.add(buf.data(), (s1 - s0) * row);
    }
    return fnv.h;
}

// ---------------------------------------------------------------------------------------------
// Checkpoint files
// ---------------------------------------------------------------------------------------------

/// Step of `checkpoint_<digits>.h5`, or -1 for any other file name.
long parse_step(const std::string& filename);

struct Header {
    long step = 0;
    double time = 0.0;
    std::string deck;
};

/// Checks format and complete flag, reads step, time and deck; "" when valid, else the reason.
std::string validate(hid_t file, const std::string& path, Header* out);

/// Opens `path` with the serial (sec2) driver, read-only, and validates it. Safe on one rank alone.
bool valid_serial(const std::string& path);

/// Valid checkpoints of `dir` as (step, path), oldest first, skipping the file named `exclude`.
std::vector<std::pair<long, std::string>> valid_checkpoints(const std::string& dir, const std::string& exclude);

/// The message suffix naming the newest valid checkpoint before `path` in its folder.
std::string previous_suffix(const std::string& path);

/// Every rank throws `msg` (the same on all ranks) followed by the previous-checkpoint suffix.
[[noreturn]] void refuse(MPI_Comm comm, const std::string& msg, const std::string& path);

} // namespace hemoscale::checkpoint_format

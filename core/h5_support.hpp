// hemoscale — core/h5_support.hpp
/// \file
/// \brief Internal: the HDF5/MPI error handling shared by core/output.cpp and core/checkpoint.cpp.
///
/// Both writers follow one error policy: every HDF5 call is checked, a failure becomes a
/// hemoscale::Error naming what failed followed by HDF5's own reason, and a failure on any rank
/// becomes the same Error on every rank, so no rank is left waiting in a collective call.
/// Not part of the public API.
#pragma once
#include <hdf5.h>
#include <mpi.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace hemoscale::h5support {

// ---------------------------------------------------------------------------------------------
// MPI
// ---------------------------------------------------------------------------------------------

/// Destructors must not touch MPI or HDF5 once MPI_Finalize has run.
bool mpi_finalized();

void bcast_string(MPI_Comm comm, int root, std::string& s);

/// The lowest failing rank's message on every rank ("" when no rank failed); `from` gets that
/// rank (the communicator's size when none failed).
std::string first_error(MPI_Comm comm, const std::string& local_error, int* from = nullptr);

/// All ranks throw the same Error when any rank failed (noting the failing rank on the others).
void collective_check(MPI_Comm comm, const std::string& local_error);

/// Runs `f`, returning the message of the exception it threw ("" when none), so that the caller
/// can pass it to collective_check() instead of leaving the other ranks waiting.
std::string attempt(const std::function<void()>& f);

/// Rank 0 creates `dir` and its parents; every rank throws when it failed.
void make_directory(MPI_Comm comm, const std::filesystem::path& dir, const std::string& kind);

// ---------------------------------------------------------------------------------------------
// HDF5 errors and handles
// ---------------------------------------------------------------------------------------------

/// Turns off HDF5's automatic error printing (we report errors ourselves); idempotent.
void h5_init();

/// HDF5's reason for the last failure: the outermost and the innermost message of its stack.
std::string h5_reason();

[[noreturn]] void h5_fail(const std::string& what);

hid_t check_id(hid_t id, const std::string& what);

void check(herr_t status, const std::string& what);

/// Owning HDF5 identifier; closed (unchecked) on destruction, checked by close().
class H5Id {
public:
    using Closer = herr_t (*)(hid_t);
    H5Id() = default;
    H5Id(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    ~H5Id() { reset(); }
    H5Id(H5Id&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
    H5Id& operator=(H5Id&& o) noexcept
    {
        if (this != &o) {
            reset();
            id_ = o.id_;
            closer_ = o.closer_;
            o.id_ = -1;
        }
        return *this;
    }
    H5Id(const H5Id&) = delete;
    H5Id& operator=(const H5Id&) = delete;

    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }
    void reset()
    {
        if (id_ >= 0 && closer_) {
            closer_(id_);
            H5Eclear2(H5E_DEFAULT);
        }
        id_ = -1;
    }
    void release() { id_ = -1; } ///< forget without closing (HDF5 already shut down with MPI)
    /// Close and report failure (H5Fclose is where buffered data reach the disk).
    void close(const std::string& what)
    {
        if (id_ < 0) return;
        const hid_t id = id_;
        id_ = -1;
        check(closer_(id), what);
    }

private:
    hid_t id_ = -1;
    Closer closer_ = nullptr;
};

H5Id make_plist(hid_t cls, const std::string& what);

/// Creates dataset `name` in `loc` (shape `dims`, every value written, so no fill) and writes
/// this rank's block [off, off+cnt) of it collectively; a rank with an empty block (`local`
/// false) still takes part. `data` holds the block in C order. Returns the open dataset.
H5Id create_and_write_block(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, int nd,
                            const hsize_t* dims, const hsize_t* off, const hsize_t* cnt, bool local,
                            const void* data, const std::string& what);

/// Reads this rank's block [off, off+cnt) of the open dataset `dset` collectively into `data` (C
/// order, `mem_type`); a rank with an empty block (`local` false) still takes part. The mirror of
/// create_and_write_block.
void read_block(hid_t dset, hid_t mem_type, int nd, const hsize_t* off, const hsize_t* cnt, bool local, void* data,
                const std::string& what);

/// File access through MPI-IO on `comm`.
H5Id mpio_fapl(MPI_Comm comm, const std::string& what);

/// mpio_fapl() for creating a file: 1.8 file format (compact/dense attribute storage, so large
/// attributes such as the deck fit) and collective metadata operations.
H5Id mpio_create_fapl(MPI_Comm comm, const std::string& what);

// ---------------------------------------------------------------------------------------------
// Names and attributes
// ---------------------------------------------------------------------------------------------

/// Names become HDF5 link names (and XDMF attribute names): no '/', not empty, not "." .
/// Returns the problem ("" when none).
std::string check_name(const std::string& name, const std::string& what);

/// Scalar attribute `name` of `loc`, replacing one of that name; every failure reads
/// "<where>: cannot write attribute '<name>': <HDF5's reason>".
void write_attribute(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, const void* value,
                     const std::string& where);
void write_attribute(hid_t loc, const std::string& name, double v, const std::string& where);
void write_attribute(hid_t loc, const std::string& name, std::int64_t v, const std::string& where);
void write_attribute(hid_t loc, const std::string& name, std::uint64_t v, const std::string& where);
/// Variable-length UTF-8 string: h5py reads it as str, and its size is not limited by the
/// 64 KiB object header (the text lives in the global heap), so a whole deck fits.
void write_attribute(hid_t loc, const std::string& name, const std::string& v, const std::string& where);

} // namespace hemoscale::h5support

// hemoscale — core/h5_support.cpp
// One copy of the HDF5/MPI error handling that core/output.cpp and core/checkpoint.cpp share.
#include "core/h5_support.hpp"

#include "core/error.hpp"

#include <exception>
#include <mutex>
#include <system_error>
#include <vector>

namespace hemoscale::h5support {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// MPI
// ---------------------------------------------------------------------------------------------

bool mpi_finalized()
{
    int fin = 0;
    MPI_Finalized(&fin);
    return fin != 0;
}

void bcast_string(MPI_Comm comm, int root, std::string& s)
{
    long len = static_cast<long>(s.size());
    MPI_Bcast(&len, 1, MPI_LONG, root, comm);
    s.resize(static_cast<size_t>(len));
    if (len > 0) MPI_Bcast(s.data(), static_cast<int>(len), MPI_CHAR, root, comm);
}

std::string first_error(MPI_Comm comm, const std::string& local_error, int* from)
{
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    int mine = local_error.empty() ? size : rank;
    int first = size;
    MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm);
    if (from) *from = first;
    if (first == size) return {};
    std::string msg = local_error;
    bcast_string(comm, first, msg);
    return msg;
}

void collective_check(MPI_Comm comm, const std::string& local_error)
{
    int first = 0;
    std::string msg = first_error(comm, local_error, &first);
    if (msg.empty()) return;
    int rank = 0, size = 1;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    if (size > 1 && rank != first) msg += " (on rank " + std::to_string(first) + ")";
    throw Error(msg);
}

std::string attempt(const std::function<void()>& f)
{
    try {
        f();
    } catch (const Error& e) {
        // "" means success to the caller: an Error without a message must not pass as one.
        return *e.what() ? e.what() : "unknown error";
    } catch (const std::exception& e) {
        return std::string("internal error: ") + e.what();
    }
    return {};
}

void make_directory(MPI_Comm comm, const fs::path& dir, const std::string& kind)
{
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    std::string err;
    if (rank == 0 && !dir.empty()) {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec)
            err = "cannot create " + kind + " directory " + dir.string() + ": " + ec.message();
        else if (!fs::is_directory(dir, ec))
            err = "cannot create " + kind + " directory " + dir.string() + ": a file of that name exists";
    }
    collective_check(comm, err); // also the barrier: no rank writes before the folder exists
}

// ---------------------------------------------------------------------------------------------
// HDF5 errors and handles
// ---------------------------------------------------------------------------------------------

void h5_init()
{
    static std::once_flag once;
    std::call_once(once, [] {
        H5open();
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // we report errors ourselves
    });
}

namespace {

herr_t collect_error(unsigned /*n*/, const H5E_error2_t* err, void* client)
{
    auto* msgs = static_cast<std::vector<std::string>*>(client);
    if (err && err->desc && *err->desc) msgs->push_back(err->desc);
    return 0;
}

} // namespace

std::string h5_reason()
{
    std::vector<std::string> msgs;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &msgs);
    H5Eclear2(H5E_DEFAULT);
    if (msgs.empty()) return "HDF5 gave no reason";
    if (msgs.size() == 1 || msgs.front() == msgs.back()) return msgs.front();
    return msgs.front() + " (" + msgs.back() + ")";
}

void h5_fail(const std::string& what) { throw Error(what + ": " + h5_reason()); }

hid_t check_id(hid_t id, const std::string& what)
{
    if (id < 0) h5_fail(what);
    return id;
}

void check(herr_t status, const std::string& what)
{
    if (status < 0) h5_fail(what);
}

H5Id make_plist(hid_t cls, const std::string& what) { return H5Id(check_id(H5Pcreate(cls), what), H5Pclose); }

H5Id mpio_fapl(MPI_Comm comm, const std::string& what)
{
    H5Id fapl = make_plist(H5P_FILE_ACCESS, what);
    check(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), what + ": cannot set MPI-IO driver");
    return fapl;
}

H5Id mpio_create_fapl(MPI_Comm comm, const std::string& what)
{
    H5Id fapl = mpio_fapl(comm, what);
    check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), what);
    check(H5Pset_all_coll_metadata_ops(fapl.get(), true), what);
    check(H5Pset_coll_metadata_write(fapl.get(), true), what);
    return fapl;
}

// ---------------------------------------------------------------------------------------------
// Names and attributes
// ---------------------------------------------------------------------------------------------

std::string check_name(const std::string& name, const std::string& what)
{
    if (name.empty()) return what + ": empty name";
    if (name == "." || name.find('/') != std::string::npos)
        return what + " '" + name + "': a name must not contain '/' or be '.'";
    return {};
}

void write_attribute(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, const void* value,
                     const std::string& where)
{
    const std::string what = where + ": cannot write attribute '" + name + "'";
    const htri_t exists = H5Aexists(loc, name.c_str());
    if (exists < 0) h5_fail(what);
    if (exists > 0) check(H5Adelete(loc, name.c_str()), what);
    H5Id space(check_id(H5Screate(H5S_SCALAR), what), H5Sclose);
    H5Id attr(check_id(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), what),
              H5Aclose);
    check(H5Awrite(attr.get(), mem_type, value), what);
    attr.close(what);
}

void write_attribute(hid_t loc, const std::string& name, double v, const std::string& where)
{
    write_attribute(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, where);
}

void write_attribute(hid_t loc, const std::string& name, std::int64_t v, const std::string& where)
{
    write_attribute(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, where);
}

void write_attribute(hid_t loc, const std::string& name, std::uint64_t v, const std::string& where)
{
    write_attribute(loc, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &v, where);
}

void write_attribute(hid_t loc, const std::string& name, const std::string& v, const std::string& where)
{
    const std::string what = where + ": cannot write attribute '" + name + "'";
    H5Id type(check_id(H5Tcopy(H5T_C_S1), what), H5Tclose);
    check(H5Tset_size(type.get(), H5T_VARIABLE), what);
    check(H5Tset_cset(type.get(), H5T_CSET_UTF8), what);
    const char* p = v.c_str();
    write_attribute(loc, name, type.get(), type.get(), &p, where);
}

H5Id create_and_write_block(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, int nd,
                            const hsize_t* dims, const hsize_t* off, const hsize_t* cnt, bool local,
                            const void* data, const std::string& what)
{
    H5Id fspace(check_id(H5Screate_simple(nd, dims, nullptr), what), H5Sclose);
    H5Id dcpl = make_plist(H5P_DATASET_CREATE, what);
    check(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), what); // every value is written
    H5Id dset(check_id(H5Dcreate2(loc, name.c_str(), file_type, fspace.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                       what + ": cannot create the dataset"),
              H5Dclose);
    H5Id mspace;
    static const double dummy = 0.0; // a valid buffer for a rank that writes nothing
    const void* buf = data;
    if (local) {
        check(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, off, nullptr, cnt, nullptr),
              what + ": cannot select the block");
        mspace = H5Id(check_id(H5Screate_simple(nd, cnt, nullptr), what), H5Sclose);
    } else {
        // Nothing here, but this rank takes part in the collective write.
        check(H5Sselect_none(fspace.get()), what);
        const hsize_t one = 1;
        mspace = H5Id(check_id(H5Screate_simple(1, &one, nullptr), what), H5Sclose);
        check(H5Sselect_none(mspace.get()), what);
        buf = &dummy;
    }
    H5Id dxpl = make_plist(H5P_DATASET_XFER, what);
    check(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), what + ": cannot request collective I/O");
    hsize_t total = 1;
    for (int d = 0; d < nd; ++d) total *= dims[d];
    if (total > 0) // an empty dataset has no storage to write to
        check(H5Dwrite(dset.get(), mem_type, mspace.get(), fspace.get(), dxpl.get(), buf), what);
    return dset;
}

void read_block(hid_t dset, hid_t mem_type, int nd, const hsize_t* off, const hsize_t* cnt, bool local, void* data,
                const std::string& what)
{
    H5Id fspace(check_id(H5Dget_space(dset), what), H5Sclose);
    H5Id mspace;
    double dummy = 0.0; // a valid buffer for a rank that reads nothing
    void* buf = data;
    if (local) {
        check(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, off, nullptr, cnt, nullptr),
              what + ": cannot select the block");
        mspace = H5Id(check_id(H5Screate_simple(nd, cnt, nullptr), what), H5Sclose);
    } else {
        // Nothing here, but this rank takes part in the collective read.
        check(H5Sselect_none(fspace.get()), what);
        const hsize_t one = 1;
        mspace = H5Id(check_id(H5Screate_simple(1, &one, nullptr), what), H5Sclose);
        check(H5Sselect_none(mspace.get()), what);
        buf = &dummy;
    }
    H5Id dxpl = make_plist(H5P_DATASET_XFER, what);
    check(H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), what + ": cannot request collective I/O");
    const hssize_t total = H5Sget_simple_extent_npoints(fspace.get());
    if (total > 0) // an empty dataset has no storage to read from
        check(H5Dread(dset, mem_type, mspace.get(), fspace.get(), dxpl.get(), buf), what);
}

} // namespace hemoscale::h5support

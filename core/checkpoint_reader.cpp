// hemoscale — core/checkpoint_reader.cpp
// CheckpointReader: validation, shape and hash checks, collective block reads (format and error
// policy: core/checkpoint_format.cpp).
#include "core/checkpoint.hpp"
#include "core/checkpoint_format.hpp"

#include "core/error.hpp"
#include "core/h5_support.hpp"
#include "core/log.hpp"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <utility>

namespace hemoscale {

namespace fs = std::filesystem;
using namespace checkpoint_format;

// =============================================================================================
// CheckpointReader
// =============================================================================================

struct CheckpointReader::Impl {
    MPI_Comm comm = MPI_COMM_NULL;
    int rank = 0;
    std::string path;
    Header header;
    H5Id file;

    ~Impl()
    {
        if (mpi_finalized()) file.release();
    }
    /// The group's location, or an invalid id when it does not exist.
    H5Id group(const std::string& g) const
    {
        if (g.empty()) return H5Id(H5Oopen(file.get(), ".", H5P_DEFAULT), H5Oclose);
        if (g.find('/') != std::string::npos || g == "." || H5Lexists(file.get(), g.c_str(), H5P_DEFAULT) <= 0) {
            H5Eclear2(H5E_DEFAULT);
            return {};
        }
        return H5Id(H5Gopen2(file.get(), g.c_str(), H5P_DEFAULT), H5Gclose);
    }
    template <class T>
    void read_slab(const std::string& g, const std::string& name, T* data, const std::vector<long>& global,
                   const std::vector<long>& offset, const std::vector<long>& count) const;
};

CheckpointReader::CheckpointReader(MPI_Comm comm, const std::string& path) : impl_(std::make_unique<Impl>())
{
    h5_init();
    auto& m = *impl_;
    m.comm = comm;
    m.path = path;
    MPI_Comm_rank(comm, &m.rank);
    const std::string cp = "checkpoint " + path;

    std::string err;
    std::error_code ec;
    if (!fs::exists(path, ec))
        err = cp + " does not exist";
    else if (fs::is_directory(path, ec))
        err = cp + " is a directory, not a checkpoint file";
    std::string msg = first_error(comm, err);
    if (!msg.empty()) refuse(comm, msg, path);

    err = attempt([&] {
        H5Id fapl = mpio_fapl(comm, "cannot open " + cp);
        const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
        if (id < 0) throw Error(cp + " is unreadable (truncated or corrupted: " + h5_reason() + ")");
        m.file = H5Id(id, H5Fclose);
    });
    msg = first_error(comm, err);
    if (msg.empty()) msg = first_error(comm, validate(m.file.get(), path, &m.header));
    if (!msg.empty()) {
        m.file.reset();
        refuse(comm, msg, path);
    }
}

CheckpointReader::~CheckpointReader() = default;

long CheckpointReader::step() const { return impl_->header.step; }
double CheckpointReader::time() const { return impl_->header.time; }
std::string CheckpointReader::deck() const { return impl_->header.deck; }
const std::string& CheckpointReader::path() const { return impl_->path; }

bool CheckpointReader::has(const std::string& group, const std::string& name) const
{
    if (!check_name(name, "").empty()) return false;
    H5Id loc = impl_->group(group);
    if (!loc.valid()) return false;
    const bool found = H5Aexists(loc.get(), name.c_str()) > 0 || H5Lexists(loc.get(), name.c_str(), H5P_DEFAULT) > 0;
    H5Eclear2(H5E_DEFAULT);
    return found;
}

double CheckpointReader::attribute_real(const std::string& group, const std::string& name) const
{
    const std::string what = "checkpoint " + impl_->path + ": attribute " + label(group, name);
    H5Id loc = impl_->group(group);
    const AttrKind kind = loc.valid() && check_name(name, "").empty() ? attribute_kind(loc.get(), name)
                                                                      : AttrKind::missing;
    if (kind == AttrKind::missing) throw Error(what + " is missing");
    if (kind != AttrKind::number) throw Error(what + " is not a number");
    return read_number<double>(loc.get(), name, H5T_NATIVE_DOUBLE, "cannot read " + what);
}

std::string CheckpointReader::attribute_string(const std::string& group, const std::string& name) const
{
    const std::string what = "checkpoint " + impl_->path + ": attribute " + label(group, name);
    H5Id loc = impl_->group(group);
    const AttrKind kind = loc.valid() && check_name(name, "").empty() ? attribute_kind(loc.get(), name)
                                                                      : AttrKind::missing;
    if (kind == AttrKind::missing) throw Error(what + " is missing");
    if (kind != AttrKind::string) throw Error(what + " is not a string");
    return read_string(loc.get(), name, "cannot read " + what);
}

template <class T>
void CheckpointReader::Impl::read_slab(const std::string& g, const std::string& name, T* data,
                                       const std::vector<long>& global, const std::vector<long>& offset,
                                       const std::vector<long>& count) const
{
    const std::string id = label(g, name);
    const std::string cp = "checkpoint " + path;
    const std::string what = cp + ": dataset " + id;
    std::string err = check_names(g, name, cp + ": dataset");
    if (err.empty()) err = check_block(what, global, offset, count, data);

    // Open and check type and shape (every rank: the same answer).
    H5Id dset;
    if (err.empty()) {
        err = attempt([&] {
            H5Id loc = group(g);
            const htri_t exists = loc.valid() ? H5Lexists(loc.get(), name.c_str(), H5P_DEFAULT) : 0;
            H5Eclear2(H5E_DEFAULT);
            if (exists <= 0) throw Error(what + " is missing");
            dset = H5Id(check_id(H5Dopen2(loc.get(), name.c_str(), H5P_DEFAULT), "cannot open " + what), H5Dclose);
            H5Id type(check_id(H5Dget_type(dset.get()), "cannot open " + what), H5Tclose);
            const H5T_class_t cls = H5Tget_class(type.get());
            if (cls != Type<T>::cls || H5Tget_size(type.get()) != 8) {
                const char* held = cls == H5T_FLOAT ? "reals" : cls == H5T_INTEGER ? "integers" : "other data";
                throw Error(what + " holds " + held + " of " + std::to_string(H5Tget_size(type.get())) +
                            " bytes, expected 8-byte " + Type<T>::noun);
            }
            H5Id space(check_id(H5Dget_space(dset.get()), "cannot open " + what), H5Sclose);
            const int nd = H5Sget_simple_extent_ndims(space.get());
            if (nd < 0) h5_fail("cannot open " + what);
            std::vector<hsize_t> dims(static_cast<size_t>(nd));
            if (nd > 0) check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), "cannot open " + what);
            const std::vector<long> shape(dims.begin(), dims.end());
            if (shape != global)
                throw Error(what + " has shape " + shape_str(shape) + ", expected " + shape_str(global));
        });
    }
    collective_check(comm, err);

    // Hash over the whole array: rank 0 reads it back slice by slice.
    std::string bad;
    if (rank == 0) {
        bad = attempt([&] {
            if (attribute_kind(dset.get(), "hash") != AttrKind::number)
                throw Error(what + " is corrupted (no hash attribute)" + previous_suffix(path));
            const auto stored =
                read_number<std::uint64_t>(dset.get(), "hash", H5T_NATIVE_UINT64, "cannot read " + what);
            if (read_hash<T>(dset.get(), global, cp + ": cannot read dataset " + id) != stored)
                throw Error(what + " is corrupted (hash mismatch)" + previous_suffix(path));
        });
    }
    bcast_string(comm, 0, bad);
    if (!bad.empty()) throw Error(bad);

    // This rank's block (collective).
    err = attempt([&] {
        const std::string cr = cp + ": cannot read dataset " + id;
        const auto off = to_hsize(offset), cnt = to_hsize(count);
        read_block(dset.get(), Type<T>::mem(), static_cast<int>(global.size()), off.data(), cnt.data(),
                   product(count) > 0, data, cr);
        dset.close(cr);
    });
    collective_check(comm, err);
}

void CheckpointReader::slab(const std::string& group, const std::string& name, double* data,
                            const std::vector<long>& global, const std::vector<long>& offset,
                            const std::vector<long>& count) const
{
    impl_->read_slab(group, name, data, global, offset, count);
}

void CheckpointReader::slab(const std::string& group, const std::string& name, std::int64_t* data,
                            const std::vector<long>& global, const std::vector<long>& offset,
                            const std::vector<long>& count) const
{
    impl_->read_slab(group, name, data, global, offset, count);
}

} // namespace hemoscale

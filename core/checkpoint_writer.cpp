// hemoscale — core/checkpoint_writer.cpp
// CheckpointWriter: collective hyperslab writes to `<name>.tmp`, hashes gathered in global order,
// renamed on commit (format and error policy: core/checkpoint_format.cpp).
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
// CheckpointWriter
// =============================================================================================

struct CheckpointWriter::Impl {
    MPI_Comm comm = MPI_COMM_NULL;
    MPI_Comm p2p = MPI_COMM_NULL; ///< private duplicate for the hash gather's messages
    int rank = 0, size = 1;
    std::string dir, tmp, final_path;
    bool open = false, committed = false;
    H5Id file;
    std::map<std::string, H5Id> groups; ///< declared after `file`: closed first
    std::set<std::string> datasets;

    ~Impl();
    std::string where() const { return "checkpoint " + tmp; }
    std::string not_open(const std::string& call) const
    {
        return open ? std::string() : "checkpoint " + final_path + ": " + call + " after commit()";
    }
    hid_t group(const std::string& g);
    template <class Put>
    void put_attribute(const std::string& g, const std::string& name, Put put);
    template <class T>
    void write_slab(const std::string& g, const std::string& name, const T* data, const std::vector<long>& global,
                    const std::vector<long>& offset, const std::vector<long>& count);
};

CheckpointWriter::Impl::~Impl()
{
    if (mpi_finalized()) {
        for (auto& [name, id] : groups) id.release();
        file.release();
        return;
    }
    try {
        groups.clear();
        file.reset();
        if (!committed && !tmp.empty()) {
            if (rank == 0) {
                std::error_code ec;
                fs::remove(tmp, ec);
            }
            MPI_Barrier(comm);
        }
    } catch (...) {
    }
    if (p2p != MPI_COMM_NULL) MPI_Comm_free(&p2p);
}

hid_t CheckpointWriter::Impl::group(const std::string& g)
{
    if (g.empty()) return file.get();
    auto it = groups.find(g);
    if (it != groups.end()) return it->second.get();
    const std::string what = where() + ": cannot create group '" + g + "'";
    H5Id id(check_id(H5Gcreate2(file.get(), g.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what), H5Gclose);
    return groups.emplace(g, std::move(id)).first->second.get();
}

CheckpointWriter::CheckpointWriter(MPI_Comm comm, const std::string& dir, long step, double time)
    : impl_(std::make_unique<Impl>())
{
    h5_init();
    auto& m = *impl_;
    m.comm = comm;
    MPI_Comm_rank(comm, &m.rank);
    MPI_Comm_size(comm, &m.size);
    m.dir = dir.empty() ? std::string(".") : dir;
    std::string err;
    if (step < 0)
        err = "checkpoint in " + m.dir + ": negative step " + std::to_string(step);
    else if (!std::isfinite(time))
        err = "checkpoint in " + m.dir + " at step " + std::to_string(step) + ": time is not finite";
    collective_check(comm, err);
    long lrange[2] = {-step, step};
    double trange[2] = {-time, time};
    MPI_Allreduce(MPI_IN_PLACE, lrange, 2, MPI_LONG, MPI_MAX, comm);
    MPI_Allreduce(MPI_IN_PLACE, trange, 2, MPI_DOUBLE, MPI_MAX, comm);
    if (-lrange[0] != lrange[1] || -trange[0] != trange[1])
        throw Error("checkpoint in " + m.dir + ": ranks disagree on the step or the time");

    char name[48];
    std::snprintf(name, sizeof name, "checkpoint_%09ld.h5", step);
    m.final_path = (fs::path(m.dir) / name).string();

    make_directory(comm, m.dir, "checkpoint");

    MPI_Comm_dup(comm, &m.p2p);
    m.tmp = m.final_path + ".tmp";
    err = attempt([&] {
        const std::string what = "cannot create checkpoint " + m.tmp;
        H5Id fapl = mpio_create_fapl(comm, what);
        m.file = H5Id(check_id(H5Fcreate(m.tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), what), H5Fclose);
        write_attribute(m.file.get(), "format", std::string(format_name), m.where());
        write_attribute(m.file.get(), "step", static_cast<std::int64_t>(step), m.where());
        write_attribute(m.file.get(), "time", time, m.where());
    });
    if (!err.empty()) m.file.reset();
    collective_check(comm, err); // on failure ~Impl removes the .tmp
    m.open = true;
}

CheckpointWriter::~CheckpointWriter() = default;

template <class Put>
void CheckpointWriter::Impl::put_attribute(const std::string& g, const std::string& name, Put put)
{
    const std::string what = where() + ": attribute " + label(g, name);
    std::string err = not_open("attribute()");
    if (err.empty()) err = check_names(g, name, where() + ": attribute");
    if (err.empty() && g.empty() && (name == "format" || name == "step" || name == "time" || name == "complete"))
        err = what + ": reserved name (set by the checkpoint itself)";
    collective_check(comm, err);
    err = attempt([&] { put(group(g)); });
    collective_check(comm, err);
}

void CheckpointWriter::attribute(const std::string& group, const std::string& name, double value)
{
    impl_->put_attribute(group, name, [&](hid_t loc) { write_attribute(loc, name, value, impl_->where()); });
}

void CheckpointWriter::attribute(const std::string& group, const std::string& name, const std::string& value)
{
    impl_->put_attribute(group, name, [&](hid_t loc) { write_attribute(loc, name, value, impl_->where()); });
}

template <class T>
void CheckpointWriter::Impl::write_slab(const std::string& g, const std::string& name, const T* data,
                                        const std::vector<long>& global, const std::vector<long>& offset,
                                        const std::vector<long>& count)
{
    const std::string id = label(g, name);
    const std::string what = where() + ": dataset " + id;
    std::string err = not_open("slab()");
    if (err.empty()) err = check_names(g, name, where() + ": dataset");
    if (err.empty()) err = check_block(what, global, offset, count, data);
    if (err.empty() && datasets.count(id)) err = what + " written twice";
    collective_check(comm, err);

    // Same dataset on every rank, and blocks that tile it.
    const long name_hash = static_cast<long>(std::hash<std::string>{}(id) & 0x3fffffffffffffffUL);
    std::array<long, 12> agree{};
    agree[0] = static_cast<long>(global.size());
    agree[1] = name_hash;
    for (size_t d = 0; d < 4; ++d) agree[2 + d] = d < global.size() ? global[d] : -1;
    for (size_t k = 0; k < 6; ++k) agree[6 + k] = -agree[k];
    MPI_Allreduce(MPI_IN_PLACE, agree.data(), 12, MPI_LONG, MPI_MIN, comm);
    for (size_t k = 0; k < 6; ++k)
        if (agree[k] != -agree[6 + k])
            throw Error(what + ": ranks disagree on the dataset name or its global shape");
    const long local = product(count);
    long covered = local;
    MPI_Allreduce(MPI_IN_PLACE, &covered, 1, MPI_LONG, MPI_SUM, comm);
    if (covered != product(global))
        throw Error(what + ": the ranks' blocks hold " + std::to_string(covered) + " values, the global shape " +
                    shape_str(global) + " has " + std::to_string(product(global)) + " (blocks must tile it)");

    // Collective hyperslab write.
    H5Id dset;
    err = attempt([&] {
        const std::string cw = "cannot write dataset " + id + " to checkpoint " + tmp;
        const int nd = static_cast<int>(global.size());
        const auto gd = to_hsize(global), off = to_hsize(offset), cnt = to_hsize(count);
        dset = create_and_write_block(group(g), name, Type<T>::file(), Type<T>::mem(), nd, gd.data(), off.data(),
                                      cnt.data(), local > 0, data, cw);
    });
    collective_check(comm, err);

    const std::uint64_t hash = gather_hash(p2p, data, global, offset, count);
    err = attempt([&] {
        write_attribute(dset.get(), "hash", hash, where());
        dset.close("cannot write dataset " + id + " to checkpoint " + tmp);
    });
    collective_check(comm, err);
    datasets.insert(id);
}

void CheckpointWriter::slab(const std::string& group, const std::string& name, const double* data,
                            const std::vector<long>& global, const std::vector<long>& offset,
                            const std::vector<long>& count)
{
    impl_->write_slab(group, name, data, global, offset, count);
}

void CheckpointWriter::slab(const std::string& group, const std::string& name, const std::int64_t* data,
                            const std::vector<long>& global, const std::vector<long>& offset,
                            const std::vector<long>& count)
{
    impl_->write_slab(group, name, data, global, offset, count);
}

std::string CheckpointWriter::commit(int keep)
{
    auto& m = *impl_;
    std::string err = m.not_open("commit()");
    if (err.empty() && keep < 1)
        err = m.where() + ": commit(keep = " + std::to_string(keep) + "): keep must be at least 1";
    collective_check(m.comm, err);

    m.open = false;
    err = attempt([&] {
        write_attribute(m.file.get(), "complete", static_cast<std::int64_t>(1), m.where());
        m.groups.clear();
        m.file.close("cannot close checkpoint " + m.tmp);
    });
    m.groups.clear();
    m.file.reset();
    collective_check(m.comm, err);

    if (m.rank == 0) {
        std::error_code ec;
        fs::rename(m.tmp, m.final_path, ec);
        if (ec) {
            err = "cannot commit checkpoint " + m.final_path + ": rename of " + m.tmp + " failed: " + ec.message();
        } else {
            // Older complete checkpoints beyond `keep` (the new one counts; newer steps, left by
            // an earlier run restarted from before them, are not touched).
            const long step = parse_step(fs::path(m.final_path).filename().string());
            std::vector<std::string> older;
            for (const auto& [s, c] : valid_checkpoints(m.dir, fs::path(m.final_path).filename().string()))
                if (s < step) older.push_back(c);
            const size_t excess = older.size() > static_cast<size_t>(keep - 1) ? older.size() - (keep - 1) : 0;
            for (size_t i = 0; i < excess; ++i) {
                fs::remove(older[i], ec);
                if (ec) log::warn("cannot delete old checkpoint " + older[i] + ": " + ec.message());
            }
        }
    }
    collective_check(m.comm, err);
    m.committed = true;
    return m.final_path;
}

} // namespace hemoscale

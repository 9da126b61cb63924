// hemoscale — core/checkpoint.hpp
/// \file
/// \brief Checkpoints: one HDF5 file per checkpoint, written collectively, atomically (to a
/// temporary name, then renamed), the last few kept; read back onto any number of ranks.
///
/// Layout of a checkpoint file `<dir>/checkpoint_<step, 9 digits>.h5`:
///   /                 attributes: format ("hemoscale-checkpoint-1"), step, time, deck (YAML text),
///                     complete (1, written last: a file without it is refused)
///   /<module>/...     each module's datasets and attributes (its own group)
/// Every dataset carries a `hash` attribute (FNV-1a of its bytes in global order) checked on read,
/// so a corrupted file is refused, not silently restarted from.
/// \code
///   CheckpointWriter w(comm, "out/run", step, time);     // opens checkpoint_<step>.h5.tmp
///   w.attribute("fluid", "steps", 1234.0);
///   w.slab("fluid", "populations", data, global_dims, offset, count);  // collective
///   w.commit(3);                                         // complete=1, close, rename, keep 3
///   CheckpointReader r(comm, "out/run/checkpoint_000001234.h5");  // checks format/complete
///   r.slab("fluid", "populations", data, global_dims, offset, count);  // checks the hash
/// \endcode
#pragma once
#include <mpi.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hemoscale {

class CheckpointWriter {
public:
    /// Creates `<dir>/checkpoint_<step>.h5.tmp` collectively (dir created if needed).
    CheckpointWriter(MPI_Comm comm, const std::string& dir, long step, double time);
    ~CheckpointWriter();  ///< without commit(): closes and deletes the temporary file
    CheckpointWriter(const CheckpointWriter&) = delete;
    CheckpointWriter& operator=(const CheckpointWriter&) = delete;

    void attribute(const std::string& group, const std::string& name, double value);
    void attribute(const std::string& group, const std::string& name, const std::string& value);
    /// A distributed array: the global array has shape `global` (row-major, last index fastest);
    /// this rank holds the block at `offset` of extent `count` (count may be all zeros). Collective.
    void slab(const std::string& group, const std::string& name, const double* data,
              const std::vector<long>& global, const std::vector<long>& offset, const std::vector<long>& count);
    void slab(const std::string& group, const std::string& name, const std::int64_t* data,
              const std::vector<long>& global, const std::vector<long>& offset, const std::vector<long>& count);
    /// Mark complete, close, rename to the final name, delete all but the newest `keep` checkpoints
    /// of `dir`. Collective. Returns the final path.
    std::string commit(int keep = 3);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

class CheckpointReader {
public:
    /// Opens and validates (format, complete flag); a missing, truncated or foreign file throws
    /// hemoscale::Error naming the file, what is wrong and the newest other valid checkpoint in
    /// the same folder ("... the previous checkpoint is checkpoint_000000900.h5").
    CheckpointReader(MPI_Comm comm, const std::string& path);
    ~CheckpointReader();
    CheckpointReader(const CheckpointReader&) = delete;
    CheckpointReader& operator=(const CheckpointReader&) = delete;

    long step() const;
    double time() const;
    std::string deck() const;
    const std::string& path() const;
    bool has(const std::string& group, const std::string& name) const;
    double attribute_real(const std::string& group, const std::string& name) const;
    std::string attribute_string(const std::string& group, const std::string& name) const;
    /// Read this rank's block; the global shape must match `global` (Error otherwise); the
    /// dataset's hash is verified over the whole array (Error on mismatch: corrupted file).
    void slab(const std::string& group, const std::string& name, double* data, const std::vector<long>& global,
              const std::vector<long>& offset, const std::vector<long>& count) const;
    void slab(const std::string& group, const std::string& name, std::int64_t* data,
              const std::vector<long>& global, const std::vector<long>& offset, const std::vector<long>& count) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Checkpoints of `dir` (complete and valid ones only), oldest first.
std::vector<std::string> list_checkpoints(const std::string& dir);

} // namespace hemoscale

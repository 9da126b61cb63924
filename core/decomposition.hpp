// hemoscale — core/decomposition.hpp
/// \file
/// \brief The split of the lattice into slabs of x-planes (the flow axis) over MPI ranks, and the
/// only MPI calls a module makes: neighbour exchanges of planes and reductions.
///
/// Rank r owns planes [offset, offset + count); the first nx % size ranks own one plane more.
/// Neighbours are periodic (the flow axis is periodic); with one rank both neighbours are itself and
/// exchanges are plain copies.
#pragma once
#include <mpi.h>

#include <cstdint>
#include <vector>

namespace hemoscale {

class SlabDecomposition {
public:
    SlabDecomposition() = default;
    /// Throws hemoscale::Error when a rank would own fewer than `min_planes` planes.
    SlabDecomposition(MPI_Comm comm, long nx_global, long min_planes = 2);

    MPI_Comm comm() const { return comm_; }
    int rank() const { return rank_; }
    int size() const { return size_; }
    long nx_global() const { return nx_; }
    long offset() const { return offset_; }
    long count() const { return count_; }
    int left() const { return left_; }
    int right() const { return right_; }
    /// Owner of global plane i (0 <= i < nx).
    int owner(long i) const;
    long offset_of(int rank) const;
    long count_of(int rank) const;

    /// Send `to_left` to the left neighbour and `to_right` to the right one; receive what they
    /// send into `from_left` / `from_right`. All four buffers hold n doubles.
    void exchange(const double* to_left, const double* to_right, double* from_left, double* from_right,
                  long n) const;
    double sum(double v) const;
    double max(double v) const;
    long sum(long v) const;
    /// Element-wise sum over ranks of n doubles, in place (every rank gets the result). Summation
    /// order is MPI's: use it only where at most one rank contributes a non-zero per element.
    void sum(double* v, long n) const;
    /// Gather n values per rank on rank 0, in rank order (others get an empty vector).
    std::vector<unsigned long long> gather(const std::vector<unsigned long long>& mine) const;
    /// Every rank's vector, concatenated in rank order, on every rank (`all`) or on rank 0 only
    /// (the others get an empty vector). Sizes may differ between ranks.
    std::vector<double> gather(const std::vector<double>& mine, bool all) const;
    std::vector<std::int64_t> gather(const std::vector<std::int64_t>& mine, bool all) const;
    /// Variable-length neighbour exchange: like exchange(), with each buffer of any length
    /// (the lengths are exchanged first).
    void exchange(const std::vector<double>& to_left, const std::vector<double>& to_right,
                  std::vector<double>& from_left, std::vector<double>& from_right) const;

    /// Records of `width` doubles whose first `keys` values are their sort key (global ids, exact
    /// in a double below 2^53): every rank's records, ordered by key (lexicographic over the key
    /// values), on every rank (`all`) or on rank 0 (the others get an empty vector). Keys must be
    /// unique, so the order is unique: the gather by global id that outputs, checkpoints, hashes
    /// and fixed-order sums use. One rank: the records sorted.
    std::vector<double> gather_by_id(const std::vector<double>& mine, int width, bool all, int keys = 1) const;

private:
    template <class T>
    std::vector<T> gather_impl(const std::vector<T>& mine, MPI_Datatype type, bool all) const;
    MPI_Comm comm_ = MPI_COMM_SELF;
    int rank_ = 0, size_ = 1, left_ = 0, right_ = 0;
    long nx_ = 1, offset_ = 0, count_ = 1;
};

/// SlabDecomposition::gather_by_id for a module that has only a communicator.
std::vector<double> gather_by_id(MPI_Comm comm, const std::vector<double>& mine, int width, bool all, int keys = 1);

/// Records of `width` doubles sorted by their first `keys` values (stable; see gather_by_id).
std::vector<double> sort_records(std::vector<double> records, int width, int keys = 1);

} // namespace hemoscale

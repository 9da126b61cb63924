// hemoscale — core/decomposition.cpp
#include "decomposition.hpp"

#include "error.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

namespace hemoscale {

SlabDecomposition::SlabDecomposition(MPI_Comm comm, long nx, long min_planes) : comm_(comm), nx_(nx)
{
    MPI_Comm_rank(comm, &rank_);
    MPI_Comm_size(comm, &size_);
    if (nx / size_ < min_planes)
        throw Error("the lattice has " + std::to_string(nx) + " planes along the flow axis, too few for " +
                    std::to_string(size_) + " MPI ranks (each needs at least " + std::to_string(min_planes) +
                    "); run on at most " + std::to_string(std::max(1L, nx / min_planes)) +
                    " ranks or lengthen the domain");
    offset_ = offset_of(rank_);
    count_ = count_of(rank_);
    left_ = (rank_ + size_ - 1) % size_;
    right_ = (rank_ + 1) % size_;
}

long SlabDecomposition::count_of(int r) const { return nx_ / size_ + (r < nx_ % size_ ? 1 : 0); }
long SlabDecomposition::offset_of(int r) const { return r * (nx_ / size_) + std::min<long>(r, nx_ % size_); }

int SlabDecomposition::owner(long i) const
{
    for (int r = 0; r < size_; ++r)
        if (i < offset_of(r) + count_of(r)) return r;
    return size_ - 1;
}

void SlabDecomposition::exchange(const double* to_left, const double* to_right, double* from_left, double* from_right,
                                 long n) const
{
    if (size_ == 1) {
        // Periodic self-exchange: what goes out on the left comes back in on the right.
        std::memcpy(from_right, to_left, sizeof(double) * n);
        std::memcpy(from_left, to_right, sizeof(double) * n);
        return;
    }
    // Counts above INT_MAX would need chunking; planes are far smaller.
    MPI_Sendrecv(to_left, int(n), MPI_DOUBLE, left_, 11, from_right, int(n), MPI_DOUBLE, right_, 11, comm_,
                 MPI_STATUS_IGNORE);
    MPI_Sendrecv(to_right, int(n), MPI_DOUBLE, right_, 12, from_left, int(n), MPI_DOUBLE, left_, 12, comm_,
                 MPI_STATUS_IGNORE);
}

double SlabDecomposition::sum(double v) const
{
    double out = v;
    if (size_ > 1) MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_SUM, comm_);
    return out;
}

double SlabDecomposition::max(double v) const
{
    double out = v;
    if (size_ > 1) MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, comm_);
    return out;
}

long SlabDecomposition::sum(long v) const
{
    long out = v;
    if (size_ > 1) MPI_Allreduce(&v, &out, 1, MPI_LONG, MPI_SUM, comm_);
    return out;
}

std::vector<unsigned long long> SlabDecomposition::gather(const std::vector<unsigned long long>& mine) const
{
    const int n = int(mine.size());
    std::vector<int> counts(size_), displs(size_);
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
    std::vector<unsigned long long> all;
    if (rank_ == 0) {
        int total = 0;
        for (int r = 0; r < size_; ++r) {
            displs[r] = total;
            total += counts[r];
        }
        all.resize(total);
    }
    MPI_Gatherv(mine.data(), n, MPI_UNSIGNED_LONG_LONG, all.data(), counts.data(), displs.data(),
                MPI_UNSIGNED_LONG_LONG, 0, comm_);
    return all;
}

void SlabDecomposition::sum(double* v, long n) const
{
    if (size_ > 1 && n > 0) MPI_Allreduce(MPI_IN_PLACE, v, int(n), MPI_DOUBLE, MPI_SUM, comm_);
}

template <class T>
std::vector<T> SlabDecomposition::gather_impl(const std::vector<T>& mine, MPI_Datatype type, bool all) const
{
    if (size_ == 1) return mine;
    const int n = int(mine.size());
    std::vector<int> counts(size_), displs(size_);
    if (all)
        MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
    else
        MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
    std::vector<T> out;
    if (all || rank_ == 0) {
        long total = 0;
        for (int r = 0; r < size_; ++r) {
            displs[r] = int(total);
            total += counts[r];
        }
        if (total > long(std::numeric_limits<int>::max()))
            throw Error("a gather of " + std::to_string(total) + " values exceeds MPI's int counts");
        out.resize(total);
    }
    if (all)
        MPI_Allgatherv(mine.data(), n, type, out.data(), counts.data(), displs.data(), type, comm_);
    else
        MPI_Gatherv(mine.data(), n, type, out.data(), counts.data(), displs.data(), type, 0, comm_);
    return out;
}

std::vector<double> SlabDecomposition::gather(const std::vector<double>& mine, bool all) const
{
    return gather_impl(mine, MPI_DOUBLE, all);
}

std::vector<std::int64_t> SlabDecomposition::gather(const std::vector<std::int64_t>& mine, bool all) const
{
    return gather_impl(mine, MPI_INT64_T, all);
}

void SlabDecomposition::exchange(const std::vector<double>& to_left, const std::vector<double>& to_right,
                                 std::vector<double>& from_left, std::vector<double>& from_right) const
{
    if (size_ == 1) {
        from_right = to_left;
        from_left = to_right;
        return;
    }
    long nl = long(to_left.size()), nr = long(to_right.size()), fl = 0, fr = 0;
    MPI_Sendrecv(&nl, 1, MPI_LONG, left_, 13, &fr, 1, MPI_LONG, right_, 13, comm_, MPI_STATUS_IGNORE);
    MPI_Sendrecv(&nr, 1, MPI_LONG, right_, 14, &fl, 1, MPI_LONG, left_, 14, comm_, MPI_STATUS_IGNORE);
    if (std::max({nl, nr, fl, fr}) > long(std::numeric_limits<int>::max()))
        throw Error("a neighbour exchange of more than 2^31 values");
    from_left.resize(fl);
    from_right.resize(fr);
    MPI_Sendrecv(to_left.data(), int(nl), MPI_DOUBLE, left_, 15, from_right.data(), int(fr), MPI_DOUBLE, right_, 15,
                 comm_, MPI_STATUS_IGNORE);
    MPI_Sendrecv(to_right.data(), int(nr), MPI_DOUBLE, right_, 16, from_left.data(), int(fl), MPI_DOUBLE, left_, 16,
                 comm_, MPI_STATUS_IGNORE);
}

std::vector<double> sort_records(std::vector<double> rec, int width, int keys)
{
    if (width < 1 || keys < 1 || keys > width || rec.size() % std::size_t(width) != 0)
        throw Error("sort_records: " + std::to_string(rec.size()) + " values are not records of width " +
                    std::to_string(width) + " with " + std::to_string(keys) + " key values");
    const std::size_t n = rec.size() / width;
    auto less = [&](std::size_t a, std::size_t b) {
        for (int k = 0; k < keys; ++k)
            if (rec[a * width + k] != rec[b * width + k]) return rec[a * width + k] < rec[b * width + k];
        return false;
    };
    bool sorted = true;
    for (std::size_t r = 1; r < n && sorted; ++r) sorted = !less(r, r - 1);
    if (sorted) return rec;
    std::vector<std::size_t> order(n);
    for (std::size_t r = 0; r < n; ++r) order[r] = r;
    std::stable_sort(order.begin(), order.end(), less);
    std::vector<double> out(rec.size());
    for (std::size_t r = 0; r < n; ++r)
        std::copy(&rec[order[r] * width], &rec[order[r] * width] + width, &out[r * width]);
    return out;
}

std::vector<double> gather_by_id(MPI_Comm comm, const std::vector<double>& mine, int width, bool all, int keys)
{
    int size = 1;
    MPI_Comm_size(comm, &size);
    return SlabDecomposition(comm, size, 1).gather_by_id(mine, width, all, keys); // one plane per rank: any comm
}

std::vector<double> SlabDecomposition::gather_by_id(const std::vector<double>& mine, int width, bool all, int keys) const
{
    return sort_records(size_ == 1 ? mine : gather(mine, all), width, keys);
}

} // namespace hemoscale

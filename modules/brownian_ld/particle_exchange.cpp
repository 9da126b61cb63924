// hemoscale — modules/brownian_ld/particle_exchange.cpp
// Slab ownership of the particles: which rank holds a particle, the fixed-width records they
// travel in, gathers by global id (output, checkpoints, hashes) and migration between neighbours.
#include "brownian_ld.hpp"

#include "core/error.hpp"
#include "core/log.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace hemoscale::brownian_ld {

long BrownianLD::plane_of(double X) const
{
    const long nx = dec_.nx_global();
    const double fl = std::floor(X);
    if (!(fl >= 0.0)) return 0; // also NaN: caught by the displacement check
    return fl >= double(nx - 1) ? nx - 1 : long(fl);
}

void BrownianLD::pack(long i, double* rec) const
{
    rec[0] = double(pf_.id(i));
    const Vec3View* vec[5] = {&pf_.x, &x0_, &pf_.f, &pf_.u, &pf_.reaction};
    int c = 1;
    for (int d = 0; d < 3; ++d) rec[c++] = pf_.x(i, d);
    for (int d = 0; d < 3; ++d) rec[c++] = double(img_(i, d));
    for (int a = 1; a < 5; ++a)
        for (int d = 0; d < 3; ++d) rec[c++] = (*vec[a])(i, d);
    if (integrator_ == Integrator::Inertial) {
        for (int d = 0; d < 3; ++d) rec[c++] = v_(i, d);
        for (int d = 0; d < 3; ++d) rec[c++] = dmv_(i, d);
    }
}

void BrownianLD::place(const std::vector<double>& recs)
{
    const int W = record_width();
    const long n = long(recs.size()) / W;
    const bool inertial = integrator_ == Integrator::Inertial;
    if (n != n_ || !pf_.x.data()) {
        // Fresh views of the new count (consumers read them through the PointSet pointer).
        pf_.x = Vec3View("brownian_ld::x", n);
        pf_.f = Vec3View("brownian_ld::f", n);
        pf_.u = Vec3View("brownian_ld::u", n);
        pf_.reaction = Vec3View("brownian_ld::reaction", n);
        pf_.id = Kokkos::View<std::int64_t*>("brownian_ld::id", n);
        x0_ = Vec3View("brownian_ld::x0", n);
        img_ = Kokkos::View<std::int64_t* [3]>("brownian_ld::img", n);
        v_ = Vec3View("brownian_ld::v", inertial ? n : 0);
        dmv_ = Vec3View("brownian_ld::dmv", inertial ? n : 0);
        pf_.v = v_;
    }
    n_ = n;
    pf_.n = n;
    ++pf_.layout_version; // indices permuted or views resized: consumers re-read
    const Vec3View vec[5] = {pf_.x, x0_, pf_.f, pf_.u, pf_.reaction};
    for (long i = 0; i < n; ++i) {
        const double* r = &recs[std::size_t(i) * W];
        pf_.id(i) = std::int64_t(r[0]);
        int c = 1;
        for (int d = 0; d < 3; ++d) pf_.x(i, d) = r[c++];
        for (int d = 0; d < 3; ++d) img_(i, d) = std::int64_t(r[c++]);
        for (int a = 1; a < 5; ++a)
            for (int d = 0; d < 3; ++d) vec[a](i, d) = r[c++];
        if (inertial) {
            for (int d = 0; d < 3; ++d) v_(i, d) = r[c++];
            for (int d = 0; d < 3; ++d) dmv_(i, d) = r[c++];
        }
    }
}

std::vector<double> BrownianLD::gather_records(bool all) const
{
    const int W = record_width();
    std::vector<double> mine(std::size_t(n_) * W);
    for (long i = 0; i < n_; ++i) pack(i, &mine[std::size_t(i) * W]);
    return dec_.gather_by_id(mine, W, all); // ids 0 .. n_global - 1, each on one rank
}

void BrownianLD::migrate(double max_dx)
{
    // A particle may cross at most into a neighbour's slab: its step along x must stay below the
    // thinnest slab (nx / ranks planes). Checked on every rank count, so that the same deck fails
    // alike; collective, so no rank is left waiting in the exchange.
    const long thinnest = dec_.nx_global() / dec_.size();
    const double worst = dec_.max(max_dx);
    if (!(worst < double(thinnest)))
        throw Error(std::isfinite(worst)
                        ? log::fmt("module '", name(), "': a particle moved ", worst, " lattice spacings along x in one ",
                                   "(sub-)step, more than a slab of ", thinnest, " planes (", dec_.size(),
                                   " ranks); lower dt or the forces, add substeps, or run on fewer ranks")
                        : log::fmt("module '", name(), "': a particle position became NaN or infinite at step ",
                                   steps_, "; check the forces (external_force, trap) and the time step"));
    if (dec_.size() == 1) return;
    const int W = record_width();
    const long lo = dec_.offset(), hi = dec_.offset() + dec_.count();
    std::vector<double> to_left, to_right, rec(W);
    std::vector<long> keep;
    keep.reserve(n_);
    for (long i = 0; i < n_; ++i) {
        const long p = plane_of(pf_.x(i, 0));
        if (p >= lo && p < hi) { keep.push_back(i); continue; }
        const int dest = dec_.owner(p);
        pack(i, rec.data());
        if (dest == dec_.left())
            to_left.insert(to_left.end(), rec.begin(), rec.end());
        else if (dest == dec_.right())
            to_right.insert(to_right.end(), rec.begin(), rec.end());
        else
            throw Error(log::fmt("module '", name(), "': particle ", pf_.id(i), " jumped past the neighbouring slab"));
    }
    std::vector<double> from_left, from_right;
    dec_.exchange(to_left, to_right, from_left, from_right);
    migrations_ += dec_.sum(long((to_left.size() + to_right.size()) / W));
    if (keep.size() == std::size_t(n_) && from_left.empty() && from_right.empty()) return;
    // Kept particles stay in id order; arrivals are merged in by id.
    std::vector<double> recs;
    recs.reserve((keep.size() + (from_left.size() + from_right.size()) / W) * W);
    for (long i : keep) {
        pack(i, rec.data());
        recs.insert(recs.end(), rec.begin(), rec.end());
    }
    recs.insert(recs.end(), from_left.begin(), from_left.end());
    recs.insert(recs.end(), from_right.begin(), from_right.end());
    const long n = long(recs.size()) / W;
    std::vector<long> order(n);
    for (long i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](long a, long b) { return recs[a * W] < recs[b * W]; });
    std::vector<double> sorted(recs.size());
    for (long i = 0; i < n; ++i) std::copy(&recs[order[i] * W], &recs[order[i] * W] + W, &sorted[i * W]);
    place(sorted);
}

} // namespace hemoscale::brownian_ld

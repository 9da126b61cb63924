// hemoscale — modules/contact_morse/surface.cpp
#include "surface.hpp"

#include "core/error.hpp"
#include "core/geometry.hpp"
#include "core/log.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace hemoscale::contact_morse {

Surface::Surface(Kokkos::View<int* [3]> tri, const std::vector<int>& tri_off, int nv, const BinBox& box,
                 double radius, double bin_size)
    : tri_off_(tri_off), nt_(int(tri.extent(0))), nv_(nv), box_(box), bin_size_(bin_size)
{
    q_.tri = tri;
    q_.radius = radius;
    for (int a = 0; a < 3; ++a) {
        q_.lo[a] = box.lo[a];
        q_.len[a] = box.len[a];
        q_.per[a] = box.periodic[a];
    }
    // Owning cell, edge neighbours (the triangle holding the reversed directed edge) and the
    // vertex -> (triangle, corner) incidence, from the fixed connectivity (host, once).
    q_.tri_cell = Kokkos::View<int*>("contact::tri_cell", nt_);
    q_.nbr = Kokkos::View<int* [3]>("contact::nbr", nt_);
    std::map<std::pair<int, int>, int> edge;
    for (int t = 0; t < nt_; ++t)
        for (int k = 0; k < 3; ++k) edge[{tri(t, k), tri(t, (k + 1) % 3)}] = t;
    for (int c = 0; c + 1 < int(tri_off.size()); ++c)
        for (int t = tri_off[c]; t < tri_off[c + 1]; ++t) q_.tri_cell(t) = c;
    for (int t = 0; t < nt_; ++t)
        for (int k = 0; k < 3; ++k) {
            auto it = edge.find({tri(t, (k + 1) % 3), tri(t, k)});
            if (it == edge.end())
                throw Error(log::fmt("contact surface: triangle ", t, " has an edge without a neighbour (the "
                                     "membrane mesh is not closed and oriented); the inside test needs closed cells"));
            q_.nbr(t, k) = it->second;
        }
    std::vector<int> cnt(nv + 1, 0);
    for (int t = 0; t < nt_; ++t)
        for (int k = 0; k < 3; ++k) ++cnt[tri(t, k) + 1];
    vt_off_ = Kokkos::View<int*>("contact::vt_off", nv + 1);
    for (int v = 0; v < nv; ++v) cnt[v + 1] += cnt[v];
    for (int v = 0; v <= nv; ++v) vt_off_(v) = cnt[v];
    vt_ = Kokkos::View<int*>("contact::vt", 3 * nt_);
    for (int t = 0; t < nt_; ++t) // ascending entry order per vertex
        for (int k = 0; k < 3; ++k) vt_(cnt[tri(t, k)]++) = 3 * t + k;
    q_.fn = Kokkos::View<double* [3]>("contact::fn", nt_);
    q_.vn = Kokkos::View<double* [3]>("contact::vn", nv);
    q_.anchor = Kokkos::View<double* [3]>("contact::anchor", nt_);
    range_ = Kokkos::View<int* [6]>("contact::range", nt_);
}

void Surface::choose_bins(double extent)
{
    // Half the largest triangle extent plus twice the search radius: every triangle in at most 27
    // bins. A query visits its own bin, whose list holds every triangle whose grown box meets it,
    // about (box + h)^3 worth of triangles: with h = box/2 that is 0.42 of h = box (each triangle in
    // at most 8 bins); measured 15.5-15.8 -> 10.4-11.2 ms contact per step on the 20-cell tube (docs/contact.md);
    // at most ~4e6 bins (a coarser grid beyond).
    double h = std::max(bin_size_ > 0.0 ? bin_size_ : 0.5 * (extent + 2.0 * q_.radius), 1e-9);
    for (;;) {
        long total = 1;
        for (int a = 0; a < 3; ++a) {
            q_.nb[a] = std::max(1, int(std::floor(q_.len[a] / h)));
            q_.h[a] = q_.len[a] / q_.nb[a];
            total *= q_.nb[a];
        }
        if (total <= 4000000) break;
        h *= 1.25;
    }
    const long nb = long(q_.nb[0]) * q_.nb[1] * q_.nb[2];
    q_.bin_off = Kokkos::View<int*>("contact::bin_off", nb + 1);
    bin_count_ = Kokkos::View<int*>("contact::bin_count", nb);
    bin_fill_ = Kokkos::View<int*>("contact::bin_fill", nb);
    bins_chosen_ = true;
}

void Surface::update(Kokkos::View<double* [3]> x)
{
    q_.x = x;
    auto q = q_;
    const auto vt_off = vt_off_, vt = vt_;
    Kokkos::parallel_for("contact::face_normals", Kokkos::RangePolicy<>(0, nt_), KOKKOS_LAMBDA(const int t) {
        const int a = q.tri(t, 0), b = q.tri(t, 1), c = q.tri(t, 2);
        double e1[3], e2[3];
        for (int k = 0; k < 3; ++k) {
            e1[k] = x(b, k) - x(a, k);
            e2[k] = x(c, k) - x(a, k);
            q.anchor(t, k) = q.wrap(x(a, k), k);
        }
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        const double l = std::sqrt(dot3(n, n));
        for (int k = 0; k < 3; ++k) q.fn(t, k) = l > 0.0 ? n[k] / l : 0.0;
    });
    Kokkos::parallel_for("contact::vertex_pseudonormals", Kokkos::RangePolicy<>(0, nv_), KOKKOS_LAMBDA(const int v) {
        double s[3] = {0, 0, 0};
        for (int e = vt_off(v); e < vt_off(v + 1); ++e) {
            const int t = vt(e) / 3, k = vt(e) % 3;
            const int p = q.tri(t, (k + 1) % 3), r = q.tri(t, (k + 2) % 3);
            double u[3], w[3];
            for (int d = 0; d < 3; ++d) {
                u[d] = x(p, d) - x(v, d);
                w[d] = x(r, d) - x(v, d);
            }
            const double c = dot3(u, w) / std::sqrt(dot3(u, u) * dot3(w, w));
            const double ang = std::acos(c < -1.0 ? -1.0 : (c > 1.0 ? 1.0 : c));
            for (int d = 0; d < 3; ++d) s[d] += ang * q.fn(t, d);
        }
        for (int d = 0; d < 3; ++d) q.vn(v, d) = s[d];
    });
    Kokkos::fence();
    if (!bins_chosen_) {
        double ext = 0.0;
        Kokkos::parallel_reduce(
            "contact::extent", Kokkos::RangePolicy<>(0, nt_),
            KOKKOS_LAMBDA(const int t, double& m) {
                for (int k = 0; k < 3; ++k) {
                    const double a = x(q.tri(t, 0), k), b = x(q.tri(t, 1), k), c = x(q.tri(t, 2), k);
                    const double e = std::max(a, std::max(b, c)) - std::min(a, std::min(b, c));
                    if (e > m) m = e;
                }
            },
            Kokkos::Max<double>(ext));
        choose_bins(ext);
        q = q_;
    }
    // Bin range of each triangle: its bounding box grown by the search radius.
    const auto range = range_;
    const auto count = bin_count_, fill = bin_fill_;
    Kokkos::parallel_for("contact::bin_range", Kokkos::RangePolicy<>(0, nt_), KOKKOS_LAMBDA(const int t) {
        for (int k = 0; k < 3; ++k) {
            const double a = q.anchor(t, k);
            const double b = a + x(q.tri(t, 1), k) - x(q.tri(t, 0), k), c = a + x(q.tri(t, 2), k) - x(q.tri(t, 0), k);
            const double lo = std::min(a, std::min(b, c)) - q.radius, hi = std::max(a, std::max(b, c)) + q.radius;
            long i0 = long(std::floor((lo - q.lo[k]) / q.h[k])), i1 = long(std::floor((hi - q.lo[k]) / q.h[k]));
            long n;
            if (q.per[k]) {
                n = i1 - i0 + 1 < q.nb[k] ? i1 - i0 + 1 : q.nb[k];
                i0 %= q.nb[k];
                if (i0 < 0) i0 += q.nb[k];
            } else {
                i0 = i0 < 0 ? 0 : (i0 >= q.nb[k] ? q.nb[k] - 1 : i0);
                i1 = i1 < 0 ? 0 : (i1 >= q.nb[k] ? q.nb[k] - 1 : i1);
                n = i1 - i0 + 1;
            }
            range(t, 2 * k) = int(i0);
            range(t, 2 * k + 1) = int(n);
        }
    });
    Kokkos::fence();
    // A counting sort in triangle order (host): every bin's list comes out in ascending triangle id,
    // with no atomics and no per-bin sort (they took ~5 ms per update on the 20-cell tube).
    const long nb = long(q.nb[0]) * q.nb[1] * q.nb[2];
    const int nbx = q.nb[0], nby = q.nb[1], nbz = q.nb[2];
    auto each_bin = [&](const int t, auto&& f) {
        const int x0 = range(t, 0), y0 = range(t, 2), z0 = range(t, 4);
        for (int cz = 0; cz < range(t, 5); ++cz) {
            const int bz = z0 + cz < nbz ? z0 + cz : z0 + cz - nbz;
            for (int cy = 0; cy < range(t, 3); ++cy) {
                const int by = y0 + cy < nby ? y0 + cy : y0 + cy - nby;
                const int row = (bz * nby + by) * nbx;
                for (int cx = 0; cx < range(t, 1); ++cx) f(row + (x0 + cx < nbx ? x0 + cx : x0 + cx - nbx));
            }
        }
    };
    for (long b = 0; b < nb; ++b) count(b) = 0;
    for (int t = 0; t < nt_; ++t) each_bin(t, [&](const int b) { ++count(b); });
    const auto off = q_.bin_off;
    int acc = 0;
    for (long b = 0; b < nb; ++b) {
        off(b) = acc;
        fill(b) = acc;
        acc += count(b);
    }
    off(nb) = acc;
    if (long(q_.bin_tri.extent(0)) < acc) q_.bin_tri = Kokkos::View<int*>("contact::bin_tri", acc + acc / 4 + 16);
    const auto bt = q_.bin_tri;
    for (int t = 0; t < nt_; ++t) each_bin(t, [&](const int b) { bt(fill(b)++) = t; });
}

double Surface::mean_candidates() const
{
    const long nb = bins();
    long filled = 0;
    for (long b = 0; b < nb; ++b)
        if (q_.bin_off(b + 1) > q_.bin_off(b)) ++filled;
    return filled ? double(q_.bin_off(nb)) / filled : 0.0;
}

double Surface::winding_number(const double p[3], int c) const
{
    // Sum of the solid angles of the cell's triangles seen from p (Van Oosterom & Strackee 1983),
    // with the minimum image of the first corner on periodic axes.
    double w = 0.0;
    for (int t = tri_off_[c]; t < tri_off_[c + 1]; ++t) {
        double A[3], B[3], C[3];
        for (int k = 0; k < 3; ++k) {
            A[k] = q_.x(q_.tri(t, 0), k) - p[k];
            if (q_.per[k]) A[k] -= q_.len[k] * std::nearbyint(A[k] / q_.len[k]);
            B[k] = A[k] + q_.x(q_.tri(t, 1), k) - q_.x(q_.tri(t, 0), k);
            C[k] = A[k] + q_.x(q_.tri(t, 2), k) - q_.x(q_.tri(t, 0), k);
        }
        w += geometry::solid_angle(A, B, C);
    }
    return w / (4.0 * 3.14159265358979323846);
}

void Surface::cell_box(int c, double lo[3], double hi[3]) const
{
    for (int k = 0; k < 3; ++k) {
        lo[k] = 1e300;
        hi[k] = -1e300;
    }
    for (int t = tri_off_[c]; t < tri_off_[c + 1]; ++t)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) {
                lo[k] = std::min(lo[k], q_.x(q_.tri(t, j), k));
                hi[k] = std::max(hi[k], q_.x(q_.tri(t, j), k));
            }
}

} // namespace hemoscale::contact_morse

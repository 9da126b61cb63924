// hemoscale — modules/contact_morse/surface.hpp
/// \file
/// \brief Closed triangulated membranes as a contact surface: face normals, angle-weighted vertex
/// pseudonormals and edge pseudonormals (Baerentzen & Aanaes 2005) for the inside/outside test,
/// and a uniform cell list (bins) over the triangles' bounding boxes grown by the search radius,
/// periodic where the domain is. A point only visits its own bin: every triangle within the
/// search radius of it is listed there, in ascending triangle id (so results do not depend on
/// the thread count). SI units.
#pragma once
#include "kernels.hpp"

#include <Kokkos_Core.hpp>

#include <array>
#include <vector>

namespace hemoscale::contact_morse {

/// Box the bins tile: periodic axes exactly [lo, lo + L); others [lo, lo + L] with clamping.
struct BinBox {
    std::array<double, 3> lo{0, 0, 0}, len{1, 1, 1};
    std::array<bool, 3> periodic{false, false, false};
};

/// Nearest triangle of one cell within the search radius, as seen from a point.
struct Hit {
    int tri = -1, cell = -1;
    Closest c{};
    double dist = 0.0;  ///< |p - closest point| (m)
    double r = 0.0;     ///< signed distance: negative inside the cell
    double m[3] = {0, 0, 0}; ///< grad r: unit normal pointing away from the surface on the point's side
};

/// Device-copyable view of the surface and its bins (rebuilt by Surface::update).
struct SurfaceQuery {
    Kokkos::View<double* [3]> x;             ///< vertex positions (m), unwrapped
    Kokkos::View<int* [3]> tri;              ///< outward oriented
    Kokkos::View<int*> tri_cell;
    Kokkos::View<int* [3]> nbr;              ///< triangle across edge ab, bc, ca
    Kokkos::View<double* [3]> fn, vn;        ///< unit face normals, vertex pseudonormals
    Kokkos::View<double* [3]> anchor;        ///< vertex a of each triangle wrapped into the box
    Kokkos::View<int*> bin_off, bin_tri;
    int nb[3] = {1, 1, 1};
    double lo[3] = {0, 0, 0}, len[3] = {1, 1, 1}, h[3] = {1, 1, 1};
    bool per[3] = {false, false, false};
    double radius = 0.0;                     ///< search radius (m)

    KOKKOS_INLINE_FUNCTION double wrap(double v, int a) const
    {
        return per[a] ? v - len[a] * std::floor((v - lo[a]) / len[a]) : v;
    }
    KOKKOS_INLINE_FUNCTION int bin_of(double v, int a) const
    {
        long i = long(std::floor((v - lo[a]) / h[a]));
        if (per[a]) { i %= nb[a]; if (i < 0) i += nb[a]; }
        else i = i < 0 ? 0 : (i >= nb[a] ? nb[a] - 1 : i);
        return int(i);
    }
    /// Point p (m) against triangle t: minimum-image offset from the anchor, closest point,
    /// distance, signed distance and normal.
    KOKKOS_INLINE_FUNCTION void evaluate(const double p[3], int t, Hit& hit) const
    {
        const int a = tri(t, 0), b = tri(t, 1), c = tri(t, 2);
        double d[3], e1[3], e2[3];
        for (int k = 0; k < 3; ++k) {
            d[k] = wrap(p[k], k) - anchor(t, k);
            if (per[k]) d[k] -= len[k] * std::nearbyint(d[k] / len[k]);
            e1[k] = x(b, k) - x(a, k);
            e2[k] = x(c, k) - x(a, k);
        }
        const Closest cl = closest_on_triangle(d, e1, e2);
        double v[3];
        for (int k = 0; k < 3; ++k) v[k] = d[k] - (cl.w[1] * e1[k] + cl.w[2] * e2[k]);
        const double dist = std::sqrt(dot3(v, v));
        // Pseudonormal of the closest feature: its sign against v says inside or outside.
        double N[3];
        for (int k = 0; k < 3; ++k) {
            switch (cl.feature) {
            case Face: N[k] = fn(t, k); break;
            case EdgeAB: N[k] = fn(t, k) + fn(nbr(t, 0), k); break;
            case EdgeBC: N[k] = fn(t, k) + fn(nbr(t, 1), k); break;
            case EdgeCA: N[k] = fn(t, k) + fn(nbr(t, 2), k); break;
            case VertA: N[k] = vn(a, k); break;
            case VertB: N[k] = vn(b, k); break;
            default: N[k] = vn(c, k); break;
            }
        }
        const double s = dot3(v, N) < 0.0 ? -1.0 : 1.0;
        hit.tri = t;
        hit.cell = tri_cell(t);
        hit.c = cl;
        hit.dist = dist;
        hit.r = s * dist;
        if (dist > 1e-15) {
            for (int k = 0; k < 3; ++k) hit.m[k] = s * v[k] / dist;
        } else { // on the surface: the pseudonormal's direction
            const double nN = std::sqrt(dot3(N, N));
            for (int k = 0; k < 3; ++k) hit.m[k] = N[k] / nN;
        }
    }
    /// The nearest triangle of vertex v's own cell on the opposite sheet, within the search radius:
    /// not incident to v and facing it (fn . vn(v) < 0; the triangles around v face as it does).
    /// False when there is none.
    KOKKOS_INLINE_FUNCTION bool nearest_self(const double p[3], int v, int cell, Hit& best) const
    {
        const int bx = bin_of(wrap(p[0], 0), 0), by = bin_of(wrap(p[1], 1), 1), bz = bin_of(wrap(p[2], 2), 2);
        const int b = (bz * nb[1] + by) * nb[0] + bx;
        const double nv[3] = {vn(v, 0), vn(v, 1), vn(v, 2)};
        Hit cur;
        best.tri = -1;
        for (int q = bin_off(b); q < bin_off(b + 1); ++q) {
            const int t = bin_tri(q);
            if (tri_cell(t) != cell || tri(t, 0) == v || tri(t, 1) == v || tri(t, 2) == v) continue;
            if (!(fn(t, 0) * nv[0] + fn(t, 1) * nv[1] + fn(t, 2) * nv[2] < 0.0)) continue;
            evaluate(p, t, cur);
            if (!(cur.dist <= radius)) continue;
            if (best.tri < 0 || cur.dist < best.dist) best = cur;
        }
        return best.tri >= 0;
    }
    /// For every cell (except skip_cell) with a triangle within the search radius of p, the
    /// nearest one (ties: lower triangle id), in ascending cell order: f(const Hit&).
    template <class F>
    KOKKOS_INLINE_FUNCTION void for_each_cell(const double p[3], int skip_cell, F&& f) const
    {
        const int bx = bin_of(wrap(p[0], 0), 0), by = bin_of(wrap(p[1], 1), 1), bz = bin_of(wrap(p[2], 2), 2);
        const int b = (bz * nb[1] + by) * nb[0] + bx;
        Hit best, cur;
        for (int q = bin_off(b); q < bin_off(b + 1); ++q) {
            const int t = bin_tri(q);
            const int cell = tri_cell(t);
            if (cell == skip_cell) continue;
            if (best.tri >= 0 && cell != best.cell) { f(best); best.tri = -1; }
            evaluate(p, t, cur);
            if (!(cur.dist <= radius)) continue;
            if (best.tri < 0 || cur.dist < best.dist) best = cur;
        }
        if (best.tri >= 0) f(best);
    }
};

class Surface {
public:
    /// Triangles (global vertex ids, outward), per-cell triangle offsets, the box and the search
    /// radius (m). Bins of at least `bin_size` (m; 0: the largest triangle extent at the first update).
    Surface(Kokkos::View<int* [3]> tri, const std::vector<int>& tri_off, int nv, const BinBox& box, double radius,
            double bin_size = 0.0);
    /// Normals and bins for positions x (m); call whenever x changed.
    void update(Kokkos::View<double* [3]> x);
    const SurfaceQuery& query() const { return q_; }
    int cells() const { return int(tri_off_.size()) - 1; }
    int triangles() const { return nt_; }
    double bin_size(int a) const { return q_.h[a]; }
    long bins() const { return long(q_.nb[0]) * q_.nb[1] * q_.nb[2]; }
    double mean_candidates() const; ///< mean triangles per non-empty bin (last update)
    /// Generalized winding number of cell c around p (host; ~1 inside, ~0 outside).
    double winding_number(const double p[3], int c) const;
    /// Bounding box of cell c (unwrapped, m) from the last update.
    void cell_box(int c, double lo[3], double hi[3]) const;

private:
    void choose_bins(double extent);
    SurfaceQuery q_;
    std::vector<int> tri_off_;
    int nt_ = 0, nv_ = 0;
    BinBox box_;
    double bin_size_ = 0.0;
    bool bins_chosen_ = false;
    Kokkos::View<int*> vt_off_, vt_;           ///< vertex -> 3*triangle + corner (CSR, ascending)
    Kokkos::View<int* [6]> range_;             ///< per triangle: first bin and count per axis
    Kokkos::View<int*> bin_count_, bin_fill_;
};

} // namespace hemoscale::contact_morse

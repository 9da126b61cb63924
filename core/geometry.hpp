// hemoscale — core/geometry.hpp
/// \file
/// \brief Point-against-triangle geometry shared by the modules that test points against closed
/// cell meshes (membrane_sl's packing checks, contact_morse's overlap count, brownian_ld's seeding
/// among cells). Triangles are given by their corners relative to the point (a = x_a - p, ...), so
/// a caller applies its own periodic minimum image; any length unit.
#pragma once
#include <Kokkos_Core.hpp>

#include <cmath>

namespace hemoscale::geometry {

KOKKOS_INLINE_FUNCTION double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Signed solid angle of the triangle (a, b, c) seen from the origin (Van Oosterom & Strackee 1983):
/// positive when the triangle is counter-clockwise seen from the origin's side opposite its normal,
/// i.e. the origin is on the inner side of an outward triangle. The sum over a closed outward mesh
/// is 4 pi inside and 0 outside (the winding number times 4 pi).
KOKKOS_INLINE_FUNCTION double solid_angle(const double a[3], const double b[3], const double c[3])
{
    const double la = std::sqrt(dot(a, a)), lb = std::sqrt(dot(b, b)), lc = std::sqrt(dot(c, c));
    const double bc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
    const double num = dot(a, bc);
    const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    return 2.0 * std::atan2(num, den);
}

/// Distance from the origin to the triangle (a, b, c): the closest point by the triangle's Voronoi
/// regions (Ericson, Real-Time Collision Detection, 5.1.5) with p = 0.
KOKKOS_INLINE_FUNCTION double origin_triangle_distance(const double a[3], const double b[3], const double c[3])
{
    const double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double ac[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double ap[3] = {-a[0], -a[1], -a[2]}, bp[3] = {-b[0], -b[1], -b[2]}, cp[3] = {-c[0], -c[1], -c[2]};
    auto len = [](double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); };
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return len(ap[0], ap[1], ap[2]);
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return len(bp[0], bp[1], bp[2]);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double v = d1 / (d1 - d3);
        return len(ap[0] - v * ab[0], ap[1] - v * ab[1], ap[2] - v * ab[2]);
    }
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return len(cp[0], cp[1], cp[2]);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double w = d2 / (d2 - d6);
        return len(ap[0] - w * ac[0], ap[1] - w * ac[1], ap[2] - w * ac[2]);
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return len(bp[0] - w * (c[0] - b[0]), bp[1] - w * (c[1] - b[1]), bp[2] - w * (c[2] - b[2]));
    }
    const double den = 1.0 / (va + vb + vc);
    const double v = vb * den, w = vc * den;
    return len(a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w);
}

} // namespace hemoscale::geometry

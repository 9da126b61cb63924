// hemoscale — modules/contact_morse/kernels.hpp
/// \file
/// \brief Pure contact kernels (device-callable, no state): the Morse potential of the paper's
/// eqn:Morse on its repulsive branch, the distance to the analytic walls of core/domain.hpp, and
/// the closest point on a triangle with its barycentric weights and feature. SI units.
#pragma once
#include "core/wall.hpp"

#include <Kokkos_Core.hpp>

#include <cmath>

namespace hemoscale::contact_morse {

/// One Morse interaction (eqn:Morse): U(r) = D_e[e^{-2 beta (r - r0)} - 2 e^{-beta (r - r0)}] + D_e
/// for r <= r0, 0 beyond; shifted by +D_e so that U(r0) = 0 and U'(r0) = 0 (continuous).
struct Morse {
    double De = 0.0;    ///< well depth (J)
    double beta = 0.0;  ///< 1/m
    double r0 = 0.0;    ///< cut-off = equilibrium distance (m)
};

struct MorseValue {
    double U;   ///< energy (J)
    double Fn;  ///< -dU/dr (N), >= 0 on the repulsive branch
    double k;   ///< d^2U/dr^2 (N/m) = -dFn/dr, >= 0 for r <= r0
};

/// U, -U' and U'' at distance r (r < 0: inside, the branch continues and pushes harder).
KOKKOS_INLINE_FUNCTION MorseValue morse(const Morse& m, double r)
{
    if (!(r <= m.r0)) return {0.0, 0.0, 0.0};
    const double e = std::exp(-m.beta * (r - m.r0));  // >= 1
    const double em1 = e - 1.0;
    // U = D_e (e - 1)^2, -U' = 2 beta D_e e (e - 1), U'' = 2 beta^2 D_e e (2e - 1).
    return {m.De * em1 * em1, 2.0 * m.beta * m.De * e * em1, 2.0 * m.beta * m.beta * m.De * e * (2.0 * e - 1.0)};
}

/// Stiffness at the cut-off, 2 beta^2 D_e (N/m): the smallest over the repulsive branch.
inline double morse_stiffness_r0(const Morse& m) { return 2.0 * m.beta * m.beta * m.De; }

/// The walls (SI here): core/wall.hpp.
using hemoscale::Wall;
using hemoscale::wall_distance;

/// Closest-point features of a triangle (a, b, c).
enum Feature : int { Face = 0, EdgeAB = 1, EdgeBC = 2, EdgeCA = 3, VertA = 4, VertB = 5, VertC = 6 };

struct Closest {
    double w[3];   ///< barycentric weights of a, b, c (closest point = sum w_i x_i)
    int feature;   ///< Feature
};

KOKKOS_INLINE_FUNCTION double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/// Closest point to p on the triangle with vertices 0, e1, e2 (p relative to vertex a), by the
/// Voronoi regions of the vertices, edges and face.
KOKKOS_INLINE_FUNCTION Closest closest_on_triangle(const double p[3], const double e1[3], const double e2[3])
{
    const double d1 = dot3(e1, p), d2 = dot3(e2, p);
    if (d1 <= 0.0 && d2 <= 0.0) return {{1.0, 0.0, 0.0}, VertA};
    const double bp[3] = {p[0] - e1[0], p[1] - e1[1], p[2] - e1[2]};
    const double d3 = dot3(e1, bp), d4 = dot3(e2, bp);
    if (d3 >= 0.0 && d4 <= d3) return {{0.0, 1.0, 0.0}, VertB};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        const double v = d1 / (d1 - d3);
        return {{1.0 - v, v, 0.0}, EdgeAB};
    }
    const double cp[3] = {p[0] - e2[0], p[1] - e2[1], p[2] - e2[2]};
    const double d5 = dot3(e1, cp), d6 = dot3(e2, cp);
    if (d6 >= 0.0 && d5 <= d6) return {{0.0, 0.0, 1.0}, VertC};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        const double w = d2 / (d2 - d6);
        return {{1.0 - w, 0.0, w}, EdgeCA};
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return {{0.0, 1.0 - w, w}, EdgeBC};
    }
    const double den = 1.0 / (va + vb + vc);
    const double v = vb * den, w = vc * den;
    return {{1.0 - v - w, v, w}, Face};
}

/// Symmetric 3x3 stored as xx yy zz xy xz yz: add s m m^T.
KOKKOS_INLINE_FUNCTION void add_outer(double K[6], double s, const double m[3])
{
    K[0] += s * m[0] * m[0];
    K[1] += s * m[1] * m[1];
    K[2] += s * m[2] * m[2];
    K[3] += s * m[0] * m[1];
    K[4] += s * m[0] * m[2];
    K[5] += s * m[1] * m[2];
}

} // namespace hemoscale::contact_morse

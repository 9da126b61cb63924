// hemoscale — tests/verification/fluid_membrane/capsule_shape.hpp: shape and rotation of a closed
// cell from its vertices, for the capsule-in-shear tests (Taylor deformation, rotation rate).
#pragma once
#include "core/seams.hpp"

#include <array>
#include <cmath>
#include <vector>

namespace hemoscale::test {

/// Second moments of the volume enclosed by cell `c`, about its volume centroid (lattice units):
/// the sum over the tetrahedra (centroid guess, triangle) of int x x^T dV = V/20 (sum_k a_k a_k^T
/// + s s^T), s the sum of the tetrahedron's vertices (one of them the origin). Exact for the
/// triangulated surface; the equivalent ellipsoid has I = V/5 diag(a^2, b^2, c^2).
struct VolumeMoments {
    double volume = 0.0;
    std::array<double, 3> centroid{0, 0, 0};
    double I[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
};

inline VolumeMoments volume_moments(const SurfaceMesh& m, int c)
{
    const long v0 = m.vert_off[c], v1 = m.vert_off[c + 1];
    std::array<double, 3> g{0, 0, 0};
    for (long v = v0; v < v1; ++v)
        for (int k = 0; k < 3; ++k) g[k] += m.x(v, k) / double(v1 - v0);
    // Two passes: the volume centroid first, then the moments about it.
    VolumeMoments out;
    for (int pass = 0; pass < 2; ++pass) {
        double V = 0.0, S[3] = {0, 0, 0}, I[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
        for (long t = m.tri_off[c]; t < m.tri_off[c + 1]; ++t) {
            double a[3][3];
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k) a[j][k] = m.x(m.tri(t, j), k) - g[k];
            const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                               a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                               a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
            const double vol = det / 6.0;
            V += vol;
            double s[3];
            for (int k = 0; k < 3; ++k) {
                s[k] = a[0][k] + a[1][k] + a[2][k];
                S[k] += vol * s[k] / 4.0;  // tetrahedron centroid = s/4
            }
            for (int i = 0; i < 3; ++i)
                for (int k = 0; k < 3; ++k)
                    I[i][k] += vol / 20.0 * (a[0][i] * a[0][k] + a[1][i] * a[1][k] + a[2][i] * a[2][k] + s[i] * s[k]);
        }
        if (pass == 0) {
            for (int k = 0; k < 3; ++k) g[k] += S[k] / V;
            continue;
        }
        out.volume = V;
        out.centroid = g;
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) out.I[i][k] = I[i][k] - S[i] * S[k] / V;  // about the exact centroid
    }
    return out;
}

/// Taylor deformation D = (L - B)/(L + B) in the shear plane (x: flow, y: gradient) and the
/// inclination of the long axis to the flow direction (rad): from the 2x2 x-y block of the volume
/// moments, whose eigenvalues are V a^2/5 and V b^2/5 for an ellipsoid (L = 2a, B = 2b).
struct Taylor {
    double D = 0.0, angle = 0.0;
};

inline Taylor taylor_deformation(const SurfaceMesh& m, int c)
{
    const VolumeMoments vm = volume_moments(m, c);
    const double a = vm.I[0][0], b = vm.I[1][1], h = vm.I[0][1];
    const double mean = 0.5 * (a + b), dev = std::sqrt(0.25 * (a - b) * (a - b) + h * h);
    const double L = std::sqrt(mean + dev), B = std::sqrt(mean - dev);
    return {(L - B) / (L + B), 0.5 * std::atan2(2.0 * h, a - b)};
}

/// Rigid-body angular velocity of cell `c` (1/step): the least-squares Omega of v - V = Omega x r
/// over its vertices (r from the vertex centroid, V the mean velocity): solves
/// (sum |r|^2 I - r r^T) Omega = sum r x (v - V).
inline std::array<double, 3> angular_velocity(const SurfaceMesh& m, int c)
{
    const long v0 = m.vert_off[c], v1 = m.vert_off[c + 1];
    const double n = double(v1 - v0);
    double g[3] = {0, 0, 0}, V[3] = {0, 0, 0};
    for (long v = v0; v < v1; ++v)
        for (int k = 0; k < 3; ++k) {
            g[k] += m.x(v, k) / n;
            V[k] += m.v(v, k) / n;
        }
    double A[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, rhs[3] = {0, 0, 0};
    for (long v = v0; v < v1; ++v) {
        double r[3], u[3];
        for (int k = 0; k < 3; ++k) {
            r[k] = m.x(v, k) - g[k];
            u[k] = m.v(v, k) - V[k];
        }
        const double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) A[i][k] += (i == k ? r2 : 0.0) - r[i] * r[k];
        rhs[0] += r[1] * u[2] - r[2] * u[1];
        rhs[1] += r[2] * u[0] - r[0] * u[2];
        rhs[2] += r[0] * u[1] - r[1] * u[0];
    }
    // Cramer's rule on the symmetric positive 3x3 system.
    auto det3 = [](const double M[3][3]) {
        return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
               M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    };
    const double d = det3(A);
    std::array<double, 3> w{0, 0, 0};
    for (int col = 0; col < 3; ++col) {
        double M[3][3];
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) M[i][k] = k == col ? rhs[i] : A[i][k];
        w[col] = det3(M) / d;
    }
    return w;
}

} // namespace hemoscale::test

namespace hemoscale::test {

/// Mesh-scale roughness of cell `c` (lattice units): the rms over its vertices of the radial part
/// of (x_v - mean of its neighbours), less its mean. A smooth shape gives a near-constant value
/// (edge^2 / 2R on a sphere); buckling at the mesh scale makes it grow.
inline double mesh_roughness(const SurfaceMesh& m, int c)
{
    const long v0 = m.vert_off[c], v1 = m.vert_off[c + 1];
    std::vector<std::vector<long>> nb(v1 - v0);
    for (long t = m.tri_off[c]; t < m.tri_off[c + 1]; ++t)
        for (int k = 0; k < 3; ++k) {
            const long a = m.tri(t, k), b = m.tri(t, (k + 1) % 3);
            nb[a - v0].push_back(b);
            nb[b - v0].push_back(a);
        }
    double g[3] = {0, 0, 0};
    for (long v = v0; v < v1; ++v)
        for (int k = 0; k < 3; ++k) g[k] += m.x(v, k) / double(v1 - v0);
    std::vector<double> h(v1 - v0);
    double mean = 0.0;
    for (long v = v0; v < v1; ++v) {
        double cm[3] = {0, 0, 0}, r[3], rn = 0.0;
        for (long u : nb[v - v0])
            for (int k = 0; k < 3; ++k) cm[k] += m.x(u, k) / double(nb[v - v0].size());
        for (int k = 0; k < 3; ++k) {
            r[k] = m.x(v, k) - g[k];
            rn += r[k] * r[k];
        }
        rn = std::sqrt(rn);
        double d = 0.0;
        for (int k = 0; k < 3; ++k) d += (m.x(v, k) - cm[k]) * r[k] / rn;
        h[v - v0] = d;
        mean += d / double(v1 - v0);
    }
    double rms = 0.0;
    for (double d : h) rms += (d - mean) * (d - mean) / double(h.size());
    return std::sqrt(rms);
}

} // namespace hemoscale::test

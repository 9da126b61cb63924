// hemoscale — tests/verification/membrane_sl/test_shear_modulus.cpp
/*! The linear shear modulus of the WLC-POW network (validation-data.md section 3), measured from
 *  the energy of a small simple shear gamma, mu = [E(gamma) + E(-gamma) - 2 E(0)] / (gamma^2 A),
 *  boundary vertices sheared, interior vertices relaxed (self-checked on a regular patch):
 *
 *  1. A regular (periodic, equilateral) triangular network with the constants of
 *     wlc_pow_from_shear_modulus: mu = mu0 within 1e-3 (the requirement; measured ~1e-7, the
 *     O(gamma^2) error at gamma = 1e-3), at two orientations, two x0 and two POW exponents.
 *  2. The RBC mesh's network: the curved cell cannot be sheared homogeneously, so a patch of the
 *     generator's own network (a cap of a relaxed spiral sphere mesh, the generator's first stage,
 *     projected conformally) stands in for it, stress-free (each link its own l0,i), p from the
 *     module's effective-l0 rule l0_eff = 2 sqrt(3) A / sum l0,i: the modulus averaged over shear
 *     directions within 5 % of mu0 (measured -1 %). Found on the way and reported: the network is
 *     anisotropic, mu between 0.84 and 1.14 mu0 with the shear direction (a square-like local order
 *     of the relaxed spiral), and a random Delaunay network relaxes 15 % below its affine modulus.
 *     The cell as a whole is tested by test_stretching.
 *  The link energy is the module's own wlc_pow (forces.hpp).
 */
#include "core/units.hpp"
#include "modules/membrane_sl/forces.hpp"
#include "modules/membrane_sl/mesh.hpp"
#include "modules/membrane_sl/model.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {

const double kT = k_boltzmann * 310.0, mu0 = 6.3e-6;

double link_energy(double l, double l0, double ks, double x0, double m)
{
    double t, e;
    wlc_pow(l, l0 / x0, pow_coefficient(ks, x0, m, l0), ks, m, m == 2.0, t, e);
    return e;
}

/// Energy density of the periodic equilateral network (3 links per vertex, area a h per vertex)
/// under the deformation gradient F, with the lattice rotated by phi.
double regular_density(const double F[2][2], double a, double phi, double x0, double m, double ks)
{
    const double h = a * std::sqrt(3.0) / 2.0;
    double E = 0.0;
    for (int k = 0; k < 3; ++k) {
        const double ang = phi + k * 3.14159265358979323846 / 3.0;
        const double d[2] = {a * std::cos(ang), a * std::sin(ang)};
        const double fx = F[0][0] * d[0] + F[0][1] * d[1], fy = F[1][0] * d[0] + F[1][1] * d[1];
        E += link_energy(std::hypot(fx, fy), a, ks, x0, m);
    }
    return E / (a * h);
}

struct Network {
    std::vector<std::array<double, 2>> x0;  // reference positions (m)
    std::vector<std::array<int, 2>> links;
    std::vector<double> l0, w;              // rest lengths, weight = triangles on the link / 2
    std::vector<char> fixed;                // boundary vertices
    double area = 0.0, edge_cv = 0.0;
};

/// Delaunay network of a jittered sunflower disc (lower convex hull of the lifted points).
Network sunflower(int n, double spacing, double jitter, unsigned seed)
{
    const double R = spacing * std::sqrt(n / 3.14159265358979);
    const double golden = 3.14159265358979 * (3.0 - std::sqrt(5.0));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Vec3> lifted;
    Network net;
    for (int i = 0; i < n; ++i) {
        const double r = R * std::sqrt((i + 0.5) / n), phi = golden * i;
        double x = r * std::cos(phi), y = r * std::sin(phi);
        if (r < R - spacing) { x += jitter * spacing * u(rng); y += jitter * spacing * u(rng); }
        net.x0.push_back({x, y});
        lifted.push_back({x / R, y / R, (x * x + y * y) / (R * R)});
    }
    std::map<std::pair<int, int>, int> count;
    for (const auto& t : convex_hull(lifted)) {
        const Vec3 &a = lifted[t[0]], &b = lifted[t[1]], &c = lifted[t[2]];
        const double nz = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if (nz >= 0.0) continue; // upper hull: not a Delaunay triangle
        net.area += -0.5 * nz * R * R;
        for (int k = 0; k < 3; ++k) {
            const int p = t[k], q = t[(k + 1) % 3];
            ++count[{std::min(p, q), std::max(p, q)}];
        }
    }
    net.fixed.assign(n, 0);
    double s = 0, s2 = 0;
    for (const auto& [e, c] : count) {
        net.links.push_back({e.first, e.second});
        const double l = std::hypot(net.x0[e.second][0] - net.x0[e.first][0], net.x0[e.second][1] - net.x0[e.first][1]);
        net.l0.push_back(l);
        net.w.push_back(0.5 * c);
        if (c == 1) net.fixed[e.first] = net.fixed[e.second] = 1; // hull boundary
        s += l;
        s2 += l * l;
    }
    const double mean = s / net.links.size();
    net.edge_cv = std::sqrt(s2 / net.links.size() - mean * mean) / mean;
    return net;
}

/// A patch of the generator's own network: a cap of a relaxed spiral sphere mesh (the RBC
/// generator's first stage) around (1, 0, 0), projected stereographically onto a plane and scaled
/// to the given mean edge (locally a uniform scaling: the network's own irregularity is kept).
Network sphere_cap(int n_sphere, double cap_deg, double spacing)
{
    const TriMesh sph = generate_sphere(n_sphere, 1.0);
    const double c = std::cos(cap_deg * 3.14159265358979 / 180.0);
    std::vector<int> id(sph.nv(), -1);
    Network net;
    std::map<std::pair<int, int>, int> count;
    std::vector<std::array<double, 2>> proj(sph.nv());
    // Stereographic projection from (-1, 0, 0): conformal, so it scales the mesh locally isotropically.
    for (int i = 0; i < sph.nv(); ++i) proj[i] = {sph.x[i][1] / (1.0 + sph.x[i][0]), sph.x[i][2] / (1.0 + sph.x[i][0])};
    for (const auto& t : sph.t) {
        bool in = true;
        for (int k = 0; k < 3; ++k) in = in && sph.x[t[k]][0] > c;
        if (!in) continue;
        for (int k = 0; k < 3; ++k)
            if (id[t[k]] < 0) {
                id[t[k]] = int(net.x0.size());
                net.x0.push_back(proj[t[k]]);
            }
        const auto &a = proj[t[0]], &b = proj[t[1]], &d = proj[t[2]];
        net.area += 0.5 * std::abs((b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]));
        for (int k = 0; k < 3; ++k) {
            const int p = id[t[k]], q = id[t[(k + 1) % 3]];
            ++count[{std::min(p, q), std::max(p, q)}];
        }
    }
    double s = 0, s2 = 0;
    for (const auto& [e, cnt] : count) {
        const double l = std::hypot(net.x0[e.second][0] - net.x0[e.first][0], net.x0[e.second][1] - net.x0[e.first][1]);
        s += l;
        s2 += l * l;
    }
    const double mean = s / count.size(), scale = spacing / mean;
    for (auto& p : net.x0) p = {p[0] * scale, p[1] * scale};
    net.area *= scale * scale;
    net.fixed.assign(net.x0.size(), 0);
    for (const auto& [e, cnt] : count) {
        net.links.push_back({e.first, e.second});
        net.l0.push_back(std::hypot(net.x0[e.second][0] - net.x0[e.first][0], net.x0[e.second][1] - net.x0[e.first][1]));
        net.w.push_back(0.5 * cnt);
        if (cnt == 1) net.fixed[e.first] = net.fixed[e.second] = 1;
    }
    net.edge_cv = std::sqrt(s2 / count.size() - mean * mean) / mean;
    return net;
}

/// A regular triangular patch (hexagon-like disc of radius R), for the measurement's self-check.
Network regular_patch(double a, double R)
{
    Network net;
    std::map<std::pair<int, int>, int> id;
    const int nr = int(R / a) + 2;
    for (int j = -nr; j <= nr; ++j)
        for (int i = -nr; i <= nr; ++i) {
            const double x = (i + 0.5 * (j & 1)) * a, y = j * a * std::sqrt(3.0) / 2.0;
            if (std::hypot(x, y) > R) continue;
            id[{i, j}] = int(net.x0.size());
            net.x0.push_back({x, y});
        }
    std::map<std::pair<int, int>, int> count;
    auto tri = [&](std::pair<int, int> p, std::pair<int, int> q, std::pair<int, int> r) {
        if (!id.count(p) || !id.count(q) || !id.count(r)) return;
        const int v[3] = {id[p], id[q], id[r]};
        net.area += a * a * std::sqrt(3.0) / 4.0;
        for (int k = 0; k < 3; ++k) ++count[{std::min(v[k], v[(k + 1) % 3]), std::max(v[k], v[(k + 1) % 3])}];
    };
    for (const auto& [ij, v] : id) {
        const int i = ij.first, j = ij.second, o = j & 1; // row offset: up neighbours (i-1+o, j+1), (i+o, j+1)
        tri({i, j}, {i + 1, j}, {i + o, j + 1});
        tri({i, j}, {i + o, j + 1}, {i - 1 + o, j + 1});
    }
    net.fixed.assign(net.x0.size(), 0);
    for (const auto& [e, c] : count) {
        net.links.push_back({e.first, e.second});
        net.l0.push_back(a);
        net.w.push_back(0.5 * c);
        if (c == 1) net.fixed[e.first] = net.fixed[e.second] = 1;
    }
    return net;
}

struct Measured {
    double mu_relaxed, mu_affine;
};

/// Simple shear of the boundary, interior relaxed (Newton iterations with the reference Hessian, CG).
Measured shear_modulus(const Network& net, double ks, double x0, double m, double gamma, double theta = 0.0)
{
    // Simple shear along the direction theta: F = I + gamma t n^T, t = (cos, sin), n = (-sin, cos).
    const double tx = std::cos(theta), ty = std::sin(theta), nx = -ty, ny = tx;
    const int n = int(net.x0.size());
    auto energy = [&](const std::vector<std::array<double, 2>>& x) {
        double E = 0.0;
        for (std::size_t l = 0; l < net.links.size(); ++l) {
            const auto& a = x[net.links[l][0]];
            const auto& b = x[net.links[l][1]];
            E += net.w[l] * link_energy(std::hypot(b[0] - a[0], b[1] - a[1]), net.l0[l], ks, x0, m);
        }
        return E;
    };
    auto gradient = [&](const std::vector<std::array<double, 2>>& x, std::vector<std::array<double, 2>>& g) {
        g.assign(n, {0.0, 0.0});
        for (std::size_t l = 0; l < net.links.size(); ++l) {
            const int i = net.links[l][0], j = net.links[l][1];
            const double dx = x[j][0] - x[i][0], dy = x[j][1] - x[i][1], len = std::hypot(dx, dy);
            double t, e;
            wlc_pow(len, net.l0[l] / x0, pow_coefficient(ks, x0, m, net.l0[l]), ks, m, m == 2.0, t, e);
            const double c = net.w[l] * t / len;
            g[i][0] -= c * dx; g[i][1] -= c * dy;
            g[j][0] += c * dx; g[j][1] += c * dy;
        }
    };
    // Reference Hessian (zero tension): sum_l w k_l e e^T with k_l = dt/dl at l0.
    std::vector<double> kl(net.links.size());
    std::vector<std::array<double, 2>> e(net.links.size());
    for (std::size_t l = 0; l < net.links.size(); ++l) {
        const double x = x0, lm = net.l0[l] / x0, q = 1.0 - x;
        kl[l] = net.w[l] * ((ks / lm) * (1.0 / (2.0 * q * q * q) + 1.0) +
                            m * pow_coefficient(ks, x0, m, net.l0[l]) / std::pow(net.l0[l], m + 1.0));
        const auto& a = net.x0[net.links[l][0]];
        const auto& b = net.x0[net.links[l][1]];
        e[l] = {(b[0] - a[0]) / net.l0[l], (b[1] - a[1]) / net.l0[l]};
    }
    auto hess = [&](const std::vector<std::array<double, 2>>& v, std::vector<std::array<double, 2>>& out) {
        out.assign(n, {0.0, 0.0});
        for (std::size_t l = 0; l < net.links.size(); ++l) {
            const int i = net.links[l][0], j = net.links[l][1];
            const double s = kl[l] * (e[l][0] * (v[j][0] - v[i][0]) + e[l][1] * (v[j][1] - v[i][1]));
            out[i][0] -= s * e[l][0]; out[i][1] -= s * e[l][1];
            out[j][0] += s * e[l][0]; out[j][1] += s * e[l][1];
        }
        for (int i = 0; i < n; ++i)
            if (net.fixed[i]) out[i] = {0.0, 0.0};
    };
    auto dotv = [&](const std::vector<std::array<double, 2>>& a, const std::vector<std::array<double, 2>>& b) {
        double s = 0;
        for (int i = 0; i < n; ++i) s += a[i][0] * b[i][0] + a[i][1] * b[i][1];
        return s;
    };
    auto sheared = [&](double g, bool relax) {
        std::vector<std::array<double, 2>> x(n);
        for (int i = 0; i < n; ++i) {
            const double dn = nx * net.x0[i][0] + ny * net.x0[i][1];
            x[i] = {net.x0[i][0] + g * tx * dn, net.x0[i][1] + g * ty * dn};
        }
        for (int it = 0; relax && it < 4; ++it) {
            std::vector<std::array<double, 2>> r, p, Ap, u(n, {0.0, 0.0});
            gradient(x, r);
            for (int i = 0; i < n; ++i) r[i] = net.fixed[i] ? std::array<double, 2>{0, 0} : std::array<double, 2>{-r[i][0], -r[i][1]};
            p = r;
            double rr = dotv(r, r);
            const double r0 = rr;
            for (int k = 0; k < 4 * n && rr > 1e-30 * r0; ++k) { // CG on H u = -g
                hess(p, Ap);
                const double alpha = rr / dotv(p, Ap);
                for (int i = 0; i < n; ++i) {
                    u[i][0] += alpha * p[i][0]; u[i][1] += alpha * p[i][1];
                    r[i][0] -= alpha * Ap[i][0]; r[i][1] -= alpha * Ap[i][1];
                }
                const double rn = dotv(r, r);
                for (int i = 0; i < n; ++i) { p[i][0] = r[i][0] + rn / rr * p[i][0]; p[i][1] = r[i][1] + rn / rr * p[i][1]; }
                rr = rn;
            }
            for (int i = 0; i < n; ++i) { x[i][0] += u[i][0]; x[i][1] += u[i][1]; }
        }
        return energy(x);
    };
    const double E0 = energy(net.x0);
    Measured r;
    r.mu_relaxed = (sheared(gamma, true) + sheared(-gamma, true) - 2.0 * E0) / (gamma * gamma * net.area);
    r.mu_affine = (sheared(gamma, false) + sheared(-gamma, false) - 2.0 * E0) / (gamma * gamma * net.area);
    return r;
}

} // namespace

TEST(MembraneShearModulus, RegularNetworkEqualsMu0)
{
    const double a = 0.5e-6, gamma = 1e-3;
    for (double x0 : {1.0 / 2.2, 0.35})
        for (double m : {2.0, 3.0})
            for (double phi : {0.0, 0.3}) {
                const WlcPow w = wlc_pow_from_shear_modulus(mu0, x0, m, a, kT);
                const double Fp[2][2] = {{1, gamma}, {0, 1}}, Fm[2][2] = {{1, -gamma}, {0, 1}}, I[2][2] = {{1, 0}, {0, 1}};
                const double mu = (regular_density(Fp, a, phi, x0, m, w.ks) + regular_density(Fm, a, phi, x0, m, w.ks) -
                                   2.0 * regular_density(I, a, phi, x0, m, w.ks)) / (gamma * gamma);
                std::printf("[ measured ] regular network x0 = %.3f, m = %.0f, angle %.1f: mu = %.6e N/m (mu0 %.1e, "
                            "rel. error %.1e)\n", x0, m, phi, mu, mu0, mu / mu0 - 1);
                // 1e-3: the requirement; the measurement's own error is O(gamma^2) ~ 1e-6.
                EXPECT_NEAR(mu / mu0, 1.0, 1e-3);
            }
}

TEST(MembraneShearModulus, RelaxationOfARegularPatchIsAffine)
{
    // Self-check of the relaxed measurement: a Bravais lattice deforms affinely, so relaxing the
    // interior changes nothing and the finite patch gives mu0 up to its boundary-link weights.
    const Network net = regular_patch(0.5e-6, 8e-6);
    const WlcPow w = wlc_pow_from_shear_modulus(mu0, 1.0 / 2.2, 2.0, 0.5e-6, kT);
    const Measured mu = shear_modulus(net, w.ks, 1.0 / 2.2, 2.0, 1e-3);
    std::printf("[ measured ] regular patch (%zu vertices): affine mu/mu0 = %.6f, relaxed mu/mu0 = %.6f\n",
                net.x0.size(), mu.mu_affine / mu0, mu.mu_relaxed / mu0);
    EXPECT_NEAR(mu.mu_relaxed / mu.mu_affine, 1.0, 1e-6);
    EXPECT_NEAR(mu.mu_affine / mu0, 1.0, 1e-3);
}

namespace {
/// Relaxed and affine moduli averaged over 8 shear directions (0 .. 157.5 deg), with the spread.
struct Directional {
    double relaxed = 0, affine = 0, min = 1e300, max = 0;
};
Directional directional(const Network& net)
{
    double sum_wl = 0;
    for (std::size_t l = 0; l < net.l0.size(); ++l) sum_wl += net.w[l] * net.l0[l];
    const double l0_eff = 2.0 * std::sqrt(3.0) * net.area / sum_wl; // the module's rule (w = 1 on closed meshes)
    const WlcPow w = wlc_pow_from_shear_modulus(mu0, 1.0 / 2.2, 2.0, l0_eff, kT);
    Directional d;
    for (int k = 0; k < 8; ++k) {
        const Measured m = shear_modulus(net, w.ks, 1.0 / 2.2, 2.0, 1e-3, k * 3.14159265358979 / 8.0);
        d.relaxed += m.mu_relaxed / mu0 / 8.0;
        d.affine += m.mu_affine / mu0 / 8.0;
        d.min = std::min(d.min, m.mu_relaxed / mu0);
        d.max = std::max(d.max, m.mu_relaxed / mu0);
    }
    return d;
}
} // namespace

TEST(MembraneShearModulus, GeneratorNetworkAveragedOverDirections)
{
    // The generator's network (relaxed spiral + hull: the RBC's links come from it, mapped smoothly).
    for (int n : {2000, 5000}) {
        const Network net = sphere_cap(n, 40.0, 0.5e-6);
        const Directional d = directional(net);
        std::printf("[ measured ] generator network (cap of a %d-vertex sphere, %zu vertices, edge cv %.3f): "
                    "mu/mu0 relaxed %.4f (affine %.4f), over directions %.3f .. %.3f\n",
                    n, net.x0.size(), net.edge_cv, d.relaxed, d.affine, d.min, d.max);
        // Requirement: within 5 % of mu0 (for the direction average; the spread is reported).
        EXPECT_NEAR(d.relaxed, 1.0, 0.05);
        EXPECT_LE(d.relaxed, d.affine * (1 + 1e-9)); // relaxation only lowers the energy
    }
}

TEST(MembraneShearModulus, RandomDelaunayNetworkForComparison)
{
    // A jittered sunflower Delaunay network: more disordered than the generator's; reported, with
    // only the bound that relaxation softens it.
    for (double jitter : {0.0, 0.25}) {
        const Network net = sunflower(900, 0.5e-6, jitter, 17);
        const Directional d = directional(net);
        std::printf("[ measured ] sunflower Delaunay network (jitter %.2f, edge cv %.3f): mu/mu0 relaxed %.4f "
                    "(affine %.4f), over directions %.3f .. %.3f\n",
                    jitter, net.edge_cv, d.relaxed, d.affine, d.min, d.max);
        EXPECT_LE(d.relaxed, d.affine * (1 + 1e-9));
        EXPECT_NEAR(d.affine, 1.0, 0.01) << "the effective-l0 rule sets the affine modulus";
    }
}

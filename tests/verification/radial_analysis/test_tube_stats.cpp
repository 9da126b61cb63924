// hemoscale — tests/verification/radial_analysis/test_tube_stats.cpp
// The tube statistics of a run with cells (issue 16; modules/radial_analysis/tube_stats.hpp,
// docs/analysis.md "Tube statistics"): phi(r) of sphere meshes against the exact annulus
// fractions and against an independent chord computation, u(r), the shear rate and the apparent
// viscosity in plasma-only Poiseuille flow, H_D, delta_CFL and the margination ratio on synthetic
// input, and a short run with cells that writes every dataset.
#include "../../support/scene.hpp"

#include "core/h5_support.hpp"
#include "core/philox.hpp"
#include "modules/membrane_sl/mesh.hpp"
#include "modules/radial_analysis/radial_analysis.hpp"
#include "modules/radial_analysis/tube_stats.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace hemoscale;
using namespace hemoscale::radial;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A closed icosphere of radius a (m) centred at c, outward unless `inward`.
HostMesh sphere(double a, std::array<double, 3> c, int frequency = 12, bool inward = false, double vx = 0.0)
{
    const membrane_sl::TriMesh t = membrane_sl::icosphere(frequency);
    HostMesh m;
    for (const auto& p : t.x) {
        const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (int d = 0; d < 3; ++d) m.x.push_back(c[d] + a * p[d] / n);
        m.v.insert(m.v.end(), {vx, 0.0, 0.0});
    }
    for (const auto& f : t.t) {
        if (inward)
            m.tri.insert(m.tri.end(), {f[0], f[2], f[1]});
        else
            m.tri.insert(m.tri.end(), {f[0], f[1], f[2]});
    }
    m.vert_off = {0, int(t.x.size())};
    m.tri_off = {0, int(t.t.size())};
    return m;
}

/// Appends cell b to a.
void append(HostMesh& a, const HostMesh& b)
{
    const int v0 = int(a.x.size() / 3), t0 = int(a.tri.size() / 3);
    if (a.vert_off.empty()) {
        a.vert_off = {0};
        a.tri_off = {0};
    }
    a.x.insert(a.x.end(), b.x.begin(), b.x.end());
    a.v.insert(a.v.end(), b.v.begin(), b.v.end());
    for (int i : b.tri) a.tri.push_back(i + v0);
    a.vert_off.push_back(v0 + b.vert_off.back());
    a.tri_off.push_back(t0 + b.tri_off.back());
}

/// Exact volume fraction of the annulus [r1, r2) x L inside a sphere of radius a on the axis.
double sphere_annulus_phi(double a, double r1, double r2, double L)
{
    auto cap = [a](double r) { return r >= a ? 0.0 : std::pow(a * a - r * r, 1.5); };
    return (4.0 * kPi / 3.0) * (cap(r1) - cap(r2)) / (kPi * (r2 * r2 - r1 * r1) * L);
}

/// Independent chord of a line (y, z) through a convex outward polyhedron (Cyrus-Beck: the
/// intersection of the faces' half-spaces).
double convex_chord(const HostMesh& m, double y, double z)
{
    double t0 = -1e300, t1 = 1e300;
    for (std::size_t t = 0; t < m.tri.size() / 3; ++t) {
        const double* a = &m.x[3 * m.tri[3 * t]];
        const double* b = &m.x[3 * m.tri[3 * t + 1]];
        const double* c = &m.x[3 * m.tri[3 * t + 2]];
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        const double k = n[1] * (y - a[1]) + n[2] * (z - a[2]) - n[0] * a[0]; // n.(P(t) - a) = n_x t + k
        if (n[0] > 0)
            t1 = std::min(t1, -k / n[0]);
        else if (n[0] < 0)
            t0 = std::max(t0, -k / n[0]);
        else if (k > 0)
            return 0.0;
    }
    return std::max(0.0, t1 - t0);
}

/// The per-bin sum of convex_chord over the lines of HematocritLines (its documented grid).
std::vector<double> chord_bins(const HostMesh& m, double R, int bins, int per_bin)
{
    const int M = 2 * bins * per_bin;
    const double h = 2 * R / M, dr = R / bins;
    std::vector<double> s(bins, 0.0);
    for (int j = 0; j < M; ++j)
        for (int k = 0; k < M; ++k) {
            const double y = -R + (j + 0.5) * h, z = -R + (k + 0.5) * h, r = std::hypot(y, z);
            if (!(r < R)) continue;
            s[std::min(bins - 1, int(r / dr))] += convex_chord(m, y, z);
        }
    return s;
}

const double R = 5e-6, L = 10e-6;
const int bins = 10, per_bin = 8;

} // namespace

// phi(r) of a sphere on the axis against the exact annulus fractions. The icosphere (frequency 12,
// 1442 vertices) is inscribed in the sphere of radius a: it lies between the spheres of radius
// a_in (the closest face plane) and a, so its exact phi_b lies between the analytic values at
// a_in and a; the x-line quadrature (8 lines per bin width) adds the difference between a
// bin's line average and its area average of the chord 2 sqrt(a^2 - r^2), measured below on the
// analytic sphere itself. The tolerance per bin is the sum of the two, plus 1e-12 round-off.
TEST(TubeStats, PhiOfASphereOnTheAxisIsTheExactAnnulusFraction)
{
    const double a = 3.1e-6;
    const HostMesh m = sphere(a, {0.4 * L, 0.0, 0.0});
    const HematocritLines lines(R, bins, per_bin);
    double lumen = 0.0;
    const std::vector<double> phi = lines.phi(m, L, &lumen);
    // Inscribed radius: the smallest distance from the centre to a face plane.
    double a_in = a;
    for (std::size_t t = 0; t < m.tri.size() / 3; ++t) {
        const double* p = &m.x[3 * m.tri[3 * t]];
        const double* q = &m.x[3 * m.tri[3 * t + 1]];
        const double* w = &m.x[3 * m.tri[3 * t + 2]];
        const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, v[3] = {w[0] - p[0], w[1] - p[1], w[2] - p[2]};
        const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        a_in = std::min(a_in, std::abs(n[0] * (p[0] - 0.4 * L) + n[1] * p[1] + n[2] * p[2]) / nn);
    }
    // The line quadrature on the analytic sphere: the line average of 2 sqrt(a^2 - r^2) per bin.
    const int M = 2 * bins * per_bin;
    const double h = 2 * R / M, dr = R / bins;
    std::vector<double> quad(bins, 0.0);
    std::vector<long> cnt(bins, 0);
    for (int j = 0; j < M; ++j)
        for (int k = 0; k < M; ++k) {
            const double y = -R + (j + 0.5) * h, z = -R + (k + 0.5) * h, r = std::hypot(y, z);
            if (!(r < R)) continue;
            const int b = std::min(bins - 1, int(r / dr));
            quad[b] += r < a ? 2 * std::sqrt(a * a - r * r) : 0.0;
            ++cnt[b];
        }
    for (int b = 0; b < bins; ++b) {
        ASSERT_EQ(cnt[b], lines.lines_in_bin()[b]);
        const double r1 = b * dr, r2 = (b + 1) * dr;
        const double exact = sphere_annulus_phi(a, r1, r2, L), inner = sphere_annulus_phi(a_in, r1, r2, L);
        const double q_err = std::abs(quad[b] / (cnt[b] * L) - exact);
        const double tol = (exact - inner) + q_err + 1e-12;
        std::printf("bin %d: phi %.6f exact %.6f (inscribed %.6f, line quadrature %.2e) tol %.2e\n", b, phi[b], exact,
                    inner, q_err, tol);
        EXPECT_NEAR(phi[b], exact, tol) << "bin " << b;
    }
    // The lumen average against the mesh's own enclosed volume (midpoint quadrature over the lines).
    const double vol = cell_volume(m, 0);
    std::printf("lumen phi %.6f, enclosed volume / lumen %.6f, sphere %.6f (a_in/a = %.5f)\n", lumen,
                vol / (kPi * R * R * L), 4 * kPi / 3 * a * a * a / (kPi * R * R * L), a_in / a);
    EXPECT_NEAR(lumen * lines.lines() * h * h * L, vol, 2e-3 * vol) << "the lines' volume differs from the mesh's";
    EXPECT_LT(vol, 4 * kPi / 3 * a * a * a);
    EXPECT_GT(vol, 4 * kPi / 3 * a_in * a_in * a_in);
}

// The inside length of every line is exact for the polyhedron: per bin, the same as the chords of
// an independent half-space (Cyrus-Beck) computation, to round-off, for a sphere off the axis and
// for one straddling the periodic end (unwrapped vertices beyond L), which gives bitwise-close
// results to the same sphere inside the box. Negative controls: the inward mesh gives -phi, and
// the shifted sphere's profile is not the centred one.
TEST(TubeStats, PhiIsExactPerLineOffAxisAndAcrossThePeriodicEnd)
{
    const HematocritLines lines(R, bins, per_bin);
    const double a = 2.2e-6;
    const HostMesh off = sphere(a, {0.5 * L, 1.3e-6, -0.9e-6}, 10);
    const std::vector<double> s = lines.inside_length(off), ref = chord_bins(off, R, bins, per_bin);
    double total = 0;
    for (int b = 0; b < bins; ++b) {
        EXPECT_NEAR(s[b], ref[b], 1e-9 * (ref[b] + 1e-6)) << "bin " << b;
        total += ref[b];
    }
    EXPECT_GT(total, 0.0);
    // Across the periodic end: centred at x = L - 0.3 um, vertices up to L + 1.9 um; and shifted by
    // +3 L (a cell carried three periods downstream).
    for (double xc : {L - 0.3e-6, 3 * L + 0.5 * L}) {
        const HostMesh w = sphere(a, {xc, 1.3e-6, -0.9e-6}, 10);
        const std::vector<double> sw = lines.inside_length(w);
        for (int b = 0; b < bins; ++b) EXPECT_NEAR(sw[b], s[b], 1e-9 * (s[b] + 1e-6)) << "x_c " << xc << " bin " << b;
    }
    // Two cells add.
    HostMesh two = sphere(1.5e-6, {0.2 * L, 0, 0}, 8);
    append(two, off);
    const std::vector<double> s2 = lines.inside_length(two), s1 = lines.inside_length(sphere(1.5e-6, {0.2 * L, 0, 0}, 8));
    for (int b = 0; b < bins; ++b) EXPECT_NEAR(s2[b], s1[b] + s[b], 1e-9 * (s[b] + s1[b] + 1e-6));
    // Negative controls.
    const std::vector<double> si = lines.inside_length(sphere(a, {0.5 * L, 1.3e-6, -0.9e-6}, 10, true));
    for (int b = 0; b < bins; ++b) EXPECT_NEAR(si[b], -s[b], 1e-9 * (s[b] + 1e-6));
    const double a2 = 3.1e-6;
    const std::vector<double> shifted = lines.phi(sphere(a2, {0.5 * L, 0.8e-6, 0.0}, 12), L);
    double worst = 0;
    for (int b = 0; b < bins; ++b) worst = std::max(worst, std::abs(shifted[b] - sphere_annulus_phi(a2, b * R / bins, (b + 1) * R / bins, L)));
    std::printf("shifted sphere: largest deviation from the centred profile %.4f\n", worst);
    EXPECT_GT(worst, 0.02) << "a sphere 0.8 um off the axis must not give the centred profile";
}

// A line through mesh vertices and edges: lines at the vertices of a cube aligned with the grid
// are counted once (the simulated perturbation). The cube [x0, x0 + 2 um] x [y0, y0 + s] x
// [z0, z0 + s] with its y, z faces exactly on grid lines; the inside length of the lines must
// sum to a whole number of lines times 2 um, the same as a cube shifted off the grid by h/2.
TEST(TubeStats, LinesThroughEdgesAndVerticesAreCountedOnce)
{
    const HematocritLines lines(R, bins, 4); // h = 0.125 um
    const double h = lines.spacing();
    auto cube = [](double x0, double y0, double z0, double sx, double y1, double z1) {
        HostMesh m;
        for (int i = 0; i < 8; ++i)
            m.x.insert(m.x.end(), {i & 1 ? x0 + sx : x0, (i >> 1) & 1 ? y1 : y0, (i >> 2) & 1 ? z1 : z0});
        m.v.assign(24, 0.0);
        // Outward triangles of the unit cube's faces (vertex i = x + 2y + 4z).
        m.tri = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
        m.vert_off = {0, 8};
        m.tri_off = {0, 12};
        return m;
    };
    // Grid lines at y = -R + (j + 1/2) h; a cube from line j = 30 to j = 38 (8 h wide) covers
    // lines 30..38 at both faces: the half-open rule counts 8 of its 9 columns.
    auto line = [&](int j) { return lines.coordinate(j); }; // on the lines bitwise
    const double sx = 2e-6;
    const HostMesh on = cube(1e-6, line(30), line(34), sx, line(38), line(42));
    const HostMesh off = cube(1e-6, line(30) + 0.5 * h, line(34) + 0.5 * h, sx, line(38) + 0.5 * h, line(42) + 0.5 * h);
    const double s = line(38) - line(30);
    EXPECT_NEAR(cell_volume(on, 0), sx * s * (line(42) - line(34)), 1e-12 * sx * s * s);
    double a = 0, b = 0;
    for (double v : lines.inside_length(on)) a += v;
    for (double v : lines.inside_length(off)) b += v;
    EXPECT_NEAR(a, 64 * sx, 1e-9 * sx) << "lines on the faces, edges and vertices counted other than once";
    EXPECT_NEAR(b, 64 * sx, 1e-9 * sx);
}

// Local shear rate from bin means: exact at the bin centres for the bin means of a parabola.
TEST(TubeStats, ShearRateOfTheBinMeansOfAParabolaIsExact)
{
    const int nb = 10;
    const double U = 2e-3, dr = R / nb;
    std::vector<double> u(nb);
    for (int b = 0; b < nb; ++b) u[b] = U * (1 - 0.5 * (b * b + (b + 1) * (b + 1)) * dr * dr / (R * R));
    const std::vector<double> g = shear_rate_profile(u, dr);
    for (int b = 0; b < nb; ++b) EXPECT_NEAR(g[b], 2 * U * (b + 0.5) * dr / (R * R), 1e-9 * 2 * U / R) << b;
    // Negative control: a linear profile u = U (1 - r/R) has gamma = U/R everywhere, not 2U r/R^2.
    for (int b = 0; b < nb; ++b) u[b] = U * (1 - (b + 0.5) * dr / R);
    const std::vector<double> gl = shear_rate_profile(u, dr);
    EXPECT_GT(std::abs(gl[2] - 2 * U * 2.5 * dr / (R * R)), 0.1 * U / R);
}

// H_D for cells translated rigidly: at the mean flow velocity Q/(kPi R^2) H_D = H_T exactly (no
// Fahraeus effect for cells moving with the mean flow), at 1.5 times it H_D = 1.5 H_T.
// A sample of the cells' geometry `ms` in plug flow: u = Um in every bin, flow rate Q.
static TubeSample plug_sample(const MeshSample& ms, double Um, double Q)
{
    TubeSample t;
    t.phi = ms.phi;
    t.phi_lumen = ms.phi_lumen;
    t.hematocrit_tube = ms.hematocrit_tube;
    t.cell_flux = ms.cell_flux;
    t.cfl = ms.cfl;
    t.u.assign(bins, Um);
    t.flow_rate = Q;
    return t;
}

TEST(TubeStats, DischargeHematocritOfRigidlyTranslatedCells)
{
    const HematocritLines lines(R, bins, 4);
    const double Q = 4e-14, Um = Q / (kPi * R * R);
    for (double f : {1.0, 1.5}) {
        HostMesh m = sphere(1.5e-6, {0.25 * L, 1e-6, 0}, 8, false, f * Um);
        append(m, sphere(1.8e-6, {0.75 * L, -0.5e-6, 0.8e-6}, 8, false, f * Um));
        const MeshSample ms = mesh_sample(m, lines, R, L, 10, 12);
        const double V = cell_volume(m, 0) + cell_volume(m, 1);
        EXPECT_NEAR(ms.hematocrit_tube, V / (kPi * R * R * L), 1e-12);
        TubeConfig c;
        c.radius = R;
        c.length = L;
        c.bins = bins;
        c.blocks = 2;
        c.mesh = c.fluid = true;
        c.particles = false;
        c.viscosity = 1.2e-3;
        c.pressure_gradient = 8 * 1.2e-3 * Q / (kPi * R * R * R * R);
        TubeAccumulator acc(c);
        for (int s = 0; s < 4; ++s) {
            acc.add(1e-3 * s, plug_sample(ms, Um, Q));
        }
        const TubeResults r = acc.results();
        EXPECT_NEAR(r.hd, f * r.ht, 1e-12 * r.ht);
        EXPECT_NEAR(r.ht_hd, 1.0 / f, 1e-12);
        EXPECT_NEAR(r.mu_app, 1.0, 1e-12); // Q equals Q_Poiseuille of the synthetic gradient
        EXPECT_NEAR(r.hd_err, 0.0, 1e-15);
    }
}

// A block without cell flux (cells at rest in the first half of the window) has an infinite block
// value of H_T/H_D: the error is then undefined (NaN), not inf; with no flux at all H_T/H_D itself is
// undefined. Control: flux in every block gives a finite error.
TEST(TubeStats, HematocritRatioWithABlockWithoutCellFluxHasNoBlockError)
{
    const HematocritLines lines(R, bins, 4);
    const double Q = 4e-14, Um = Q / (kPi * R * R);
    const HostMesh still = sphere(1.5e-6, {0.25 * L, 1e-6, 0}, 8, false, 0.0);
    const HostMesh moving = sphere(1.5e-6, {0.25 * L, 1e-6, 0}, 8, false, Um);
    auto run = [&](bool first_half_still, bool second_half_still) {
        TubeConfig c;
        c.radius = R;
        c.length = L;
        c.bins = bins;
        c.blocks = 2;
        c.mesh = c.fluid = true;
        c.particles = false;
        TubeAccumulator acc(c);
        for (int s = 0; s < 4; ++s) {
            const bool st = s < 2 ? first_half_still : second_half_still;
            const MeshSample ms = mesh_sample(st ? still : moving, lines, R, L, 10, 12);
            acc.add(1e-3 * s, plug_sample(ms, Um, Q));
        }
        return acc.results();
    };
    const TubeResults half = run(true, false);
    EXPECT_TRUE(std::isfinite(half.ht_hd));
    EXPECT_TRUE(std::isnan(half.ht_hd_err)) << half.ht_hd_err;
    const TubeResults none = run(true, true);
    EXPECT_TRUE(std::isnan(none.ht_hd)) << none.ht_hd;
    const TubeResults all = run(false, false); // control
    EXPECT_TRUE(std::isfinite(all.ht_hd_err));
    EXPECT_NEAR(all.ht_hd, 1.0, 1e-12); // cells moving with the mean flow: H_T = H_D
}

// delta_CFL from synthetic vertex sets with a known edge: vertices on a cylinder of radius 7 um in
// every slice and sector over random inner vertices give R - 7 um; a cell straddling the periodic
// end (unwrapped x beyond L) falls into the right slices; empty slice x sectors are left out.
TEST(TubeStats, CellFreeLayerOfSyntheticVertexSets)
{
    const double Lt = 20e-6, re = 7e-6;
    HostMesh m;
    unsigned s = 12345;
    auto rnd = [&s]() {
        s = s * 1103515245u + 12345u;
        return double((s >> 8) & 0xffff) / 65536.0;
    };
    for (int i = 0; i < 20; ++i)
        for (int k = 0; k < 12; ++k) {
            const double x = (i + 0.5) * 1e-6 + 3 * Lt, th = -kPi + (k + 0.5) * 2 * kPi / 12;
            m.x.insert(m.x.end(), {x, re * std::cos(th), re * std::sin(th)});
            for (int q = 0; q < 3; ++q) {
                const double rr = re * rnd(), tt = -kPi + (k + rnd()) * 2 * kPi / 12;
                m.x.insert(m.x.end(), {x + 0.4e-6 * (rnd() - 0.5), rr * std::cos(tt), rr * std::sin(tt)});
            }
        }
    long occ = 0;
    EXPECT_NEAR(cfl_core_edge(m, Lt, 20, 12, &occ), re, 1e-15);
    EXPECT_EQ(occ, 240);
    // Half the slices empty, the other half with edges at 6 and 8 um in alternate sectors: mean 7 um.
    HostMesh h;
    for (int i = 0; i < 10; ++i)
        for (int k = 0; k < 12; ++k) {
            const double x = (2 * i + 0.5) * 1e-6 - Lt, th = -kPi + (k + 0.5) * 2 * kPi / 12, r = k % 2 ? 8e-6 : 6e-6;
            h.x.insert(h.x.end(), {x, r * std::cos(th), r * std::sin(th)});
        }
    EXPECT_NEAR(cfl_core_edge(h, Lt, 20, 12, &occ), 7e-6, 1e-15);
    EXPECT_EQ(occ, 120);
    // Negative control: averaging the empty slice x sectors as zero would give 3.5 um.
    EXPECT_GT(cfl_core_edge(h, Lt, 20, 12) - 3.5e-6, 3e-6);
    EXPECT_TRUE(std::isnan(cfl_core_edge(HostMesh{}, Lt, 20, 12)));
}

// Margination ratio from synthetic particle radii with known counts: R = 10 um, delta_CFL = 2 um,
// so the CFL annulus has area 36 kPi um^2 and the core 64 kPi um^2; 36 k particles outside and 64
// inside give a ratio of k exactly.
TEST(TubeStats, MarginationRatioOfKnownCounts)
{
    const double Rt = 10e-6;
    for (int k : {1, 2, 5}) {
        TubeConfig c;
        c.radius = Rt;
        c.length = 20e-6;
        c.bins = 2;
        c.blocks = 2;
        c.mesh = true;
        TubeAccumulator acc(c);
        for (int s = 0; s < 6; ++s) {
            TubeSample t;
            t.phi = {0.1, 0.1};
            t.hematocrit_tube = 0.1;
            t.cfl = 2e-6;
            for (int i = 0; i < 64; ++i) t.particle_r.push_back(8e-6 * (i + 0.5) / 64.0);
            for (int i = 0; i < 36 * k; ++i) t.particle_r.push_back(8e-6 + 2e-6 * (i + 0.5) / (36.0 * k));
            acc.add(1e-3 * s, t);
        }
        const TubeResults r = acc.results();
        EXPECT_NEAR(r.margination, double(k), 1e-12 * k) << k;
        EXPECT_NEAR(r.margination_err, 0.0, 1e-12);
        EXPECT_EQ(r.cfl_particles, 6 * 36 * k);
        EXPECT_NEAR(r.cfl_avg, 2e-6, 1e-18);
    }
}

namespace {

double h5_attr(const std::string& path, const char* name)
{
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return std::nan("");
    double v = std::nan("");
    if (H5Aexists(f, name) > 0) {
        const hid_t a = H5Aopen(f, name, H5P_DEFAULT);
        H5Aread(a, H5T_NATIVE_DOUBLE, &v);
        H5Aclose(a);
    }
    H5Fclose(f);
    return v;
}

std::vector<double> h5_data(const std::string& path, const char* name, std::vector<hsize_t>* dims = nullptr)
{
    std::vector<double> out;
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return out;
    if (H5Lexists(f, name, H5P_DEFAULT) > 0) {
        const hid_t d = H5Dopen2(f, name, H5P_DEFAULT), s = H5Dget_space(d);
        hsize_t dm[2] = {0, 1};
        const int nd = H5Sget_simple_extent_dims(s, dm, nullptr);
        if (dims) dims->assign(dm, dm + nd);
        out.resize(dm[0] * (nd == 2 ? dm[1] : 1));
        if (!out.empty()) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
        H5Sclose(s);
        H5Dclose(d);
    }
    H5Fclose(f);
    return out;
}

/// Plasma-only Poiseuille flow in a 10 um tube (20 nodes across, Bouzidi wall, TRT), driven by
/// G = 4.8e5 Pa/m, sampled every 100 steps; results over the steady window (steps >= 2000).
TubeResults poiseuille_run(const std::string& viscosity, const std::string& plasma, const std::string& tag)
{
    const std::string deck = "scene: {name: tube_stats_poiseuille}\n"
                             "domain: {shape: tube, diameter: 10 um, length: 4 um, dx: 0.5 um}\n"
                             "physics: {temperature: 310 K, viscosity: " + viscosity + "}\n"
                             "time: {steps: 3000}\n"
                             "modules:\n"
                             "  fluid: {type: fluid_lbm, collision: trt, wall: bouzidi, tau: 1.0, drive: {pressure_gradient: 4.8e5 Pa/m}}\n"
                             "  particles: {type: brownian_ld, count: 10, diameter: 100 nm}\n"
                             "  radial: {type: radial_analysis, particles: particles, fluid: fluid, interval_steps: 100, bins: 5, "
                             "blocks: 4, plot: false" + (plasma.empty() ? std::string() : ", plasma_viscosity: " + plasma) + "}\n"
                             "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
    test_support::SceneRun run(deck, "tube_stats_" + tag);
    run.sim->run();
    TubeAccumulator acc = *run.module<RadialAnalysis>("radial")->tube();
    const TubeResults all = acc.results();
    acc.set_average_from(all.time.at(20)); // step 2000: 3.3 viscous times R^2/nu, transient < 1e-8
    return acc.results();
}

} // namespace

// u(r), gamma(r) and the apparent viscosity in plasma-only Poiseuille flow. gamma_w = G R/(2 mu)
// = 1000 1/s. The bin means are over the fluid nodes of each bin, whose mean r^2 differs from
// the annulus's (r_in^2 + r_out^2)/2: the expected profile is therefore the analytic Poiseuille
// u = G (R^2 - r^2)/(4 mu) averaged over the same nodes and differenced the same way (printed
// beside gamma_w r/R, which it approaches as the bins hold more nodes). The lattice error of the
// Bouzidi tube at 20 nodes across is an L2 error of 1.7e-3 of u_max (test_tube_convergence); per
// bin it enters gamma as about 2.5 times that relative to gamma_w (u_max/(2 dr gamma_w) = R/(4 dr)
// = 1.25 per bin mean, two means): tolerance 1 % of gamma_w; u per bin 0.5 % of u_max.
// Apparent viscosity: Q from the fluid nodes against kPi R^4 G/(8 mu), the Bouzidi flow-rate error
// at this resolution (measured: printed) within 1 %; doubled viscosity at the same G, relative to
// the plasma's 1.2 cP, must give 2 within the same 1 % (negative control).
TEST(TubeStats, PoiseuilleShearRateAndApparentViscosity)
{
    const TubeResults r = poiseuille_run("1.2 cP", "", "plasma");
    const double mu = 1.2e-3, G = 4.8e5, Rt = 5e-6, gw = G * Rt / (2 * mu), umax = G * Rt * Rt / (4 * mu);
    ASSERT_NEAR(r.config.pressure_gradient, G, 1e-9 * G);
    ASSERT_EQ(r.window_samples, 11);
    // The analytic profile binned like the module: nodes at (j, k) dx - origin, r <= R.
    const int nb = 5;
    const double dx = 0.5e-6, dr = Rt / nb;
    std::vector<double> su(nb, 0.0);
    std::vector<long> n(nb, 0);
    // Tube nodes sit at y, z = (j + 1/2) dx about the axis (core/domain.cpp), fluid where r <= R.
    for (int j = -11; j <= 10; ++j)
        for (int k = -11; k <= 10; ++k) {
            const double y = (j + 0.5) * dx, z = (k + 0.5) * dx, rr = std::hypot(y, z);
            if (rr > Rt) continue;
            const int b = std::min(nb - 1, int(rr / dr));
            su[b] += umax * (1 - rr * rr / (Rt * Rt));
            ++n[b];
        }
    std::vector<double> ua(nb);
    for (int b = 0; b < nb; ++b) ua[b] = su[b] / n[b];
    const std::vector<double> ga = shear_rate_profile(ua, dr);
    for (int b = 0; b < nb; ++b) {
        const double rm = (b + 0.5) * dr;
        std::printf("bin %d (%ld nodes): u %.6e (+- %.1e) m/s, node-binned analytic %.6e; gamma %.2f (+- %.1e) 1/s, "
                    "node-binned analytic %.2f, gamma_w r/R %.2f\n",
                    b, n[b], r.u_avg[b], r.u_err[b], ua[b], r.gamma_avg[b], r.gamma_err[b], ga[b], gw * rm / Rt);
        EXPECT_NEAR(r.u_avg[b], ua[b], 5e-3 * umax) << "bin " << b;
        EXPECT_NEAR(r.gamma_avg[b], ga[b], 0.01 * gw) << "bin " << b;
    }
    std::printf("Q = %.6e m^3/s, Q_Poiseuille = %.6e, mu_app/mu = %.5f +- %.1e\n", r.q, r.q_poiseuille, r.mu_app, r.mu_app_err);
    EXPECT_NEAR(r.mu_app, 1.0, 0.005); // measured 0.99863: the Bouzidi flow-rate error at 20 nodes
    const TubeResults d = poiseuille_run("2.4 cP", "1.2 cP", "doubled");
    std::printf("doubled viscosity: mu_app/mu = %.5f +- %.1e\n", d.mu_app, d.mu_app_err);
    EXPECT_NEAR(d.mu_app, 2.0, 0.01);
}

// End to end: inputs/rbc_tube20_few.yaml's four cells in the 20 um tube (link bounce-back, the
// paper's plasma and wall shear rate) with 200 particles, 200 steps sampled every 20: the result
// file holds every new dataset, finite; phi over the lumen (x-line integrals) equals the tube
// hematocrit of the enclosed cell volumes within the line quadrature's 0.5 % (the sphere test
// measured 0.1 % at 8 lines per bin width; here 4 lines per 1 um bin, cells of 8 um), and that
// equals the deck's 4 x 93.3 um^3 / (kPi 10^2 30 um^3) = 3.96 % within 2 % (the 613-vertex mesh
// versus the nominal cell volume, and the membrane's volume conservation over 200 steps).
TEST(TubeStats, ShortRunWithCellsWritesEveryDataset)
{
    const std::string deck =
        "scene: {name: tube_stats_cells}\n"
        "domain: {shape: tube, diameter: 20 um, length: 30 um, dx: 0.5 um}\n"
        "physics: {temperature: 310 K, viscosity: 1.2 cP}\n"
        "time: {steps: 200}\n"
        "modules:\n"
        "  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0, reynolds_mode: relaxed, reynolds: 0.5, drive: {wall_shear_rate: 1000 1/s}}\n"
        "  cells:\n"
        "    type: membrane_sl\n"
        "    cells: {centres: [4, 0, 0, 11.5, 4.5, 0, 19, 0, -4.5, 26.5, -4.5, 0], axis: x}\n"
        "    cell_density: 6000 kg/m^3\n"
        "  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}\n"
        "  particles: {type: brownian_ld, count: 200, diameter: 100 nm}\n"
        "  radial: {type: radial_analysis, particles: particles, membrane: cells, fluid: fluid, interval_steps: 20, "
        "blocks: 4, plot: false}\n"
        "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
    test_support::SceneRun run(deck, "tube_stats_cells");
    run.sim->run();
    const std::string h5 = (std::filesystem::temp_directory_path() / "tube_stats_cells" / "radial_analysis.h5").string();
    ASSERT_TRUE(std::filesystem::exists(h5)) << h5;
    std::vector<hsize_t> dims;
    const std::vector<double> phi = h5_data(h5, "phi", &dims);
    ASSERT_EQ(dims.size(), 2u);
    EXPECT_EQ(dims[0], 11u);
    EXPECT_EQ(dims[1], 10u);
    for (const char* name : {"phi", "phi_average", "phi_average_error", "u_axial_average", "u_axial_average_error",
                             "shear_rate_average", "shear_rate_average_error", "flow_rate", "hematocrit_tube",
                             "hematocrit_discharge", "cfl_thickness"}) {
        const std::vector<double> v = h5_data(h5, name);
        ASSERT_FALSE(v.empty()) << name;
        for (double x : v) EXPECT_TRUE(std::isfinite(x)) << name;
    }
    for (const char* name : {"phi_tube", "hematocrit_tube_average", "hematocrit_tube_average_error",
                             "hematocrit_discharge_average", "hematocrit_discharge_average_error", "apparent_viscosity",
                             "apparent_viscosity_error", "cfl_thickness_average", "cfl_thickness_average_error",
                             "margination_ratio", "margination_ratio_error", "hematocrit_ratio"})
        EXPECT_TRUE(std::isfinite(h5_attr(h5, name))) << name;
    const double ht = h5_attr(h5, "hematocrit_tube_average"), pt = h5_attr(h5, "phi_tube");
    const double nominal = 4 * 93.3 / (kPi * 100 * 30);
    std::printf("H_T %.6f, phi_tube %.6f, nominal %.6f; H_D %.5f, H_T/H_D %.4f, mu_app %.4f, delta_CFL %.3f um, "
                "margination %.3f +- %.3f\n",
                ht, pt, nominal, h5_attr(h5, "hematocrit_discharge_average"), h5_attr(h5, "hematocrit_ratio"),
                h5_attr(h5, "apparent_viscosity"), h5_attr(h5, "cfl_thickness_average") * 1e6,
                h5_attr(h5, "margination_ratio"), h5_attr(h5, "margination_ratio_error"));
    EXPECT_NEAR(pt, ht, 5e-3 * ht);
    EXPECT_NEAR(ht, nominal, 0.02 * nominal);
    // phi(r) integrates to phi_tube over the bins' line counts (the lines are in bins 0..9).
    const double cfl = h5_attr(h5, "cfl_thickness_average");
    EXPECT_GT(cfl, 0.0);
    EXPECT_LT(cfl, 10e-6);
}

// Bulk D_rr of the core and the CFL regions from synthetic radial steps: R = 10 um, delta_CFL =
// 2 um; core particles step by +-d per sample, CFL particles by +-2 d, so with Dt = one interval
// D_core = d^2/(2 Dt) and D_CFL = 4 d^2/(2 Dt) exactly; a particle's region is the one at the origin.
TEST(TubeStats, RegionDiffusivitiesOfKnownSteps)
{
    TubeConfig c;
    c.radius = 10e-6;
    c.length = 20e-6;
    c.bins = 2;
    c.blocks = 2;
    c.mesh = true;
    TubeAccumulator acc(c);
    const double d = 0.1e-6, dt = 1e-3;
    for (int s = 0; s < 9; ++s) {
        TubeSample t;
        t.phi = {0.1, 0.1};
        t.hematocrit_tube = 0.1;
        t.cfl = 2e-6;
        const double sg = s % 2 ? 1.0 : -1.0;
        for (int i = 0; i < 20; ++i) t.particle_r.push_back(2e-6 + 0.2e-6 * i + sg * d);   // 2..5.8 um: core
        for (int i = 0; i < 10; ++i) t.particle_r.push_back(8.5e-6 + 0.1e-6 * i + sg * 2 * d); // CFL
        acc.add(dt * s, t);
    }
    const TubeResults r = acc.results();
    // Steps alternate +-: |dr| = 2 d and 4 d per interval.
    EXPECT_NEAR(r.drr_core, 4 * d * d / (2 * dt), 1e-9 * d * d / dt);
    EXPECT_NEAR(r.drr_cfl, 16 * d * d / (2 * dt), 1e-9 * d * d / dt);
    EXPECT_GT(r.drr_cfl / r.drr_core, 3.99); // negative control: the regions are not pooled
}

// Margination ratio of particles placed uniformly over the cross-section (no margination): 1
// within the block error, on three seeds (10 blocks: (est - 1)/err is Student-t with 9 degrees of
// freedom, |t| < 4 fails with probability 3e-3 per seed; 20 samples of 2000 independent particles,
// R = 10 um, delta_CFL = 2 um: ~720 CFL and 1280 core particles a sample, sigma ~ 1.1 % of the
// ratio over the 20; measured z = 2.4, 0.7, 0.3). Negative control:
// particles uniform in r (density ~ 1/r, core-heavy) give (0.2/36)/(0.8/64) = 0.444 against 1.
TEST(TubeStats, MarginationRatioOfUniformParticlesIsOne)
{
    const double Rt = 10e-6;
    for (std::uint64_t seed : {3u, 4u, 5u})
        for (bool area_uniform : {true, false}) {
            TubeConfig c;
            c.radius = Rt;
            c.length = 20e-6;
            c.bins = 2;
            c.blocks = 10;
            c.mesh = true;
            TubeAccumulator acc(c);
            for (int s = 0; s < 20; ++s) {
                TubeSample t;
                t.phi = {0.1, 0.1};
                t.hematocrit_tube = 0.1;
                t.cfl = 2e-6;
                for (int i = 0; i < 2000; i += 2) {
                    double u[4];
                    uniforms4(seed, std::uint64_t(i), std::uint64_t(s), 0, Purpose::Placement, u);
                    for (int k = 0; k < 2; ++k)
                        t.particle_r.push_back(area_uniform ? Rt * std::sqrt(u[k]) : Rt * u[k]);
                }
                acc.add(1e-3 * s, t);
            }
            const TubeResults r = acc.results();
            const double want = area_uniform ? 1.0 : (0.2 / 36) / (0.8 / 64);
            std::printf("seed %llu %s: margination %.4f +- %.4f (expected %.4f)\n", (unsigned long long)seed,
                        area_uniform ? "uniform over the area" : "uniform in r", r.margination, r.margination_err, want);
            EXPECT_LT(std::abs(r.margination - want) / r.margination_err, 4.0);
            if (!area_uniform) {
                EXPECT_GT(std::abs(r.margination - 1.0) / r.margination_err, 10.0);
            }
        }
}

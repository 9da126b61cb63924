// hemoscale — tests/verification/brownian_ld/test_seed_among_cells.cpp
// Particles seeded among red blood cells (issue 16; the paper's Setup: "particles and RBCs
// uniformly and randomly mixed", particles at 2r/d_v <= 0.6): brownian_ld's placement.avoid keeps
// every particle out of the cells of a membrane by d_p/2 + placement.cell_gap. The checks are
// independent of the seeding's own test (winding number, nearest triangle): inside-ness by the
// parity of an x-ray's crossings of the cell (Moller-Trumbore), the clearance by the distance to a
// dense set of points on every triangle.
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include "core/error.hpp"
#include "core/registry.hpp"
#include "coupling/run/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

using namespace hemoscale;

namespace {

// Two discs across a 12 um tube, 12 um long (162-vertex mesh, axis x: the disc spans y, z up to
// 3.9 um and x over 2.6 um), the second straddling the periodic end (x 9.7..12.3 um). Particles of
// 500 nm out to 2r/d_v = 0.9; the cells take ~11 % of that region.
std::string deck(bool avoid, int seed, double gap_um = 0.25)
{
    std::ostringstream o;
    o << "scene: {name: seed_cells}\n"
      << "domain: {shape: tube, diameter: 12 um, length: 12 um, dx: 0.5 um}\n"
      << "time: {steps: 1, dt: 1e-7 s}\n"
      << "modules:\n"
      << "  cells:\n"
      << "    type: membrane_sl\n"
      << "    mesh: {vertices: 162}\n"
      << "    cells: {placement: given, centres: [3, 0, 0, 11, 0, 0], axis: x}\n"
      << "  particles:\n"
      << "    type: brownian_ld\n"
      << "    count: 3000\n"
      << "    diameter: 500 nm\n"
      << "    seed: " << seed << "\n"
      << "    placement: {region: uniform, radius_fraction: 0.9"
      << (avoid ? ", avoid: cells, cell_gap: " + std::to_string(gap_um) + " um" : std::string()) << "}\n";
    return o.str();
}

struct Seeded {
    std::vector<std::array<double, 3>> x; // by particle id, node coordinates
    std::vector<std::array<double, 3>> v; // cell vertices, node coordinates
    std::vector<std::array<int, 3>> t;
    std::vector<int> tri_off;
    double lx = 0.0, yc = 0.0, zc = 0.0, R = 0.0; // periodic length, axis, radius (nodes)
    std::string seeding;
};

Seeded seed_scene(const std::string& text)
{
    Registry reg;
    register_all(reg);
    Deck d = Deck::from_string(text, "seed_cells.yaml");
    Simulation sim(d, reg, MPI_COMM_WORLD);
    sim.setup_modules();
    auto* p = dynamic_cast<brownian_ld::BrownianLD*>(sim.scheduler().find("particles"));
    auto* m = dynamic_cast<membrane_sl::MembraneSL*>(sim.scheduler().find("cells"));
    Seeded s;
    const PointSet& ps = p->fields();
    s.x.resize(ps.n_global);
    for (long i = 0; i < ps.n; ++i) s.x[ps.id(i)] = {ps.x(i, 0), ps.x(i, 1), ps.x(i, 2)};
    const SurfaceMesh& me = m->mesh();
    for (long i = 0; i < me.nv; ++i) s.v.push_back({me.x(i, 0), me.x(i, 1), me.x(i, 2)});
    for (long i = 0; i < me.nt; ++i) s.t.push_back({me.tri(i, 0), me.tri(i, 1), me.tri(i, 2)});
    s.tri_off = me.tri_off;
    s.lx = double(sim.domain().nodes()[0]);
    Report r;
    p->report(r);
    for (const auto& e : r.texts())
        if (e.name == "seeding") s.seeding = e.value;
    const double dx = sim.units().dx();
    s.yc = -sim.domain().origin()[1] / dx;
    s.zc = -sim.domain().origin()[2] / dx;
    s.R = sim.domain().tube_radius() / dx;
    return s;
}

/// Crossings of the ray from p along +x with triangle (a, b, c) (Moller-Trumbore).
bool ray_x_hits(const std::array<double, 3>& p, const std::array<double, 3>& a, const std::array<double, 3>& b,
                const std::array<double, 3>& c)
{
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double d[3] = {1, 0, 0};
    const double h[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
    const double det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
    if (std::abs(det) < 1e-14) return false;
    const double s[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    const double u = (s[0] * h[0] + s[1] * h[1] + s[2] * h[2]) / det;
    if (u < 0 || u > 1) return false;
    const double q[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
    const double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    if (v < 0 || u + v > 1) return false;
    return (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det > 0;
}

/// Inside any cell (x-ray parity over the cell and its periodic images), and the smallest distance
/// to a cell's surface from 66 points per triangle (barycentric grid of 1/10: the triangles of the
/// 162-vertex mesh are ~0.9 um across, so the points lie within ~0.05 um of every surface point).
std::pair<bool, double> probe(const Seeded& s, const std::array<double, 3>& p)
{
    bool inside = false;
    double dmin = 1e300;
    for (std::size_t c = 0; c + 1 < s.tri_off.size(); ++c)
        for (int img = -1; img <= 1; ++img) {
            const std::array<double, 3> q{p[0] + img * s.lx, p[1], p[2]};
            // Far from this image's bounding box (by more than 2 nodes): outside and far.
            double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
            for (int t = s.tri_off[c]; t < s.tri_off[c + 1]; ++t)
                for (int k = 0; k < 3; ++k)
                    for (int d = 0; d < 3; ++d) {
                        lo[d] = std::min(lo[d], s.v[s.t[t][k]][d]);
                        hi[d] = std::max(hi[d], s.v[s.t[t][k]][d]);
                    }
            bool far = false;
            for (int d = 0; d < 3; ++d) far = far || q[d] < lo[d] - 2.0 || q[d] > hi[d] + 2.0;
            if (far) continue;
            int hits = 0;
            for (int t = s.tri_off[c]; t < s.tri_off[c + 1]; ++t) {
                const auto& a = s.v[s.t[t][0]];
                const auto& b = s.v[s.t[t][1]];
                const auto& cc = s.v[s.t[t][2]];
                hits += ray_x_hits(q, a, b, cc);
                for (int i = 0; i <= 10; ++i)
                    for (int j = 0; i + j <= 10; ++j) {
                        const double u = i / 10.0, v = j / 10.0, w = 1 - u - v;
                        double r2 = 0;
                        for (int k = 0; k < 3; ++k) {
                            const double y = w * a[k] + u * b[k] + v * cc[k] - q[k];
                            r2 += y * y;
                        }
                        dmin = std::min(dmin, std::sqrt(r2));
                    }
            }
            inside = inside || (hits % 2 == 1);
        }
    return {inside, dmin};
}

} // namespace

TEST(SeedAmongCells, NoParticleInsideOrNearACellAndDrawsKeptWhereFree)
{
    // dx = 0.5 um: clearance d_p/2 + gap = 0.5 um = 1 node; the point grid's error 0.05 um = 0.1 node.
    const double clear = 1.0, grid_err = 0.1;
    for (int seed : {1, 2, 3}) {
        const Seeded plain = seed_scene(deck(false, seed));
        const Seeded kept = seed_scene(deck(true, seed));
        ASSERT_EQ(plain.x.size(), kept.x.size());
        long in_plain = 0, near_plain = 0, moved = 0, in_kept = 0, near_kept = 0, moved_wrongly = 0;
        for (std::size_t i = 0; i < kept.x.size(); ++i) {
            const auto a = probe(plain, plain.x[i]);
            const auto b = probe(kept, kept.x[i]);
            in_plain += a.first;
            near_plain += !a.first && a.second < clear;
            in_kept += b.first;
            near_kept += !b.first && b.second < clear - grid_err;
            const bool same = plain.x[i] == kept.x[i];
            moved += !same;
            // A particle whose plain draw is clear (by the grid's error) keeps it; one inside moves.
            if (!a.first && a.second > clear + grid_err && !same) ++moved_wrongly;
            if (a.first && same) ++moved_wrongly;
        }
        std::printf("seed %d: plain seeding %ld inside cells, %ld within the clearance; avoid: %ld moved, %ld inside, "
                    "%ld near\n", seed, in_plain, near_plain, moved, in_kept, near_kept);
        // Negative control: the plain seeding puts particles in the cells (they take ~11 % of the
        // seeding region: ~300 of 3000) and next to their membranes.
        EXPECT_GT(in_plain, 150) << "seed " << seed;
        EXPECT_GT(near_plain, 50) << "seed " << seed;
        EXPECT_EQ(in_kept, 0) << "seed " << seed;
        EXPECT_EQ(near_kept, 0) << "seed " << seed;
        EXPECT_EQ(moved_wrongly, 0) << "seed " << seed;
        EXPECT_GE(moved, in_plain) << "every particle drawn inside a cell is drawn again";
        EXPECT_NE(kept.seeding.find(": " + std::to_string(moved) + " particles drawn again"), std::string::npos)
            << "the report names the redraws: " << kept.seeding;
        // Still in the seeding region 2r/d_v <= 0.9.
        for (const auto& q : kept.x) EXPECT_LE(std::hypot(q[1] - kept.yc, q[2] - kept.zc), 0.9 * kept.R + 1e-9);
    }
}

TEST(SeedAmongCells, RefusesWhatItCannotDo)
{
    Registry reg;
    register_all(reg);
    auto refused = [&](const std::string& text, const std::string& what) {
        Deck d = Deck::from_string(text, "bad.yaml");
        try {
            Simulation sim(d, reg, MPI_COMM_WORLD);
            sim.setup_modules();
            ADD_FAILURE() << "accepted: " << what;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    // avoid with a region that places the particles itself.
    std::string t = deck(true, 1);
    t.replace(t.find("region: uniform"), 15, "region: point, point: [6, 0, 0]");
    refused(t, "needs placement.region: uniform");
    // A membrane instance that does not exist: the scheduler names the missing field.
    t = deck(true, 1);
    t.replace(t.find("avoid: cells"), 12, "avoid: cels");
    refused(t, "cels.mesh");
    // No room: a gap of 4 um around two cells in a region of radius 0.5 x 6 um.
    t = deck(true, 1, 4.0);
    t.replace(t.find("radius_fraction: 0.9"), 20, "radius_fraction: 0.5, attempts: 50");
    refused(t, "found no place out of the cells");
}

// hemoscale — tests/unit/fluid_membrane/test_link_search.cpp
/*! Link search and inside flags of the fluid-membrane coupler (issue 14; eqn:fsi1 needs every link
 *  crossing a membrane triangle, exactly once).
 *
 *  References (exact unless stated):
 *  - Cube [a, b]^3 with integer corners: faces on lattice planes, edges on lattice lines, corners on
 *    nodes (every tie at once). Under the search's perturbation (the lattice translated by
 *    eps (1, eps, eps^2)) a node is inside iff a <= X_d < b on every axis, and a link is cut iff it
 *    joins an inside and an outside node, once. Negative control: the inclusive test counts ties twice.
 *  - Octahedron with vertices on lattice lines and edges crossing lattice lines: every lattice line
 *    crosses a convex closed surface 0 or 2 times; the line through two vertices and a line through
 *    two edges cross exactly twice at the known fractions. Negative control: inclusive test, 4.
 *  - Two parallel sheets within one link: each direction takes its nearest sheet (fraction, velocity).
 *  - Sphere (icosphere): number of cut links against the swept volume 2 sum_q sum_tri |c_q.n| A
 *    (lattice-point count in the swept shells) and against the sphere's 2 (2 pi R^2) sum_q |c_q|;
 *    inside flags against the analytic inside test outside the band between the polyhedron and the
 *    sphere, and the flags agree with the link parity on every link.
 */
#include "meshes.hpp"

#include "core/error.hpp"
#include "coupling/fluid_membrane/link_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <tuple>

using namespace hemoscale;
using namespace hemoscale::test;
using namespace hemoscale::fluid_membrane;

namespace {

std::array<long, 3> coords(const LatticeLayout& L, long c) { return {c % L.n[0], (c / L.n[0]) % L.n[1], c / (L.n[0] * L.n[1])}; }

long neighbour(const LatticeLayout& L, long c, int q)
{
    auto x = coords(L, c);
    const int e[3] = {d3q19::cx[q], d3q19::cy[q], d3q19::cz[q]};
    for (int d = 0; d < 3; ++d) x[d] = (x[d] + e[d] + L.n[d]) % L.n[d];
    return L.index(x[0], x[1], x[2]);
}

/// Line key of the undirected link from node c along head q: (q, the point of the line whose first
/// non-zero coordinate of c_q is 0). No wrapping: the meshes sit well inside the box.
std::tuple<int, long, long, long> line_key(const LatticeLayout& L, long c, int q)
{
    auto x = coords(L, c);
    const long e[3] = {d3q19::cx[q], d3q19::cy[q], d3q19::cz[q]};
    const int d = e[0] != 0 ? 0 : (e[1] != 0 ? 1 : 2);
    const long s = x[d] * e[d];
    return {q, x[0] - s * e[0], x[1] - s * e[1], x[2] - s * e[2]};
}

std::map<std::tuple<int, long, long, long>, int> crossings_per_line(const LatticeLayout& L, const std::vector<Crossing>& cr)
{
    std::map<std::tuple<int, long, long, long>, int> m;
    for (auto& c : cr) ++m[line_key(L, c.a, c.q)];
    return m;
}

/// Every link whose flags differ has an odd number of crossings, every other link an even number.
long parity_mismatches(const LatticeLayout& L, const std::vector<Crossing>& cr, const Kokkos::View<int*>& flag)
{
    std::map<std::pair<long, int>, int> n;
    for (auto& c : cr) ++n[{c.a, c.q}];
    long bad = 0;
    for (long c = 0; c < L.nodes(); ++c)
        for (int q = 1; q <= 9; ++q) {
            const long b = neighbour(L, c, q);
            auto it = n.find({c, q});
            const int k = it == n.end() ? 0 : it->second;
            if ((flag(c) != flag(b)) != (k % 2 == 1)) ++bad;
        }
    return bad;
}

} // namespace

TEST(LinkSearch, LatticeAlignedCubeIsExact)
{
    const long a = 3, b = 9;
    const auto L = periodic_layout(14, 14, 14);
    const SurfaceMesh m = to_surface(cube({double(a), double(a), double(a)}, {double(b), double(b), double(b)}));
    auto inside = [&](long c) {
        const auto x = coords(L, c);
        for (int d = 0; d < 3; ++d)
            if (x[d] < a || x[d] >= b) return false;
        return true;
    };
    Kokkos::View<int*> flag("flag", L.nodes());
    EXPECT_EQ(inside_flags(m, L, flag), 0);
    long n_in = 0, wrong = 0;
    for (long c = 0; c < L.nodes(); ++c) {
        n_in += flag(c) == 0;
        wrong += (flag(c) == 0) != inside(c);
    }
    EXPECT_EQ(n_in, (b - a) * (b - a) * (b - a)); // exact (perturbation rule above)
    EXPECT_EQ(wrong, 0);
    // Crossings per undirected link: exactly one on every link joining inside and outside; on the
    // others none, or two at end nodes lying on the surface (the perturbed segment leaves and
    // re-enters, e.g. (8, 9) -> (9, 8) across the corner region of the face pair y = 9, x = 9).
    std::set<std::pair<long, int>> expect;
    for (long c = 0; c < L.nodes(); ++c)
        for (int q = 1; q < d3q19::Q; ++q)
            if (inside(c) != inside(neighbour(L, c, q))) expect.insert({c, q});
    const auto cr = find_crossings(m, L);
    std::map<std::pair<long, int>, std::vector<double>> per_link;
    for (auto& x : cr) per_link[{x.a, x.q}].push_back(x.t);
    long single = 0, grazing = 0, bad = 0;
    for (auto& [k, ts] : per_link) {
        const bool cut = inside(k.first) != inside(neighbour(L, k.first, k.second));
        if (ts.size() == 1 && cut) ++single;
        else if (ts.size() == 2 && !cut && (ts[0] == 0.0 || ts[0] == 1.0) && (ts[1] == 0.0 || ts[1] == 1.0)) ++grazing;
        else ++bad;
    }
    EXPECT_EQ(bad, 0);
    EXPECT_EQ(2 * single, long(expect.size())); // every inside-outside link, once
    LinkSet ls;
    build_links(cr, m, ls);
    std::set<std::pair<long, int>> got;
    for (long l = 0; l < ls.n; ++l) got.insert({ls.node(l), ls.q(l)});
    EXPECT_EQ(long(got.size()), ls.n); // no duplicate (node, q)
    EXPECT_EQ(ls.n, long(expect.size()) + 2 * grazing);
    EXPECT_TRUE(std::includes(got.begin(), got.end(), expect.begin(), expect.end()));
    std::printf("[ measured ] cube %ld^3: %ld inside nodes, %ld links crossed once (expected %zu directed), %ld "
                "twice at surface nodes, %ld other\n",
                b - a, n_in, single, expect.size(), grazing, bad);
    // Negative control: counting ties as hits in every triangle double counts shared edges.
    const auto naive = find_crossings(m, L, SearchOptions{false});
    EXPECT_GT(naive.size(), cr.size());
    std::printf("[ measured ] cube, inclusive tie rule (negative control): %zu crossings\n", naive.size());
}

TEST(LinkSearch, LinesThroughVerticesAndEdgesOfAnOctahedronCrossTwice)
{
    const auto L = periodic_layout(16, 16, 16);
    // vertices at (4.5, 7, 7), (10.5, 7, 7): the x line (y, z) = (7, 7) passes through both vertices;
    // the y line (x, z) = (7, 7) lies in the plane z = 7 of four edges and crosses two of them.
    const SurfaceMesh m = to_surface(octahedron({7.5, 7.0, 7.0}, 3.0));
    const auto cr = find_crossings(m, L);
    const auto lines = crossings_per_line(L, cr);
    long odd_or_many = 0;
    for (auto& [k, n] : lines) odd_or_many += (n != 2);
    EXPECT_EQ(odd_or_many, 0) << "a lattice line crosses a convex closed surface 0 or 2 times";
    auto on_line = [&](int q, long i, long j, long k) {
        std::vector<double> pos; // crossing coordinate along the line
        for (auto& c : cr)
            if (line_key(L, c.a, c.q) == line_key(L, L.index(i, j, k), q)) {
                const auto x = coords(L, c.a);
                pos.push_back(double(x[q == 1 ? 0 : 1]) + c.t);
            }
        std::sort(pos.begin(), pos.end());
        return pos;
    };
    const auto px = on_line(1, 0, 7, 7), py = on_line(2, 7, 0, 7);
    ASSERT_EQ(px.size(), 2u);
    EXPECT_NEAR(px[0], 4.5, 1e-12); // through the vertices (fractions exact in fixed point)
    EXPECT_NEAR(px[1], 10.5, 1e-12);
    ASSERT_EQ(py.size(), 2u);
    EXPECT_NEAR(py[0], 4.5, 1e-12); // |x - 7.5| + |y - 7| = 3 at x = 7
    EXPECT_NEAR(py[1], 9.5, 1e-12);
    // Inside flags agree with the crossings on every link.
    Kokkos::View<int*> flag("flag", L.nodes());
    inside_flags(m, L, flag);
    EXPECT_EQ(parity_mismatches(L, cr, flag), 0);
    // Negative control: the inclusive rule counts the edge crossings of the y line twice.
    const auto naive = find_crossings(m, L, SearchOptions{false});
    long many = 0;
    for (auto& [k, n] : crossings_per_line(L, naive)) many += (n > 2);
    EXPECT_GT(many, 0);
    std::printf("[ measured ] octahedron: %zu lines crossed, %zu crossings; inclusive rule: %ld lines with > 2\n",
                lines.size(), cr.size(), many);
}

TEST(LinkSearch, TwoSheetsWithinOneLinkTakeTheNearestCrossingAndTheMeanVelocity)
{
    const auto L = periodic_layout(16, 16, 16);
    HostMesh h = sheet(5.2, 2.3, 8.7, 2.4, 8.6, {0.01, 0, 0});
    h.append(sheet(5.7, 2.3, 8.7, 2.4, 8.6, {0.02, 0, 0}));
    const SurfaceMesh m = to_surface(h);
    LinkSet ls;
    build_links(m, L, ls);
    long checked = 0, border = 0;
    auto under = [](long v) { return v >= 3 && v <= 8; }; // node x or z under both sheets
    for (long l = 0; l < ls.n; ++l) {
        const auto x = coords(L, ls.node(l));
        const int q = ls.q(l);
        const int cy = d3q19::cy[q];
        ASSERT_TRUE((cy > 0 && x[1] == 5) || (cy < 0 && x[1] == 6)) << "link off the two sheets";
        EXPECT_NEAR(ls.wgt(l, 0) + ls.wgt(l, 1) + ls.wgt(l, 2), 1.0, 1e-14);
        const long xe = x[0] + d3q19::cx[q], ze = x[2] + d3q19::cz[q];
        if (!(under(x[0]) && under(x[2]) && under(xe) && under(ze))) {
            ++border; // near the sheets' edges a diagonal link may meet one sheet only
            continue;
        }
        // a link from y = 5 upwards meets y = 5.2 first, from y = 6 downwards y = 5.7 first: the
        // fraction and the triangle (the momentum's recipient) are the nearest sheet's
        const double qd = cy > 0 ? 0.2 : 0.3, u = cy > 0 ? 0.01 : 0.02, uf = cy > 0 ? 0.02 : 0.01;
        EXPECT_NEAR(ls.qd(l), qd, 1e-4); // vertex snapping to 2^-16 dx: fraction to ~1e-5
        double un = 0.0, ufar = 0.0;
        for (int a = 0; a < 3; ++a) {
            un += ls.wgt(l, a) * m.v(ls.vert(l, a), 0);
            ufar += ls.wgt_far(l, a) * m.v(ls.vert_far(l, a), 0);
        }
        EXPECT_NEAR(un, u, 1e-15);
        EXPECT_NEAR(ufar, uf, 1e-15);
        // the wall velocity: the mean of the two sheets' (the same for the link and its reverse, so
        // their wall terms in eqn:fsi1 cancel and the fluid's mass is kept)
        EXPECT_NEAR(ls.uw(l, 0), 0.015, 1e-15);
        ++checked;
    }
    // 6 x 6 nodes x (5 links up + 5 down), less the diagonal ones leaving the 6 x 6 square
    EXPECT_EQ(checked, 2 * (36 + 4 * 30));
    std::printf("[ measured ] two sheets: %ld links, %ld checked for the nearest sheet, %ld near the edges\n", ls.n, checked, border);
}

TEST(LinkSearch, SphereCrossingCountMatchesTheSweptVolume)
{
    const double R = 8.0;
    const double sphere = 2.0 * 2.0 * M_PI * R * R * (3.0 + 6.0 * std::sqrt(2.0)); // directed links
    const auto L = periodic_layout(24, 24, 24);
    // symmetric centres (lattice-resonant) and generic ones
    const double offsets[6][3] = {{0.0, 0.0, 0.0},    {0.5, 0.5, 0.5},    {0.31, 0.17, 0.73},
                                  {0.77, 0.41, 0.09}, {0.12, 0.93, 0.55}, {0.64, 0.28, 0.37}};
    double mean = 0.0;
    for (auto& o : offsets) {
        const HostMesh h = icosphere({12 + o[0], 12 + o[1], 12 + o[2]}, R, 4);
        double swept = 0.0; // 2 sum over heads and triangles of |c.n| A, n A = (B-A)x(C-A)/2
        for (auto& t : h.tri) {
            const Vec3 n = 0.5 * cross(h.x[t[1]] - h.x[t[0]], h.x[t[2]] - h.x[t[0]]);
            for (int q = 1; q <= 9; ++q) swept += 2.0 * std::abs(d3q19::cx[q] * n[0] + d3q19::cy[q] * n[1] + d3q19::cz[q] * n[2]);
        }
        const SurfaceMesh m = to_surface(h);
        LinkSet ls;
        const long n = build_links(m, L, ls);
        const double rel = (n - swept) / swept;
        mean += rel / 6.0;
        // lattice-point count in the thin swept shells: about 0.2 % at generic centres, up to 2.6 %
        // at symmetric ones (measured); a lost direction would be 8.7 % (one axis) or 12 % (diagonal)
        EXPECT_LT(std::abs(rel), 0.03) << "offset " << o[0];
        // the polyhedron (5120 triangles) is 0.1 % below the sphere's swept volume
        EXPECT_NEAR(n / sphere, 1.0, 0.03);
        std::printf("[ measured ] sphere R = 8, offset (%.2f %.2f %.2f): %ld links, swept volume %.1f (%+.3f %%), "
                    "sphere estimate %.1f (%+.3f %%)\n",
                    o[0], o[1], o[2], n, swept, 100 * rel, sphere, 100 * (n / sphere - 1));
    }
    EXPECT_LT(std::abs(mean), 0.005); // the count is unbiased: the mean over centres is within 0.5 %
    std::printf("[ measured ] sphere: mean relative deviation from the swept volume %+.3f %%\n", 100 * mean);
}

TEST(LinkSearch, SphereInsideFlagsMatchTheAnalyticTest)
{
    const double R = 7.0;
    const Vec3 c{10.37, 10.61, 10.13};
    const auto L = periodic_layout(21, 21, 21);
    const HostMesh h = icosphere(c, R, 3);
    // the polyhedron lies between its smallest face-plane distance and R
    double rmin = R;
    for (auto& t : h.tri) {
        Vec3 n = cross(h.x[t[1]] - h.x[t[0]], h.x[t[2]] - h.x[t[0]]);
        rmin = std::min(rmin, std::abs(dot(n, h.x[t[0]] - c)) / std::sqrt(dot(n, n)));
    }
    const SurfaceMesh m = to_surface(h);
    Kokkos::View<int*> flag("flag", L.nodes());
    inside_flags(m, L, flag);
    auto compare = [&](Vec3 centre) {
        long wrong = 0, band = 0, in = 0;
        for (long n = 0; n < L.nodes(); ++n) {
            const auto x = coords(L, n);
            const Vec3 d{x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]};
            const double r = std::sqrt(dot(d, d));
            in += flag(n) == 0;
            if (r > rmin && r < R) {
                ++band;
                continue;
            }
            wrong += (flag(n) == 0) != (r <= rmin);
        }
        return std::array<long, 3>{wrong, band, in};
    };
    const auto res = compare(c);
    EXPECT_EQ(res[0], 0); // exact outside the band
    // inside count against the polyhedron volume sum over faces of (x0 . n)/6; lattice count
    // fluctuates by about the surface area x 0.1 spacing: 5 %.
    double vol = 0.0;
    for (auto& t : h.tri) vol += dot(h.x[t[0]] - c, cross(h.x[t[1]] - c, h.x[t[2]] - c)) / 6.0;
    EXPECT_NEAR(res[2] / vol, 1.0, 0.05);
    const auto cr = find_crossings(m, L);
    EXPECT_EQ(parity_mismatches(L, cr, flag), 0); // flags and links from the same exact predicates
    // Negative control: the flags against a sphere displaced by one spacing disagree.
    const auto off = compare({c[0] + 1.0, c[1], c[2]});
    EXPECT_GT(off[0], 50);
    std::printf("[ measured ] sphere R = 7: %ld inside (polyhedron volume %.1f), %ld nodes in the band "
                "[%.3f, %.1f], %ld wrong outside it; displaced sphere: %ld wrong\n",
                res[2], vol, res[1], rmin, R, res[0], off[0]);
}

TEST(LinkSearch, MovingSphereFlagsFollowTheCell)
{
    // Kept current as the cell moves: flags recomputed from the moved vertices equal the flags of a
    // sphere built at the new position, and the parity rule holds at every position.
    const auto L = periodic_layout(20, 20, 20);
    Kokkos::View<int*> a("a", L.nodes()), b("b", L.nodes());
    HostMesh h = icosphere({10.2, 9.9, 10.05}, 5.0, 3);
    long changed = 0;
    for (int s = 1; s <= 5; ++s) {
        HostMesh moved = h;
        for (auto& x : moved.x) x[0] += 0.37 * s;
        SurfaceMesh m = to_surface(moved);
        inside_flags(m, L, a);
        const SurfaceMesh ref = to_surface(icosphere({10.2 + 0.37 * s, 9.9, 10.05}, 5.0, 3));
        inside_flags(ref, L, b);
        long diff = 0;
        for (long n = 0; n < L.nodes(); ++n) diff += a(n) != b(n);
        // same points up to rounding of x + 0.37 s: identical after snapping (or a node exactly on it)
        EXPECT_EQ(diff, 0);
        EXPECT_EQ(parity_mismatches(L, find_crossings(m, L), a), 0);
        if (s == 1) {
            inside_flags(to_surface(h), L, b);
            for (long n = 0; n < L.nodes(); ++n) changed += a(n) != b(n);
        }
    }
    EXPECT_GT(changed, 0); // the step moved nodes across the membrane
}

TEST(LinkSearch, BadMeshesAreRefused)
{
    const auto L = periodic_layout(14, 14, 14);
    HostMesh open = cube({3, 3, 3}, {9.5, 9.5, 9.5});
    open.tri.pop_back();
    open.tri_off.back() -= 1;
    Kokkos::View<int*> flag("flag", L.nodes());
    EXPECT_THROW(inside_flags(to_surface(open), L, flag), Error); // not closed
    HostMesh nan = octahedron({7, 7, 7}, 2);
    nan.x[0][1] = std::nan("");
    EXPECT_THROW(find_crossings(to_surface(nan), L), Error);
    HostMesh far = octahedron({7, 7, 7}, 2);
    far.x[0][2] = 3e4; // beyond the fixed-point range (|X| < 2^14) along an axis that is not periodic
    auto closed_z = L;
    closed_z.periodic[2] = false;
    EXPECT_THROW(find_crossings(to_surface(far), closed_z), Error);
    // Along a periodic axis a cell is wrapped into the box first: a cell that travelled 1e5 periods
    // (the membrane's positions are unwrapped; a 2 s paper run takes a cell ~8 mm, 16 000 spacings)
    // gives the crossings of the cell in the box, bitwise.
    HostMesh moved = octahedron({7, 7, 7}, 2), home = octahedron({7, 7, 7}, 2);
    for (auto& v : moved.x) v[0] += 14.0 * 1e5;
    const auto a = find_crossings(to_surface(home), L), b = find_crossings(to_surface(moved), L);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 0u);
    for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].a, b[k].a);
        EXPECT_EQ(a[k].q, b[k].q);
        EXPECT_EQ(a[k].t, b[k].t);
    }
    Kokkos::View<int*> small("small", 5);
    EXPECT_THROW(inside_flags(to_surface(octahedron({7, 7, 7}, 2)), L, small), Error);
}

TEST(LinkSearch, OrderIsSortedAndRepeatable)
{
    const auto L = periodic_layout(20, 20, 20);
    HostMesh h = icosphere({10.3, 10.1, 9.8}, 4.0, 3);
    h.append(icosphere({10.3, 10.1, 1.0}, 2.5, 2)); // second cell, across the periodic z face
    const SurfaceMesh m = to_surface(h);
    LinkSet a, b;
    build_links(m, L, a);
    build_links(m, L, b);
    ASSERT_EQ(a.n, b.n);
    long unsorted = 0, differ = 0;
    for (long l = 0; l < a.n; ++l) {
        if (l > 0 && !(a.node(l - 1) < a.node(l) || (a.node(l - 1) == a.node(l) && a.q(l - 1) < a.q(l)))) ++unsorted;
        differ += a.node(l) != b.node(l) || a.q(l) != b.q(l) || a.qd(l) != b.qd(l);
    }
    EXPECT_EQ(unsorted, 0);
    EXPECT_EQ(differ, 0);
    Kokkos::View<int*> flag("flag", L.nodes());
    inside_flags(m, L, flag);
    long in1 = 0;
    for (long n = 0; n < L.nodes(); ++n) in1 += flag(n) == 1;
    EXPECT_GT(in1, 30); // the wrapped cell has an inside (4/3 pi 2.5^3 = 65)
}

// The line walk (per pair direction, one exact test per lattice line through the triangle) must
// give exactly the crossings of the full walk over each triangle's box (every candidate link tested
// exactly): same links, same fractions and weights to the bit. Meshes with every kind of tie
// (lattice-aligned faces, vertices on nodes, edges through nodes) and generic ones, some across a
// periodic face. Negative control: the comparison tells the inclusive tie rule's set apart.
TEST(LinkSearch, LineWalkMatchesTheFullBoxWalk)
{
    const auto L = periodic_layout(20, 20, 20);
    std::vector<HostMesh> meshes;
    meshes.push_back(cube({3, 3, 3}, {9, 9, 9}));
    // large triangles: the 128-bit hit arithmetic, and more crossings per chunk of triangles than
    // the search's first staging capacity (8 per triangle), so it grows and runs again
    meshes.push_back(cube({1.5, 1.25, 1.125}, {18.5, 18.25, 18.125}));
    meshes.push_back(octahedron({7, 7, 7}, 2));
    meshes.push_back(octahedron({7.5, 7.25, 7.0}, 3));
    meshes.push_back(icosphere({10.3, 10.1, 9.8}, 4.0, 3));
    HostMesh two = icosphere({10.3, 10.1, 9.8}, 4.0, 2);
    two.append(icosphere({10.3, 10.1, 1.0}, 2.5, 2)); // across the periodic z face
    meshes.push_back(two);
    meshes.push_back(sheet(5.2, 2.3, 8.7, 2.4, 8.6));
    auto same = [](const std::vector<Crossing>& x, const std::vector<Crossing>& y) {
        if (x.size() != y.size()) return false;
        for (std::size_t i = 0; i < x.size(); ++i) {
            if (x[i].a != y[i].a || x[i].b != y[i].b || x[i].q != y[i].q || x[i].tri != y[i].tri) return false;
            if (std::memcmp(&x[i].t, &y[i].t, sizeof(double)) != 0 || std::memcmp(x[i].w, y[i].w, sizeof x[i].w) != 0)
                return false;
        }
        return true;
    };
    for (std::size_t k = 0; k < meshes.size(); ++k) {
        const SurfaceMesh m = to_surface(meshes[k]);
        const auto walk = find_crossings(m, L);
        SearchOptions full;
        full.line_walk = false;
        const auto ref = find_crossings(m, L, full);
        EXPECT_GT(ref.size(), 0u) << "mesh " << k;
        EXPECT_TRUE(same(walk, ref)) << "mesh " << k << ": " << walk.size() << " vs " << ref.size() << " crossings";
        if (k == 0) {
            EXPECT_FALSE(same(find_crossings(m, L, SearchOptions{false}), ref)); // negative control
        }
    }
}

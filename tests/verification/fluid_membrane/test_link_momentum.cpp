// hemoscale — tests/verification/fluid_membrane/test_link_momentum.cpp
/*! Momentum exchange on the links of a moving closed surface (the paper's eqn:fsi1, eqn:fsi2).
 *
 *  Requirement: in a periodic box with no force, the only momentum source of the fluid is the link
 *  bounce-back, so over any number of steps the fluid's momentum change plus the momentum given to
 *  the surface (the sum of LinkSet::momentum over every link of every step) is zero to round-off;
 *  the mass changes only by the wall terms, sum over links of -6 w_q c_q.u_w, and those cancel: a
 *  link and its reverse carry the same u_w, the mean over the link's first and last crossings
 *  (LinkSet::vert_far), also where a link crosses two sheets (near tangency, a chord with both ends
 *  outside; between two cells closer than a spacing); and the vertex forces gathered with the
 *  barycentric weights sum to the same total. The scenes: a sphere (icosphere, 1280 triangles, R = 5)
 *  translating and rotating through fluid initially at rest, links rebuilt from the moved vertices
 *  at every step, both AA parities, with half-way and with interpolated (qd-using) links; two
 *  spheres 0.4 spacings apart sliding past each other in opposite directions.
 *  Negative controls: the fluid's momentum change alone is far from zero (the test is not trivially
 *  satisfied); dropping the wall term of eqn:fsi2 breaks the balance; each direction with the
 *  velocity of its own nearest crossing (the rule before the mean) puts mass into the fluid.
 */
#include "membrane_harness.hpp"

#include "../../unit/fluid_membrane/meshes.hpp"
#include "coupling/fluid_membrane/link_search.hpp"
#include "core/domain.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::test;

namespace {
struct Body {
    Vec3 c, U, W; ///< centre, velocity, angular velocity (lattice units)
};

void moving_sphere(bool interpolated, bool two_cells = false)
{
    const long N = 20;
    const Domain d = Domain::make(Shape::Box, 1.0, double(N), double(N), double(N));
    fluid_lbm::AALattice lat(d, 1.0);
    const auto L = periodic_layout(N, N, N);
    std::vector<Body> body;
    HostMesh h;
    if (!two_cells) {
        body.push_back({{10.2, 9.7, 10.4}, {0.02, 0.01, -0.006}, {0.0, 0.0, 0.003}});
        h = icosphere(body[0].c, 5.0, 3);
    } else {
        // gap 0.4 spacings along x: most links between them cross both sheets
        body.push_back({{5.83, 9.7, 10.4}, {0.0, 0.02, 0.004}, {0.0, 0.0, 0.002}});
        body.push_back({{14.63, 9.9, 10.3}, {0.0, -0.02, -0.003}, {0.001, 0.0, 0.0}});
        h = icosphere(body[0].c, 4.2, 3);
        h.append(icosphere(body[1].c, 4.2, 3));
    }
    LinkSet links;
    lat.set_surface_links(&links, interpolated);
    const auto col = fluid_lbm::Collision::bgk(0.8);
    const auto t0 = fluid_totals(lat);
    double gain[3] = {0, 0, 0}, scale = 0.0, vert[3] = {0, 0, 0}, wall_term[3] = {0, 0, 0}, wall_mass = 0.0;
    double nearest_mass = 0.0; // the wall terms had each direction taken its nearest crossing's velocity
    const int steps = 40;
    long nlinks = 0, two_sheets = 0;
    for (int s = 0; s < steps; ++s) {
        h.v.assign(h.x.size(), {0, 0, 0});
        for (std::size_t b = 0; b < body.size(); ++b)
            for (int v = h.vert_off[b]; v < h.vert_off[b + 1]; ++v) h.v[v] = body[b].U + cross(body[b].W, h.x[v] - body[b].c);
        const SurfaceMesh m = to_surface(h);
        nlinks += fluid_membrane::build_links(m, L, links, s);
        lat.step(col, {0, 0, 0}, Kokkos::View<double* [3]>());
        for (long l = 0; l < links.n; ++l) {
            const int q = links.q(l);
            const double eu = d3q19::cx[q] * links.uw(l, 0) + d3q19::cy[q] * links.uw(l, 1) + d3q19::cz[q] * links.uw(l, 2);
            const int e[3] = {d3q19::cx[q], d3q19::cy[q], d3q19::cz[q]};
            wall_mass += -6.0 * d3q19::w[q] * eu;
            Vec3 un{0, 0, 0};
            bool two = false;
            for (int a = 0; a < 3; ++a) {
                un = un + links.wgt(l, a) * h.v[links.vert(l, a)];
                two = two || links.vert(l, a) != links.vert_far(l, a) || links.wgt(l, a) != links.wgt_far(l, a);
            }
            two_sheets += two ? 1 : 0;
            nearest_mass += -6.0 * d3q19::w[q] * (e[0] * un[0] + e[1] * un[1] + e[2] * un[2]);
            for (int k = 0; k < 3; ++k) {
                gain[k] += links.momentum(l, k);
                scale += std::abs(links.momentum(l, k));
                wall_term[k] += -6.0 * d3q19::w[q] * eu * e[k]; // c_q (f* + f_opp) contains c_q (-6 w c.u_w)
                for (int a = 0; a < 3; ++a) vert[k] += links.wgt(l, a) * links.momentum(l, k);
            }
        }
        for (std::size_t v = 0; v < h.x.size(); ++v) h.x[v] = h.x[v] + h.v[v];
        for (auto& b : body) b.c = b.c + b.U;
    }
    const auto t1 = fluid_totals(lat);
    double worst = 0.0, worst_vert = 0.0, change = 0.0, without_wall = 0.0;
    for (int k = 0; k < 3; ++k) {
        const double dp = t1[1 + k] - t0[1 + k];
        worst = std::max(worst, std::abs(dp + gain[k]));
        worst_vert = std::max(worst_vert, std::abs(vert[k] - gain[k]));
        change = std::max(change, std::abs(dp));
        without_wall = std::max(without_wall, std::abs(dp + gain[k] - wall_term[k]));
    }
    // round-off: a few ulps of the summed magnitude of the link momenta (about 1e5 terms of O(0.1))
    EXPECT_LT(worst, 1e-13 * scale);
    EXPECT_LT(worst_vert, 1e-13 * scale); // barycentric weights sum to one
    // mass: collision round-off, about 1e-16 per node and step (test_mass.cpp), 40 steps: 1e-13;
    // the wall terms cancel pairwise (the sum of ~1e5 terms of O(1e-3) in link order: 1e-15 each)
    EXPECT_LT(std::abs(t1[0] - t0[0] - wall_mass), 1e-13 * t0[0]);
    EXPECT_LT(std::abs(t1[0] - t0[0]), 1e-13 * t0[0]);
    EXPECT_LT(std::abs(wall_mass), 1e-12);
    // negative control: links crossing two sheets exist (460 and 1268 over the 40 steps), and with
    // the nearest crossing's velocity per direction they would have put mass into the fluid:
    // measured 3.8e-9 (one sphere, chords near tangency) and 2.4e-8 (two cells), above the bound
    // on the mean rule's terms by more than 3000x (in the 20-cell tube the old rule gave 1e-2 per step)
    EXPECT_GT(two_sheets, 0);
    EXPECT_GT(std::abs(nearest_mass), 1e-9);
    EXPECT_GT(change, 1e4 * 1e-13 * scale);        // negative control: the fluid did receive momentum
    EXPECT_GT(without_wall, 1e4 * 1e-13 * scale);  // negative control: eqn:fsi2 without its wall term fails
    std::printf("[ measured ] %s: %d steps, %ld links in all: |dP_fluid + sum momentum| = %.2e (scale %.2e), "
                "|dP_fluid| = %.3e, vertex gather %.2e, mass change %.3e (wall terms %.3e) of %.1f; without the wall term "
                "%.3e; %ld links crossing two sheets, whose nearest crossings' velocities would have added mass %.3e\n",
                two_cells ? "two cells 0.4 apart" : interpolated ? "interpolated (BFL, rest-mass corrected)" : "half-way",
                steps, nlinks, worst, scale, change, worst_vert, t1[0] - t0[0], wall_mass, t0[0], without_wall, two_sheets,
                nearest_mass);
}
} // namespace

TEST(LinkMomentum, FluidLossEqualsSurfaceGainOnAMovingSphere) { moving_sphere(false); }

// The interpolated links change the values, not the accounting: the same balance holds, and the
// rest-population correction keeps the mass change equal to the wall terms.
TEST(LinkMomentum, InterpolatedLinksConserveAsWell) { moving_sphere(true); }

// Two cells closer than a spacing: a link between them crosses both membranes, moving in opposite
// directions; the pair's one u_w keeps the fluid's mass (the mass leak of the 20-cell tube).
TEST(LinkMomentum, TwoCloseCellsKeepTheFluidMass) { moving_sphere(false, true); }

// A link set comes from another module: a link that names a node off the lattice, a direction
// outside [1, 18], or a solid node is refused with the link's index, also when the set is reused
// between rebuilds (the fluid caches each link's addresses by its (node, q) and must notice an
// entry that changed after the cache was filled). No tolerance: the error or nothing.
TEST(LinkMomentum, BadSurfaceLinksAreRefusedAlsoInAReusedSet)
{
    const Domain d = Domain::make(Shape::Tube, 1.0, 4, 20, 20); // the wall a circle in y-z
    fluid_lbm::AALattice lat(d, 1.0);
    const long n0 = d.nodes()[0], n1 = d.nodes()[1], nodes = d.node_count();
    auto node = [&](long i, long j, long k) { return i + n0 * (j + n1 * k); };
    LinkSet links;
    const long nl = 2;
    links.node = Kokkos::View<long*>("node", nl);
    links.q = Kokkos::View<int*>("q", nl);
    links.qd = Kokkos::View<double*>("qd", nl);
    links.uw = Vec3View("uw", nl);
    links.momentum = Vec3View("m", nl);
    links.n = nl;
    // a link along +x (q 1) and its reverse, both ends fluid near the axis
    links.node(0) = node(1, 10, 10);
    links.q(0) = 1;
    links.node(1) = node(2, 10, 10);
    links.q(1) = d3q19::opposite(1);
    ASSERT_EQ(d3q19::cx[1], 1);
    ASSERT_EQ(d3q19::cx[d3q19::opposite(1)], -1);
    lat.set_surface_links(&links);
    const auto col = fluid_lbm::Collision::bgk(0.8);
    auto step_error = [&]() -> std::string {
        try {
            lat.step(col, {0, 0, 0}, Kokkos::View<double* [3]>());
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_EQ(step_error(), "");
    EXPECT_EQ(step_error(), ""); // both parities accept the valid set
    // Control: a valid set reused for another step is accepted (the cache does not refuse).
    EXPECT_EQ(step_error(), "");
    // Reused set, entry 1 changed to a node off the lattice: refused, named by its index.
    links.node(1) = nodes;
    std::string e = step_error();
    const std::string ns = std::to_string(nodes);
    EXPECT_NE(e.find("surface link 1 has node " + ns + " (bound [0, " + ns + "))"), std::string::npos) << e;
    links.node(1) = node(2, 10, 10);
    links.q(1) = 0;
    e = step_error();
    EXPECT_NE(e.find("surface link 1 has node"), std::string::npos) << e;
    EXPECT_NE(e.find("direction 0 (bound [1, 18])"), std::string::npos) << e;
    // Entry 0 moved onto the tube's wall (y = 0 is outside the circle): refused as a solid node.
    links.q(1) = d3q19::opposite(1);
    links.node(0) = node(1, 0, 10);
    e = step_error();
    EXPECT_NE(e.find("surface link 0 (node " + std::to_string(node(1, 0, 10)) + ", direction 1) touches a solid node"),
              std::string::npos)
        << e;
    // A fresh lattice (an empty cache) and a direction of -1 on node 0: refused. The range is
    // checked on every link, so an entry equal to what the new cache happens to hold is caught too
    // (with the check inside the cache branch this case passed or not by the allocator's leftovers).
    fluid_lbm::AALattice fresh(d, 1.0);
    LinkSet one = links;
    one.n = 1;
    one.node = Kokkos::View<long*>("node1", 1);
    one.q = Kokkos::View<int*>("q1", 1);
    one.node(0) = 0;
    one.q(0) = -1;
    fresh.set_surface_links(&one);
    e.clear();
    try {
        fresh.step(col, {0, 0, 0}, Kokkos::View<double* [3]>());
    } catch (const Error& err) {
        e = err.what();
    }
    EXPECT_NE(e.find("surface link 0 has node 0"), std::string::npos) << e;
    EXPECT_NE(e.find("direction -1 (bound [1, 18])"), std::string::npos) << e;
}

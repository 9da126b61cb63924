// hemoscale — tests/verification/fluid_membrane/test_link_momentum.cpp
/*! Momentum exchange on the links of a moving closed surface (the paper's eqn:fsi1, eqn:fsi2).
 *
 *  Requirement: in a periodic box with no force, the only momentum source of the fluid is the link
 *  bounce-back, so over any number of steps the fluid's momentum change plus the momentum given to
 *  the surface (the sum of LinkSet::momentum over every link of every step) is zero to round-off;
 *  the mass changes only by the wall terms, sum over links of -6 w_q c_q.u_w (zero for a pair of
 *  links that share their crossing; non-zero only where a link crosses the surface twice, near
 *  tangency, and each direction takes its own nearest crossing), to round-off; and the vertex forces gathered with the barycentric weights sum to the same
 *  total. The scene: a sphere (icosphere, 1280 triangles, R = 5) translating and rotating through
 *  fluid initially at rest, links rebuilt from the moved vertices at every step, both AA parities.
 *  The same with the interpolated (qd-using) links. Negative control: the fluid's momentum change alone is far from zero (the test is not trivially
 *  satisfied), and dropping the wall term of eqn:fsi2 breaks the balance.
 */
#include "membrane_harness.hpp"

#include "../../unit/fluid_membrane/meshes.hpp"
#include "coupling/fluid_membrane/link_search.hpp"
#include "core/domain.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::test;

namespace {
void moving_sphere(bool interpolated)
{
    const long N = 20;
    const Domain d = Domain::make(Shape::Box, 1.0, double(N), double(N), double(N));
    fluid_lbm::AALattice lat(d, 1.0);
    const auto L = periodic_layout(N, N, N);
    Vec3 c{10.2, 9.7, 10.4};
    const Vec3 U{0.02, 0.01, -0.006}, W{0.0, 0.0, 0.003};
    HostMesh h = icosphere(c, 5.0, 3);
    LinkSet links;
    lat.set_surface_links(&links, interpolated);
    const auto col = fluid_lbm::Collision::bgk(0.8);
    const auto t0 = fluid_totals(lat);
    double gain[3] = {0, 0, 0}, scale = 0.0, vert[3] = {0, 0, 0}, wall_term[3] = {0, 0, 0}, wall_mass = 0.0;
    const int steps = 40;
    long nlinks = 0;
    for (int s = 0; s < steps; ++s) {
        h.v.assign(h.x.size(), {0, 0, 0});
        for (std::size_t v = 0; v < h.x.size(); ++v) h.v[v] = U + cross(W, h.x[v] - c);
        const SurfaceMesh m = to_surface(h);
        nlinks += fluid_membrane::build_links(m, L, links, s);
        lat.step(col, {0, 0, 0}, Kokkos::View<double* [3]>());
        for (long l = 0; l < links.n; ++l) {
            const int q = links.q(l);
            const double eu = d3q19::cx[q] * links.uw(l, 0) + d3q19::cy[q] * links.uw(l, 1) + d3q19::cz[q] * links.uw(l, 2);
            const int e[3] = {d3q19::cx[q], d3q19::cy[q], d3q19::cz[q]};
            wall_mass += -6.0 * d3q19::w[q] * eu;
            for (int k = 0; k < 3; ++k) {
                gain[k] += links.momentum(l, k);
                scale += std::abs(links.momentum(l, k));
                wall_term[k] += -6.0 * d3q19::w[q] * eu * e[k]; // c_q (f* + f_opp) contains c_q (-6 w c.u_w)
                for (int a = 0; a < 3; ++a) vert[k] += links.wgt(l, a) * links.momentum(l, k);
            }
        }
        for (std::size_t v = 0; v < h.x.size(); ++v) h.x[v] = h.x[v] + h.v[v];
        c = c + U;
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
    // mass: collision round-off, about 1e-16 per node and step (test_mass.cpp), 40 steps: 1e-13
    EXPECT_LT(std::abs(t1[0] - t0[0] - wall_mass), 1e-13 * t0[0]);
    EXPECT_GT(change, 1e4 * 1e-13 * scale);        // negative control: the fluid did receive momentum
    EXPECT_GT(without_wall, 1e4 * 1e-13 * scale);  // negative control: eqn:fsi2 without its wall term fails
    std::printf("[ measured ] %s: %d steps, %ld links in all: |dP_fluid + sum momentum| = %.2e (scale %.2e), "
                "|dP_fluid| = %.3e, vertex gather %.2e, mass change %.3e (wall terms %.3e) of %.1f; without the wall term "
                "%.3e\n",
                interpolated ? "interpolated (BFL, rest-mass corrected)" : "half-way", steps, nlinks, worst, scale, change, worst_vert, t1[0] - t0[0], wall_mass, t0[0], without_wall);
}
} // namespace

TEST(LinkMomentum, FluidLossEqualsSurfaceGainOnAMovingSphere) { moving_sphere(false); }

// The interpolated links change the values, not the accounting: the same balance holds, and the
// rest-population correction keeps the mass change equal to the wall terms.
TEST(LinkMomentum, InterpolatedLinksConserveAsWell) { moving_sphere(true); }

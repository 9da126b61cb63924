// hemoscale — tests/verification/fluid_membrane/test_sheet_couette.cpp
/*! A flat membrane sheet moved at a fixed velocity drives Couette flow (issue 14), with the link
 *  bounce-back of the paper (eqn:fsi1, half-way) and with the interpolated variant that uses qd.
 *  \verbatim
 *    y2 = y0 + H  ------------  sheet at rest          periodic in x, y, z; L_y = 2H, so the fluid
 *                 linear u(y)                          on both sides of the sheets is in Couette flow
 *    y1 = y0      ----->------  sheet moving at U e_x  (the sheet's triangles are moved every step)
 *  \endverbatim
 *  Both sheets are open triangulations (1 x 1 quads, each its own cell, spanning the box); links
 *  are rebuilt from the moved vertices at every step. Steady state: run until the slowest mode
 *  exp(-nu (pi/H)^2 t) is below 1e-13 (BGK, tau = 3/2).
 *  - Sheets at half-way positions (y0 = j + 1/2, qd = 1/2): half-way bounce-back places the wall
 *    exactly there and BGK reproduces the linear profile to round-off (H = 4, 8).
 *  - Sheets at y0 = j + 1/4 (qd = 1/4 and 3/4): half-way bounce-back puts the wall at the mid-link
 *    j + 1/2, a shift of dx/4; the profile is the exact linear profile of the shifted walls (to
 *    round-off), and its error against the true sheet position is U/(4H): first order in dx. The
 *    observed order over H = 4, 8, 16 is asserted in [0.9, 1.1].
 *  - The same sheets with the interpolated (qd-using, linear BFL) links: the true profile to
 *    round-off (linear interpolation is exact for a linear profile), so better than second order.
 */
#include "../fluid/lbm_harness.hpp"
#include "../../unit/fluid_membrane/meshes.hpp"
#include "coupling/fluid_membrane/link_search.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::test;

namespace {

constexpr double U = 0.01;
constexpr long NXZ = 4;

HostMesh sheet_grid(double y, Vec3 vel)
{
    HostMesh h;
    for (long i = 0; i < NXZ; ++i)
        for (long k = 0; k < NXZ; ++k) h.append(sheet(y, double(i), double(i + 1), double(k), double(k + 1), vel));
    return h;
}

struct Result {
    double err_true;     ///< max |u - u_exact(true sheet positions)| / U
    double err_halfway;  ///< max |u - u_exact(walls at the mid-links)| / U
};

/// Steady Couette flow between a sheet at y0 moving at U and one at rest at y0 + H, box 2H high.
Result couette(long H, double y0, bool interpolated = false)
{
    const long ny = 2 * H;
    const Domain d = Domain::make(Shape::Box, 1.0, double(NXZ), double(NXZ), double(ny));
    fluid_lbm::AALattice lat(d, 1.0);
    const auto L = periodic_layout(NXZ, ny, NXZ);
    HostMesh h = sheet_grid(y0, {U, 0, 0});
    const long nmoving = long(h.x.size());
    h.append(sheet_grid(y0 + H, {0, 0, 0}));
    SurfaceMesh mesh = to_surface(h);
    LinkSet links;
    lat.set_surface_links(&links, interpolated);
    const double tau = 1.5, nu = (tau - 0.5) / 3.0;
    const auto col = fluid_lbm::Collision::bgk(tau);
    long steps = long(30.0 * H * H / (nu * M_PI * M_PI)); // exp(-nu (pi/H)^2 t) < 1e-13
    steps += steps % 2;
    for (long s = 0; s < steps; ++s) {
        fluid_membrane::build_links(mesh, L, links, s);
        lat.step(col, {0, 0, 0}, Kokkos::View<double* [3]>());
        for (long v = 0; v < nmoving; ++v) mesh.x(v, 0) += U; // the sheet moves in its own plane
    }
    const auto m = macro(lat, {0, 0, 0});
    const double y1 = y0, y2 = y0 + H;
    const double h1 = std::floor(y1) + 0.5, h2 = std::floor(y2) + 0.5; // half-way walls
    Result r{0, 0};
    for (long j = 0; j < ny; ++j) {
        auto profile = [&](double a, double b, double y) {
            // moving wall at a, resting wall at b = a + H, period 2H: linear on both sides
            double t = y;
            while (t < a) t += double(ny);
            while (t >= a + double(ny)) t -= double(ny);
            return t <= b ? U * (b - t) / (b - a) : U * (t - b) / (a + double(ny) - b);
        };
        for (long k = 0; k < NXZ; ++k)
            for (long i = 0; i < NXZ; ++i) {
                const double u = m.ux(i, j, k);
                r.err_true = std::max(r.err_true, std::abs(u - profile(y1, y2, double(j))) / U);
                r.err_halfway = std::max(r.err_halfway, std::abs(u - profile(h1, h2, double(j))) / U);
            }
    }
    return r;
}

} // namespace

TEST(SheetCouette, HalfwayPositionsAreExact)
{
    for (long H : {4L, 8L}) {
        const Result r = couette(H, 4.5);
        // round-off (sums of O(1) populations over ~1e3 steps) plus the 1e-13 transient
        EXPECT_LT(r.err_true, 1e-9) << "H = " << H;
        std::printf("[ measured ] sheets at half-way positions, H = %ld: max |u - u_exact| / U = %.2e\n", H, r.err_true);
    }
}

TEST(SheetCouette, OffHalfwayPositionsShowTheHalfwayFirstOrderError)
{
    std::vector<double> Hs, err;
    for (long H : {4L, 8L, 16L}) {
        const Result r = couette(H, 4.25);
        // the profile is that of walls at the mid-links, to round-off (this is what half-way does)
        EXPECT_LT(r.err_halfway, 1e-9) << "H = " << H;
        // and its error against the true sheets is the shift dx/4 over H
        EXPECT_NEAR(r.err_true, 0.25 / double(H), 1e-9) << "H = " << H;
        Hs.push_back(double(H));
        err.push_back(r.err_true);
        std::printf("[ measured ] sheets at y0 = 4.25 (qd = 1/4), H = %ld: error vs the true sheets %.4e, vs mid-link "
                    "walls %.2e\n",
                    H, r.err_true, r.err_halfway);
    }
    const double order = observed_order(Hs, err);
    // first order: the half-way wall sits dx/4 from the sheet at every resolution (band for the fit)
    EXPECT_GT(order, 0.9);
    EXPECT_LT(order, 1.1);
    std::printf("[ measured ] observed order of the half-way link bounce-back at qd = 1/4: %.3f\n", order);
}

TEST(SheetCouette, InterpolatedLinksPlaceTheSheetWhereItIs)
{
    // Linear BFL interpolation with qd is exact for a linear profile: the sheets at y0 = 4.25 give the
    // true Couette profile to round-off at every resolution (the half-way error U/(4H) is gone).
    for (long H : {4L, 8L}) {
        const Result r = couette(H, 4.25, true);
        EXPECT_LT(r.err_true, 1e-9) << "H = " << H; // round-off plus the 1e-13 transient
        EXPECT_GT(r.err_halfway, 0.1 / double(H)); // negative control: not the half-way profile
        std::printf("[ measured ] interpolated links, sheets at y0 = 4.25, H = %ld: max |u - u_exact| / U = %.2e "
                    "(vs mid-link walls %.3e)\n",
                    H, r.err_true, r.err_halfway);
    }
}

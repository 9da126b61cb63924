// hemoscale — tests/verification/fluid_membrane/test_sheet_poiseuille.cpp
/*! Force-driven Poiseuille flow between two resting membrane sheets at qd = 1/4 (issue 14): the
 *  order of the link bounce-back in the wall position on a curved profile.
 *  Sheets at y0 = 4.25 and y0 + H in a periodic box 2H high (two channels of width H), body force F
 *  along x (Guo), TRT with Lambda = 3/16 (half-way walls at mid-links are then exact, so the error is
 *  only the wall placement). Exact: u = F/(2 nu) (y - y1)(y2 - y) in each channel.
 *  - interpolated (qd-using, linear BFL) links: observed order of max |u - u_exact| / u_max over
 *    H = 4, 8, 16 asserted in [1.7, 2.5] (second order);
 *  - half-way links (negative control): the wall sits dx/4 off, first order: order in [0.8, 1.2].
 */
#include "../fluid/lbm_harness.hpp"
#include "../../unit/fluid_membrane/meshes.hpp"
#include "coupling/fluid_membrane/link_search.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::test;

namespace {

constexpr long NXZ = 4;
constexpr double umax = 0.01;

double poiseuille(long H, bool interpolated)
{
    const long ny = 2 * H;
    const double y1 = 4.25, y2 = y1 + double(H);
    const Domain d = Domain::make(Shape::Box, 1.0, double(NXZ), double(NXZ), double(ny));
    fluid_lbm::AALattice lat(d, 1.0);
    const auto L = periodic_layout(NXZ, ny, NXZ);
    HostMesh h;
    for (double y : {y1, y2})
        for (long i = 0; i < NXZ; ++i)
            for (long k = 0; k < NXZ; ++k) h.append(sheet(y, double(i), double(i + 1), double(k), double(k + 1)));
    const SurfaceMesh mesh = to_surface(h);
    LinkSet links;
    fluid_membrane::build_links(mesh, L, links, 0); // resting sheets: the links do not change
    lat.set_surface_links(&links, interpolated);
    const double tau = 1.5, nu = (tau - 0.5) / 3.0;
    const auto col = fluid_lbm::Collision::trt(tau, 3.0 / 16.0);
    const double F = 8.0 * nu * umax / double(H * H);
    const std::array<double, 3> bf{F, 0, 0};
    long steps = long(30.0 * H * H / (nu * M_PI * M_PI)); // slowest mode below 1e-13
    steps += steps % 2;
    for (long s = 0; s < steps; ++s) lat.step(col, bf, Kokkos::View<double* [3]>());
    const auto m = macro(lat, bf);
    double worst = 0.0;
    for (long j = 0; j < ny; ++j) {
        double t = double(j);
        while (t < y1) t += double(ny);
        while (t >= y1 + double(ny)) t -= double(ny);
        const double a = t <= y2 ? y1 : y2, b = t <= y2 ? y2 : y1 + double(ny);
        const double exact = F / (2.0 * nu) * (t - a) * (b - t);
        for (long k = 0; k < NXZ; ++k)
            for (long i = 0; i < NXZ; ++i) worst = std::max(worst, std::abs(m.ux(i, j, k) - exact) / umax);
    }
    return worst;
}

} // namespace

TEST(SheetPoiseuille, InterpolatedLinksAreSecondOrderHalfwayFirst)
{
    std::vector<double> Hs, e_int, e_hw;
    for (long H : {4L, 8L, 16L}) {
        Hs.push_back(double(H));
        e_int.push_back(poiseuille(H, true));
        e_hw.push_back(poiseuille(H, false));
        std::printf("[ measured ] Poiseuille between sheets at qd = 1/4, H = %ld: max error / u_max interpolated %.3e, "
                    "half-way %.3e\n",
                    H, e_int.back(), e_hw.back());
    }
    const double p_int = observed_order(Hs, e_int), p_hw = observed_order(Hs, e_hw);
    std::printf("[ measured ] observed order: interpolated %.3f, half-way %.3f\n", p_int, p_hw);
    EXPECT_GT(p_int, 1.7); // second order (band for a 3-point fit on small H)
    EXPECT_LT(p_int, 2.5);
    EXPECT_GT(p_hw, 0.8); // negative control: the half-way wall placement error is first order
    EXPECT_LT(p_hw, 1.2);
    EXPECT_LT(e_int.back(), e_hw.back());
}

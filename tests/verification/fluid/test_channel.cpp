// hemoscale — tests/verification/fluid/test_channel.cpp
/*! Plane Poiseuille and Couette flow between half-way bounce-back walls (D3Q19, Guo forcing).
 *
 *  Requirement: TRT with Lambda = 3/16, and BGK at tau = 1/2 + sqrt(3)/4, reproduce the parabola to
 *  round-off; BGK at other tau shows the uniform slip u_num - u_exact = F (16 Lambda - 3)/(24 nu),
 *  Lambda = (tau - 1/2)^2 (validation-data.md, half-way bounce-back section), to 1e-8 of u_max;
 *  Couette flow between a moving and a resting wall is linear to round-off.
 *  \verbatim
 *    y = +h/2  ==============  (wall, moving at U for Couette)
 *              ->  ->  ->      body force F along x (Poiseuille), periodic in x and z
 *    y = -h/2  ==============
 *  \endverbatim
 */
#include "lbm_harness.hpp"

#include "modules/fluid_lbm/d3q19.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::fluid_lbm;
using namespace hemoscale::test;

namespace {

constexpr long H = 16; // fluid nodes across; walls at y = +-8

/// Steady force-driven channel; returns max |u_num - u_exact - slip| / u_max over the fluid nodes.
double poiseuille_deviation(const Collision& c, double nu, double expected_slip_coeff, double* measured_slip = nullptr)
{
    const Domain d = Domain::make(Shape::Channel, 1.0, 2, 2, H);
    AALattice lat(d, 1.0);
    const double umax = 0.01, F = 8.0 * nu * umax / (H * H); // u = F (h^2/4 - y^2)/(2 nu)
    const std::array<double, 3> bf{F, 0, 0};
    // Decay of the slowest mode exp(-nu (pi/h)^2 t) to below 1e-15.
    long steps = long(36.0 / (nu * (pi / H) * (pi / H)));
    steps += steps % 2;
    for (long s = 0; s < steps; ++s) lat.step(c, bf, {});
    const auto m = macro(lat, bf);
    const double slip = expected_slip_coeff * F / nu;
    double worst = 0.0, sl = 0.0;
    for (long j = 1; j <= H; ++j) {
        const double y = d.position(0, j, 0)[1];
        const double exact = F * (0.25 * H * H - y * y) / (2.0 * nu);
        worst = std::max(worst, std::abs(m.ux(0, j, 0) - exact - slip) / umax);
        if (j == 1) sl = m.ux(0, j, 0) - exact;
    }
    if (measured_slip) *measured_slip = sl * nu / F;
    return worst;
}

} // namespace

TEST(ChannelPoiseuille, TrtWithMagicThreeSixteenthsIsExactForAnyViscosity)
{
    for (double tau : {0.6, 0.8, 1.0, 1.7}) {
        const double dev = poiseuille_deviation(Collision::trt(tau, 3.0 / 16.0), (tau - 0.5) / 3.0, 0.0);
        // round-off: 1e-11 of u_max (sums of 19 terms of O(1) over ~1e4 steps)
        EXPECT_LT(dev, 1e-11) << "tau = " << tau;
        std::printf("[ measured ] TRT tau = %.2f: max |u - u_exact| / u_max = %.2e\n", tau, dev);
    }
}

TEST(ChannelPoiseuille, BgkAtTheMagicTauIsExact)
{
    const double tau = 0.5 + std::sqrt(3.0) / 4.0;
    const double dev = poiseuille_deviation(Collision::bgk(tau), (tau - 0.5) / 3.0, 0.0);
    EXPECT_LT(dev, 1e-11); // round-off, as above
    std::printf("[ measured ] BGK tau = 1/2 + sqrt(3)/4: max deviation / u_max = %.2e\n", dev);
}

TEST(ChannelPoiseuille, BgkAtOtherTauShowsTheKnownSlip)
{
    // slip nu / F = (16 Lambda - 3)/24: -0.1183 (0.6), -0.0650 (0.8), +0.0417 (1.0), +0.5417 (1.5)
    for (double tau : {0.6, 0.8, 1.0, 1.5}) {
        const double lambda = (tau - 0.5) * (tau - 0.5);
        const double coeff = (16.0 * lambda - 3.0) / 24.0;
        double measured = 0.0;
        const double dev = poiseuille_deviation(Collision::bgk(tau), (tau - 0.5) / 3.0, coeff, &measured);
        EXPECT_LT(dev, 1e-8) << "tau = " << tau; // the bound, relative to u_max
        std::printf("[ measured ] BGK tau = %.2f: slip nu/F = %.6f (theory %.6f), deviation %.2e\n", tau, measured,
                    coeff, dev);
    }
}

TEST(ChannelCouette, LinearProfileToRoundOffForBgkAndTrt)
{
    for (const auto& [name, c] : {std::pair<const char*, Collision>{"bgk 0.8", Collision::bgk(0.8)},
                                  {"bgk 1.5", Collision::bgk(1.5)},
                                  {"trt 0.8", Collision::trt(0.8, 3.0 / 16.0)}}) {
        const Domain d = Domain::make(Shape::Channel, 1.0, 2, 2, H);
        AALattice lat(d, 1.0);
        const double U = 0.01;
        lat.set_wall_velocity([&](long, long j, long) { return std::array<double, 3>{j > H ? U : 0.0, 0.0, 0.0}; });
        const double nu = (1.0 / c.omega_plus - 0.5) / 3.0;
        long steps = long(36.0 / (nu * (pi / H) * (pi / H)));
        steps += steps % 2;
        for (long s = 0; s < steps; ++s) lat.step(c, {0, 0, 0}, {});
        const auto m = macro(lat, {0, 0, 0});
        double worst = 0.0;
        for (long j = 1; j <= H; ++j) {
            const double y = d.position(0, j, 0)[1];
            worst = std::max(worst, std::abs(m.ux(0, j, 0) - U * (y + 0.5 * H) / H) / U);
        }
        EXPECT_LT(worst, 1e-11) << name; // round-off
        std::printf("[ measured ] Couette %s: max |u - u_exact| / U = %.2e\n", name, worst);
    }
}

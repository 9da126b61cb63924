// hemoscale — tests/stability/test_stability_fluid.cpp
// Requirement (issue 17, stability suite): the fluid at the ends of its accepted range either runs
// its length with its invariants kept, or is refused before the first step with the reason and the
// bound. Cases: tau -> 1/2 (0.505) and tau = 3, BGK and TRT, in a channel (exact reference) and in
// a staircase tube (10 nodes across); the lattice Mach number 0.1 (runs, warned) and 0.36 (refused,
// bound 0.3). Invariants: the mass to round-off, every diagnostic finite, and the flow rate at the
// steady state against the exact lattice solution (channel) or within the staircase's error (tube).
//
// The channel reference, derived: half-way walls at y = +-H/2 (H nodes), body force F, viscosity
// nu = (tau - 1/2)/3: u_j = F/(2 nu) (H^2/4 - y_j^2) + u_s with the slip u_s = F (16 Lambda - 3)/(24 nu)
// (BGK Lambda = (tau - 1/2)^2, TRT Lambda = 3/16: u_s = 0; docs/verification.md). The module's flow
// rate sums u over the node centres y_j = -H/2 + j + 1/2, so Q/Q_analytic = 1 + 1/(2 H^2) (the
// midpoint sum of the parabola) + (16 Lambda - 3)/(2 H^2) (the slip) = 1 + (16 Lambda - 2)/(2 H^2).
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "tests/support/scene.hpp"

#include "core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace hemoscale;
using hemoscale::test_support::SceneRun;

namespace {

std::string channel_deck(const std::string& collision, double tau, double reynolds, long steps)
{
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", tau);
    return "scene: {name: stability_channel}\n"
           "domain: {shape: channel, length: 1 um, height: 4 um, width: 1 um, dx: 0.5 um}\n"
           "time: {steps: " + std::to_string(steps) + "}\n"
           "modules:\n"
           "  fluid: {type: fluid_lbm, collision: " + collision + ", tau: " + b +
           ", reynolds: " + std::to_string(reynolds) + ", drive: {wall_shear_rate: 1000 1/s}}\n"
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

std::string tube_deck(const std::string& collision, double tau, long steps)
{
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", tau);
    return "scene: {name: stability_tube}\n"
           "domain: {shape: tube, diameter: 5 um, length: 1 um, dx: 0.5 um}\n"
           "time: {steps: " + std::to_string(steps) + "}\n"
           "modules:\n"
           "  fluid: {type: fluid_lbm, collision: " + collision + ", tau: " + b +
           ", drive: {wall_shear_rate: 1000 1/s}}\n"
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

struct Diag {
    double q = 0, qa = 0, mass = 0, umax = 0, mach = 0;
    bool finite = true;
};

Diag diagnose(fluid_lbm::FluidLBM& f)
{
    std::vector<std::pair<std::string, double>> v;
    std::vector<std::string> u;
    f.diagnostics(v, u);
    Diag d;
    for (const auto& [n, x] : v) {
        d.finite = d.finite && std::isfinite(x);
        if (n == "fluid.flow_rate") d.q = x;
        if (n == "fluid.flow_rate_analytic") d.qa = x;
        if (n == "fluid.mass") d.mass = x;
        if (n == "fluid.max_velocity") d.umax = x;
        if (n == "fluid.max_mach") d.mach = x;
    }
    return d;
}

/// Steps for the slowest viscous mode (wavelength 2 H) to decay by exp(-e_folds) at lattice nu.
long steps_to_steady(double tau, double H, double e_folds)
{
    const double nu = (tau - 0.5) / 3.0, k = M_PI / H;
    return long(std::ceil(e_folds / (nu * k * k)));
}

struct Case {
    std::string collision;
    double tau;
};

} // namespace

TEST(StabilityFluid, ChannelAtTauNearHalfAndTauThreeKeepsMassAndTheExactSolution)
{
    // H = 8 nodes. 18 e-folds of the slowest mode (exp(-18) = 1.5e-8 of the start-up transient):
    // 7.0e4 steps at tau = 0.505, 59 at tau = 3 (at least 2000 run, so that the run is long).
    const double H = 8.0;
    for (const Case& c : {Case{"bgk", 0.505}, Case{"trt", 0.505}, Case{"bgk", 3.0}, Case{"trt", 3.0}}) {
        const long steps = std::max(2000L, steps_to_steady(c.tau, H, 18.0));
        SceneRun s(channel_deck(c.collision, c.tau, 0.5, steps), "hemoscale_stab_channel");
        auto* f = s.module<fluid_lbm::FluidLBM>("fluid");
        ASSERT_NE(f, nullptr);
        const Diag d0 = diagnose(*f);
        s.sim->advance(steps);
        const Diag d1 = diagnose(*f);
        const double lambda = c.collision == "trt" ? 3.0 / 16.0 : (c.tau - 0.5) * (c.tau - 0.5);
        const double expected = 1.0 + (16.0 * lambda - 2.0) / (2.0 * H * H);
        std::printf("[ measured ] channel %s tau %.3f: %ld steps, Q/Q_a = %.10f (exact %.10f), mass drift %.2e, Ma %.2e\n",
                    c.collision.c_str(), c.tau, steps, d1.q / d1.qa, expected, d1.mass / d0.mass - 1.0, d1.mach);
        EXPECT_TRUE(d1.finite) << c.collision << " tau " << c.tau;
        // Mass: round-off only (a few ulps per step, docs/verification.md test_mass: 1e-15 per step).
        EXPECT_LT(std::abs(d1.mass / d0.mass - 1.0), 1e-15 * double(steps) + 1e-13);
        // Steady profile: exact up to the undecayed transient (1.5e-8) and round-off; 1e-6 of Q.
        EXPECT_NEAR(d1.q / d1.qa, expected, 1e-6) << c.collision << " tau " << c.tau;
    }
}

TEST(StabilityFluid, TubeAtTauNearHalfAndTauThreeKeepsMassAndStaysBounded)
{
    // Staircase tube, 10 nodes across (R = 5 nodes; the slowest mode decays at nu (2.405/R)^2).
    // Reference: Poiseuille Q = pi G R^4/(8 mu). TRT (Lambda = 3/16) keeps the wall where it is for
    // any tau: within 5 % (the staircase's error at 10 nodes is 2 %, test_tube_convergence; measured
    // -1.98 % at both tau). BGK's wall moves with tau: a planar-wall estimate of its slip,
    // dQ/Q = (16 Lambda - 3)/(3 R^2), is -4 % at tau = 0.505 (measured -7.4 % with the staircase's
    // -2 %): within 10 %; at tau = 3 (Lambda = 6.25) the flow rate is larger (measured +36 %),
    // asserted only finite and above the analytic.
    for (const Case& c : {Case{"bgk", 0.505}, Case{"trt", 0.505}, Case{"bgk", 3.0}, Case{"trt", 3.0}}) {
        const double nu = (c.tau - 0.5) / 3.0, k = 2.405 / 5.0;
        const long steps = std::max(2000L, long(std::ceil(14.0 / (nu * k * k))));
        SceneRun s(tube_deck(c.collision, c.tau, steps), "hemoscale_stab_tube");
        auto* f = s.module<fluid_lbm::FluidLBM>("fluid");
        ASSERT_NE(f, nullptr);
        const Diag d0 = diagnose(*f);
        s.sim->advance(steps);
        const Diag d1 = diagnose(*f);
        std::printf("[ measured ] tube %s tau %.3f: %ld steps, Q/Q_a - 1 = %+.4e, mass drift %.2e, Ma %.2e\n",
                    c.collision.c_str(), c.tau, steps, d1.q / d1.qa - 1.0, d1.mass / d0.mass - 1.0, d1.mach);
        EXPECT_TRUE(d1.finite);
        EXPECT_LT(std::abs(d1.mass / d0.mass - 1.0), 1e-15 * double(steps) + 1e-13);
        if (c.collision == "trt")
            EXPECT_LT(std::abs(d1.q / d1.qa - 1.0), 0.05) << c.collision << " tau " << c.tau;
        else if (c.tau < 1.0)
            EXPECT_LT(std::abs(d1.q / d1.qa - 1.0), 0.10) << c.collision << " tau " << c.tau;
        else
            EXPECT_GT(d1.q / d1.qa, 1.0);
    }
}

TEST(StabilityFluid, MachPointOneRunsWithTheExactProfile)
{
    // The relaxed Re sets Ma = sqrt(3) (tau - 1/2)/3 dx Re/L: Re = 10 (the schema's bound) at
    // tau = 0.6386 in the 4 um channel gives Ma = 0.100 (warned above 0.1, docs/units.md). A
    // unidirectional steady flow has no convective term, so the profile stays the exact lattice
    // one at this Mach number: Q/Q_a within 1e-6 of the formula above; mass to round-off.
    const double H = 8.0;
    for (const std::string col : {"bgk", "trt"}) {
        const double tau = 0.6386;
        const long steps = steps_to_steady(tau, H, 18.0);
        SceneRun s(channel_deck(col, tau, 10.0, steps), "hemoscale_stab_mach");
        auto* f = s.module<fluid_lbm::FluidLBM>("fluid");
        const Diag d0 = diagnose(*f);
        s.sim->advance(steps);
        const Diag d1 = diagnose(*f);
        const double lambda = col == "trt" ? 3.0 / 16.0 : (tau - 0.5) * (tau - 0.5);
        const double expected = 1.0 + (16.0 * lambda - 2.0) / (2.0 * H * H);
        std::printf("[ measured ] channel %s at Ma %.4f: Q/Q_a = %.10f (exact %.10f), mass drift %.2e\n", col.c_str(),
                    d1.mach, d1.q / d1.qa, expected, d1.mass / d0.mass - 1.0);
        EXPECT_GT(d1.mach, 0.09);
        EXPECT_TRUE(d1.finite);
        EXPECT_LT(std::abs(d1.mass / d0.mass - 1.0), 1e-15 * double(steps) + 1e-13);
        EXPECT_NEAR(d1.q / d1.qa, expected, 1e-6);
    }
}

TEST(StabilityFluid, MachAboveTheBoundIsRefusedBeforeAnyStepWithTheBound)
{
    // tau = 1, Re = 10 in the same channel: Ma = 0.361 > 0.3. Refused while the deck is read (the
    // Simulation's constructor builds the modules; nothing is allocated or stepped).
    try {
        SceneRun s(channel_deck("trt", 1.0, 10.0, 10), "hemoscale_stab_mach_refused", false);
        FAIL() << "Ma = 0.36 was accepted";
    } catch (const Error& e) {
        const std::string m = e.what();
        std::printf("[ message ] %s\n", m.c_str());
        EXPECT_NE(m.find("key 'modules.fluid.reynolds'"), std::string::npos) << m;
        EXPECT_NE(m.find("Ma = sqrt(3) u_max dt/dx = 0.36"), std::string::npos) << m;
        EXPECT_NE(m.find("exceeds 0.3"), std::string::npos) << m;
        EXPECT_NE(m.find("lower tau or the Reynolds target, or refine dx"), std::string::npos) << m;
    }
    // Negative control: just below the bound it is accepted.
    EXPECT_NO_THROW(SceneRun(channel_deck("trt", 0.9, 10.0, 10), "hemoscale_stab_mach_ok", false));
}

TEST(StabilityFluid, TauAtOrBelowOneHalfIsRefused)
{
    for (const char* tau : {"0.5", "0.4"}) {
        const std::string deck = "scene: {name: t}\n"
                                 "domain: {shape: channel, length: 1 um, height: 4 um, width: 1 um, dx: 0.5 um}\n"
                                 "time: {steps: 10}\n"
                                 "modules:\n  fluid: {type: fluid_lbm, tau: " + std::string(tau) +
                                 ", drive: {wall_shear_rate: 1000 1/s}}\n";
        try {
            SceneRun s(deck, "hemoscale_stab_tau", false);
            FAIL() << "tau = " << tau << " accepted";
        } catch (const Error& e) {
            const std::string m = e.what();
            std::printf("[ message ] %s\n", m.c_str());
            EXPECT_NE(m.find("'modules.fluid.tau'"), std::string::npos) << m;
            EXPECT_NE(m.find("0.5"), std::string::npos) << m;
            EXPECT_NE(m.find("viscosity"), std::string::npos) << m;
        }
    }
}

TEST(StabilityFluid, TauAboveTheCollisionsUpperBoundIsRefused)
{
    // BGK above tau = 3 (its wall slip, the bound of the per-node viscosity too, docs/fluid.md) and
    // TRT above 1/2 + Lambda/0.01 = 19.25 (omega_minus > 1.96) are refused while the deck is read.
    struct Bad {
        std::string collision;
        double tau;
        std::string text;
    };
    for (const Bad& b : {Bad{"bgk", 3.01, "BGK at tau = 3.01 exceeds 3: its half-way wall slip"},
                         Bad{"trt", 19.3, "TRT at tau = 19.3 exceeds 1/2 + Lambda/0.01 = 19.25"}}) {
        try {
            SceneRun s(channel_deck(b.collision, b.tau, 0.5, 10), "hemoscale_stab_tau_upper", false);
            FAIL() << b.collision << " tau " << b.tau << " accepted";
        } catch (const Error& e) {
            const std::string m = e.what();
            std::printf("[ message ] %s\n", m.c_str());
            EXPECT_NE(m.find("key 'modules.fluid.tau'"), std::string::npos) << m;
            EXPECT_NE(m.find(b.text), std::string::npos) << m;
        }
    }
    // At the bound TRT is accepted (Re 0.1 keeps Ma = 0.14 under 0.3; BGK at tau = 3 runs above).
    EXPECT_NO_THROW(SceneRun(channel_deck("trt", 19.25, 0.1, 10), "hemoscale_stab_tau_upper_ok", false));
}

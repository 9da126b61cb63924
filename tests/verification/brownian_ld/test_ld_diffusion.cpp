// hemoscale — tests/verification/brownian_ld/test_ld_diffusion.cpp
// Requirements (issue 6, verification): in a quiescent solvent (no fluid module, u = 0: one-way),
// independent particles' unwrapped MSD/(6t) equals the Stokes-Einstein D_B of validation-data.md
// §5 within 3 %, overdamped and inertial alike; the inertial (exact Ornstein-Uhlenbeck) update
// also reproduces the ballistic-to-diffusive MSD 6D[t - (1 - e^{-gamma t})/gamma] at steps of
// 0.5/gamma, where an explicit scheme would not; independent particles in a harmonic trap reach
// exp(-U/kT) by a chi^2 test, and the same test at a wrong temperature fails (negative control).
#include "../../support/chi2.hpp"

#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

using namespace hemoscale;

namespace {

struct LdRun {
    Registry reg;
    std::unique_ptr<Deck> deck;
    std::unique_ptr<Simulation> sim;
    brownian_ld::BrownianLD* ld = nullptr;
    explicit LdRun(const std::string& text)
    {
        register_all(reg);
        deck = std::make_unique<Deck>(Deck::from_string(text, "ld.yaml"));
        RunOptions o;
        o.progress = false;
        o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_ld_diffusion").string();
        sim = std::make_unique<Simulation>(*deck, reg, MPI_COMM_WORLD, o);
        sim->setup();
        ld = dynamic_cast<brownian_ld::BrownianLD*>(sim->scheduler().find("particles"));
    }
    double msd() const
    {
        const auto x = ld->unwrapped_si();
        const auto& x0 = ld->initial_si();
        double s = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i) s += (x[i] - x0[i]) * (x[i] - x0[i]);
        return s / double(ld->count());
    }
};

std::string box_deck(const std::string& particles, const std::string& dt, long steps)
{
    return "scene: {name: ld}\n"
           "domain: {shape: box, length: 20 um, width: 20 um, height: 20 um, dx: 0.5 um}\n"
           "time: {steps: " + std::to_string(steps) + ", dt: " + dt + "}\n"
           "modules:\n  particles: {type: brownian_ld, " + particles + "}\n"
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

// Stokes-Einstein D0 (um^2/s) of validation-data.md §5 (T = 310 K, mu = 1.2 mPa s).
constexpr double table_D_100nm = 3.784e-12;

} // namespace

TEST(LangevinDiffusion, FrictionAndDiffusivityMatchTheStokesEinsteinTable)
{
    const double d[] = {10e-9, 50e-9, 100e-9, 200e-9, 500e-9, 1e-6, 2.5e-6};
    const double D[] = {37.84, 7.569, 3.784, 1.892, 0.7569, 0.3784, 0.1514};   // um^2/s
    const double z[] = {1.131e-10, 5.655e-10, 1.131e-9, 2.262e-9, 5.655e-9, 1.131e-8, 2.827e-8};
    for (int i = 0; i < 7; ++i) {
        LdRun r(box_deck("count: 1, diameter: " + std::to_string(d[i] * 1e9) + " nm", "1e-4 s", 1));
        // The table has 4 significant figures: 1e-3 relative.
        EXPECT_NEAR(r.ld->diffusivity_si() * 1e12 / D[i], 1.0, 1e-3) << "d_p = " << d[i];
        EXPECT_NEAR(r.ld->zeta_si() / z[i], 1.0, 1e-3) << "d_p = " << d[i];
    }
}

TEST(LangevinDiffusion, OverdampedMsdGivesStokesEinstein)
{
    // 2e4 particles: the relative standard error of MSD/(6t) is sqrt(2/(3N)) = 0.58 %, so 3 % is 5 sigma.
    LdRun r(box_deck("count: 20000, diameter: 100 nm, placement: {region: uniform}", "1e-3 s", 100));
    r.sim->advance(r.sim->total_steps());
    const double t = r.sim->total_steps() * r.sim->units().dt();
    const double D = r.msd() / (6.0 * t);
    std::printf("[ measured ] overdamped: MSD/(6t) = %.4e m^2/s, D_B(table) = %.4e, ratio - 1 = %+.4f\n", D,
                table_D_100nm, D / table_D_100nm - 1.0);
    EXPECT_NEAR(D / table_D_100nm, 1.0, 0.03);
}

TEST(LangevinDiffusion, InertialMsdGivesStokesEinsteinAtLongTimes)
{
    LdRun r(box_deck("count: 20000, diameter: 100 nm, integrator: inertial", "1e-3 s", 100));
    r.sim->advance(r.sim->total_steps());
    const double t = r.sim->total_steps() * r.sim->units().dt();
    const double D = r.msd() / (6.0 * t); // gamma t ~ 2e8: the ballistic offset 1/gamma is negligible
    std::printf("[ measured ] inertial: MSD/(6t) = %.4e m^2/s, ratio - 1 = %+.4f\n", D, D / table_D_100nm - 1.0);
    EXPECT_NEAR(D / table_D_100nm, 1.0, 0.03);
}

TEST(LangevinDiffusion, InertialOrnsteinUhlenbeckIsExactAtCoarseSteps)
{
    // 100 nm, 1050 kg/m^3: gamma = zeta/m ~ 2.06e9 1/s. Steps of 0.5/gamma.
    LdRun probe(box_deck("count: 1, diameter: 100 nm, integrator: inertial", "1e-9 s", 1));
    const double gamma = probe.ld->zeta_si() / probe.ld->mass_si(), D = probe.ld->diffusivity_si();
    const double h = 0.5 / gamma;
    char dt[64];
    std::snprintf(dt, sizeof dt, "%.17g s", h);
    LdRun r(box_deck("count: 20000, diameter: 100 nm, integrator: inertial, placement: {region: point, point: [10, 10, "
                   "10]}",
                   dt, 40));
    long done = 0;
    for (long n : {1L, 4L, 20L, 40L}) {
        r.sim->advance(n - done);
        done = n;
        const double t = n * h;
        const double expect = 6.0 * D * (t - (1.0 - std::exp(-gamma * t)) / gamma);
        std::printf("[ measured ] OU: gamma t = %5.1f, MSD / analytic - 1 = %+.4f\n", gamma * t, r.msd() / expect - 1.0);
        // 3 %: 5 standard errors of a mean of 2e4 chi^2_3 samples (0.58 %).
        EXPECT_NEAR(r.msd() / expect, 1.0, 0.03) << "gamma t = " << gamma * t;
    }
}

namespace {

/// chi^2 of the trap positions (x, y, z pooled) against N(c, kT'/k), 14 bins of width sigma/2 on
/// [-3, 3] sigma plus two tails (bins built on the true sigma).
double trap_chi2(const LdRun& r, double k, double kT_assumed)
{
    const double s_true = std::sqrt(r.ld->kT_si() / k), s = std::sqrt(kT_assumed / k);
    const auto x = r.ld->unwrapped_si();
    const double c = 0.5 * (40 - 1) * 0.5e-6; // box centre (node coordinates 19.5)
    const int nb = 14;
    std::vector<double> obs(nb, 0.0);
    auto edge = [&](int b) { return -3.0 * s_true + 0.5 * s_true * (b - 1); }; // edge below bin b (b >= 1)
    for (double xi : x) {
        const double z = xi - c;
        int b = 0;
        while (b < nb - 1 && z >= edge(b + 1)) ++b;
        obs[b] += 1.0;
    }
    auto cdf = [&](double z) { return 0.5 * std::erfc(-z / (s * std::sqrt(2.0))); };
    double chi2 = 0.0;
    const double n = double(x.size());
    for (int b = 0; b < nb; ++b) {
        const double lo = b == 0 ? 0.0 : cdf(edge(b)), hi = b == nb - 1 ? 1.0 : cdf(edge(b + 1));
        const double e = n * (hi - lo);
        chi2 += (obs[b] - e) * (obs[b] - e) / e;
    }
    return chi2;
}

} // namespace

TEST(LangevinDiffusion, HarmonicTrapReachesBoltzmann)
{
    // 100 nm, zeta = 1.131e-9 N s/m, dt = 1e-4 s: k = 1e-3 zeta/dt gives dt k/zeta = 1e-3 (the issue's
    // bound; the Euler-Maruyama variance bias is k dt/(2 zeta) = 5e-4). 3000 steps = 3 relaxation times
    // zeta/k from the centre: the variance is converged to exp(-6) = 2.5e-3 (a chi^2 bias ~0.1).
    const double k = 1e-3 * 1.1309733552923256e-9 / 1e-4;
    char kk[64];
    std::snprintf(kk, sizeof kk, "%.17g N/m", k);
    // Three seeds: each chi^2 below its 1e-3 quantile (34.53 for 13 dof) and the sum (39 dof) below
    // its 1 - 1e-4 quantile, so a correct model fails with probability ~3e-3; the negative control
    // (a 20 % higher temperature, a 10 % wider Gaussian) must be rejected on every seed.
    double sum = 0.0;
    for (const char* seed : {"1", "2", "3"}) {
        LdRun r(box_deck(std::string("count: 5000, diameter: 100 nm, seed: ") + seed +
                             ", placement: {region: point, point: [9.75, 9.75, 9.75]}, trap: {stiffness: " + kk + "}",
                         "1e-4 s", 3000));
        r.sim->advance(r.sim->total_steps());
        const double chi2 = trap_chi2(r, k, r.ld->kT_si());
        const double chi2_wrong = trap_chi2(r, k, 1.2 * r.ld->kT_si());
        std::printf("[ measured ] seed %s, trap: chi^2 = %.2f (13 dof), at 1.2 T: %.1f\n", seed, chi2, chi2_wrong);
        EXPECT_LT(chi2, 34.53) << "seed " << seed;
        EXPECT_GT(chi2_wrong, 34.53) << "seed " << seed; // negative control: a 10 % wider Gaussian is rejected
        sum += chi2;
    }
    const double q = hemoscale::test::chi2_quantile(39, 1.0 - 1e-4);
    std::printf("[ measured ] summed chi^2 = %.2f (39 dof; 1 - 1e-4 quantile %.2f)\n", sum, q);
    EXPECT_LT(sum, q);
}

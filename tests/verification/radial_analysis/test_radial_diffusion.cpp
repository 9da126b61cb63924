// hemoscale — tests/verification/radial_analysis/test_radial_diffusion.cpp
// Requirements (issue 7, verification): without cells nothing drives point particles across a
// tube, so particles released from the uniformly seeded core 2r/d_v <= 0.6 spread by radial
// diffusion in a cylinder with a reflecting wall (brownian_ld's stand-in wall at R_e = R - d_p/2):
//   c/cbar = 1 + sum_n A_n J0(j_n r/R_e) exp(-j_n^2 D t/R_e^2),  j_n zeros of J1 (docs/analysis.md).
// The in-run radial_analysis module's C_n(r, t) matches the bin integrals of that series at
// D t/R_e^2 = 0.01 ... 0.2 within the multinomial counting error (4 seeds: the Pearson chi^2 summed
// over seeds and that of the pooled counts below their 1 - 1e-4 quantiles, so a correct model fails
// with probability <= 1e-3); the series at 1.2 D fails the pooled one (negative control); C_n becomes
// uniform at D t/R_e^2 = 1; and D_rr(r) = D_B in every bin within the block-average error (z
// Student-t with 9 degrees of freedom for 10 blocks: |z| < 5, sum of z^2 below its 0.999 quantile), the
// wall bin short by the first-order reflection deficit (2/3) sqrt(2/pi) sigma P/A of a step
// sigma = sqrt(2 D_B Dt) (which the uncorrected D_B misses by several sigma: the test resolves it).
// No fluid (u = 0): the scene's time step is time.dt.
#include "../../support/chi2.hpp"

#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/radial_analysis/radial_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

using namespace hemoscale;
using hemoscale::test::chi2_quantile;

namespace {

struct TubeRun {
    Registry reg;
    std::unique_ptr<Deck> deck;
    std::unique_ptr<Simulation> sim;
    brownian_ld::BrownianLD* ld = nullptr;
    radial::RadialAnalysis* ra = nullptr;
    explicit TubeRun(const std::string& text)
    {
        register_all(reg);
        deck = std::make_unique<Deck>(Deck::from_string(text, "radial.yaml"));
        RunOptions o;
        o.progress = false;
        o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_radial_diffusion").string();
        sim = std::make_unique<Simulation>(*deck, reg, MPI_COMM_WORLD, o);
        sim->setup();
        ld = dynamic_cast<brownian_ld::BrownianLD*>(sim->scheduler().find("particles"));
        ra = dynamic_cast<radial::RadialAnalysis*>(sim->scheduler().find("radial"));
    }
};

// 10 um tube (R = 5 um), 100 nm particles: D_B = 3.784e-12 m^2/s, R_e = 4.95 um.
std::string deck(long count, double frac, const std::string& dt, long steps, long every, const char* seed = nullptr)
{
    char b[1024];
    std::snprintf(b, sizeof b,
                  "scene: {name: radial_verification}\n"
                  "domain: {shape: tube, diameter: 10 um, length: 2 um, dx: 0.5 um}\n"
                  "time: {steps: %ld, dt: %s}\n"
                  "modules:\n"
                  "  particles: {type: brownian_ld, count: %ld, diameter: 100 nm, seed: %s,\n"
                  "              placement: {region: uniform, radius_fraction: %.17g}}\n"
                  "  radial: {type: radial_analysis, particles: particles, interval_steps: %ld, plot: false}\n"
                  "output: {snapshots: 0, series: 0, checkpoints: 0}\n",
                  steps, dt.c_str(), count, seed ? seed : (std::getenv("RADIAL_SEED") ? std::getenv("RADIAL_SEED") : "3"),
                  frac, every);
    return b;
}

// 0.999 quantiles of chi^2 with k = 1..10 degrees of freedom.
constexpr double chi2_999[11] = {0, 10.83, 13.82, 16.27, 18.47, 20.52, 22.46, 24.32, 26.12, 27.88, 29.59};

struct Fit {
    double chi2 = 0.0;
    int dof = 0;
    double worst_z = 0.0;
};

/// Pearson chi^2 of the counts of sample s against expected fractions (bins with N p >= 10; the
/// multinomial sum constraint removes one degree of freedom when every bin is used).
Fit fit(const radial::RadialResults& r, long s, const std::vector<double>& p)
{
    Fit f;
    const double N = double(r.config.count);
    int used = 0;
    for (int b = 0; b < r.config.bins; ++b) {
        const double e = N * p[b], n = double(r.count[s * r.config.bins + b]);
        if (e < 10.0) continue;
        f.chi2 += (n - e) * (n - e) / e;
        f.worst_z = std::max(f.worst_z, std::abs(n - e) / std::sqrt(e * (1.0 - p[b])));
        if (std::getenv("RADIAL_VERBOSE")) std::printf("   bin %d: n = %.0f, expected %.1f, z = %+.2f\n", b, n, e, (n - e) / std::sqrt(e * (1.0 - p[b])));
        ++used;
    }
    f.dof = used == r.config.bins ? used - 1 : used;
    return f;
}

} // namespace

// Several seeds, a statistic with a known distribution. Each seed's counts at a fixed time are
// multinomial (independent particles), so (i) the chi^2 summed over seeds is chi^2 with the summed
// degrees of freedom, and (ii) the counts pooled over seeds are multinomial with S N particles (this
// one sees a bias common to all seeds, e.g. a wrong D). Both are asserted below their
// 1 - 1e-4 quantile at each of the 5 times: 10 checks, so a correct model fails with probability
// <= 1e-3 (Bonferroni; the times of one run are correlated, which only lowers it). The series of a
// 20 % larger D must be rejected by the pooled statistic at tau = 0.02 and 0.05 (measured 88 and
// 114 against 33.7: the wrong model fails with probability ~0.999 at each).
TEST(RadialDiffusion, CoreReleaseFollowsTheBesselSeries)
{
    // 4 seeds x 5000 particles, dt = 1.25e-3 s: a step of sqrt(2 D dt) = 0.020 R_e, tau = D t/R_e^2 =
    // 1.9e-4 per step; samples every 5 steps (9.7e-4 in tau) up to tau = 0.2.
    const std::vector<const char*> seeds{"3", "4", "5", "6"};
    const std::vector<double> taus{0.01, 0.02, 0.05, 0.1, 0.2};
    const double q = 1.0 - 1e-4;
    std::vector<radial::RadialResults> res;
    double D = 0.0;
    for (const char* seed : seeds) {
        TubeRun run(deck(5000, 0.6, "1.25e-3 s", 1040, 5, seed));
        run.sim->advance(run.sim->total_steps());
        res.push_back(run.ra->accumulator().results());
        D = run.ld->diffusivity_si();
    }
    const double R = 5e-6, Re = R - 50e-9, a = 0.6 * R;
    EXPECT_NEAR(D / 3.784e-12, 1.0, 1e-3); // validation-data.md §5 table
    const int bins = res[0].config.bins;
    for (double want : taus) {
        const long s = std::lround(want * Re * Re / D / res[0].interval);
        ASSERT_LT(s, long(res[0].time.size()));
        const double tau = D * res[0].time[s] / (Re * Re);
        for (double dfac : {1.0, 1.2}) {
            const auto p = radial::core_release_bin_fractions(res[0].r_in, res[0].r_out, a, Re, dfac * tau);
            double sum = 0.0;
            int dof = 0;
            std::string per_seed;
            for (const auto& r : res) {
                const Fit f = fit(r, s, p);
                sum += f.chi2;
                dof += f.dof;
                per_seed += " " + std::to_string(f.chi2).substr(0, 5);
            }
            // Pooled counts of all seeds (S N particles).
            radial::RadialResults pooled = res[0];
            pooled.config.count = 0;
            for (int b = 0; b < bins; ++b) pooled.count[s * bins + b] = 0;
            for (const auto& r : res) {
                pooled.config.count += r.config.count;
                for (int b = 0; b < bins; ++b) pooled.count[s * bins + b] += r.count[s * bins + b];
            }
            const Fit g = fit(pooled, s, p);
            const double qs = chi2_quantile(dof, q), qp = chi2_quantile(g.dof, q);
            std::printf("[ measured ] tau = %.4f, D x %.1f: chi^2 per seed%s; sum %.1f (%d dof, bound %.1f); pooled %.1f "
                        "(%d dof, bound %.1f), worst pooled bin %.2f sigma\n",
                        tau, dfac, per_seed.c_str(), sum, dof, qs, g.chi2, g.dof, qp, g.worst_z);
            if (dfac == 1.0) {
                EXPECT_LT(sum, qs) << "tau = " << tau;
                EXPECT_LT(g.chi2, qp) << "tau = " << tau;
            } else if (want == 0.02 || want == 0.05) {
                // Negative control: the profile of a 20 % larger D is rejected by the pooled statistic
                // (measured 88 and 114 against 33.7: noncentrality ~80-105, a miss ~1e-3 each). The
                // summed one (118, 166 against 76.4) would miss at tau = 0.02 about 2 % of the time:
                // printed, not asserted. Earlier and later the difference is near the counting error.
                EXPECT_GT(g.chi2, qp) << "tau = " << tau;
            }
        }
    }
}

TEST(RadialDiffusion, ConcentrationBecomesUniform)
{
    // Coarser steps (0.055 R_e) to tau = 1: the first Bessel mode has decayed by e^{-14.7}; the
    // uniform state of r < R_e is (area in the bin)/(pi R_e^2) for every bin. Three seeds: the
    // chi^2 summed over seeds (independent multinomial counts) is asserted below its 1 - 1e-4
    // quantile, each seed's worst bin below 4.5 sigma (a correct model fails with probability
    // ~1e-4 + 3 x 10 x 7e-6 = 3e-4). Negative control: early on (tau ~ 0.02) every seed is far
    // from uniform.
    const double Re = 5e-6 - 50e-9;
    double sum = 0.0;
    int dof = 0;
    for (const char* seed : {"3", "4", "5"}) {
        TubeRun run(deck(10000, 0.6, "1e-2 s", 700, 50, seed));
        run.sim->advance(run.sim->total_steps());
        const auto r = run.ra->accumulator().results();
        std::vector<double> p;
        for (int b = 0; b < 10; ++b) {
            const double ro = std::min(r.r_out[b], Re);
            p.push_back((ro * ro - r.r_in[b] * r.r_in[b]) / (Re * Re));
        }
        const long last = long(r.time.size()) - 1;
        const Fit f = fit(r, last, p);
        std::printf("[ measured ] seed %s, tau = %.3f: chi^2 against uniform = %.2f (%d dof), worst bin %.2f sigma\n",
                    seed, run.ld->diffusivity_si() * r.time[last] / (Re * Re), f.chi2, f.dof, f.worst_z);
        sum += f.chi2;
        dof += f.dof;
        EXPECT_LT(f.worst_z, 4.5) << "seed " << seed;
        EXPECT_GT(fit(r, 1, p).chi2, 100.0) << "seed " << seed; // negative control: not yet uniform
    }
    const double q = chi2_quantile(dof, 1.0 - 1e-4);
    std::printf("[ measured ] summed chi^2 = %.2f (%d dof; 1 - 1e-4 quantile %.2f)\n", sum, dof, q);
    EXPECT_LT(sum, q);
}

TEST(RadialDiffusion, RadialDiffusivityIsBrownianInEveryBin)
{
    // Equilibrium (uniform to 0.9899 R ~ R_e), Dt = dt = 1e-5 s: sigma = sqrt(2 D Dt) = 8.7 nm, 200
    // origins of 2e4 particles, 10 blocks of 20 origins (independent increments: blocks are independent).
    // Three seeds; each bin's z (a t_9 per seed) averaged over the seeds, times sqrt(3), is close to
    // normal: |.| < 5 per bin (p ~ 6e-7 x 10 bins), and the summed z^2 over seeds and bins below 150.
    const double R = 5e-6, Re = R - 50e-9;
    std::vector<double> zsum(10, 0.0), drr9;
    double chi2 = 0.0, zbulk = 0.0, dev9 = 0.0, err9 = 0.0;
    const char* seeds[] = {"3", "4", "5"};
    for (const char* seed : seeds) {
        TubeRun run(deck(20000, 0.9899, "1e-5 s", 201, 1, seed));
        run.sim->advance(run.sim->total_steps());
        const auto r = run.ra->accumulator().results();
        const double D = run.ld->diffusivity_si();
        const double sigma = std::sqrt(2.0 * D * r.dt);
        // Reflection deficit of the MSD per unit wall length for a uniform density c: c (2/3) sqrt(2/pi) sigma^3
        // (flat wall, first order in sigma/R); relative to the bin's c A sigma^2: (2/3) sqrt(2/pi) sigma P / A.
        const double k = 2.0 / 3.0 * std::sqrt(2.0 / 3.14159265358979323846) * sigma * 2.0 * 3.14159265358979323846 * Re;
        const double wall_bias = k / (3.14159265358979323846 * (Re * Re - r.r_in[9] * r.r_in[9]));
        const double bulk_bias = k / (3.14159265358979323846 * Re * Re);
        for (int b = 0; b < 10; ++b) {
            const double expect = D * (b == 9 ? 1.0 - wall_bias : 1.0);
            const double z = (r.drr[b] - expect) / r.drr_err[b];
            zsum[b] += z;
            chi2 += z * z;
            std::printf("[ measured ] seed %s bin %d: D_rr/D_B = %.4f +- %.4f (expected %.4f, %+.2f sigma, %ld samples)\n",
                        seed, b, r.drr[b] / D, r.drr_err[b] / D, expect / D, z, r.drr_samples[b]);
        }
        zbulk += (r.bulk_avg - D * (1.0 - bulk_bias)) / r.bulk_err;
        std::printf("[ measured ] seed %s: bulk <D_rr>/D_B = %.5f +- %.5f (expected %.5f); wall bin deficit expected %.4f\n",
                    seed, r.bulk_avg / D, r.bulk_err / D, 1.0 - bulk_bias, wall_bias);
        dev9 += (r.drr[9] - D) / D;
        err9 += r.drr_err[9] * r.drr_err[9] / (D * D);
    }
    const double n = 3.0;
    for (int b = 0; b < 10; ++b) EXPECT_LT(std::abs(zsum[b] / std::sqrt(n)), 5.0) << "bin " << b;
    // 30 squared t_9 (variance 9/7 each): mean 38.6, sd ~14; 150 is ~8 sd above.
    EXPECT_LT(chi2, 150.0);
    EXPECT_LT(std::abs(zbulk / std::sqrt(n)), 5.0);
    // The wall deficit is resolved: D_B without it is more than 5 sigma off in the wall bin (pooled).
    const double z9 = (dev9 / n) / (std::sqrt(err9) / n);
    std::printf("[ measured ] wall bin against D_B without the deficit: %.2f sigma (pooled over seeds)\n", z9);
    EXPECT_GT(std::abs(z9), 5.0);
}

// Long version (not in CI; 1e9 particle steps, 230 s on 2 shared threads): 1e5 particles, steps of
// 0.010 R_e (dt = 3.2e-4 s), tau to 0.5 -- run with
//   build/tests/test_radial_diffusion --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_*'
TEST(RadialDiffusion, DISABLED_LongCoreReleaseFollowsTheBesselSeries)
{
    TubeRun run(deck(100000, 0.6, "3.2e-4 s", 10125, 20));
    run.sim->advance(run.sim->total_steps());
    const auto r = run.ra->accumulator().results();
    const double D = run.ld->diffusivity_si(), R = 5e-6, Re = R - 50e-9, a = 0.6 * R;
    for (double want : {0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5}) {
        const long s = std::lround(want * Re * Re / D / r.interval);
        if (s >= long(r.time.size())) break;
        const double tau = D * r.time[s] / (Re * Re);
        const Fit f = fit(r, s, radial::core_release_bin_fractions(r.r_in, r.r_out, a, Re, tau));
        std::printf("[ measured ] long: tau = %.4f: chi^2 = %6.2f (%d dof), worst bin %.2f sigma\n", tau, f.chi2, f.dof,
                    f.worst_z);
        EXPECT_LT(f.chi2, chi2_999[f.dof]) << "tau = " << tau;
    }
}

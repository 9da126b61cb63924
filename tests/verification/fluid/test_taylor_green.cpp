// hemoscale — tests/verification/fluid/test_taylor_green.cpp
/*! Decay of the 2D Taylor-Green vortex u = U sin(kx) cos(ky), v = -U cos(kx) sin(ky) in a periodic box.
 *
 *  Requirement: the vortex amplitude decays as exp(-2 nu k^2 t) (energy as exp(-4 nu k^2 t)); nu_eff,
 *  fitted by least squares to the log of the amplitude of the velocity mode, equals
 *  (tau - 1/2)/3 within 1 % at k = 2 pi / 32, and its error converges at second order in k at fixed
 *  tau (validation-data.md, Taylor-Green section): every local order between N = 16, 32, 64, 128 in
 *  (1.8, 2.3) -- measured BGK 2.00, 2.00, 2.00 and TRT 2.19, 2.06, 1.98 (TRT's k^2 coefficient at
 *  Lambda = 3/16 is a tenth of BGK's, so its k^4 term shows at N = 16).
 *  U is fixed and small (1e-3, Ma = 1.7e-3) rather than scaled with k: under diffusive scaling from
 *  U = 0.04 at N = 16 the compressibility error (~Ma^2, with acoustic waves of wavevector (k, k)
 *  projecting on the measured mode) made the local orders irregular (BGK 2.44, 1.48, 1.98, 2.43; TRT
 *  0.98, 3.50, 2.11, 0.59 for N = 16 ... 256), so these resolutions were not in the asymptotic range
 *  of the viscous error; at fixed small U they are.
 */
#include "lbm_harness.hpp"

#include "modules/fluid_lbm/d3q19.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::fluid_lbm;
using namespace hemoscale::test;

namespace {

/// Amplitude of the mode sin(kx) cos(ky) in u_x (projection; acoustic modes do not project on it).
double amplitude(AALattice& lat, long N, double k)
{
    const auto m = macro(lat, {0, 0, 0});
    double a = 0.0, n = 0.0;
    for (long j = 0; j < N; ++j)
        for (long i = 0; i < N; ++i) {
            const double b = std::sin(k * i) * std::cos(k * j);
            a += m.ux(i, j, 0) * b;
            n += b * b;
        }
    return a / n;
}

/// Relative error of the fitted viscosity for an N x N vortex.
double nu_error(long N, const Collision& c)
{
    const Domain d = Domain::make(Shape::Box, 1.0, N, 1, N); // x: N, y: N, z: 1
    AALattice lat(d, 1.0);
    const double k = 2.0 * pi / N, U = 1e-3; // fixed: see the header
    const double tau = 1.0 / c.omega_plus;
    for (long j = 0; j < N; ++j)
        for (long i = 0; i < N; ++i) {
            const double x = i, y = j;
            const double ux = U * std::sin(k * x) * std::cos(k * y), uy = -U * std::cos(k * x) * std::sin(k * y);
            const double p = -0.25 * U * U * (std::cos(2 * k * x) + std::cos(2 * k * y)); // rho0 = 1
            double f[Q];
            // Equilibrium plus the Chapman-Enskog non-equilibrium part -3 tau w rho e_a e_b d_a u_b,
            // so that no acoustic transient is launched.
            const double s = U * k * std::cos(k * x) * std::cos(k * y);
            for (int q = 0; q < Q; ++q)
                f[q] = equilibrium(q, 1.0 + 3.0 * p, ux, uy, 0.0) - 3.0 * tau * w[q] * s * (cx[q] * cx[q] - cy[q] * cy[q]);
            lat.set_populations(i, j, 0, f);
        }
    const double nu = (1.0 / c.omega_plus - 0.5) / 3.0;
    const double tdecay = 1.0 / (4.0 * nu * k * k);       // e-folding time of the energy
    long t1 = long(0.2 * tdecay), t2 = long(1.2 * tdecay); // skip the initial non-equilibrium transient
    t1 += t1 % 2;
    t2 += t2 % 2;
    for (long s = 0; s < t1; ++s) lat.step(c, {0, 0, 0}, {});
    // Least-squares slope of ln A(t) over 20 samples in [t1, t2].
    const long samples = 20, stride = 2 * std::max(1L, (t2 - t1) / (2 * samples));
    std::vector<double> ts, ls;
    for (long s = t1, t = t1;; ++s) {
        if ((s - t1) % stride == 0) {
            ts.push_back(double(t));
            ls.push_back(std::log(amplitude(lat, N, k)));
            if (long(ts.size()) == samples) break;
        }
        lat.step(c, {0, 0, 0}, {});
        ++t;
    }
    double st = 0, sl = 0, stt = 0, stl = 0;
    const double n = double(ts.size());
    for (std::size_t i = 0; i < ts.size(); ++i) {
        st += ts[i];
        sl += ls[i];
        stt += ts[i] * ts[i];
        stl += ts[i] * ls[i];
    }
    const double slope = (n * stl - st * sl) / (n * stt - st * st);
    const double nu_eff = -slope / (2.0 * k * k);
    return nu_eff / nu - 1.0;
}

} // namespace

TEST(TaylorGreen, ViscosityWithinOnePercentAndSecondOrder)
{
    FILE* csv = std::fopen("taylor_green.csv", "w"); // for tools/plot_convergence.py
    if (csv) std::fprintf(csv, "collision,N,nu_error\n");
    for (const auto& [name, c] : {std::pair<const char*, Collision>{"bgk", Collision::bgk(0.8)},
                                  {"trt", Collision::trt(0.8, 3.0 / 16.0)}}) {
        const std::vector<double> Ns{16, 32, 64, 128};
        std::vector<double> err;
        for (double N : Ns) {
            const double e = nu_error(long(N), c);
            err.push_back(std::abs(e));
            std::printf("[ measured ] %s N = %2.0f: nu_eff/nu - 1 = %+.3e\n", name, N, e);
            if (csv) std::fprintf(csv, "%s,%.0f,%.6e\n", name, N, e);
        }
        EXPECT_LT(err[1], 0.01) << name; // the 1 % at k = 2 pi/32
        for (std::size_t i = 1; i < Ns.size(); ++i) {
            const double order = std::log(err[i - 1] / err[i]) / std::log(Ns[i] / Ns[i - 1]);
            std::printf("[ measured ] %s local order %.0f -> %.0f: %.2f\n", name, Ns[i - 1], Ns[i], order);
            EXPECT_GT(order, 1.8) << name << " N = " << Ns[i]; // second order (band: header)
            EXPECT_LT(order, 2.3) << name << " N = " << Ns[i];
        }
    }
    if (csv) std::fclose(csv);
}

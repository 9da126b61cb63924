// hemoscale — tests/verification/fluid/test_viscosity_layers.cpp
/*! Two-layer channel flow with a viscosity jump (per-node viscosity, AALattice::set_viscosity):
 *  the nodes j = 1..J carry nu_1 = lambda nu, the nodes J+1..H nu_2 = nu.
 *  \verbatim
 *    y = +h  ==============  wall (moving at U for Couette)
 *              nu_2 = nu         nodes J+1..H
 *    y_i     - - - - - - - -  interface: half-way between node J and node J+1
 *              nu_1 = lambda nu  nodes 1..J
 *    y = -h  ==============  wall at rest      (h = H/2, half-way bounce-back)
 *  \endverbatim
 *  Analytic profile (continuous u and shear stress nu du/dy at y_i):
 *  - Couette: the stress s is uniform, u = s (y + h)/nu_1 below y_i, u_i + s (y - y_i)/nu_2 above.
 *  - Poiseuille (force density F, walls at rest): s = -F (y - y0), u = int_{-h}^y s/nu, with y0 from
 *    u(h) = 0: y0 = (y_i^2 - h^2)/2 (1/nu_1 - 1/nu_2) / ((y_i + h)/nu_1 + (h - y_i)/nu_2).
 *
 *  Interface position, derived (docs/fluid.md): in steady shear flow the post-collision stress
 *  (1 - omega_n/2) Pi_xy^neq is uniform across nodes, and the velocity difference over the link
 *  j -> j+1 is that stress times (1/(2 nu_j) + 1/(2 nu_j+1)): each half-link carries its own node's
 *  viscosity, i.e. the interface sits half-way between the last node of one layer and the first of
 *  the other, as the half-way walls do. Couette flow is then exact to round-off for BGK and TRT; TRT
 *  with the same Lambda = 3/16 on every node (the fluid keeps Lambda fixed) also keeps the
 *  two-layer parabolas exact; BGK, whose Lambda = (tau_n - 1/2)^2 differs between the layers, is
 *  second order: its error falls as 1/H^2 (measured order asserted).
 *
 *  Negative controls: the same runs with the ratio ignored (uniform viscosity), and the analytic
 *  profile with the interface on node J instead of half a spacing above it, both fail the
 *  assertions that the two-layer runs pass.
 */
#include "lbm_harness.hpp"

#include "core/error.hpp"
#include "modules/fluid_lbm/d3q19.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace hemoscale;
using namespace hemoscale::fluid_lbm;
using namespace hemoscale::test;

namespace {

struct Layers {
    double lambda;      ///< viscosity ratio of the lower layer
    long H, J;          ///< fluid nodes across, nodes in the lower layer
    double nu;          ///< upper layer (base) lattice viscosity
    double y_i(double shift) const { return -0.5 * H + J + shift; }  ///< interface (shift 0: half-way)
};

/// The analytic two-layer profile at y; shift moves the interface (0: half-way between J and J+1).
double exact(const Layers& L, bool couette, double U, double F, double y, double shift = 0.0)
{
    const double h = 0.5 * L.H, yi = L.y_i(shift), n1 = L.lambda * L.nu, n2 = L.nu;
    if (couette) {
        const double s = U / ((yi + h) / n1 + (h - yi) / n2);
        return y < yi ? s * (y + h) / n1 : s * (yi + h) / n1 + s * (y - yi) / n2;
    }
    const double y0 = 0.5 * (yi * yi - h * h) * (1.0 / n1 - 1.0 / n2) / ((yi + h) / n1 + (h - yi) / n2);
    auto part = [&](double a, double b, double nu) { return -F / nu * (0.5 * (b * b - a * a) - y0 * (b - a)); };
    return y < yi ? part(-h, y, n1) : part(-h, yi, n1) + part(yi, y, n2);
}

struct Profile {
    std::vector<double> u;  ///< u_x at nodes j = 1..H (index j - 1)
    double umax = 0.0;      ///< largest analytic |u| (the scale of the errors)
};

/// Steady two-layer flow on the lattice; `use_ratio` false runs the uniform fluid (negative control).
Profile steady(const Collision& c, double tau, double lambda_trt, const Layers& L, bool couette, double U, double F,
               bool use_ratio = true, double efolds = 30.0)
{
    const Domain d = Domain::make(Shape::Channel, 1.0, 2, 2, double(L.H));
    AALattice lat(d, 1.0);
    const auto n = lat.n();
    NodeViscosity v;
    v.ratio = ScalarView("ratio", n[0] * n[1] * n[2]);
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j)
            for (long i = 0; i < n[0]; ++i) v.ratio((k * n[1] + j) * n[0] + i) = (j >= 1 && j <= L.J) ? L.lambda : 1.0;
    v.version = 1;
    if (use_ratio) lat.set_viscosity(&v, tau, lambda_trt);
    if (couette) lat.set_wall_velocity([&](long, long j, long) { return std::array<double, 3>{j > L.H ? U : 0.0, 0.0, 0.0}; });
    // The slowest mode decays as exp(-nu_min (pi/H)^2 t) (or faster): 30 e-folds take it below
    // 1e-13 of the start, under the round-off assertions' 1e-11.
    const double nu_min = std::min(L.nu, L.lambda * L.nu);
    long steps = long(efolds / (nu_min * (pi / L.H) * (pi / L.H)));
    steps += steps % 2;
    const std::array<double, 3> bf{couette ? 0.0 : F, 0, 0};
    for (long s = 0; s < steps; ++s) lat.step(c, bf, {});
    const auto m = macro(lat, bf);
    Profile r;
    for (long j = 1; j <= L.H; ++j) {
        r.u.push_back(m.ux(0, j, 0));
        const double y = d.position(0, j, 0)[1];
        r.umax = std::max(r.umax, std::abs(exact(L, couette, U, F, y)));
    }
    return r;
}

/// max_j |u_num - u_exact| / u_max against the analytic profile with the interface shifted by `shift`.
double deviation(const Profile& r, const Layers& L, bool couette, double U, double F, double shift = 0.0)
{
    double worst = 0.0;
    for (long j = 1; j <= L.H; ++j) {
        const double y = -0.5 * (L.H + 1) + j; // node j's position (walls at +-H/2)
        worst = std::max(worst, std::abs(r.u[j - 1] - exact(L, couette, U, F, y, shift)) / r.umax);
    }
    return worst;
}

constexpr double roundoff = 1e-11; // of u_max: sums of 19 O(1) terms over ~1e4-1e5 steps (as test_channel)

} // namespace

TEST(ViscosityLayers, CouetteIsExactWithTheInterfaceHalfWayForBgkAndTrt)
{
    const double U = 0.01;
    for (double lambda : {5.0, 0.2}) {
        for (const bool trt : {false, true}) {
            const double tau = 0.8, Lam = 3.0 / 16.0;
            const Collision c = trt ? Collision::trt(tau, Lam) : Collision::bgk(tau);
            const Layers L{lambda, 8, 3, (tau - 0.5) / 3.0};
            const Profile r = steady(c, tau, trt ? Lam : 0.0, L, true, U, 0.0);
            const double dev = deviation(r, L, true, U, 0.0);
            EXPECT_LT(dev, roundoff) << "lambda " << lambda << (trt ? " trt" : " bgk");
            // Negative controls: interface on node J, and the ratio ignored.
            const double dev_node = deviation(r, L, true, U, 0.0, -0.5);
            // (10 e-folds leave 5e-5 of the start: enough to show a deviation of several percent)
            const double dev_uniform = deviation(steady(c, tau, 0.0, L, true, U, 0.0, false, 10.0), L, true, U, 0.0);
            EXPECT_GT(dev_node, 100 * roundoff) << "the test must resolve the interface position";
            EXPECT_GT(dev_uniform, 0.05) << "the uniform fluid must fail";
            std::printf("[ measured ] Couette lambda %.1f %s: dev %.2e; interface on node J %.2e; ratio ignored %.2e\n",
                        lambda, trt ? "trt" : "bgk", dev, dev_node, dev_uniform);
        }
    }
}

TEST(ViscosityLayers, PoiseuilleTrtWithFixedLambdaIsExact)
{
    const double tau = 0.8, Lam = 3.0 / 16.0;
    const Collision c = Collision::trt(tau, Lam);
    for (double lambda : {5.0, 0.2}) {
        const Layers L{lambda, 8, 3, (tau - 0.5) / 3.0};
        const double F = 4e-5;
        const Profile r = steady(c, tau, Lam, L, false, 0.0, F);
        const double dev = deviation(r, L, false, 0.0, F);
        EXPECT_LT(dev, roundoff) << "lambda " << lambda;
        const double dev_node = deviation(r, L, false, 0.0, F, -0.5);
        const double dev_uniform = deviation(steady(c, tau, Lam, L, false, 0.0, F, false, 10.0), L, false, 0.0, F);
        EXPECT_GT(dev_node, 100 * roundoff);
        EXPECT_GT(dev_uniform, 0.05);
        std::printf("[ measured ] Poiseuille TRT lambda %.1f: dev %.2e; interface on node J %.2e; ratio ignored %.2e\n",
                    lambda, dev, dev_node, dev_uniform);
    }
}

TEST(ViscosityLayers, PoiseuilleBgkConvergesAtSecondOrder)
{
    // BGK: Lambda_n = (tau_n - 1/2)^2 differs between the layers, so the wall slips differ: an error
    // O(F/nu) against u_max = O(F H^2/nu), i.e. second order in 1/H. Asserted: the observed order
    // over H = 8, 12, 16 (same fractions: the lower layer 3/8 of the channel) is at least 1.8, and
    // the error at H = 16 below 2 % of u_max.
    const double tau = 0.8;
    const Collision c = Collision::bgk(tau);
    for (double lambda : {5.0, 0.2}) {
        std::vector<double> N, err;
        for (long H : {8L, 12L, 16L}) {
            const Layers L{lambda, H, 3 * H / 8, (tau - 0.5) / 3.0};
            const double F = 1e-3 / (H * H); // u_max ~ 1e-3 / nu: the same Mach number at every H
            // 20 e-folds: the start is below 2e-9 of u_max, far under the errors measured (> 5e-3).
            const Profile r = steady(c, tau, 0.0, L, false, 0.0, F, true, 20.0);
            N.push_back(double(H));
            err.push_back(deviation(r, L, false, 0.0, F));
            std::printf("[ measured ] Poiseuille BGK lambda %.1f H %ld: dev %.3e\n", lambda, H, err.back());
        }
        const double order = observed_order(N, err);
        std::printf("[ measured ] Poiseuille BGK lambda %.1f: observed order %.3f\n", lambda, order);
        EXPECT_GT(order, 1.8) << "lambda " << lambda;
        EXPECT_LT(err.back(), 0.02) << "lambda " << lambda;
    }
}

TEST(ViscosityLayers, RatiosOutsideTheStableRangeAreRefused)
{
    const Domain d = Domain::make(Shape::Channel, 1.0, 2, 2, 8);
    const auto tb_bgk = AALattice::tau_bounds(0.0), tb_trt = AALattice::tau_bounds(3.0 / 16.0);
    EXPECT_DOUBLE_EQ(tb_bgk[0], 0.51);
    EXPECT_DOUBLE_EQ(tb_bgk[1], 3.0);
    EXPECT_DOUBLE_EQ(tb_trt[1], 0.5 + 3.0 / 16.0 / 0.01);
    struct Case {
        double ratio;
        bool trt;
        const char* bound;  ///< expected in the message
    };
    // tau = 0.8: ratio 0.02 gives tau_n 0.506 < 0.51; BGK ratio 9 gives 3.2 > 3; TRT ratio 70 gives 21.5.
    for (const Case& k : {Case{0.02, false, "below the bound 0.51"}, Case{0.0, true, "below the bound 0.51"},
                          Case{-1.0, false, "below the bound 0.51"}, Case{std::nan(""), true, "below the bound 0.51"},
                          Case{9.0, false, "above the bound 3:"}, Case{70.0, true, "above the bound 19.25:"}}) {
        AALattice lat(d, 1.0);
        const auto n = lat.n();
        NodeViscosity v;
        v.ratio = ScalarView("ratio", n[0] * n[1] * n[2]);
        Kokkos::deep_copy(v.ratio, 1.0);
        v.ratio(lat.n()[0] * 3) = k.ratio; // node (0, 3, 0), a fluid node
        const double tau = 0.8;
        const Collision c = k.trt ? Collision::trt(tau, 3.0 / 16.0) : Collision::bgk(tau);
        lat.set_viscosity(&v, tau, k.trt ? 3.0 / 16.0 : 0.0);
        try {
            lat.step(c, {0, 0, 0}, {});
            ADD_FAILURE() << "ratio " << k.ratio << " was accepted";
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(k.bound), std::string::npos) << msg;
            EXPECT_NE(msg.find("node (0, 3, 0)"), std::string::npos) << msg;
        }
    }
    // In range: accepted (ratio 5 and 0.2 at tau 0.8 give 2.0 and 0.56).
    for (double ratio : {5.0, 0.2}) {
        AALattice lat(d, 1.0);
        const auto n = lat.n();
        NodeViscosity v;
        v.ratio = ScalarView("ratio", n[0] * n[1] * n[2]);
        Kokkos::deep_copy(v.ratio, ratio);
        lat.set_viscosity(&v, 0.8, 0.0);
        EXPECT_NO_THROW(lat.step(Collision::bgk(0.8), {0, 0, 0}, {}));
    }
}

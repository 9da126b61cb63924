// hemoscale — tests/verification/fluid_membrane/test_capsule_shear.cpp
/*! A spherical spectrin-link capsule in simple shear between moving walls, coupled to the plasma by
 *  the paper's link bounce-back (issue 14; docs/fluid-membrane.md, "Capsule in shear"). Radius
 *  R = 8 lattice spacings (642 vertices, edges ~1.2 dx as the paper's RBC mesh at dx = 0.5 um),
 *  viscosity ratio 1, Re = gamma R^2/nu = 0.14, the fluid started in the walls' Couette profile.
 *
 *  1. Small deformation (Ca = 0.002, D ~ 0.0045): the Taylor deformation D = (L - B)/(L + B) of the
 *     enclosed volume's shear-plane inertia tensor against Barthes-Biesel & Rallison (1981),
 *     D = (5/4) Ca (2 + nu_s)/(1 + nu_s), with nu_s = (K - mu0)/(K + mu0) from this membrane's
 *     moduli; the wall and periodic-image correction removed by extrapolating two box sizes in
 *     (R/H)^3. The same runs: the capsule rotates at gamma/2 (Jeffery 1922).
 *  2. The Poisson ratio enters as the theory says: raising the local area modulus from ~0 to
 *     8 mu0 lowers D by the theory's factor (negative control for 1: a model in which the area
 *     modulus did not act, or acted globally only, would give a ratio of 1).
 *  3. Moderate deformation (G = Ca/3 = 0.0125, D ~ 0.08): against Doddi & Bagchi 2008's
 *     neo-Hookean capsule, and ALD against IBM (4-point kernel) on the same scene.
 *  4. Viscosity ratio 5 (tau = 3 inside): the small deformation and the rotation as at lambda 1
 *     (first-order theory), the transient slower (the control that the ratio acts).
 */
#include "capsule_shape.hpp"
#include "tests/support/scene.hpp"

#include "coupling/fluid_membrane/fluid_membrane.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace hemoscale;

namespace {

constexpr double kDx = 0.5e-6;      // m
constexpr double kRadius = 8.0;     // lattice spacings
constexpr double kGamma = 1e4;      // 1/s
constexpr double kMu = 1.2e-3;      // Pa s (the scene's plasma)

struct CapsuleResult {
    double D = 0.0;      ///< Taylor deformation, mean over the last third of the run
    double omega = 0.0;  ///< rotation rate about z over gamma (Jeffery: -1/2, clockwise for u_x = gamma y)
    double volume_drift = 0.0;
    double inside_density = 0.0;  ///< mean density of the nodes flagged inside, minus 1, at the end
    double angle = 0.0;           ///< inclination of the long axis to the flow (deg), mean over the last third
    double area_change = 0.0;     ///< membrane area at the end over the start, minus 1
};

double mesh_area(const SurfaceMesh& m)
{
    double A = 0.0;
    for (long t = 0; t < m.nt; ++t) {
        double a[3], b[3];
        for (int k = 0; k < 3; ++k) {
            a[k] = m.x(m.tri(t, 1), k) - m.x(m.tri(t, 0), k);
            b[k] = m.x(m.tri(t, 2), k) - m.x(m.tri(t, 0), k);
        }
        const double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
        A += 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    }
    return A;
}

/// A capsule of capillary number Ca = mu gamma R / G_s in a cubic box of `box` spacings (channel:
/// walls at y = +-box/2), `steps` steps, with `membrane_extra` deck lines for the membrane.
CapsuleResult run_capsule(int box, double Ca, const std::string& membrane_extra, long steps,
                          const std::string& method = "ald", bool print_series = false, int vertices = 642,
                          const std::string& coupling_extra = "")
{
    const double L = box * kDx * 1e6;               // um
    const double Gs = kMu * kGamma * kRadius * kDx / Ca;  // N/m
    const double U = kGamma * box * kDx / 2.0;      // m/s
    char deck[2048];
    std::snprintf(deck, sizeof deck, R"(
scene: {name: capsule_shear_test}
domain: {shape: channel, length: %g um, height: %g um, width: %g um, dx: 0.5 um}
time: {steps: %ld}
modules:
  fluid:
    type: fluid_lbm
    walls: {top_velocity: %.10g m/s, bottom_velocity: %.10g m/s}
  cells:
    type: membrane_sl
    mesh: {shape: sphere, radius: %g um, vertices: %d}
    cells: {centres: [%g, 0, %g]}
    shear_modulus: %.10g uN/m
%s
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: %s%s}
output: {snapshots: 0, series: 0, checkpoints: 0}
)",
                  L, L, L, steps, U, -U, kRadius * kDx * 1e6, vertices, L / 2, L / 2, Gs * 1e6, membrane_extra.c_str(), method.c_str(),
                  coupling_extra.c_str());
    test_support::SceneRun r(deck, "hemoscale_capsule_shear");
    const double dt = r.sim->units().dt();
    test_support::start_in_shear(r, U * dt / kDx);
    auto* m = r.module<membrane_sl::MembraneSL>("cells");
    const double V0 = test::volume_moments(m->mesh(), 0).volume, A0 = mesh_area(m->mesh());
    CapsuleResult out;
    const long chunk = 10, start_avg = steps - steps / 3;
    int samples = 0;
    for (long s = 0; s < steps; s += chunk) {
        r.sim->advance(chunk);
        if (print_series && (s + chunk) % (steps / 20) == 0) {
            const test::Taylor tay = test::taylor_deformation(m->mesh(), 0);
            std::printf("[ series ] gamma t %.3f  D %.5f  angle %.2f deg  Omega/gamma %.4f  area %+.3f %%  volume %+.2e  "
                        "roughness %.4f dx\n",
                        (s + chunk) * kGamma * dt, tay.D, tay.angle * 180.0 / M_PI,
                        test::angular_velocity(m->mesh(), 0)[2] / (kGamma * dt), 100 * (mesh_area(m->mesh()) / A0 - 1.0),
                        test::volume_moments(m->mesh(), 0).volume / V0 - 1.0, test::mesh_roughness(m->mesh(), 0));
        }
        if (s + chunk <= start_avg) continue;
        const test::Taylor tay = test::taylor_deformation(m->mesh(), 0);
        out.D += tay.D;
        out.angle += tay.angle * 180.0 / M_PI;
        out.omega += test::angular_velocity(m->mesh(), 0)[2] / (kGamma * dt);
        ++samples;
    }
    out.D /= samples;
    out.omega /= samples;
    out.angle /= samples;
    out.area_change = mesh_area(m->mesh()) / A0 - 1.0;
    out.volume_drift = test::volume_moments(m->mesh(), 0).volume / V0 - 1.0;
    // The fluid inside the cell (swept nodes keep their populations and change side): its mean
    // density, from the coupler's inside flags (collective).
    if (method == "ald") {
        r.module<fluid_lbm::FluidLBM>("fluid")->update_macroscopic();
        auto* c = r.module<coupling::FluidMembrane>("coupling");
        out.inside_density = c->inside_mass()[0] / double(c->inside_nodes()[0]) - 1.0;
    }
    return out;
}

/// Barthes-Biesel & Rallison 1981, viscosity ratio 1: D = (5/4) Ca (2 + nu_s)/(1 + nu_s).
double bbr_slope(double mu0, double K)
{
    const double nu = (K - mu0) / (K + mu0);
    return 1.25 * (2.0 + nu) / (1.0 + nu);
}

// 700 steps = gamma t 0.41: the start (membrane at rest in the developed shear) rings down within
// ~350 steps (measured: D within 0.3 % of its later value from step 450); mean over the last third.
constexpr long kSteps = 700;
constexpr double kCa = 0.002;
// Local area modulus of the default runs, stated in the deck: the network's own K = 2 mu0 dominates.
const std::string kKd = "    local_area_modulus: 2.84 uN/m\n";

} // namespace

TEST(CapsuleShear, SmallDeformationMatchesBarthesBieselRallisonAndRotatesAtHalfTheShearRate)
{
    const double mu0 = kMu * kGamma * kRadius * kDx / kCa;  // G_s = 24 mN/m
    // K for a local (Poisson) deformation: the network's 2 mu0 plus the local area term k_d. The
    // global area term k_a (A - A0)^2/(2 A0) acts only on the total area, which a first-order
    // (P2) deformation at fixed volume leaves unchanged: it does not enter nu_s.
    const double K = 2.0 * mu0 + 2.84e-6;
    const double theory = bbr_slope(mu0, K);  // nu_s = 0.333: D/Ca = 2.188
    const int boxes[2] = {48, 56};
    CapsuleResult res[2];
    for (int b = 0; b < 2; ++b) {
        res[b] = run_capsule(boxes[b], kCa, kKd, kSteps);
        std::printf("[ measured ] box %d^3 (2R/H = %.3f): D/Ca = %.4f (BB&R %.4f, %+.2f %%), Omega/gamma = %.4f, "
                    "volume drift %.2e, inside density - 1 = %.2e\n",
                    boxes[b], 2 * kRadius / boxes[b], res[b].D / kCa, theory, 100 * (res[b].D / kCa / theory - 1),
                    res[b].omega, res[b].volume_drift, res[b].inside_density);
        // Jeffery 1922: a torque-free sphere in simple shear rotates at gamma/2. Measured -0.499 and
        // -0.501 (the walls at 2R/H <= 1/3 slow it by < 0.5 %); 2 % is the issue's bound at R >= 8.
        EXPECT_NEAR(res[b].omega, -0.5, 0.01) << "box " << boxes[b];
        // The cell's fluid is its volume: the vertex volume stays put (measured < 1e-4).
        EXPECT_LT(std::abs(res[b].volume_drift), 1e-3);
        // The mass inside: the bounce-back moves 6 w c.u_w per link pair across the membrane, the
        // swept nodes carry theirs; for this nearly rigid capsule the inside density stays within
        // 1e-4 of the outside's (measured ~5e-6 over 700 steps; at tau = 3 the soft capsule's rises
        // 100 times faster, docs/fluid-membrane.md).
        EXPECT_LT(std::abs(res[b].inside_density), 1e-4);
    }
    // Walls and periodic images raise D by ~ (R/H)^3 (the leading image correction of a force-free
    // particle between walls, Shapira & Haber 1990): extrapolate the two boxes to H -> infinity.
    const double x0 = std::pow(2 * kRadius / boxes[0], 3), x1 = std::pow(2 * kRadius / boxes[1], 3);
    const double D_inf = (res[1].D * x0 - res[0].D * x1) / (x0 - x1);
    std::printf("[ measured ] extrapolated D/Ca = %.4f against BB&R %.4f (nu_s = %.3f): %+.2f %%\n", D_inf / kCa, theory,
                (K - mu0) / (K + mu0), 100 * (D_inf / kCa / theory - 1));
    // 4 %: the half-way links place the surface within +-1/2 dx (the hydrodynamic radius, which
    // enters Ca linearly, to ~2 % at R = 8); the 642-vertex network's modulus to ~1-2 % of the
    // continuum's; the box correction itself is < 1 % between the boxes (measured 0.7 %).
    EXPECT_NEAR(D_inf / kCa / theory, 1.0, 0.04);
    // The larger box alone, without the extrapolation: within 5 %.
    EXPECT_NEAR(res[1].D / kCa / theory, 1.0, 0.05);
    // The correction has the expected sign (closer walls deform more).
    EXPECT_GT(res[0].D, res[1].D);
}

TEST(CapsuleShear, ViscosityRatioFiveLeavesTheSmallDeformationAndTheRotation)
{
    // Barthes-Biesel & Rallison 1981: at first order in Ca the steady deformation of an initially
    // spherical capsule, D = (5/4) Ca (2 + nu_s)/(1 + nu_s), and its membrane's rotation at gamma/2
    // (rigid at zeroth order) do not depend on the internal viscosity; lambda enters the
    // transient and the second order. The physiological lambda = 5 puts tau = 3 inside the cell
    // (plasma tau = 1), where the link bounce-back was seen to leak mass into a soft capsule
    // (docs/fluid-membrane.md): the volume and the inside density are checked as well.
    const CapsuleResult one = run_capsule(48, kCa, kKd, kSteps);
    const CapsuleResult five = run_capsule(48, kCa, kKd, kSteps, "ald", false, 642, ", viscosity_ratio: 5");
    std::printf("[ measured ] lambda 5 against 1: D %.5f / %.5f (%+.2f %%), Omega/gamma %.4f / %.4f, volume %+.2e / %+.2e, "
                "inside density - 1 %.2e / %.2e\n",
                five.D, one.D, 100 * (five.D / one.D - 1), five.omega, one.omega, five.volume_drift, one.volume_drift,
                five.inside_density, one.inside_density);
    // 3 %: the second-order terms at D ~ 0.0045 (the inclination's O(Ca) shift, which depends on
    // lambda, changes the measured D by O(Ca^2)/D ~ 0.5 %) and the longer ring-down inside (the
    // mean over the last third starts at gamma t 0.27)
    EXPECT_NEAR(five.D / one.D, 1.0, 0.03);
    EXPECT_NEAR(five.omega, -0.5, 0.01); // as at lambda 1 (Jeffery 1922), within the walls' 0.5 %
    EXPECT_LT(std::abs(five.volume_drift), 1e-3);
    EXPECT_LT(std::abs(five.inside_density), 1e-4);
    // Negative control (the ratio acts): the transient. The capsule starts at rest in the developed
    // shear and its deformation overshoots before it rings down; a more viscous interior resists
    // the deformation rate (BB&R's relaxation time grows with lambda), so early on D lags. Measured
    // over steps 40-60: 0.00498 against 0.00700 (-29 %; -20 % at steps 20-30, -30 % at 80-120).
    const CapsuleResult early1 = run_capsule(48, kCa, kKd, 60);
    const CapsuleResult early5 = run_capsule(48, kCa, kKd, 60, "ald", false, 642, ", viscosity_ratio: 5");
    std::printf("[ measured ] steps 40-60: D %.5f (lambda 5) / %.5f (lambda 1)\n", early5.D, early1.D);
    EXPECT_LT(early5.D, 0.9 * early1.D);
}

TEST(CapsuleShear, AreaModulusLowersTheDeformationAsThePoissonRatioPredicts)
{
    const double mu0 = kMu * kGamma * kRadius * kDx / kCa;
    // Same box and Ca; k_d = 2.84 uN/m (nu_s = 0.333) against k_d = 8 mu0 (K = 10 mu0, nu_s = 0.818).
    char extra[128];
    std::snprintf(extra, sizeof extra, "    local_area_modulus: %.10g uN/m\n", 8.0 * mu0 * 1e6);
    const CapsuleResult soft = run_capsule(48, kCa, kKd, kSteps);
    const CapsuleResult hard = run_capsule(48, kCa, extra, kSteps);
    const double predicted = bbr_slope(mu0, 10.0 * mu0 + 2.84e-6) / bbr_slope(mu0, 2.0 * mu0 + 2.84e-6);
    const double measured = hard.D / soft.D;
    std::printf("[ measured ] D(k_d = 8 mu0)/D(k_d ~ 0) = %.4f, BB&R %.4f (%+.2f %%)\n", measured, predicted,
                100 * (measured / predicted - 1));
    // 2.5 %: the box correction and the discretisation act alike on both runs and cancel in the
    // ratio to first order; the theory's ratio is 0.886, so a model where the area modulus did
    // not act (ratio 1) misses by 13 %, five times the tolerance.
    EXPECT_NEAR(measured / predicted, 1.0, 0.025);
}

TEST(CapsuleShear, ModerateDeformationMatchesDoddiBagchiAndTheImmersedBoundary)
{
    // G = mu gamma R / E_s = Ca/3 = 0.0125 (E_s = 3 G_s, the neo-Hookean convention of the table in
    // validation-data.md section 7): Doddi & Bagchi 2008, D = 0.083. 2400 steps (gamma t = 0.85),
    // mean over the last third (measured steady to 0.2 % from gamma t = 0.64 on).
    // Bending 1e-17 J (bending number k_c/(G_s R^2) = 5e-4, too small to change D): without it the
    // compressed equator of this bending-free network buckles at the mesh scale under ALD
    // (docs/fluid-membrane.md, "Soft membranes under ALD"); IBM's kernel hides that.
    const double Ca = 0.0375;
    const std::string bend = "    bending_modulus: 1e-17 J\n";
    const CapsuleResult ald = run_capsule(48, Ca, kKd + bend, 2400);
    const CapsuleResult ibm = run_capsule(48, Ca, kKd + bend, 2400, "ibm");
    const CapsuleResult flat = run_capsule(48, Ca, kKd, 2400);
    for (const auto& [name, c] : {std::pair<const char*, const CapsuleResult&>{"ald", ald}, {"ibm", ibm},
                                  {"ald, k_c = 2.4e-19 J", flat}})
        std::printf("[ measured ] G = 0.0125, %s: D = %.4f (Doddi & Bagchi 0.083: %+.1f %%), angle %.2f deg, area %+.3f %%, "
                    "volume %+.2e\n",
                    name, c.D, 100 * (c.D / 0.083 - 1), c.angle, 100 * c.area_change, c.volume_drift);
    // 5 %: this network is not neo-Hookean (nu_s = 1/3 against 1/2 raises the small-deformation
    // slope by 5 %; the WLC strain-hardens where neo-Hookean softens), and the 48^3 box adds ~2 %
    // (the small-deformation extrapolation above). Measured D = 0.0830 (0.0 %).
    EXPECT_NEAR(ald.D / 0.083, 1.0, 0.05);
    // ALD against IBM on the same scene: the 4-point kernel spreads the surface over 4 dx and widens
    // the hydrodynamic radius by a few tenths of dx (Krueger, Varnik & Raabe 2011), i.e. by 4-6 % in
    // Ca at R = 8: IBM deforms more, by less than 8 % (measured 4.6 %); the inclination agrees
    // within 1.5 deg (measured 0.26 deg).
    EXPECT_GT(ibm.D, ald.D);
    EXPECT_LT(ibm.D / ald.D - 1.0, 0.08);
    EXPECT_NEAR(ibm.angle, ald.angle, 1.5);
    // The area: second order in D for a smooth shape (IBM and ALD with bending: +0.4 %).
    EXPECT_LT(std::abs(ald.area_change), 0.01);
    EXPECT_LT(std::abs(ibm.area_change), 0.01);
    // Control: with the default (RBC) bending modulus, 200 times weaker against this membrane's
    // tension, ALD's mesh-scale buckling gains area (measured +1.41 %, D = 0.0885): the area
    // check above can fail.
    EXPECT_GT(flat.area_change, 0.01);
}

namespace {
double env_or(const char* k, double d)
{
    const char* s = std::getenv(k);
    return s ? std::atof(s) : d;
}
} // namespace

// Opt-in scan behind the D(G) tables of docs/fluid-membrane.md ("Soft membranes under ALD"), not a
// test (no assertion; minutes per point):
//   CA=0.0375 BOX=48 STEPS=3000 METHOD=ibm KC=1e-17 NV=642 tests/test_capsule_shear (one line)
//     --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_Scan'
TEST(CapsuleShear, DISABLED_Scan)
{
    const double Ca = env_or("CA", 0.0375);
    const int box = int(env_or("BOX", 48));
    const long steps = long(env_or("STEPS", 3000));
    const char* method = std::getenv("METHOD");
    char extra[256];
    std::snprintf(extra, sizeof extra, "    bending_modulus: %g J\n", env_or("KC", 2.4e-19));
    const CapsuleResult c = run_capsule(box, Ca, kKd + extra, steps, method ? method : "ald", true, int(env_or("NV", 642)));
    std::printf("[ measured ] Ca %g (G %g), box %d, %s: D %.4f (mean of the last third), angle %.2f deg, area %+.3f %%\n", Ca,
                Ca / 3, box, method ? method : "ald", c.D, c.angle, 100 * c.area_change);
}

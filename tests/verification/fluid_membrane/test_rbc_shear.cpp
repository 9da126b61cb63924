// hemoscale — tests/verification/fluid_membrane/test_rbc_shear.cpp
/*! One red blood cell (the paper's 613-vertex spectrin-link membrane on the Evans-Fung disc,
 *  stress-free links and bending: its resting shape is its memory, carried mostly by the in-plane
 *  network, docs/fluid-membrane.md) in simple shear between the
 *  channel's moving walls, coupled by the paper's link bounce-back (issue 14; docs/fluid-membrane.md,
 *  "A red blood cell in shear"). Viscosity ratio 1 (the paper's: cytoplasm = plasma), tau = 1.
 *
 *  The disc starts across the flow (its axis along x, so its long axis in the shear plane x-y is
 *  at 90 deg to the flow), the fluid in the walls' Couette profile. Measured every few steps:
 *  - the inclination theta of the long axis of the cell's shear-plane section to the flow (from the
 *    enclosed volume's inertia tensor, unwrapped over time; the flow u_x = gamma y turns it
 *    clockwise, theta decreasing);
 *  - the phase phi of a marker vertex (on the rim, in the mid-plane z = z_c) about the centroid in
 *    the x-y plane, and its phase in the body frame psi = phi - theta (unwrapped).
 *  Tumbling: theta passes through 0 (the disc axis through 90 deg) and beyond while psi stays
 *  bounded (the material turns with the body). Tank-treading/swinging: theta stays bounded around a
 *  positive mean while psi runs down (the membrane circulates). The tank-treading frequency is
 *  f = 1/T from the time psi takes to fall by pi (half a turn: the section has a centre of
 *  symmetry, so in the steady state half a turn takes T/2), reported as 4 pi f/gamma (1 for a
 *  sphere, Jeffery) beside Keller & Skalak 1982 at the measured axis ratio and the published
 *  measurements (tests/data/rbc_shear_published.csv).
 *  Asserted: 0.1 Pa (Ca 0.046) tumbles; 1 Pa (Ca 0.46) tank-treads with 4 pi f/gamma within 10 % of
 *  Keller & Skalak; control: a cell 20 times stiffer at 1 Pa tumbles (each regime's run is the
 *  other's negative control: a model that always tank-treads or always tumbles fails one).
 *
 *  Lattice (docs/fluid-membrane.md says what it costs): dx = 0.5 um (the paper's; the cell's
 *  radius 7.8 dx), a channel 16 x 12 x 10 um, so the cell spans 0.65 of the gap and its periodic
 *  images are 2 um apart along z; the Reynolds number relaxed to Re = U H/nu = 2 (a cell Reynolds
 *  number gamma a^2/nu = 0.42), so that one strain unit is 860 steps. Measured: halving Re_cell or
 *  widening the gap to 16 um changes 4 pi f/gamma by +0.6 % and +1.7 %.
 */
#include "capsule_shape.hpp"
#include "tests/support/scene.hpp"

#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace hemoscale;

namespace {

constexpr double kMu = 1.2e-3;      // Pa s, plasma and cytoplasm (viscosity ratio 1)
constexpr double kRho = 1025.0;     // kg/m^3, the plasma's physical density
constexpr double kGs = 6.3e-6;      // N/m, the paper's shear modulus (Fedosov 2010)
constexpr double kKc = 2.4e-19;     // J, the paper's bending modulus
constexpr double kARbc = 2.9e-6;    // m, the paper's a_RBC in Ca = mu gamma a_RBC / G_s (docs/units.md)

double env_or(const char* k, double d)
{
    const char* s = std::getenv(k);
    return s ? std::atof(s) : d;
}

/// The scene: lattice and box (nodes), the relaxed Reynolds number U H / nu.
struct Scene {
    double dx_um = 0.5;
    int nx = 32, ny = 24, nz = 20;
    double reynolds = 2.0;
    int vertices = 613;
    std::string theta0 = "reference";  ///< membrane_sl's theta0 (the scan's THETA0: formula or degrees)
    double lambda = 1.0;               ///< viscosity ratio cytoplasm/plasma (the scan's LAMBDA)
};

struct ShearResult {
    double strain = 0.0;          ///< gamma t at the end
    double theta_min = 0.0;       ///< smallest inclination of the long axis reached (deg, unwrapped)
    double theta_turn = 0.0;      ///< how far the long axis turned from its start (deg, > 0 clockwise)
    double psi_turn = 0.0;        ///< how far the marker turned in the body frame (deg, > 0 clockwise)
    double theta_mean = 0.0, theta_amp = 0.0;  ///< mean and half the range of theta over the TT window (deg)
    double ttf = -1.0;            ///< 4 pi f / gamma from the half turns of psi (-1: fewer than one)
    int half_turns = 0;
    double ks = 0.0;              ///< Keller-Skalak 2 r/(1 + r^2) at the mean axis ratio r = L/B of the window
    double D = 0.0;               ///< mean Taylor deformation over the window
    double area_error = 0.0, volume_error = 0.0;
};

/// A cell at shear rate `gamma` (1/s) with the moduli times `stiffness`, run for `strain` strain
/// units; the tank-treading window starts at `window_from` (strain units).
ShearResult run_rbc(double gamma, double stiffness, double strain, double window_from, const Scene& sc = Scene{},
                    bool print_series = false)
{
    const double dx = sc.dx_um * 1e-6;
    const double Lx = sc.nx * dx, H = sc.ny * dx, W = sc.nz * dx;
    const double U = gamma * H / 2.0;
    // The fluid's relaxed density (fluid_lbm: Re = rho U H / mu raised to the target) and the cell's
    // raised with it: light vertices in a dense fluid diverge (docs/fluid-membrane.md, "Vertex mass").
    const double rho_sim = std::max(kRho, sc.reynolds * kMu / (U * H));
    const double nu_lu = 1.0 / 6.0;  // tau = 1
    const double dt = nu_lu * dx * dx * rho_sim / kMu;
    const long steps = long(std::ceil(strain / (gamma * dt)));
    char deck[2048];
    std::snprintf(deck, sizeof deck, R"(
scene: {name: rbc_shear_test}
domain: {shape: channel, length: %g um, height: %g um, width: %g um, dx: %g um}
physics: {viscosity: %g cP}
time: {steps: %ld}
modules:
  fluid:
    type: fluid_lbm
    tau: 1.0
    reynolds_mode: relaxed
    reynolds: %g
    walls: {top_velocity: %.10g m/s, bottom_velocity: %.10g m/s}
  cells:
    type: membrane_sl
    mesh: {vertices: %d}
    cells: {centres: [%g, 0, %g], axis: x}
    shear_modulus: %.10g uN/m
    bending_modulus: %.10g J
    cell_density: %.10g kg/m^3
    theta0: %s
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald, viscosity_ratio: %g}
output: {snapshots: 0, series: 0, checkpoints: 0}
)",
                  Lx * 1e6, H * 1e6, W * 1e6, sc.dx_um, kMu * 1e3, steps, sc.reynolds, U, -U, sc.vertices,
                  Lx * 1e6 / 2, W * 1e6 / 2, kGs * stiffness * 1e6, kKc * stiffness, rho_sim, sc.theta0.c_str(),
                  sc.lambda);
    test_support::SceneRun r(deck, "hemoscale_rbc_shear");
    const double dt_run = r.sim->units().dt();
    EXPECT_NEAR(dt_run / dt, 1.0, 1e-9) << "the test's time step differs from the fluid's";
    test_support::start_in_shear(r, U * dt_run / dx);
    auto* cells = r.module<membrane_sl::MembraneSL>("cells");
    const SurfaceMesh& m = cells->mesh();
    const double g_lu = gamma * dt_run;  // shear rate per step

    // Marker: of the vertices within 0.3 um of the mid-plane z = z_c, the one farthest along +y
    // (on the rim of the disc standing across the flow).
    const test::VolumeMoments vm0 = test::volume_moments(m, 0);
    long marker = -1;
    for (long v = 0; v < m.nv; ++v)
        if (std::abs(m.x(v, 2) - vm0.centroid[2]) < 0.3e-6 / dx && (marker < 0 || m.x(v, 1) > m.x(marker, 1))) marker = v;

    auto wrap = [](double a) { return a - 2 * M_PI * std::floor((a + M_PI) / (2 * M_PI)); };
    double theta = 0.0, psi = 0.0, theta0 = 0.0, psi0 = 0.0;
    bool first = true;
    std::vector<double> ts, psis, thetas, Ds;
    const long chunk = 20;
    ShearResult out;
    out.theta_min = 1e9;
    for (long s = 0; s <= steps; s += chunk) {
        if (s > 0) r.sim->advance(chunk);
        const test::VolumeMoments vm = test::volume_moments(m, 0);
        const test::Taylor tay = test::taylor_deformation(m, 0);
        const double phi = std::atan2(m.x(marker, 1) - vm.centroid[1], m.x(marker, 0) - vm.centroid[0]);
        if (first) {
            theta = tay.angle;
            if (theta < 0) theta += M_PI;  // the start: the long axis along y, +90 deg
            psi = wrap(phi - theta);
            theta0 = theta;
            psi0 = psi;
            first = false;
        } else {
            // Unwrap: the section's axis has period pi, the marker's phase 2 pi.
            double dth = tay.angle - theta;
            dth -= M_PI * std::round(dth / M_PI);
            theta += dth;
            double dps = wrap(phi - theta) - psi;
            dps = wrap(dps);
            psi += dps;
        }
        const double t = s * g_lu;
        ts.push_back(t);
        psis.push_back(psi);
        thetas.push_back(theta);
        Ds.push_back(tay.D);
        out.theta_min = std::min(out.theta_min, theta * 180 / M_PI);
        if (print_series && s % (chunk * 25) == 0)
            std::printf("[ series ] gamma t %6.2f  theta %8.2f deg  psi %9.2f deg  D %.4f\n", t, theta * 180 / M_PI,
                        psi * 180 / M_PI, tay.D);
    }
    out.strain = ts.back();
    out.theta_turn = (theta0 - thetas.back()) * 180 / M_PI;
    out.psi_turn = (psi0 - psis.back()) * 180 / M_PI;
    // The window: from window_from on. Half turns of psi: the times psi falls through the levels
    // psi(window_from) - k pi, k = 0, 1, ... (linearly interpolated); f from the first to the last.
    std::vector<double> cross;
    double level = 0.0;
    for (size_t i = 1; i < ts.size(); ++i) {
        if (ts[i] < window_from) continue;
        if (cross.empty()) {
            level = psis[i];
            cross.push_back(ts[i]);
            continue;
        }
        while (psis[i] <= level - M_PI && psis[i - 1] > level - M_PI) {
            level -= M_PI;
            cross.push_back(ts[i - 1] + (ts[i] - ts[i - 1]) * (psis[i - 1] - level) / (psis[i - 1] - psis[i]));
        }
    }
    if (cross.size() >= 2) {
        out.half_turns = int(cross.size()) - 1;
        const double T_half = (cross.back() - cross.front()) / out.half_turns;  // strain units
        out.ttf = 4 * M_PI / (2 * T_half);  // 4 pi f/gamma with f/gamma = 1/(2 T_half)
    }
    double thmax = -1e9, thmin = 1e9, thsum = 0, Dsum = 0;
    int n = 0;
    const double w0 = cross.size() >= 2 ? cross.front() : window_from, w1 = cross.size() >= 2 ? cross.back() : ts.back();
    for (size_t i = 0; i < ts.size(); ++i) {
        if (ts[i] < w0 || ts[i] > w1) continue;
        thmax = std::max(thmax, thetas[i]);
        thmin = std::min(thmin, thetas[i]);
        thsum += thetas[i];
        Dsum += Ds[i];
        ++n;
    }
    if (n > 0) {
        out.theta_mean = thsum / n * 180 / M_PI;
        out.theta_amp = 0.5 * (thmax - thmin) * 180 / M_PI;
        out.D = Dsum / n;
        const double rr = (1 + out.D) / (1 - out.D);
        out.ks = 2 * rr / (1 + rr * rr);
    }
    const auto [ea, ev] = cells->area_volume_errors();
    out.area_error = ea;
    out.volume_error = ev;
    const double Ca = kMu * gamma * kARbc / (kGs * stiffness);
    std::printf("[ measured ] gamma %g 1/s (mu gamma %.3g Pa), stiffness x %g: Ca %.4g, gamma t %.2f (%ld steps, dt %.3g s, "
                "Re_cell %.2f): long axis turned %.1f deg (min %.1f), marker in the body frame %.1f deg; window from %.1f: "
                "theta %.1f +- %.1f deg, D %.3f, %d half turns, 4 pi f/gamma %.3f (Keller-Skalak at L/B %.2f: %.3f); "
                "area %.4f, volume %.4f\n",
                gamma, kMu * gamma, stiffness, Ca, out.strain, steps, dt_run, g_lu * std::pow(3.91 / sc.dx_um, 2) / nu_lu,
                out.theta_turn, out.theta_min, out.psi_turn, window_from, out.theta_mean, out.theta_amp, out.D,
                out.half_turns, out.ttf, (1 + out.D) / (1 - out.D), out.ks, ea, ev);
    return out;
}

} // namespace

// Opt-in scan behind the table of docs/fluid-membrane.md ("A red blood cell in shear"); no assertion:
//   GAMMA=200 STIFF=1 STRAIN=20 FROM=6 DX=0.5 NX=32 NY=24 NZ=20 RE=2 NV=613 THETA0=reference LAMBDA=1
//     tests/test_rbc_shear (one line)
//     --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_Scan'
TEST(RbcShear, DISABLED_Scan)
{
    Scene sc;
    sc.dx_um = env_or("DX", sc.dx_um);
    sc.nx = int(env_or("NX", sc.nx));
    sc.ny = int(env_or("NY", sc.ny));
    sc.nz = int(env_or("NZ", sc.nz));
    sc.reynolds = env_or("RE", sc.reynolds);
    sc.vertices = int(env_or("NV", sc.vertices));
    if (const char* t = std::getenv("THETA0")) sc.theta0 = t;
    sc.lambda = env_or("LAMBDA", sc.lambda);
    run_rbc(env_or("GAMMA", 200), env_or("STIFF", 1), env_or("STRAIN", 20), env_or("FROM", 6), sc, true);
}

namespace {

/// The published rows (tests/data/rbc_shear_published.csv), printed beside the measurement.
void print_published()
{
    std::FILE* f = std::fopen(HEMOSCALE_TEST_DATA "/rbc_shear_published.csv", "r");
    ASSERT_NE(f, nullptr) << "tests/data/rbc_shear_published.csv is missing";
    char line[1024];
    bool header = true;
    while (std::fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        if (header) {
            header = false;
            continue;
        }
        std::printf("[ published ] %s", line);
    }
    std::fclose(f);
}

// The two regimes' shear rates (the scan of docs/fluid-membrane.md: tumbling at mu gamma <= 0.2 Pa,
// Ca <= 0.09; tank-treading at >= 0.5 Pa, Ca >= 0.23, with the paper's G_s = 6.3 uN/m).
constexpr double kGammaTumble = 83.0;   // 1/s: mu gamma = 0.1 Pa, Ca = 0.046
constexpr double kGammaTT = 830.0;      // 1/s: mu gamma = 1.0 Pa, Ca = 0.46 (inputs/rbc_shear.yaml)

} // namespace

TEST(RbcShear, TumblesAtLowShearStressAndTankTreadsAtHigh)
{
    print_published();
    // Low shear stress: 10 strain units from the disc across the flow (its long axis at +90 deg).
    const ShearResult tb = run_rbc(kGammaTumble, 1.0, 10.0, 4.0);
    // Tumbling: the long axis turns through the flow direction and on by > 30 deg (> 120 deg from
    // the start; measured 156 deg: a Jeffery-like flip, slow near alignment), i.e. the disc axis
    // passes 90 deg and beyond ...
    EXPECT_GT(tb.theta_turn, 120.0);
    // ... while the marker stays put on the body (measured within 8 deg; a tank-treading membrane
    // would carry it by > 60 deg over the same strain, the high-Ca run below).
    EXPECT_LT(std::abs(tb.psi_turn), 30.0);

    // High shear stress: 19 strain units; the window from gamma t = 4 (the inclination has
    // settled to within a few degrees of its swinging mean by then, the series of the scan).
    const ShearResult tt = run_rbc(kGammaTT, 1.0, 19.0, 4.0);
    // Tank-treading/swinging: the long axis stays inclined to the flow and never reaches it
    // (measured: it settles by gamma t 4 and swings between 11.8 and 19.9 deg at twice the
    // tank-treading frequency), ...
    EXPECT_GT(tt.theta_min, 3.0);
    EXPECT_LT(tt.theta_turn, 90.0);
    // Swinging: over the half turn the inclination oscillates (measured +-4.1 deg about 15.5 deg,
    // period T/2), as the shape-memory model of Abkarian et al. 2007 predicts; a fluid drop's steady
    // tank-treading would hold it constant. > 1.5 deg: above what the end of the start's rotation
    // (from +90 deg, settled by gamma t 4 to within ~2 deg, the scan's series) could give alone.
    EXPECT_GT(tt.theta_amp, 1.5);
    EXPECT_LT(tt.theta_amp, 15.0);
    // ... while the marker circulates around the membrane: more than half a turn in the body
    // frame (measured 194 deg by gamma t 19; a tumbling cell's marker stays within 8 deg).
    EXPECT_GT(tt.psi_turn, 180.0);
    ASSERT_GE(tt.half_turns, 1) << "no complete half turn of the membrane in the window";
    // The frequency, 4 pi f/gamma: below the sphere's 1 (Jeffery; a round section turns with the
    // vorticity) and within 10 % of Keller & Skalak's fluid ellipsoid at the cell's own measured
    // axis ratio (validation-data.md section 7 [D]). Measured 0.484 against 0.491 (-1.5 %; the
    // 40-unit scan: 0.487 over two half turns, and at Ca 1.1: 0.429 against 0.420, +2 %). 10 %:
    // the biconcave cell is not an ellipsoid (its rim material dwells at the tips), the half turn
    // from gamma t 4 includes the last of the start (the later ones differ by ~2 %), and the walls
    // at 0.65 of the gap and Re_cell = 0.4 act on shape and frequency alike. A membrane that
    // turned with the body has no half turn (the ASSERT above); one slipping round like a fluid
    // sphere's would give ~1 (+100 %), one dragged at half the rate ~0.25 (-50 %).
    EXPECT_LT(tt.ttf, 1.0);
    EXPECT_NEAR(tt.ttf / tt.ks, 1.0, 0.10);
    std::printf("[ measured ] 4 pi f/gamma = %.3f at Ca %.3f (Keller-Skalak at the measured L/B: %.3f; Fischer 2007 [M]: "
                "0.25-0.6 at viscosity ratios 0.06-0.6)\n",
                tt.ttf, kMu * kGammaTT * kARbc / kGs, tt.ks);

    // Control: the same shear rate with a cell 20 times stiffer (shear and bending moduli; Ca 0.023)
    // tumbles: the regime is set by the elasticity against the viscous stress (a model whose
    // membrane slipped round regardless, or whose tumbling came from the box, would fail one of
    // the two).
    const ShearResult stiff = run_rbc(kGammaTT, 20.0, 10.0, 4.0);
    EXPECT_GT(stiff.theta_turn, 120.0);
    EXPECT_LT(std::abs(stiff.psi_turn), 30.0);

    // The constraints hold over the runs (the soft cell's area creeps under ALD, docs/fluid-membrane.md:
    // measured +0.8 % area, +0.3 % volume at 1 Pa by gamma t 19; < 0.3 % for the tumbling cells).
    for (const ShearResult* r : {&tb, &tt, &stiff}) {
        EXPECT_LT(r->area_error, 0.02);
        EXPECT_LT(r->volume_error, 0.01);
    }
}

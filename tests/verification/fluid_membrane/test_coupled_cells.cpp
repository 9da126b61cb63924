// hemoscale — tests/verification/fluid_membrane/test_coupled_cells.cpp
/*! The fluid_membrane coupler with a free spectrin-link cell (issue 14), through the module
 *  interface: deck -> scheduler -> fluid_lbm + membrane_sl + fluid_membrane.
 *
 *  1. Momentum: in a periodic box with no external force, the fluid's momentum plus the cell's
 *     (sum of M_v V_v) stays at its initial value 0: the membrane receives exactly what the fluid
 *     loses (fixed-point vertex sums, the reference-pressure terms cancel in pairs, the implicit
 *     drag is matched by the fluid's Gauss-Seidel correction). Negative control: skipping that
 *     correction leaves the implicit drag unmatched and the total drifts.
 *  2. Rest: a stress-free cell in fluid at rest, at a generic position, stays at rest. Negative
 *     control: without subtracting the reference pressure (2 w_q c_q per link), the absolute
 *     pressure squeezes the chords of the cell (links crossed twice) and the cell moves at once.
 *  3. Contact carried with the flow (touching cells, particles on a cell's front): linearised in the
 *     relative motion it neither brakes nor presses; the lab-frame linearisation is the control.
 */
#include "tests/support/scene.hpp"

#include "coupling/fluid_membrane/fluid_membrane.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

using namespace hemoscale;

namespace {

std::string deck(const std::string& coupling, double perturbation, const std::string& extra_cells = "")
{
    return R"(
scene: {name: coupled_cell}
domain: {shape: box, length: 12 um, height: 12 um, width: 12 um, dx: 0.5 um}
time: {steps: 100}
modules:
  fluid: {type: fluid_lbm}
  cells:
    type: membrane_sl
    mesh: {shape: sphere, radius: 2.5 um, vertices: 162, perturbation: )" +
           std::to_string(perturbation) + R"(}
    cells: {centres: [6.1, 5.9, 6.2]}
)" + extra_cells + R"(
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid)" +
           coupling + R"(}
output: {snapshots: 0, series: 0, checkpoints: 0}
)";
}

struct Totals {
    std::array<double, 3> fluid{0, 0, 0}, cell{0, 0, 0};
    double cell_abs = 0.0;  ///< sum of |M_v V_v|: the scale of the exchanged momentum
    double max_disp = 0.0;  ///< largest vertex displacement from the start (dx)
};

Totals totals(test_support::SceneRun& r, const Kokkos::View<double* [3]>* x0 = nullptr)
{
    auto* fl = r.module<fluid_lbm::FluidLBM>("fluid");
    auto* m = r.module<membrane_sl::MembraneSL>("cells");
    fl->update_macroscopic();
    Totals t;
    const LatticeFields& f = fl->fields();
    for (long i = 0; i < f.layout.nodes(); ++i)
        for (int k = 0; k < 3; ++k) t.fluid[k] += f.rho(i) * f.u(i, k); // no force: u is the momentum / rho
    const SurfaceMesh& s = m->mesh();
    for (long v = 0; v < s.nv; ++v)
        for (int k = 0; k < 3; ++k) {
            t.cell[k] += s.mass(v) * s.v(v, k);
            t.cell_abs += std::abs(s.mass(v) * s.v(v, k));
            if (x0) t.max_disp = std::max(t.max_disp, std::abs(s.x(v, k) - (*x0)(v, k)));
        }
    return t;
}

double imbalance(const Totals& t)
{
    double e = 0.0;
    for (int k = 0; k < 3; ++k) e = std::max(e, std::abs(t.fluid[k] + t.cell[k]));
    return e;
}

double run_momentum(const std::string& coupling, const std::string& extra, bool correction, double* scale)
{
    test_support::SceneRun r(deck(coupling, 0.2, extra), "hemoscale_coupled_momentum");
    auto* c = r.module<coupling::FluidMembrane>("coupling");
    c->set_test_options(correction, true);
    r.sim->advance(60);
    const Totals t = totals(r);
    *scale = t.cell_abs;
    return imbalance(t);
}

} // namespace

TEST(CoupledCell, MomentumOfFluidAndCellIsConserved)
{
    // Implicit drag + Gauss-Seidel correction (default), and the explicit exchange with a heavy
    // membrane (explicit is stable only for beta + g < 2). Each term of the vertex sums is rounded
    // to 2^-50 (8.9e-16); ~3500 links x 3 vertices x 3 components per step over 60 steps gives a
    // random-walk bound of ~1e-12 absolute. The exchanged momentum (sum |M V|) is ~1e-3 or more,
    // so a missing term of one link (~1e-3 x 0.1) would show 8 orders above the tolerance.
    for (const auto& [coupling, extra] : {std::pair<std::string, std::string>{"", ""},
                                         {", vertex_drag: explicit", "    cell_density: 100000 kg/m^3\n"}}) {
        double scale = 0.0;
        const double e = run_momentum(coupling, extra, true, &scale);
        EXPECT_LT(e, 1e-11) << "coupling options '" << coupling << "': fluid + cell momentum " << e;
        EXPECT_GT(scale, 1e-6) << "the cell must move (the test would be empty)";
    }
    // Negative control: the membrane takes the link drag at its new velocity but the fluid is not
    // told, so the exchanged momentum differs by Z (V' - V) per step.
    double scale = 0.0;
    const double e = run_momentum("", "", false, &scale);
    EXPECT_GT(e, 1e-8) << "without the correction the balance must break (imbalance " << e << ")";
}

TEST(CoupledCell, MomentumGainUnderABodyForceIsTheDrive)
{
    // A uniform body force G on every fluid node of a periodic box (no wall): the total momentum of
    // fluid and cell must grow by G V t exactly, with or without the cell (the cytoplasm is fluid and
    // is driven too; what it gains reaches the plasma through the membrane). Compared: the same box
    // without the cell after the same steps; the totals agree to the vertex sums' round-off
    // (~1e-12, as above) relative to the drive's ~N F n.
    auto run = [](bool cell, double* cell_part) {
        std::string d = deck("", 0.2);
        if (!cell) {
            const auto a = d.find("  cells:"), b = d.find("output:");
            d.erase(a, b - a);
        }
        test_support::SceneRun r(d, cell ? "hemoscale_coupled_drive" : "hemoscale_coupled_drive_nocell");
        auto* fl = r.module<fluid_lbm::FluidLBM>("fluid");
        fl->set_body_force_lattice({2e-6, 0.0, 0.0}); // 60 steps: u ~ 1.2e-4, the cell carried along
        r.sim->advance(60);
        fl->update_macroscopic();
        const LatticeFields& f = fl->fields();
        double p = 0.0;
        for (long i = 0; i < f.layout.nodes(); ++i) p += f.rho(i) * f.u(i, 0);
        *cell_part = 0.0;
        if (cell) {
            const SurfaceMesh& s = r.module<membrane_sl::MembraneSL>("cells")->mesh();
            for (long v = 0; v < s.nv; ++v) *cell_part += s.mass(v) * s.v(v, 0);
        }
        return p + *cell_part;
    };
    double c0 = 0.0, c1 = 0.0;
    const double without = run(false, &c0), with = run(true, &c1);
    std::printf("[ measured ] x momentum after 60 steps: without the cell %.12e, with it %.12e (cell's part %.3e)\n",
                without, with, c1);
    EXPECT_GT(std::abs(c1), 1e-6 * std::abs(without)) << "the cell must be carried (else the test is empty)";
    EXPECT_NEAR(with / without, 1.0, 1e-9) << "the coupling must pass the whole drive on";
}

TEST(CoupledCell, TouchingCellsCarriedByTheFluidKeepTheMomentum)
{
    // Two spheres 0.2 um apart along x (inside the cell-cell range r0 = 0.25 um: in contact), in a
    // periodic box whose fluid moves uniformly at U = 0.02 along x. Contact is internal (action +
    // reaction), so fluid + cells must keep their momentum. The membrane takes the contact force
    // linearly implicitly, F(x') = F - K (x' - x0); linearised against the lab frame (each vertex
    // alone) it brakes a touching pair by K dt V per step, a friction against the frame that drained
    // 20 % of the drive in the 10 um paper tube (docs/contact.md). Linearised in the relative motion
    // (EntityForces::Ku) it leaves only the implicit-explicit difference K dt (v' - v) per step,
    // second order: measured 1.9e-7 over 300 steps against 1.5e-4 in the lab frame. Bound 2e-6
    // (an order above the second-order residual, 75x below the first-order loss); negative control:
    // the lab-frame linearisation (no Ku) loses more than 1e-5.
    // The box of deck() with a second sphere and the contact between them.
    std::string d = deck("", 0.0);
    const std::string one = "    cells: {centres: [6.1, 5.9, 6.2]}\n";
    d.replace(d.find(one), one.size(),
              "    cells: {centres: [3.4, 6.0, 6.0, 8.6, 6.0, 6.0]}\n  contact: {type: contact_morse, membrane: cells}\n");
    auto change = [&](bool galilean) {
        test_support::SceneRun r(d, galilean ? "hemoscale_touching_cells" : "hemoscale_touching_cells_lab");
        r.module<contact_morse::ContactMorse>("contact")->set_galilean_contact(galilean);
        test_support::start_uniform_flow(r, 0.02);
        r.sim->advance(1); // the fluid's macroscopic fields after the start
        const Totals t0 = totals(r);
        r.sim->advance(300);
        const Totals t1 = totals(r);
        const double p0 = t0.fluid[0] + t0.cell[0], p1 = t1.fluid[0] + t1.cell[0];
        std::printf("[ measured ] touching cells carried at U (%s): x momentum %.12e -> %.12e, relative change %.3e\n",
                    galilean ? "relative motion" : "lab frame", p0, p1, (p1 - p0) / p0);
        return (p1 - p0) / p0;
    };
    EXPECT_LT(std::abs(change(true)), 2e-6) << "contact between carried cells must not brake them";
    EXPECT_GT(std::abs(change(false)), 1e-5) << "negative control: the lab-frame linearisation brakes the pair";
}

namespace {
struct Riders {
    double force = 0.0;     ///< mean |C| of the contact force on the particles at the end, over zeta U
    double momentum = 0.0;  ///< relative change of the x momentum of fluid + cell over the run
    long touching = 0;      ///< particle-cell pairs inside r0 at the end
    double nearest = 0.0;   ///< nearest particle-cell distance at the end, over r0
};

/// The sphere of deck() carried by fluid moving uniformly at U = 0.02 along x, with 40 particles
/// (100 nm, no noise) put on its front (face normal n_x > 0.7), 5 nm inside the Morse range r0.
Riders front_riders(bool galilean, long steps)
{
    std::string d = deck("", 0.0);
    const std::string one = "    cells: {centres: [6.1, 5.9, 6.2]}\n";
    d.replace(d.find(one), one.size(),
              one + "  particles: {type: brownian_ld, count: 40, diameter: 100 nm, noise: false, placement: {region: "
                    "point, point: [1, 1, 1]}}\n"
                    "  pcoupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}\n"
                    "  contact: {type: contact_morse, particles: particles, membrane: cells}\n");
    test_support::SceneRun r(d, galilean ? "hemoscale_front_riders" : "hemoscale_front_riders_lab");
    auto* c = r.module<contact_morse::ContactMorse>("contact");
    c->set_galilean_contact(galilean);
    const double U = 0.02, dx = r.sim->domain().dx();
    {
        const SurfaceMesh& s = r.module<membrane_sl::MembraneSL>("cells")->mesh();
        const auto x = r.module<brownian_ld::BrownianLD>("particles")->fields().x;
        const double off = (c->particle_cell().r0 - 5e-9) / dx;
        long i = 0;
        for (long t = 0; t < s.nt && i < long(x.extent(0)); ++t) {
            const int a = s.tri(t, 0), b = s.tri(t, 1), e = s.tri(t, 2);
            double e1[3], e2[3], n[3];
            for (int k = 0; k < 3; ++k) {
                e1[k] = s.x(b, k) - s.x(a, k);
                e2[k] = s.x(e, k) - s.x(a, k);
            }
            n[0] = e1[1] * e2[2] - e1[2] * e2[1];
            n[1] = e1[2] * e2[0] - e1[0] * e2[2];
            n[2] = e1[0] * e2[1] - e1[1] * e2[0];
            const double ln = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            if (n[0] / ln < 0.7) continue; // outward normals (the mesh is oriented)
            for (int k = 0; k < 3; ++k) x(i, k) = (s.x(a, k) + s.x(b, k) + s.x(e, k)) / 3.0 + off * n[k] / ln;
            ++i;
        }
        EXPECT_EQ(i, long(x.extent(0))) << "the sphere must offer 40 front faces";
    }
    test_support::start_uniform_flow(r, U);
    {
        // The cell starts at U too: uniform flow with a rigidly translating cell is an exact state of
        // the link bounce-back (the populations' odd part is 2 w rho c.U/c_s^2 on either side).
        const auto v = r.module<membrane_sl::MembraneSL>("cells")->velocities(); // m/s
        const double us = U * dx / r.sim->units().dt();
        for (long i = 0; i < long(v.extent(0)); ++i) v(i, 0) = us;
    }
    // The pressed particles are released in the first steps (then no force acts on the fluid, whose
    // u carries half the force); the momentum is counted from step 20.
    r.sim->advance(20);
    const Totals t0 = totals(r);
    r.sim->advance(steps);
    const Totals t1 = totals(r);
    Riders out;
    const auto& P = r.module<brownian_ld::BrownianLD>("particles")->fields();
    const auto f = c->particle_forces().f;
    for (long i = 0; i < P.n; ++i)
        out.force += std::sqrt(f(i, 0) * f(i, 0) + f(i, 1) * f(i, 1) + f(i, 2) * f(i, 2)) / (P.zeta * U * double(P.n));
    const double p0 = t0.fluid[0] + t0.cell[0], p1 = t1.fluid[0] + t1.cell[0];
    out.momentum = (p1 - p0) / p0;
    out.touching = c->stats().particle_cell;
    out.nearest = c->stats().min_particle_cell / c->particle_cell().r0;
    std::printf("[ measured ] particles on the front of a carried cell (%s): mean |C| = %.3e zeta U, %ld in range, "
                "nearest at %.4f r0; x momentum of fluid + cell changed by %.3e\n",
                galilean ? "relative motion" : "lab frame", out.force, out.touching, out.nearest, out.momentum);
    return out;
}
} // namespace

TEST(CoupledCell, ParticlesOnTheFrontOfACarriedCellAreNotPressedIntoIt)
{
    // Galilean invariance of the particle-cell contact. Fluid, cell and particles translating together
    // at U are the scene at rest seen from a moving frame: a particle put 5 nm inside the Morse range
    // is pushed out to r0 and the force relaxes to zero within a few steps. The particle steps
    // linearly implicitly, C(x') = C - K (x' - x - V h); linearised against a membrane at rest (V = 0)
    // it lags the front by about one step's travel and rides pressed in with C = h K U_n, h k/zeta
    // times its Stokes drag (here h k/zeta ~ 7 at that depth; ~300 in the paper decks, where the
    // particles sat 35-42 nm deep against 52 nm: docs/accuracy-cost-paper.md).
    // Force after 400 steps: measured 2.4e-6 zeta U (the particles ride at 1.0000 r0, 3 of 40 inside
    // it by round-off); bound 0.05 zeta U. Negative control: the lab-frame linearisation leaves
    // 6.3 zeta U (nearest particle at 0.875 r0); bound > 1.
    // Momentum of fluid + cell from step 20 (after the release) to 420: contact is internal and the
    // overdamped particles pass on what they feel. The corners' stiffness linearised against particles
    // at rest brakes the cell by K' V h per step: the control loses 7.3e-2. Linearised in the relative
    // motion, what is left is the second-order K' (V' - V) t of the implicit step while the released
    // particles settle: measured 2.8e-6 by step 100, 3.0e-6 by 400 and 800 (no steady part; 3.9e-15
    // with the particles away from the cell); bound 1e-5, 7000 times below the control.
    const Riders g = front_riders(true, 400);
    EXPECT_LT(g.nearest, 1.1) << "the particles must still ride the cell (else the test is empty)";
    EXPECT_LT(g.force, 0.05) << "particles riding a carried cell must not be pressed into it";
    EXPECT_LT(std::abs(g.momentum), 1e-5) << "particles on a carried cell must not brake it";
    const Riders l = front_riders(false, 400);
    EXPECT_GT(l.force, 1.0) << "negative control: the lab-frame linearisation presses them in";
    EXPECT_LT(l.momentum, -1e-3) << "negative control: the lab-frame corner stiffness brakes the cell";
}

TEST(CoupledCell, StressFreeCellInFluidAtRestStaysAtRest)
{
    // 150 steps. The fluid starts uniform at rest and the mesh is its own reference: every force is
    // round-off (fixed-point rounding 2^-51 per term, elastic forces ~1e-17 lattice units); a cell
    // left at rest moves ~1e-12 dx at most over the run. Tolerance 1e-9 dx.
    for (bool subtract : {true, false}) {
        test_support::SceneRun r(deck("", 0.0), "hemoscale_coupled_rest");
        auto* c = r.module<coupling::FluidMembrane>("coupling");
        c->set_test_options(true, subtract);
        auto* m = r.module<membrane_sl::MembraneSL>("cells");
        Kokkos::View<double* [3]> x0("x0", m->mesh().nv);
        Kokkos::deep_copy(x0, m->mesh().x);
        if (!subtract) {
            // Negative control: the absolute pressure p0 = 1/3 on unpaired chord crossings squeezes
            // the cell; it either moves by far more than the tolerance or its links reach l_m.
            bool broke = false;
            try {
                r.sim->advance(150);
            } catch (const Error&) {
                broke = true;
            }
            if (!broke) {
                EXPECT_GT(totals(r, &x0).max_disp, 1e-3) << "the reference pressure must act when kept";
            }
            continue;
        }
        r.sim->advance(150);
        const Totals t = totals(r, &x0);
        {
            EXPECT_LT(t.max_disp, 1e-9) << "a stress-free cell in fluid at rest moved " << t.max_disp << " dx";
            EXPECT_LT(c->stability_margin(), 3.0);
        }
    }
}

namespace {
struct Carried {
    double shape = 0.0;           ///< largest vertex displacement relative to the centroid's (dx)
    double ratio = 0.0;           ///< the cell's mean vertex velocity over U
    double cx = 0.0;              ///< the centroid's x at the end (dx)
    std::vector<double> x;        ///< the vertex positions relative to the centroid at the end (dx)
};

/// A stress-free cell in fluid moving uniformly at U (lattice units, along x) for `steps`.
Carried carried_cell(const std::string& coupling, double U, long steps)
{
    test_support::SceneRun r(deck(coupling, 0.0), "hemoscale_coupled_carried");
    test_support::start_uniform_flow(r, U);
    auto* m = r.module<membrane_sl::MembraneSL>("cells");
    const SurfaceMesh& s = m->mesh();
    auto centroid = [&](int k) {
        double c = 0.0;
        for (long v = 0; v < s.nv; ++v) c += s.x(v, k) / double(s.nv);
        return c;
    };
    std::vector<std::array<double, 3>> rel0(s.nv);
    const std::array<double, 3> c0{centroid(0), centroid(1), centroid(2)};
    for (long v = 0; v < s.nv; ++v)
        for (int k = 0; k < 3; ++k) rel0[v][k] = s.x(v, k) - c0[k];
    r.sim->advance(steps);
    const std::array<double, 3> c1{centroid(0), centroid(1), centroid(2)};
    Carried out;
    double vx = 0.0;
    for (long v = 0; v < s.nv; ++v) {
        vx += s.v(v, 0) / double(s.nv);
        for (int k = 0; k < 3; ++k) {
            out.shape = std::max(out.shape, std::abs(s.x(v, k) - c1[k] - rel0[v][k]));
            out.x.push_back(s.x(v, k) - c1[k]);
        }
    }
    out.ratio = vx / U;
    out.cx = c1[0];
    std::printf("[ measured ] carried cell, U = %g%s: %ld steps, shape change %.4e dx, v_cell/U = %.6f\n", U,
                coupling.c_str(), steps, out.shape, out.ratio);
    return out;
}
} // namespace

TEST(CoupledCell, GalileanExchangeChangesOnlyTheUnpairedLinksAtSecondOrderInTheWallSpeed)
{
    // A stress-free sphere (R = 5 dx, 162 vertices) at rest in fluid moving uniformly at U (periodic
    // box): the fluid carries it (v/U ends at m_fluid/(m_fluid + m_cell) = 0.958, momentum conservation
    // with the fictitious vertex mass) while it crosses the lattice, 15 dx at both speeds.
    // Wen et al. 2014's exchange adds -u_w 6 w_q (c_q.u_w) per link: the two directed links of a link
    // crossed once share u_w and their extra terms cancel on the same triangle, so it acts only on
    // links crossed twice (chords, each direction at its own nearest crossing), where it is second
    // order in u_w, and cancels in the cell's total. Asserted: (1) the cell's velocity is unchanged to
    // 1e-5 relative (measured 2e-6: the cancellation in the total); (2) the option acts on the vertices
    // (their positions relative to the centroid differ); (3) that difference grows faster than U at the
    // same distance travelled: at least 2.5x for 2x U. A first-order term gives at most 2x (1x if it
    // accumulates as a tangential drift over the 2x shorter run); second order gives 4x (2x as a drift);
    // measured 2.84.
    double diff[2];
    int k = 0;
    for (const auto& [U, steps] : {std::pair<double, long>{0.025, 600}, {0.05, 300}}) {
        const Carried a = carried_cell("", U, steps), b = carried_cell(", momentum_exchange: galilean", U, steps);
        EXPECT_NEAR(b.ratio / a.ratio, 1.0, 1e-5) << "U = " << U;
        double d = 0.0;
        for (size_t i = 0; i < a.x.size(); ++i) d = std::max(d, std::abs(a.x[i] - b.x[i]));
        std::printf("[ measured ] U = %g: centroid x difference %.3e dx; largest vertex difference galilean - "
                    "standard relative to the centroid %.3e dx (%.1f %% of the shape change)\n",
                    U, b.cx - a.cx, d, 100.0 * d / a.shape);
        EXPECT_GT(d, 1e-6) << "the option must act on the vertices (else the test is empty)";
        diff[k++] = d;
    }
    EXPECT_GT(diff[1] / diff[0], 2.5) << "second order in the wall speed or higher";
}

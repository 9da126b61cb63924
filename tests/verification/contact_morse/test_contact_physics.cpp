// hemoscale — tests/verification/contact_morse/test_contact_physics.cpp
// Requirements (issue 8, verification): Brownian particles against a soft Morse wall (D_e of a
// few kT, bins resolving the layer) reach the density exp(-U/kT) by a chi^2 test, and a wrong
// temperature fails it (negative control); at the paper's D_e no particle comes closer to the wall
// than a stated distance; 10 nm particles driven hard against a cell and against the wall at
// D_e up to 1e8 kT keep a stated minimum distance with no NaN, where the explicit update at the
// same step diverges (the remedy is needed); two cells pressed together by loads do not cross,
// and do without the cell-cell pair (negative control).
#include "../../support/chi2.hpp"
#include "../../unit/contact_morse/contact_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

using namespace hemoscale;
using namespace hemoscale::contact_morse;
using contact_test::Scene;
using contact_test::tube_deck;

namespace {

// chi^2 of folded wall distances r = H/2 - |y| against p(r) ~ exp(-U(r)/T_ratio kT) on [lo, hi].
double chi2_wall(const std::vector<double>& r, const Morse& m, double kT, double lo, double hi, int nb, int& dof)
{
    std::vector<double> obs(nb, 0.0), p(nb, 0.0);
    for (double v : r) {
        const int b = int(std::floor((v - lo) / (hi - lo) * nb));
        if (b >= 0 && b < nb) obs[b] += 1.0;
    }
    double Z = 0.0;
    for (int b = 0; b < nb; ++b) {
        const int q = 200; // midpoint quadrature in each bin: (width beta / q)^2 ~ 1e-7 relative
        for (int k = 0; k < q; ++k) {
            const double x = lo + (hi - lo) * (b + (k + 0.5) / q) / nb;
            p[b] += std::exp(-morse(m, x).U / kT);
        }
        Z += p[b];
    }
    double n = 0.0;
    for (double o : obs) n += o;
    double chi2 = 0.0;
    dof = -1;
    for (int b = 0; b < nb; ++b) {
        const double e = n * p[b] / Z;
        if (e < 5.0) continue; // chi^2 needs >= 5 expected per bin
        chi2 += (obs[b] - e) * (obs[b] - e) / e;
        ++dof;
    }
    return chi2;
}

} // namespace

TEST(ContactEquilibrium, SoftMorseWallGivesTheBoltzmannDensityByChiSquare)
{
    // 100 nm particles in a 2 um channel; soft wall D_e = 2 kT, beta = 10/um, r0 = 50 nm + 400 nm:
    // U(d_p/2) = 2 kT (e^4 - 1)^2 ~ 5700 kT, so the reflection stand-in at d_p/2 is never reached.
    // dt = 5 us: the displacement per step sqrt(2 D dt) = 6 nm against 1/beta = 100 nm, and
    // dt k/zeta <= 0.07 where U < 5 kT (the implicit step's variance bias a/2 <= 3.5 % there, in
    // the tail). Start: exp(-U/kT) itself (rejection sampling), 2000 steps = 10 ms = 4 relaxation
    // times of the layer ((1/beta)^2/D = 2.6 ms): a scheme with another stationary density moves
    // the layer's particles there.
    // Three seeds of 7000 particles (each its own start sample and noise): the chi^2 summed over the
    // seeds is chi^2 with the summed dof, the pooled 21000 particles give one chi^2 that sees a bias
    // common to all seeds; both below their 1 - 1e-4 quantiles, so a correct scheme fails with
    // probability <= 2e-4. The wrong temperature (1.5 kT) must exceed the pooled bound.
    const double kT = k_boltzmann * 310.0, H = 2e-6, a = 50e-9;
    const Morse m{2.0 * kT, 10e6, a + 400e-9};
    const double lo = a, hi = 0.5 * H; // bins of 20 nm from d_p/2 to H/2: 1/5 of 1/beta, resolving the layer
    const int nb = int(std::lround((hi - lo) / 20e-9));
    std::vector<double> pooled;
    double sum = 0.0, sum_wrong = 0.0;
    int dof_sum = 0, dof_sum_wrong = 0;
    for (int seed : {3, 4, 5}) {
        const std::string csv =
            (std::filesystem::temp_directory_path() / ("hemoscale_contact_chi2_" + std::to_string(seed) + ".csv")).string();
        {
            std::ofstream f(csv);
            f << "x,y,z\n";
            std::mt19937_64 rng(17 + seed);
            std::uniform_real_distribution<double> u(0.0, 1.0);
            for (int n = 0; n < 7000;) {
                const double r = a + (0.5 * H - a) * u(rng);
                if (u(rng) > std::exp(-morse(m, r).U / kT)) continue;
                const double y = (u(rng) < 0.5 ? -1.0 : 1.0) * (0.5 * H - r);
                f << 2.0 * u(rng) << "," << y * 1e6 << "," << 2.0 * u(rng) << "\n";
                ++n;
            }
        }
        const std::string deck =
            "scene: {name: contact_chi2}\n"
            "domain: {shape: channel, length: 2 um, width: 2 um, height: 2 um, dx: 0.5 um}\n"
            "time: {steps: 2000, dt: 5e-6 s}\n"
            "modules:\n"
            "  contact: {type: contact_morse, particles: particles, particle_wall: {depth: 2, beta: 10 1/um, gap: 400 nm}}\n"
            "  particles: {type: brownian_ld, count: 7000, diameter: 100 nm, seed: " + std::to_string(seed) + ", "
            "placement: {region: file, file: '" + csv + "'}}\n"
            "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
        Scene s(deck);
        ASSERT_NEAR(s.contact->particle_wall().r0 / m.r0, 1.0, 1e-12);
        s.sim->advance(2000);
        const auto x = s.ld->fields().x;
        const auto o = s.sim->domain().origin();
        const double dx = s.sim->domain().dx();
        ASSERT_NEAR(s.sim->domain().channel_height(), H, 1e-15);
        std::vector<double> r;
        for (long i = 0; i < s.ld->count(); ++i) r.push_back(0.5 * H - std::abs(o[1] + x(i, 1) * dx));
        int dof = 0, dof2 = 0;
        const double chi2 = chi2_wall(r, m, kT, lo, hi, nb, dof);
        const double chi2_wrong = chi2_wall(r, m, 1.5 * kT, lo, hi, nb, dof2);
        std::printf("[ measured ] seed %d: chi^2 = %.1f (%d dof), against 1.5 kT %.1f (%d dof)\n", seed, chi2, dof,
                    chi2_wrong, dof2);
        sum += chi2;
        dof_sum += dof;
        sum_wrong += chi2_wrong;
        dof_sum_wrong += dof2;
        pooled.insert(pooled.end(), r.begin(), r.end());
    }
    int dofp = 0, dofp2 = 0;
    const double chi2p = chi2_wall(pooled, m, kT, lo, hi, nb, dofp);
    const double chi2p_wrong = chi2_wall(pooled, m, 1.5 * kT, lo, hi, nb, dofp2);
    const double q = 1.0 - 1e-4;
    std::printf("[ measured ] summed chi^2 = %.1f (%d dof, bound %.1f); pooled %.1f (%d dof, bound %.1f); at 1.5 kT: "
                "summed %.1f (bound %.1f), pooled %.1f (bound %.1f)\n",
                sum, dof_sum, test::chi2_quantile(dof_sum, q), chi2p, dofp, test::chi2_quantile(dofp, q), sum_wrong,
                test::chi2_quantile(dof_sum_wrong, q), chi2p_wrong, test::chi2_quantile(dofp2, q));
    ASSERT_GT(dofp, 20);
    EXPECT_LT(sum, test::chi2_quantile(dof_sum, q));
    EXPECT_LT(chi2p, test::chi2_quantile(dofp, q));
    // Negative control: the pooled samples against exp(-U/(1.5 kT)) must fail. Measured 131 against
    // 70.6: a noncentrality of about 100, so it fails with probability ~0.998. (The summed statistic,
    // 186 against 156, would miss it about one time in ten: it is printed, not asserted.)
    EXPECT_GT(chi2p_wrong, test::chi2_quantile(dofp2, q)) << "the test cannot tell 1.5 kT from kT";
}

namespace {

// Morse penetration at which the force balances F (N): solve Fn(r0 - d) = F for d (bisection).
double penetration(const Morse& m, double F)
{
    double a = 0.0, b = m.r0 + 1e-6;
    for (int i = 0; i < 200; ++i) {
        const double c = 0.5 * (a + b);
        (morse(m, m.r0 - c).Fn < F ? a : b) = c;
    }
    return 0.5 * (a + b);
}

std::string pressed_particles(double depth, const std::string& force, const std::string& placement,
                              const std::string& cells = "")
{
    const std::string mem = cells.empty() ? "" : ", membrane: cells";
    return tube_deck("  contact: {type: contact_morse, particles: particles" + mem +
                         ", particle_wall: {depth: " + std::to_string(depth) + "}, particle_cell: {depth: " +
                         std::to_string(depth) + "}}\n"
                         "  particles: {type: brownian_ld, count: 400, diameter: 10 nm, seed: 5, external_force: " +
                         force + ", placement: " + placement + "}\n" + cells,
                     "8 um");
}

} // namespace

// Minimum distances of the hard cases. Entering: a particle outside the range meets no force, so
// its last free step (drift F dt/zeta = 6.2 nm plus the thermal sqrt(2 D dt) = 1.6 nm, 6 sigma)
// may end that deep inside; the next step, implicit in the stiffness it now feels, takes it to
// the force balance. Pressed (end of the run, all particles arrived): r0 - d(F) less 1 nm, d(F)
// the penetration where the Morse force balances F (thermal spread sqrt(kT/k) = 0.11 nm at 1e7 kT).
namespace {
double entry_allowance(double F, double dt, double zeta, double kT) { return F * dt / zeta + 6.0 * std::sqrt(2.0 * kT * dt / zeta); }
} // namespace

TEST(ContactHardCases, ParticlesDrivenAgainstTheWallKeepTheirDistanceAtThePapersDepthAndTenfold)
{
    // 10 nm particles at the fluid step of a 0.5 um lattice (3.5e-8 s), pushed toward +y by 20 pN
    // (47 kT of work across the 10 nm gap). Explicit Euler ratio dt k/(2 zeta) = 53 (1e7 kT) and
    // 530 (1e8 kT). 1e4 steps; 1e5: `hemoscale bench contact hard` (docs/contact.md).
    for (double depth : {1e7, 1e8}) {
        Scene s(pressed_particles(depth, "[0, 20, 0]", "{region: uniform, radius_fraction: 0.95}"));
        const Morse m = s.contact->particle_wall();
        const double entry = m.r0 - entry_allowance(20e-12, s.sim->units().dt(), s.ld->zeta_si(), s.ld->kT_si());
        double rmin = 1e300;
        for (int k = 0; k < 100; ++k) {
            s.sim->advance(100);
            rmin = std::min(rmin, s.contact->stats().min_particle_wall);
        }
        EXPECT_EQ(s.ld->wall_clearance().second, 0) << "NaN positions";
        EXPECT_GE(rmin, entry) << "D_e = " << depth << " kT";
        EXPECT_GE(s.contact->stats().min_particle_wall, m.r0 - penetration(m, 20e-12) - 1e-9) << depth;
        EXPECT_EQ(s.contact->stats().particle_wall, 400) << "all particles pressed at the end";
    }
}

TEST(ContactHardCases, ParticlesDrivenAgainstAFrozenCellStayOutside)
{
    // A 162-vertex cell at x = 10 um (disc in x-y, normal z), frozen: vertex mass 5.8e-10 kg (cell_density
    // 1e9 kg/m^3) and drag 1e-3 N s/m (drag rate 1.7e6 1/s, stable step 1.2e-6 s, no sub-steps; the
    // particles' load moves a vertex by < 1 nm over the run). A real cell would crumple under the
    // 8 nN of 400 particles at 20 pN (its elastic force scale mu0 x size is ~40 pN).
    // 400 particles released 2.2 um above its centre, pushed down (-z) by 20 pN into the dimple.
    // Distances as for the wall; no particle inside (winding number), no NaN. 3000 steps (all
    // arrive within ~150).
    for (double depth : {1e7, 1e8}) {
        Scene s(pressed_particles(depth, "[0, 0, -20]", "{region: point, point: [10, 0, 2.2]}",
                                  "  cells: {type: membrane_sl, mesh: {vertices: 162}, drag: 1e-3 N*s/m, cell_density: 1e9 kg/m^3, "
                                  "cells: {centres: [10, 0, 0]}}\n"));
        const Morse m = s.contact->particle_cell();
        const double entry = m.r0 - entry_allowance(20e-12, s.sim->units().dt(), s.ld->zeta_si(), s.ld->kT_si());
        double rmin = 1e300;
        for (int k = 0; k < 30; ++k) {
            s.sim->advance(100);
            rmin = std::min(rmin, s.contact->stats().min_particle_cell);
        }
        EXPECT_EQ(s.ld->wall_clearance().second, 0) << "NaN positions";
        EXPECT_GE(rmin, entry) << "D_e = " << depth << " kT";
        // No pressed bound here: on the faceted dimple the load's tangential part pushes a particle
        // across a crease into the next face's range every step, a free step again (docs/contact.md).
        EXPECT_GE(s.contact->stats().particle_cell, 200) << "the particles must be pressed onto the cell";
        EXPECT_EQ(s.contact->particles_inside(), 0);
    }
}

TEST(ContactHardCases, ThePapersDepthNeedsTheImplicitStepTheExplicitOneDiverges)
{
    // Negative control of the remedy: the same particles integrated explicitly (K dropped) at the
    // same step. With dt k/zeta ~ 100 a pressed particle overshoots by ~100x its penetration each step:
    // the explicit update leaves the contact range or lands far inside it; the implicit one does not.
    Scene s(pressed_particles(1e7, "[0, 20, 0]", "{region: uniform, radius_fraction: 0.95}"));
    s.sim->advance(2000); // all 400 arrive (7.8 um at 6.2 nm per step)
    const Morse m = s.contact->particle_wall();
    // Pressed particles, each kicked outward by one thermal step sqrt(2 D dt) (1.6 nm), then 20 steps
    // along the wall normal with the Morse force and the load: explicit, r += dt F/zeta, against
    // the linearly implicit r += dt F/zeta / (1 + dt k/zeta) of the particle module.
    const auto pf = s.contact->particle_forces();
    const double fs = s.sim->units().scale(dim::force), dx = s.sim->domain().dx(), dt = s.sim->units().dt();
    const double zeta = s.ld->zeta_si(), kick = std::sqrt(2.0 * s.ld->kT_si() * dt / zeta);
    const double r_bal = m.r0 - penetration(m, 20e-12);
    int diverged = 0, pressed = 0, implicit_ok = 0;
    const auto x = s.ld->fields().x;
    const auto o = s.sim->domain().origin();
    const double R = s.sim->domain().tube_radius();
    for (long i = 0; i < s.ld->count(); ++i) {
        const double p[3] = {o[0] + x(i, 0) * dx, o[1] + x(i, 1) * dx, o[2] + x(i, 2) * dx};
        const double r_i = R - std::hypot(p[1], p[2]);
        if (!(r_i < m.r0)) continue;
        ++pressed;
        double re = r_i + kick, ri = r_i + kick;
        for (int step = 0; step < 20; ++step) {
            if (std::abs(re - r_bal) < 1e-6) re += dt * (morse(m, re).Fn - 20e-12) / zeta;
            const auto v = morse(m, ri);
            ri += dt * (v.Fn - 20e-12) / zeta / (1.0 + dt * v.k / zeta);
        }
        if (!(std::abs(re - r_bal) < 1e-9)) ++diverged;   // 1 nm from the balance: not held
        if (std::abs(ri - r_bal) < 1e-10) ++implicit_ok;
    }
    (void)pf;
    (void)fs;
    ASSERT_EQ(pressed, 400);
    EXPECT_EQ(implicit_ok, pressed);   // the implicit step returns every one to the balance (0.1 nm)
    EXPECT_EQ(diverged, pressed);      // the explicit one loses every one
}

TEST(ContactHardCases, TwoCellsPressedTogetherDoNotCrossAndDoWithoutCellCellContact)
{
    // Two cells stacked along z (rims 0.1 um apart), each pulled apart along z by 50 pN per side:
    // the lower cell's top side is pulled up into the upper cell's bottom side, pulled down.
    // 3000 steps of 1 us (3 ms, three membrane relaxation times drag/mu0 ~ 1 ms).
    auto deck = [](bool cc) {
        return tube_deck(std::string("  contact: {type: contact_morse, membrane: cells, cell_cell: {enabled: ") +
                             (cc ? "true" : "false") + "}}\n"
                             "  cells: {type: membrane_sl, mesh: {vertices: 162}, cells: {centres: [10, 0, 1.35, 10, 0, "
                             "-1.35]}, load: {force: 50 pN, axis: z}}\n",
                         "12 um", "1e-6 s");
    };
    auto min_cross = [](Scene& s) {
        // Smallest signed distance of a vertex of one cell to the other cell (via a contact module
        // that always evaluates the cell-cell pair, so the control can be measured too).
        return s.contact->stats().min_cell_cell;
    };
    {
        Scene s(deck(true));
        double worst = 1e300;
        for (int k = 0; k < 30; ++k) {
            s.sim->advance(100);
            worst = std::min(worst, min_cross(s));
        }
        EXPECT_GT(worst, 0.0) << "a vertex crossed into the other cell";
        EXPECT_LT(worst, s.contact->cell_cell().r0) << "the cells must be pressed into the range";
    }
    {
        // Control: the pair off; measure crossing with the winding number of every vertex.
        Scene s(deck(false));
        s.sim->advance(3000);
        const auto x = s.cells->positions();
        const auto& cl = s.cells->cells();
        Scene probe(deck(true)); // its surface machinery, moved to the control's positions
        Kokkos::deep_copy(probe.cells->mesh().x, s.cells->mesh().x); // what the contact reads
        probe.cells->published_positions_changed();
        probe.contact->evaluate();
        long inside = 0;
        for (int c = 0; c < 2; ++c)
            for (int v = cl.vert_off[c]; v < cl.vert_off[c + 1]; ++v) {
                const double p[3] = {x(v, 0), x(v, 1), x(v, 2)};
                if (probe.contact->surface()->winding_number(p, 1 - c) > 0.5) ++inside;
            }
        EXPECT_GT(inside, 0) << "without cell-cell contact the loads should press the cells into each other";
    }
}

namespace {
/// One 613-vertex RBC (the paper's) in a 20 um tube (its wall out of reach), contact with `self` (cell_cell.self), with its
/// published vertices moved by `move` (lattice units; z along the disc's axis) and evaluated once.
struct SelfProbe {
    long self = 0;              ///< self contacts found
    double up = 0.0, down = 0.0; ///< smallest F_z over the upper-sheet contacts, largest over the lower
    double net = 0.0, scale = 0.0; ///< |sum of the vertex forces| and sum of |F|
    std::vector<double> fz;        ///< F_z on every vertex (lattice units)
};
template <class Move>
SelfProbe self_probe(bool self, Move move)
{
    Scene s(tube_deck(std::string("  contact: {type: contact_morse, membrane: cells, cell_cell: {self: ") +
                      (self ? "true" : "false") + "}}\n  cells: {type: membrane_sl, cells: {centres: [10, 0, 0]}}\n", "20 um"));
    auto& mesh = s.cells->mesh();
    double zc = 0.0;
    for (long v = 0; v < mesh.nv; ++v) zc += mesh.x(v, 2) / double(mesh.nv);
    std::vector<int> side(mesh.nv); // +1 upper sheet, -1 lower, 0 the rim (within 0.025 um of the middle)
    for (long v = 0; v < mesh.nv; ++v) side[v] = mesh.x(v, 2) > zc + 0.05 ? 1 : (mesh.x(v, 2) < zc - 0.05 ? -1 : 0);
    move(mesh, zc);
    s.cells->published_positions_changed();
    s.contact->evaluate();
    SelfProbe r;
    r.self = s.contact->stats().cell_self;
    r.up = 1e300;
    r.down = -1e300;
    const auto f = s.contact->vertex_forces().f;
    double net[3] = {0, 0, 0};
    for (long v = 0; v < mesh.nv; ++v) {
        r.fz.push_back(f(v, 2));
        const double a = std::sqrt(f(v, 0) * f(v, 0) + f(v, 1) * f(v, 1) + f(v, 2) * f(v, 2));
        r.scale += a;
        for (int d = 0; d < 3; ++d) net[d] += f(v, d);
        if (a == 0.0) continue;
        if (side[v] > 0) r.up = std::min(r.up, f(v, 2));
        if (side[v] < 0) r.down = std::max(r.down, f(v, 2));
    }
    r.net = std::sqrt(net[0] * net[0] + net[1] * net[1] + net[2] * net[2]);
    return r;
}
} // namespace

TEST(ContactHardCases, SqueezedOrFoldedSheetsOfACellArePushedApart)
{
    // Squeezed between neighbours (stacked parachutes in the 20 um tube at phi = 0.05) the two sheets
    // of a cell met and passed through each other: no pair acted between them, and the cytoplasm
    // between sheets closer than dx is not resolved by the fluid. A neighbour's vertex then found
    // itself "inside" the crossed sheet (signed distance -0.24 um), took the Morse branch at r < 0
    // and broke a link (docs/contact.md, "A cell's own opposite sheet"). cell_cell.self puts the
    // cell-cell Morse between a vertex and its own membrane's opposite sheet, at the unsigned distance.
    // 1. The stress-free RBC (Evans-Fung, thinnest 0.81 um at the dimple, beyond 2 r0 = 0.5 um): no
    //    self contact (no false positive of the facing test on the rim's curvature).
    const SelfProbe rest = self_probe(true, [](const SurfaceMesh&, double) {});
    EXPECT_EQ(rest.self, 0) << "the resting cell's sheets are beyond the range";
    // 2. Squashed along its axis to 12 % of its thickness (0.1 um at the dimple, 0.29 um at the rim,
    //    r0 = 0.25 um): contacts between the sheets, every force on a touching upper-sheet vertex up and
    //    on a lower-sheet one down (the rim's, at mid-height, point outward), and no net force (action and reaction within one cell; bound 1e-12
    //    of sum |F|, round-off of the barycentric split).
    auto squash = [](const SurfaceMesh& m, double zc) {
        for (long v = 0; v < m.nv; ++v) m.x(v, 2) = zc + 0.12 * (m.x(v, 2) - zc);
    };
    const SelfProbe sq = self_probe(true, squash);
    std::printf("[ measured ] squashed cell: %ld self contacts, min F_z on the upper sheet %.3e, max on the lower %.3e, "
                "|net|/sum|F| %.2e\n", sq.self, sq.up, sq.down, sq.net / sq.scale);
    EXPECT_GT(sq.self, 100) << "the squashed sheets must meet";
    EXPECT_GT(sq.up, 0.0) << "the upper sheet must be pushed up";
    EXPECT_LT(sq.down, 0.0) << "the lower sheet must be pushed down";
    EXPECT_LT(sq.net, 1e-12 * sq.scale);
    // Negative control: without the pair the squashed cell feels no force at all.
    const SelfProbe off = self_probe(false, squash);
    EXPECT_EQ(off.self, 0);
    EXPECT_EQ(off.scale, 0.0) << "control: nothing else acts on a lone cell away from the wall";
    // 3. Through the outside: the resting cell folded shut like a taco, its half x > xc turned 180 deg
    //    about the y-parallel axis 0.075 um above its highest point, so that the two halves' upper
    //    sheets face each other across 0.15 um of outside (r0 = 0.25 um) near the rims' crests. Each
    //    side is pushed away from the other: the lower half's touching upper-sheet vertices down, the
    //    folded half's up (a separation measured "through the cell" would take the gap for a crossing,
    //    r < 0, and pull them through each other with ~10 nN: what broke the phi = 0.05 paper case at
    //    step 15 587 in this pair's first form, which here pushes all 68 touching crest vertices towards
    //    the other side). Vertices within 1 um of the fold are left out: the
    //    triangles across it, stretched up to the folded half, make a wall there.
    std::vector<int> half(1); // per vertex: -1 the lower half, +1 the folded one, 0 near the fold or lower sheet
    const SelfProbe fold = self_probe(true, [&](const SurfaceMesh& m, double zc) {
        double xc = 0.0, zmax = -1e300;
        for (long v = 0; v < m.nv; ++v) {
            xc += m.x(v, 0) / double(m.nv);
            zmax = std::max(zmax, m.x(v, 2));
        }
        const double zf = zmax + 0.15; // lattice units: 0.075 um above the crest, a gap of 0.15 um
        half.assign(m.nv, 0);
        for (long v = 0; v < m.nv; ++v) {
            const bool up = m.x(v, 2) > zc + 0.05;
            if (m.x(v, 0) < xc - 2.0 && up) half[v] = -1;
            if (m.x(v, 0) > xc + 2.0 && up) half[v] = 1;
            if (m.x(v, 0) > xc) {
                m.x(v, 0) = 2.0 * xc - m.x(v, 0);
                m.x(v, 2) = 2.0 * zf - m.x(v, 2);
            }
        }
    });
    long below = 0, above = 0, wrong = 0;
    for (std::size_t v = 0; v < half.size(); ++v) {
        if (half[v] == 0 || fold.fz[v] == 0.0) continue;
        (half[v] < 0 ? below : above) += 1;
        if (half[v] * fold.fz[v] < 0.0) ++wrong;
    }
    std::printf("[ measured ] folded cell: %ld self contacts; touching crest vertices %ld below, %ld above, %ld pushed "
                "towards the other side\n", fold.self, below, above, wrong);
    EXPECT_GT(below, 5) << "the folded halves must touch (else the test is empty)";
    EXPECT_GT(above, 5);
    EXPECT_EQ(wrong, 0) << "each sheet must be pushed away from the other";
}

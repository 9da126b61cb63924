// hemoscale — tests/unit/contact_morse/test_contact_kernels.cpp
// Requirements (issue 8): the Morse branch of eqn:Morse is zero and continuous at r0, its force
// and stiffness are -U' and U'' (finite differences); the closest point on a triangle is the
// nearest of a dense sample; the wall kernel is Domain::wall_distance; in scenes with every pair
// type the contact forces on particles and vertices are -grad U (central differences on the total
// energy), action and reaction cancel, and the binned search finds exactly the pairs of a
// brute-force search, also for cells across the periodic tube ends.
#include "tests/support/contact_scene.hpp"

#include "modules/contact_morse/kernels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace hemoscale;
using namespace hemoscale::contact_morse;
using contact_test::Scene;
using contact_test::tube_deck;

TEST(ContactKernels, MorseIsZeroAndContinuousAtR0AndItsForceIsMinusTheGradient)
{
    const double kT = k_boltzmann * 310.0;
    const Morse m{1e7 * kT, 2e6, 15e-9};
    const auto at = morse(m, m.r0), beyond = morse(m, m.r0 * (1.0 + 1e-12));
    EXPECT_EQ(at.U, 0.0);
    EXPECT_EQ(at.Fn, 0.0);
    EXPECT_EQ(beyond.U, 0.0);
    // U'' at r0 is 2 beta^2 D_e (the stiffness the margins use); 1e-14: a few roundings.
    EXPECT_NEAR(at.k / morse_stiffness_r0(m), 1.0, 1e-14);
    for (double r : {14e-9, 10e-9, 5e-9, 0.0, -5e-9, -15e-9}) {
        // Step 1e-12 m: truncation (beta h)^2 ~ 1e-24 and (h/scale)^2 far below round-off
        // eps U/(h F) <= 1e-9 (U/F <= 1/beta there): 1e-6 relative.
        const double h = 1e-12;
        const auto v = morse(m, r), vp = morse(m, r + h), vm = morse(m, r - h);
        EXPECT_NEAR(-(vp.U - vm.U) / (2 * h) / v.Fn, 1.0, 1e-6) << r;
        EXPECT_NEAR(-(vp.Fn - vm.Fn) / (2 * h) / v.k, 1.0, 1e-6) << r;
        EXPECT_GT(v.Fn, 0.0);
    }
}

TEST(ContactKernels, ClosestPointOnTriangleIsTheNearestOfADenseSample)
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const int n = 300; // sample spacing 1/300 of an edge: a sample lies within |e|/300 of any point
    for (int trial = 0; trial < 200; ++trial) {
        const double e1[3] = {u(rng), u(rng), u(rng)}, e2[3] = {u(rng), u(rng), u(rng)};
        const double p[3] = {2 * u(rng), 2 * u(rng), 2 * u(rng)};
        const Closest c = closest_on_triangle(p, e1, e2);
        EXPECT_NEAR(c.w[0] + c.w[1] + c.w[2], 1.0, 1e-12);
        for (double w : c.w) EXPECT_GE(w, -1e-12);
        double q[3], d2 = 0.0;
        for (int k = 0; k < 3; ++k) {
            q[k] = c.w[1] * e1[k] + c.w[2] * e2[k];
            d2 += (p[k] - q[k]) * (p[k] - q[k]);
        }
        double best = 1e300;
        for (int i = 0; i <= n; ++i)
            for (int j = 0; i + j <= n; ++j) {
                double s2 = 0.0;
                for (int k = 0; k < 3; ++k) {
                    const double y = (double(i) * e1[k] + double(j) * e2[k]) / n - p[k];
                    s2 += y * y;
                }
                best = std::min(best, s2);
            }
        const double emax = std::max(std::sqrt(dot3(e1, e1)), std::sqrt(dot3(e2, e2)));
        // Never farther than a sample; at most one sample spacing closer (2 |e|/n covers the diagonal).
        EXPECT_LE(std::sqrt(d2), std::sqrt(best) + 1e-12);
        EXPECT_GE(std::sqrt(d2), std::sqrt(best) - 2.0 * emax / n);
    }
}

TEST(ContactKernels, WallKernelIsTheDomainsWall)
{
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-5e-6, 5e-6);
    for (Shape s : {Shape::Tube, Shape::Channel}) {
        const Domain d = Domain::make(s, 0.5e-6, 10e-6, 10e-6, 10e-6);
        const Wall w{s == Shape::Tube ? 2 : 1, d.tube_radius(), d.channel_height()};
        for (int i = 0; i < 100; ++i) {
            const double p[3] = {u(rng), u(rng), u(rng)};
            double r, n[3];
            ASSERT_TRUE(wall_distance(w, p, r, n));
            EXPECT_EQ(r, d.wall_distance({p[0], p[1], p[2]})); // the same formula: the same bits
            // n = grad r by central differences (r is linear or a cone: 1e-6 is round-off)
            for (int k = 0; k < 3; ++k) {
                double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]}, ra, rb, na[3];
                a[k] += 1e-10;
                b[k] -= 1e-10;
                wall_distance(w, a, ra, na);
                wall_distance(w, b, rb, na);
                EXPECT_NEAR((ra - rb) / 2e-10, n[k], 1e-5);
            }
        }
    }
}

namespace {

// Two 162-vertex cells stacked along z at x0 (rims ~0.1 um apart: cell-cell contact), in a tube.
std::string two_cells(const std::string& centres, const std::string& diameter, const std::string& extra = "")
{
    return tube_deck("  contact: {type: contact_morse, particles: particles, membrane: cells" + extra + "}\n"
                     "  particles: {type: brownian_ld, count: 60, diameter: 10 nm, placement: {region: point, point: "
                     "[18, 0, 0]}}\n"
                     "  cells: {type: membrane_sl, mesh: {vertices: 162}, cells: {centres: " + centres + "}}\n",
                     diameter);
}

// Put particles near random triangles (signed offsets -0.6 .. 0.9 r0 along the face normal) and,
// from `wall_from` on, near the wall (0.3 .. 0.95 r0 from it, away from the cells along x).
void place(Scene& s, long wall_from, std::uint64_t seed)
{
    auto x = s.ld->fields().x;
    const auto mx = s.cells->positions();
    const auto& cl = s.cells->cells();
    const double r0 = s.contact->particle_cell().r0, dx = s.sim->domain().dx();
    const auto o = s.sim->domain().origin();
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (long i = 0; i < s.ld->count(); ++i) {
        double p[3];
        if (i < wall_from) {
            const int t = int(u(rng) * cl.nt) % cl.nt;
            const int a = cl.tri(t, 0), b = cl.tri(t, 1), c = cl.tri(t, 2);
            double e1[3], e2[3], n[3];
            for (int k = 0; k < 3; ++k) {
                e1[k] = mx(b, k) - mx(a, k);
                e2[k] = mx(c, k) - mx(a, k);
            }
            n[0] = e1[1] * e2[2] - e1[2] * e2[1];
            n[1] = e1[2] * e2[0] - e1[0] * e2[2];
            n[2] = e1[0] * e2[1] - e1[1] * e2[0];
            const double ln = std::sqrt(dot3(n, n)), s0 = (-0.6 + 1.5 * u(rng)) * r0;
            double w1 = u(rng), w2 = u(rng);
            if (w1 + w2 > 1) { w1 = 1 - w1; w2 = 1 - w2; }
            for (int k = 0; k < 3; ++k) p[k] = mx(a, k) + w1 * e1[k] + w2 * e2[k] + s0 * n[k] / ln;
        } else {
            const double R = s.sim->domain().tube_radius(), th = 6.283185307179586 * u(rng);
            const double rho = R - (0.3 + 0.65 * u(rng)) * s.contact->particle_wall().r0;
            p[0] = 1e-6 + 3e-6 * u(rng);
            p[1] = rho * std::cos(th);
            p[2] = rho * std::sin(th);
        }
        const double L = s.sim->domain().length();
        p[0] -= L * std::floor(p[0] / L);
        for (int k = 0; k < 3; ++k) x(i, k) = (p[k] - o[k]) / dx;
    }
}

struct FdResult {
    double worst = 0.0; ///< largest error over its allowance
    long checked = 0;
};

// Allowance of a central difference with h = 1e-12 m: truncation (h/l)^2 |F| with l the smallest
// length of the energy (1/beta >= 0.125 um; the distance to the surface, >= ~1 nm, sets the
// curvature of r near edges and vertices) <= 1e-6 |F|; round-off 4 eps E/h of the total energy E.
double allowed(double mag, double E) { return 1e-6 * mag + 4.0 * 2.2e-16 * std::abs(E) / 1e-12; }

// Central differences of the total contact energy against the published forces (SI).
FdResult fd_check(Scene& s, bool particles, long stride)
{
    FdResult res;
    auto& c = *s.contact;
    const double fs = s.sim->units().scale(dim::force), dx = s.sim->domain().dx();
    const double h = 1e-12; // m
    c.evaluate();
    if (particles) {
        auto x = s.ld->fields().x;
        // A copy (create_mirror always allocates): the live view changes with every evaluation.
        const auto f0 = Kokkos::create_mirror(c.particle_forces().f);
        Kokkos::deep_copy(f0, c.particle_forces().f);
        for (long i = 0; i < s.ld->count(); i += stride)
            for (int d = 0; d < 3; ++d) {
                // Relative to the force's magnitude (a component may vanish along a normal).
                const double F = f0(i, d) * fs, keep = x(i, d);
                const double mag = fs * std::sqrt(f0(i, 0) * f0(i, 0) + f0(i, 1) * f0(i, 1) + f0(i, 2) * f0(i, 2));
                if (mag < 1e-15) continue; // no contact
                x(i, d) = keep + h / dx;
                c.evaluate();
                const double Ep = c.stats().energy;
                x(i, d) = keep - h / dx;
                c.evaluate();
                const double Em = c.stats().energy;
                x(i, d) = keep;
                res.worst = std::max(res.worst, std::abs(-(Ep - Em) / (2 * h) - F) / allowed(mag, Ep));
                ++res.checked;
            }
    } else {
        // The contact reads the membrane's published mesh (lattice units): move its vertices.
        auto x = s.cells->mesh().x;
        const auto f0 = Kokkos::create_mirror(c.vertex_forces().f);
        Kokkos::deep_copy(f0, c.vertex_forces().f);
        for (long v = 0; v < long(x.extent(0)); v += stride)
            for (int d = 0; d < 3; ++d) {
                const double F = f0(v, d) * fs, keep = x(v, d);
                const double mag = fs * std::sqrt(f0(v, 0) * f0(v, 0) + f0(v, 1) * f0(v, 1) + f0(v, 2) * f0(v, 2));
                if (mag < 1e-15) continue;
                x(v, d) = keep + h / dx;
                s.cells->published_positions_changed();
                c.evaluate();
                const double Ep = c.stats().energy;
                x(v, d) = keep - h / dx;
                s.cells->published_positions_changed();
                c.evaluate();
                const double Em = c.stats().energy;
                x(v, d) = keep;
                s.cells->published_positions_changed();
                res.worst = std::max(res.worst, std::abs(-(Ep - Em) / (2 * h) - F) / allowed(mag, Ep));
                ++res.checked;
            }
    }
    c.evaluate();
    return res;
}

} // namespace

// Force checks: every component of every entity in contact within allowed() (see there); a
// missing reaction or a wrong sign would be an O(1) error.
TEST(ContactForces, ParticleCellParticleWallAndCellWallForcesAreMinusTheEnergyGradient)
{
    // One cell with its rim 0.09 um from the wall of an 8 um tube: all three pairs meet. The
    // membrane's reactions are the Morse force's own (particle_cell.reaction: instantaneous): this
    // checks the potential's gradient; the transmitted reactions are checked below.
    Scene s(two_cells("[10, 0, 0]", "8 um", ", particle_cell: {reaction: instantaneous}"));
    place(s, 40, 11);
    s.contact->evaluate();
    const auto& st = s.contact->stats();
    ASSERT_GT(st.particle_cell, 20);
    ASSERT_GT(st.particle_wall, 10);
    ASSERT_GT(st.cell_wall, 0);
    const auto p = fd_check(s, true, 1);
    EXPECT_GT(p.checked, 100);
    EXPECT_LT(p.worst, 1.0);
    const auto v = fd_check(s, false, 1);
    EXPECT_GT(v.checked, 30);
    EXPECT_LT(v.worst, 1.0);
}

TEST(ContactForces, CellCellForcesAreMinusTheEnergyGradientAndActionCancelsReaction)
{
    Scene s(two_cells("[10, 0, 1.35, 10, 0, -1.35]", "12 um", ", particle_cell: {reaction: instantaneous}"));
    place(s, 60, 5); // all particles near cells, none near the wall (no external force anywhere)
    s.contact->evaluate();
    const auto& st = s.contact->stats();
    ASSERT_GT(st.cell_cell, 10);
    ASSERT_GT(st.particle_cell, 30);
    ASSERT_EQ(st.particle_wall, 0);
    ASSERT_EQ(st.cell_wall, 0);
    const auto v = fd_check(s, false, 1);
    EXPECT_GT(v.checked, 30);
    EXPECT_LT(v.worst, 1.0);
    const auto p = fd_check(s, true, 2);
    EXPECT_GT(p.checked, 30);
    EXPECT_LT(p.worst, 1.0);
    // Total force: particles and vertices (lattice -> N); zero up to round-off of the sum, 1e-12 of sum |F|.
    const double fs = s.sim->units().scale(dim::force);
    const auto pf = s.contact->particle_forces().f;
    const auto vf = s.contact->vertex_forces().f;
    for (int d = 0; d < 3; ++d) {
        double sum = 0.0, mag = 0.0;
        for (long i = 0; i < long(pf.extent(0)); ++i) { sum += pf(i, d) * fs; mag += std::abs(pf(i, d) * fs); }
        for (long v2 = 0; v2 < long(vf.extent(0)); ++v2) { sum += vf(v2, d) * fs; mag += std::abs(vf(v2, d) * fs); }
        ASSERT_GT(mag, 0.0);
        EXPECT_LT(std::abs(sum), 1e-12 * mag) << d;
    }
}

// The membrane's reactions to overdamped particles (particle_cell.reaction: transmitted, the
// default) are what each particle's linearly implicit step passes on, and brownian_ld hands the
// fluid the rest: over a step the massless particles give fluid and membranes zero net momentum.
// Checked against brownian_ld's own reaction (its Forces phase, an independent formula: zeta (v_p
// - u), v_p from the implicit solve), with the particles carried by a fluid velocity u != 0 at each
// point. Each particle's sum is exact up to round-off (1e-12 of sum |F|). Control: the
// instantaneous reaction -C leaves a third of the exchanged force unbalanced (measured 0.36; h k/zeta
// up to 122 here).
TEST(ContactForces, TransmittedReactionsGiveFluidAndMembranesNoNetMomentum)
{
    for (const std::string reaction : {"transmitted", "instantaneous"}) {
        Scene s(two_cells("[10, 0, 1.35, 10, 0, -1.35]", "12 um", ", particle_cell: {reaction: " + reaction + "}"));
        place(s, 60, 5);
        const auto& pts = s.ld->fields();
        for (long i = 0; i < pts.n; ++i)
            for (int d = 0; d < 3; ++d) pts.u(i, d) = 1e-3 * double((i + d) % 5 - 2); // dx/dt
        s.contact->evaluate();
        ASSERT_EQ(s.contact->stats().particle_wall, 0);
        ASSERT_GT(s.contact->stats().particle_cell, 30);
        s.ld->run(Phase::Forces, StepInfo{0, 0.0, s.sim->units().dt(), 0, 1});
        const auto vf = s.contact->vertex_forces().f;
        double worst = 0.0, stiff = 0.0;
        for (int d = 0; d < 3; ++d) {
            double sum = 0.0, mag = 0.0;
            for (long i = 0; i < pts.n; ++i) { sum += pts.reaction(i, d); mag += std::abs(pts.reaction(i, d)); }
            for (long v = 0; v < long(vf.extent(0)); ++v) { sum += vf(v, d); mag += std::abs(vf(v, d)); }
            ASSERT_GT(mag, 0.0);
            worst = std::max(worst, std::abs(sum) / mag);
        }
        const auto K = s.contact->particle_forces().K;
        for (long i = 0; i < pts.n; ++i) stiff = std::max(stiff, (K(i, 0) + K(i, 1) + K(i, 2)) / pts.zeta);
        std::printf("[ measured ] %s: |net| / sum |F| = %.3g (largest h k/zeta %.3g)\n", reaction.c_str(), worst, stiff);
        if (reaction == "transmitted")
            EXPECT_LT(worst, 1e-12);
        else
            EXPECT_GT(worst, 0.1) << "control: the instantaneous reaction must leave momentum unbalanced";
    }
}

TEST(ContactSearch, BinnedSearchFindsTheBruteForcePairsAcrossThePeriodicEnds)
{
    // Cells centred 0.5 um and 19.5 um along a 20 um tube: both straddle the periodic ends.
    Scene s(two_cells("[0.5, 0, 1.35, 19.5, 0, -1.35]", "12 um", ", particle_cell: {gap: 200 nm}"));
    const Surface& surf = *s.contact->surface();
    const SurfaceQuery& q = surf.query();
    const auto& cl = s.cells->cells();
    const double L = s.sim->domain().length();
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    long found = 0, across = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        // Points near the surfaces (a vertex plus up to 0.3 um), wrapped into the box.
        const int v = int(u(rng) * cl.nv) % cl.nv;
        double p[3];
        for (int k = 0; k < 3; ++k) p[k] = s.cells->positions()(v, k) + 0.6e-6 * (u(rng) - 0.5);
        const bool wrapped = p[0] < 0.0 || p[0] >= L;
        p[0] -= L * std::floor(p[0] / L);
        std::vector<std::pair<int, double>> binned, brute;
        q.for_each_cell(p, -1, [&](const Hit& h) { binned.push_back({h.tri, h.dist}); });
        for (int c = 0; c < surf.cells(); ++c) {
            int best = -1;
            double bd = 1e300;
            for (int t = cl.tri_off[c]; t < cl.tri_off[c + 1]; ++t) {
                // Independent of the anchors and minimum image: the nearest of the images -1, 0, +1.
                double dmin = 1e300;
                for (int img = -1; img <= 1; ++img) {
                    double a[3], e1[3], e2[3], pp[3];
                    for (int k = 0; k < 3; ++k) {
                        a[k] = s.cells->positions()(cl.tri(t, 0), k) + (k == 0 ? img * L : 0.0);
                        e1[k] = s.cells->positions()(cl.tri(t, 1), k) - s.cells->positions()(cl.tri(t, 0), k);
                        e2[k] = s.cells->positions()(cl.tri(t, 2), k) - s.cells->positions()(cl.tri(t, 0), k);
                        pp[k] = p[k] - a[k];
                    }
                    const Closest c2 = closest_on_triangle(pp, e1, e2);
                    double d2 = 0.0;
                    for (int k = 0; k < 3; ++k) {
                        const double y = pp[k] - c2.w[1] * e1[k] - c2.w[2] * e2[k];
                        d2 += y * y;
                    }
                    dmin = std::min(dmin, std::sqrt(d2));
                }
                if (dmin <= q.radius && dmin < bd) { bd = dmin; best = t; }
            }
            if (best >= 0) brute.push_back({best, bd});
        }
        ASSERT_EQ(binned.size(), brute.size()) << "trial " << trial;
        for (std::size_t k = 0; k < brute.size(); ++k) {
            // The same nearest distance (the triangle may differ only at a tie: a shared edge or vertex).
            EXPECT_NEAR(binned[k].second, brute[k].second, 1e-15);
        }
        found += long(brute.size());
        if (wrapped && !brute.empty()) ++across;
    }
    EXPECT_GT(found, 1000);  // the test sees pairs...
    EXPECT_GT(across, 50);   // ...and pairs across the periodic ends
}

TEST(ContactSearch, SignedDistanceIsNegativeInsideACell)
{
    Scene s(two_cells("[10, 0, 0]", "12 um"));
    const SurfaceQuery& q = s.contact->surface()->query();
    const auto mx = s.cells->positions();
    const auto& cl = s.cells->cells();
    // Points displaced from vertices along +-(vertex pseudonormal): outside and inside, checked
    // against the winding number.
    long in = 0, out = 0;
    for (int v = 0; v < cl.nv; ++v) {
        const double n[3] = {q.vn(v, 0), q.vn(v, 1), q.vn(v, 2)}, ln = std::sqrt(dot3(n, n));
        for (double sgn : {-1.0, 1.0}) {
            double p[3];
            for (int k = 0; k < 3; ++k) p[k] = mx(v, k) + sgn * 5e-9 * n[k] / ln;
            int hits = 0;
            q.for_each_cell(p, -1, [&](const Hit& h) {
                ++hits;
                EXPECT_EQ(h.r < 0.0, sgn < 0.0) << v;
            });
            EXPECT_EQ(hits, 1);
            const double w = s.contact->surface()->winding_number(p, 0);
            EXPECT_NEAR(w, sgn < 0.0 ? 1.0 : 0.0, 1e-6);
            (sgn < 0.0 ? in : out) += 1;
        }
    }
    EXPECT_EQ(in, cl.nv);
    EXPECT_EQ(out, cl.nv);
}

TEST(ContactModule, RunsBeforeItsTargetsWhateverTheDeckOrderAndBuildsOnlyThePairsOfTheScene)
{
    // Listed after the particles: the scheduler still runs the contact first in Forces (it writes
    // what they read), so the particles take this step's contact force, and the state is the
    // same as with the contact listed first.
    const std::string particles = "  particles: {type: brownian_ld, count: 10, diameter: 10 nm, "
                                  "placement: {region: uniform, radius_fraction: 0.98}, external_force: [0, 0.2, 0]}\n";
    const std::string contact = "  contact: {type: contact_morse, particles: particles}\n";
    Scene after(tube_deck(particles + contact, "4 um"));
    Scene first(tube_deck(contact + particles, "4 um"));
    const auto forces = after.sim->scheduler().phase_table()[0].second;
    ASSERT_EQ(forces.size(), 2u);
    EXPECT_EQ(forces[0]->name(), "contact");
    after.sim->advance(5);
    first.sim->advance(5);
    EXPECT_EQ(after.ld->state_hash(), first.ld->state_hash());
    // A box has no walls and this scene no cells: no pair, no surface, no search.
    Scene box("scene: {name: box}\ndomain: {shape: box, length: 4 um, width: 4 um, height: 4 um, dx: 0.5 um}\n"
              "time: {steps: 1, dt: 1e-7 s}\nmodules:\n"
              "  contact: {type: contact_morse, particles: particles}\n"
              "  particles: {type: brownian_ld, count: 10, diameter: 10 nm}\n"
              "output: {snapshots: 0, series: 0, checkpoints: 0}\n");
    EXPECT_TRUE(box.contact->active_pairs().empty());
    EXPECT_EQ(box.contact->surface(), nullptr);
    box.sim->advance(1);
    EXPECT_EQ(box.contact->stats().particle_wall + box.contact->stats().particle_cell, 0);
}

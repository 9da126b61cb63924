// hemoscale — tests/verification/membrane_sl/test_relaxed_shape.cpp
/*! The relaxed cell stays biconcave (validation-data.md section 2): relaxed with the module's
 *  dynamics to equilibrium, the 613- and 642-vertex RBCs keep area and volume within 0.5 % of the
 *  mesh's own reference and diameter (7.82 um), centre thickness (0.810 um) and maximum thickness
 *  (2.566 um) within 3 % of Evans-Fung; the same check fails for a cup (stomatocyte-like bend of
 *  the relaxed cell) and for a sphere of equal area, so it can fail.
 *
 *  Bending: the default, stress-free bending (theta0: reference, each edge's spontaneous angle its
 *  reference angle), makes the mesh the model's equilibrium, and a cell started 3 % perturbed must
 *  find its way back (with the weak drag used here for speed, a 10 % perturbation releases enough
 *  energy into the nearly undamped stiff modes to drive links to l_m; test_hard_cases relaxes 30 %
 *  perturbations with the default, overdamped drag).
 *
 *  No uniform spontaneous angle holds the Evans-Fung shape with k_c = 2.4e-19 J and mu0 = 6.3 uN/m
 *  (docs/membrane.md): Evans-Fung is not a Helfrich equilibrium at its own area and volume (the
 *  axisymmetric Helfrich minimum has a 1.19 um centre for c0 = 0, 1.26 um for the formula's c0), and
 *  the stress-free network only partly resists. Measured, 613 vertices: centre +22 % with the
 *  formula's 6.275 deg, +23 % with theta0 = 0. Those two relaxed cells are the negative controls of
 *  the check (bulged dimples must fail it); area, volume and diameter still hold and are asserted.
 */
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {

struct Relaxed {
    ShapeMetrics start, end;
    double area_error = 0, volume_error = 0;
    int inverted = 0;
    TriMesh mesh;
};

Relaxed relax(const std::string& extra, long steps = 8000)
{
    Deck d = Deck::from_string("scene: {name: relax}\n"
                               "domain: {shape: box, length: 12 um, height: 12 um, width: 12 um, dx: 0.5 um}\n"
                               "time: {dt: 1e-7 s, steps: 1}\n"
                               "modules:\n  rbc:\n    type: membrane_sl\n" + extra +
                               "    drag: 3e-12 N*s/m\n    write_meshes: false\n"
                               "output: {snapshots: 0, series: 0}\n");
    Registry reg;
    register_all(reg);
    Simulation sim(d, reg, MPI_COMM_WORLD);
    sim.setup();
    auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
    Relaxed r;
    r.start = shape_metrics(m->cell_mesh(0));
    // 8000 steps (default) of 0.9 x the stable step: about 30 damping times of the cell-scale modes (the
    // energy then changes by < 1e-9 per 1000 steps).
    m->advance(steps, 0.9 * m->dt_bound());
    r.mesh = m->cell_mesh(0);
    r.end = shape_metrics(r.mesh);
    std::tie(r.area_error, r.volume_error) = m->area_volume_errors();
    r.inverted = count_inverted(m->cells(), m->positions());
    return r;
}

void print(const char* what, int nv, const Relaxed& r)
{
    std::printf("[ measured ] %s, Nv = %d: area %.3f %%, volume %.3f %% off the mesh; D %.3f um (start %.3f), "
                "centre %.3f um (%.3f), max %.3f um (%.3f)\n",
                what, nv, 100 * r.area_error, 100 * r.volume_error, r.end.diameter, r.start.diameter,
                r.end.centre_thickness, r.start.centre_thickness, r.end.max_thickness, r.start.max_thickness);
}

} // namespace

TEST(MembraneRelaxedShape, DefaultBendingReturnsToTheBiconcaveShape)
{
    for (int nv : {613, 642}) {
        // The default bending (theta0: reference), spelled out nowhere in the deck.
        const Relaxed r = relax("    mesh: {vertices: " + std::to_string(nv) + ", perturbation: 0.03}\n");
        print("default (theta0 reference), 3 % perturbed start", nv, r);
        EXPECT_LT(r.area_error, 0.005);
        EXPECT_LT(r.volume_error, 0.005);
        const BiconcaveCheck c = check_biconcave(r.end);
        EXPECT_TRUE(c.pass(0.03)) << c.describe();
        EXPECT_EQ(r.inverted, 0);
        // The check fails for a cup made from the relaxed cell and for a sphere of equal area.
        TriMesh relaxed = r.mesh;
        centre_mesh(relaxed);
        const BiconcaveCheck cup = check_biconcave(shape_metrics(bend_into_cup(relaxed, 0.5)));
        EXPECT_FALSE(cup.pass(0.03)) << cup.describe();
        const BiconcaveCheck sph =
            check_biconcave(shape_metrics(generate_sphere(nv, std::sqrt(r.end.area / (4 * 3.14159265358979)))));
        EXPECT_FALSE(sph.pass(0.03)) << sph.describe();
        std::printf("[ measured ] cup: %s\n[ measured ] sphere: %s\n", cup.describe().c_str(), sph.describe().c_str());
    }
}

// Negative controls: a uniform spontaneous angle (the paper's formula, or none) lets the dimples
// bulge; the biconcave check must catch it, while area, volume and diameter hold.
TEST(MembraneRelaxedShape, UniformAngleBulgesTheDimplesAndFailsTheCheck)
{
    for (const char* th : {"formula", "0"}) {
        // Half the relaxation: the bulge is past 10 % by then (the check needs a failure, not its end value).
        const Relaxed r = relax(std::string("    mesh: {vertices: 613}\n    theta0: '") + th + "'\n", 4000);
        print((std::string("theta0 ") + th).c_str(), 613, r);
        EXPECT_LT(r.area_error, 0.005);
        EXPECT_LT(r.volume_error, 0.005);
        const BiconcaveCheck c = check_biconcave(r.end);
        EXPECT_LT(std::abs(c.diameter_err), 0.03);
        EXPECT_EQ(r.inverted, 0);
        // Measured +22 % (formula) and +23 % (0): well past the 3 % bound, so the check can fail.
        EXPECT_GT(c.centre_err, 0.10) << th << ": " << c.describe();
        EXPECT_FALSE(c.pass(0.03)) << th << ": " << c.describe();
    }
}

// hemoscale — tests/verification/membrane_sl/test_relaxed_shape.cpp
/*! A deformed cell, released, returns to the biconcave shape (validation-data.md section 2).
 *
 *  With the default stress-free bending (theta0: reference) and stress-free links the reference
 *  Evans-Fung mesh is the model's energy minimum, so relaxing from the mesh itself (or from a small
 *  random perturbation) proves nothing: it would pass with no bending at all. Here the 613-vertex
 *  cell starts genuinely deformed, outside the check:
 *   - bent into a cup (stomatocyte-like bend of the mesh, bend_into_cup b = 0.5): diameter +6.8 %,
 *     maximum thickness +5.0 % of Evans-Fung;
 *   - stretched by the optical-tweezers load (47.2 pN per side on 2 % of the vertices, 4000 steps to
 *     its stretched equilibrium, D_A 11.84 um: +51 %) and released.
 *  Requirement: after 4000 steps at 0.9 x dt_stable (drag 3e-12 N s/m, about 15 damping times of the
 *  cell-scale modes) both are back within 3 % of Evans-Fung in diameter (7.82 um), centre thickness
 *  (0.810 um) and maximum thickness (2.566 um) -- 3 %: validation-data.md's suggestion, about 4x the
 *  generated 613 mesh's own offset from the continuum shape (0.81 % in volume, -0.2 % in D) -- with
 *  area and volume within 0.5 % of the reference and no inverted triangle.
 *
 *  Negative controls (each must fail the same check from the same start):
 *   - no bending (bending_modulus 0): the network alone does not find the dimples back (the cup
 *     stays folded: centre thickness measured +300 %, diameter -6 %);
 *   - a wrong reduced volume: the cup relaxed with the volume target 10 % low (reduced volume 0.58
 *     instead of 0.645; centre measured -55 %);
 *   - the check itself fails for a cup made from the relaxed cell and for a sphere of equal area.
 *  And the paper's uniform spontaneous angle (theta0: formula, or 0): the dimples bulge by +22 %
 *  (+23 %), which the check catches, while area, volume and diameter hold (docs/membrane.md: no
 *  uniform angle holds the Evans-Fung shape at k_c = 2.4e-19 J, mu0 = 6.3 uN/m).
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

enum class Start { Reference, Cup, Stretched };

/// Relaxes cell 0 for `steps` steps from `start`; `volume_factor` scales the volume target (a wrong
/// reduced volume, for the negative control).
Relaxed relax(const std::string& extra, long steps = 8000, Start start = Start::Reference, double volume_factor = 1.0)
{
    Deck d = Deck::from_string("scene: {name: relax}\n"
                               "domain: {shape: box, length: 12 um, height: 12 um, width: 12 um, dx: 0.5 um}\n"
                               "time: {dt: 1e-7 s, steps: 1}\n"
                               "modules:\n  rbc:\n    type: membrane_sl\n" + extra +
                               "    drag: 3e-12 N*s/m\n    write_meshes: false\n    load: {fraction: 0.02}\n"
                               "output: {snapshots: 0, series: 0}\n");
    Registry reg;
    register_all(reg);
    Simulation sim(d, reg, MPI_COMM_WORLD);
    sim.setup();
    auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
    const double dt = 0.9 * m->dt_bound();
    if (start == Start::Cup) {
        // Bend the reference mesh into a cup about its centroid (positions in m, the mesh in um).
        TriMesh t = m->cell_mesh(0);
        double c[3] = {0, 0, 0};
        for (const auto& p : t.x)
            for (int k = 0; k < 3; ++k) c[k] += p[k] / t.nv();
        centre_mesh(t);
        const TriMesh cup = bend_into_cup(t, 0.5);
        auto x = m->positions();
        for (int v = 0; v < cup.nv(); ++v)
            for (int k = 0; k < 3; ++k) x(v, k) = (cup.x[v][k] + c[k]) * 1e-6;
    } else if (start == Start::Stretched) {
        m->set_load(47.245e-12); // Mills' 47.2 pN point; 4000 steps reach its equilibrium (test_stretching)
        m->advance(4000, dt);
        m->set_load(0.0);
    }
    if (volume_factor != 1.0) {
        auto v0 = m->cells().V0_cell; // a handle on the module's volume target
        v0(0) *= volume_factor;
    }
    Relaxed r;
    r.start = shape_metrics(m->cell_mesh(0));
    // 4000 steps of 0.9 x the stable step: about 15 damping times of the cell-scale modes (measured:
    // both deformed starts are back on the reference mesh to 1e-6 by then).
    m->advance(steps, dt);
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

TEST(MembraneRelaxedShape, ReleasedCellsReturnToTheBiconcaveShape)
{
    for (const auto& [name, start] : {std::pair<const char*, Start>{"cup", Start::Cup}, {"stretched", Start::Stretched}}) {
        const Relaxed r = relax("    mesh: {vertices: 613}\n", 4000, start);
        print((std::string("default bending, released from ") + name).c_str(), 613, r);
        // The start is outside the check (the test's start is not its answer).
        const BiconcaveCheck c0 = check_biconcave(r.start);
        EXPECT_FALSE(c0.pass(0.03)) << name << " start: " << c0.describe();
        EXPECT_LT(r.area_error, 0.005);
        EXPECT_LT(r.volume_error, 0.005);
        const BiconcaveCheck c = check_biconcave(r.end);
        EXPECT_TRUE(c.pass(0.03)) << name << ": " << c.describe();
        EXPECT_EQ(r.inverted, 0);
        if (start != Start::Cup) continue;
        // The check fails for a cup made from the relaxed cell and for a sphere of equal area.
        TriMesh relaxed = r.mesh;
        centre_mesh(relaxed);
        const BiconcaveCheck cup = check_biconcave(shape_metrics(bend_into_cup(relaxed, 0.5)));
        EXPECT_FALSE(cup.pass(0.03)) << cup.describe();
        const BiconcaveCheck sph =
            check_biconcave(shape_metrics(generate_sphere(613, std::sqrt(r.end.area / (4 * 3.14159265358979)))));
        EXPECT_FALSE(sph.pass(0.03)) << sph.describe();
        std::printf("[ measured ] cup: %s\n[ measured ] sphere: %s\n", cup.describe().c_str(), sph.describe().c_str());
    }
}

// Negative controls from the cup: without bending, or with a 10 % low volume target, the released
// cell does not come back to the biconcave shape.
TEST(MembraneRelaxedShape, WithoutBendingOrAtAWrongReducedVolumeItDoesNotReturn)
{
    const Relaxed nob = relax("    mesh: {vertices: 613}\n    bending_modulus: 0 J\n", 4000, Start::Cup);
    print("no bending, released from the cup", 613, nob);
    const BiconcaveCheck a = check_biconcave(nob.end);
    EXPECT_FALSE(a.pass(0.03)) << "without bending: " << a.describe();
    const Relaxed vol = relax("    mesh: {vertices: 613}\n", 4000, Start::Cup, 0.9);
    print("volume target x 0.9, released from the cup", 613, vol);
    const BiconcaveCheck b = check_biconcave(vol.end);
    EXPECT_FALSE(b.pass(0.03)) << "volume x 0.9: " << b.describe();
    std::printf("[ measured ] no bending: %s\n[ measured ] volume x 0.9: %s\n", a.describe().c_str(),
                b.describe().c_str());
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

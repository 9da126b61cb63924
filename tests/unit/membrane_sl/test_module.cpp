// hemoscale — tests/unit/membrane_sl/test_module.cpp
/*! The membrane_sl module: registered, configured from a deck in physical units, bad input stops
 *  with the key and the reason; the stable time step is computed (symplectic Euler closed form and
 *  the bisection agree) and enforced: 0.9x the bound runs stable, 1.1x is sub-stepped (substep) or
 *  refused (refuse), and run unchecked well above the linear limit it stops with an error instead
 *  of blowing up silently; meshes are written to HDF5 + XDMF; the state hash is reproducible.
 */
#include "core/deck.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "modules/membrane_sl/model.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {

std::string deck(const std::string& module_lines, const std::string& time = "dt: 1e-7 s, steps: 10",
                 const std::string& output = "snapshots: 0, series: 0")
{
    return "scene: {name: membrane_test}\n"
           "domain: {shape: box, length: 20 um, height: 20 um, width: 20 um, dx: 0.5 um}\n"
           "time: {" + time + "}\n"
           "modules:\n  rbc:\n    type: membrane_sl\n" + module_lines +
           "output: {" + output + "}\n";
}

struct Scene {
    Deck d;
    Registry reg;
    std::unique_ptr<Simulation> sim;
    MembraneSL* m = nullptr;
    explicit Scene(const std::string& text, const std::string& out = "")
        : d(Deck::from_string(text, "test.yaml"))
    {
        register_all(reg);
        RunOptions o;
        o.progress = false;
        o.out_dir = out.empty() ? ::testing::TempDir() + "membrane_module" : out;
        sim = std::make_unique<Simulation>(d, reg, MPI_COMM_WORLD, o);
        m = dynamic_cast<MembraneSL*>(sim->scheduler().find("rbc"));
    }
};

std::string error_of(const std::string& text)
{
    try {
        Scene r(text);
        r.sim->setup();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

/// Bound of the deck's membrane with a given drag (constructs the module only).
double bound_of(const std::string& lines)
{
    Scene r(deck(lines));
    return r.m->dt_bound();
}

} // namespace

TEST(MembraneModule, RegisteredWithDerivedNumbers)
{
    Registry reg;
    register_all(reg);
    ASSERT_TRUE(reg.has("membrane_sl"));
    Scene r(deck("    mesh: {vertices: 162}\n"));
    const Report rep = r.sim->report();
    for (const char* k : {"dt_stable", "dt_linear_limit", "omega_max", "ks", "kp_mean_link", "theta0", "vertex_mass",
                          "edge_min", "angle_min", "mesh_volume_deficit"})
        EXPECT_NE(rep.find("rbc", k), nullptr) << k;
    // theta0: reference (the default) reports the mean reference angle: a biconcave 162 mesh bends
    // by about 10 deg per edge on average (a 162-vertex sphere: 10.0 deg); the formula is selectable.
    EXPECT_GT(rep.find("rbc", "theta0")->value, 5.0);
    EXPECT_LT(rep.find("rbc", "theta0")->value, 15.0);
    Scene rf(deck("    mesh: {vertices: 162}\n    theta0: formula\n"));
    EXPECT_NEAR(rf.sim->report().find("rbc", "theta0")->value, spontaneous_angle(162) * 180 / 3.141592653589793, 1e-9);
    // M = cell mass / Nv with the default density 1100 kg/m^3 and the mesh's own volume.
    EXPECT_NEAR(r.m->vertex_mass(0), 1100.0 * rep.find("rbc", "mesh_volume")->value / 162, 1e-30);
    // The info text names the stiffest term.
    EXPECT_NE(r.sim->info(false).find("stiffest_term"), std::string::npos);
}

// The stable step's omega_max comes from cell 0 alone: every cell is the same mesh turned and moved
// (a rigid motion keeps the Hessian's spectrum). Checked against the power iteration over all cells
// at the start (= reference) state of three cells, two of them turned. Tolerance 1e-6: cell 0
// alone (600 steps) against all cells (200 steps, another start vector), both converged on this
// 162-vertex mesh (they agree to ~4e-12; on 613 vertices 200 steps stop ~5e-4 short, so the
// test keeps the small mesh), and turned positions round differently. Control: a perturbed start (a stiffer state, which the
// bound then takes from all cells) moves the all-cells value by ~1e-2, above the tolerance.
TEST(MembraneModule, OmegaMaxOfOneCellIsThatOfAllCells)
{
    const std::string cells = "    mesh: {vertices: 162}\n    cells: {centres: [0, 0, 0, 8, 0, 0, -8, 0, 0], orientations: "
                              "[1, 0, 0, 0, 0.8, 0.6, 0, 0, 0.5, 0.5, 0.5, 0.5]}\n";
    Scene r(deck(cells));
    const double one = r.m->omega_max(), all = r.m->omega_max_now(200);
    EXPECT_NEAR(one / all, 1.0, 1e-6) << "omega_max of cell 0 " << one << ", of all cells " << all;
    Scene p(deck(cells + "    mesh.perturbation: 0.1\n"));
    const double rough = p.m->omega_max_now(200);
    std::printf("[ measured ] omega_max: cell 0 %.9g, all cells %.9g (ratio - 1 = %.2e); perturbed start %.6g\n", one,
                all, one / all - 1.0, rough);
    EXPECT_GT(std::abs(rough / all - 1.0), 1e-6) << "the control's start is not stiffer";
}

TEST(MembraneModule, ReachOfTheUndeformedCellIsTheEvansFungRadius)
{
    // The paper's RBC (Evans-Fung profile, R0 = 3.91 um): its farthest vertex from the centroid is a
    // rim vertex. The 613-vertex mesh places rim vertices on the equator: within 0.5 % of R0 (its
    // chords cut inside the circle by at most 1 - cos(pi/n) at n ~ 40 rim vertices, 0.3 %), and not
    // below. At the start the vertices are the reference's, so the live reach equals it; moving one
    // vertex 1 um outwards along x shows reach() is measured, not copied from the reference.
    Scene r(deck("    mesh: {vertices: 613}\n"));
    r.sim->setup();
    const double R = r.m->reach_reference();
    EXPECT_GT(R, 3.91e-6 * (1.0 - 0.005));
    EXPECT_LT(R, 3.91e-6 * (1.0 + 0.005));
    EXPECT_NEAR(r.m->reach(), R, 1e-12 * R);
    const Report rep = r.sim->report();
    ASSERT_NE(rep.find("rbc", "reach_reference"), nullptr);
    EXPECT_DOUBLE_EQ(rep.find("rbc", "reach_reference")->value, R);
    // The vertex farthest along +x, 1 um further out: the centroid moves by 1 um / 613. The reach is
    // then at most R + 1 um (1 - 1/613) and at least that vertex's x-distance, >= 0.995 R + 0.998 um
    // (the rim within 0.5 % of R, above); the reference stays.
    const Positions x = r.m->positions();
    int far = 0;
    for (int v = 1; v < int(x.extent(0)); ++v)
        if (x(v, 0) > x(far, 0)) far = v;
    x(far, 0) += 1e-6;
    EXPECT_LE(r.m->reach(), R + 1e-6 * (1.0 - 1.0 / 613) + 1e-15);
    EXPECT_GE(r.m->reach(), 0.995 * R + 1e-6 * (1.0 - 1.0 / 613));
    EXPECT_EQ(r.m->reach_reference(), R);
}

TEST(MembraneModule, BadInputNamesTheKey)
{
    EXPECT_NE(error_of(deck("    theta0: steep\n")).find("theta0"), std::string::npos);
    EXPECT_NE(error_of(deck("    cells: {centres: [0, 0]}\n")).find("multiple of 3"), std::string::npos);
    EXPECT_NE(error_of(deck("    mesh: {source: file}\n")).find("mesh.file"), std::string::npos);
    EXPECT_NE(error_of(deck("    mesh: {source: file, file: /nonexistent.off}\n")).find("cannot open"),
              std::string::npos);
    EXPECT_NE(error_of(deck("    mesh: {vertices: 613, method: icosahedral}\n")).find("10 k^2 + 2"),
              std::string::npos);
    EXPECT_NE(error_of(deck("    shear_modulus: -1 uN/m\n")).find("shear_modulus"), std::string::npos);
    EXPECT_NE(error_of(deck("    bending_modulus: 2.4e-19 N\n")).find("bending_modulus"), std::string::npos);
    EXPECT_NE(error_of(deck("    shear_modulu: 6 uN/m\n")).find("shear_modulus"), std::string::npos) << "suggestion";
    EXPECT_NE(error_of(deck("    load: {fraction: 0.5}\n")).find("load.fraction"), std::string::npos);
    const std::string e = error_of(deck("    mesh: {vertices: 162}\n    stability: refuse\n", "dt: 1e-3 s, steps: 1"));
    EXPECT_NE(e.find("stable step"), std::string::npos) << e;
    EXPECT_NE(e.find("stability"), std::string::npos) << e;
}

TEST(MembraneModule, StableStepFormulas)
{
    // Symplectic Euler: closed form; undamped limit 2/omega; overdamped limit 2/gamma.
    EXPECT_NEAR(stable_time_step(Integrator::SymplecticEuler, 1e6, 0.0), 2e-6, 1e-18);
    EXPECT_NEAR(stable_time_step(Integrator::SymplecticEuler, 1.0, 1e8) * 1e8, 2.0, 1e-6);
    // Velocity Verlet (bisection on the update matrix): 2/omega without drag as well.
    EXPECT_NEAR(stable_time_step(Integrator::VelocityVerlet, 1e6, 0.0), 2e-6, 1e-12);
    EXPECT_GT(stable_time_step(Integrator::VelocityVerlet, 1e6, 1e5), 0.0);
    // Link stiffening: 1 at rest, diverging at l_m.
    EXPECT_DOUBLE_EQ(link_stiffness_ratio(1.0 / 2.2, 1.0 / 2.2, 2.0), 1.0);
    EXPECT_GT(link_stiffness_ratio(0.84, 1.0 / 2.2, 2.0), 10.0);
}

TEST(MembraneModule, NinetyPercentOfTheBoundIsStable)
{
    const std::string lines = "    mesh: {vertices: 162, perturbation: 0.05}\n    drag: 1e-12 N*s/m\n";
    const double b = bound_of(lines);
    std::ostringstream t;
    t.precision(17);
    t << "dt: " << 0.9 * b << " s, steps: 3000";
    Scene r(deck(lines, t.str()));
    r.sim->setup();
    EXPECT_EQ(r.m->substeps(), 1);
    r.sim->advance(3000);
    const auto [ea, ev] = r.m->area_volume_errors();
    std::printf("[ measured ] 0.9 x bound (%.3e s): after 3000 steps area error %.2e, volume error %.2e, "
                "max l/l_m %.3f\n", 0.9 * b, ea, ev, r.m->last_stats().max_extension);
    // Stable and relaxed: the perturbation (5 % of an edge) decayed, constraints hold to 1 %.
    EXPECT_LT(ev, 0.01);
    EXPECT_LT(ea, 0.01);
    EXPECT_LT(r.m->last_stats().max_extension, 0.6);
    EXPECT_EQ(count_inverted(r.m->cells(), r.m->positions()), 0);
}

TEST(MembraneModule, AboveTheBoundIsSubSteppedOrRefused)
{
    const std::string lines = "    mesh: {vertices: 162, perturbation: 0.05}\n    drag: 1e-12 N*s/m\n";
    const double b = bound_of(lines);
    std::ostringstream t;
    t.precision(17);
    t << "dt: " << 1.1 * b << " s, steps: 3000";
    {
        Scene r(deck(lines, t.str()));
        r.sim->setup();
        EXPECT_EQ(r.m->substeps(), 2) << "ceil(1.1)";
        r.sim->advance(3000);
        const auto [ea, ev] = r.m->area_volume_errors();
        EXPECT_LT(ev, 0.01);
        EXPECT_LT(r.m->last_stats().max_extension, 0.6);
        std::printf("[ measured ] 1.1 x bound, 2 sub-steps: volume error %.2e\n", ev);
    }
    {
        Scene r(deck(lines + "    stability: refuse\n", t.str()));
        EXPECT_THROW(r.sim->setup(), Error);
    }
    // Unchecked at 1.1x the linear limit (the bound is stability_safety = 0.5 of it): the run must
    // stop with an error (the extension guard), not continue with garbage. This shows the linear
    // limit is real, not merely conservative.
    {
        Scene probe(deck(lines));
        const double limit = probe.m->dt_linear_limit();
        EXPECT_NEAR(b, 0.5 * limit, 1e-12 * limit);
        std::ostringstream t2;
        t2.precision(17);
        t2 << "dt: " << 1.1 * limit << " s, steps: 3000";
        Scene r(deck(lines + "    stability: unchecked\n", t2.str()));
        r.sim->setup();
        bool stopped = false;
        try {
            r.sim->advance(3000);
        } catch (const Error& e) {
            stopped = std::string(e.what()).find("maximum length") != std::string::npos;
            // The refusal names the link and what pushed its ends, so that a long run that stops
            // is diagnosed from its message alone (one cell here: cell 0).
            EXPECT_NE(std::string(e.what()).find("Worst link: cell 0, vertices "), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(" m/s, internal force "), std::string::npos) << e.what();
        }
        EXPECT_TRUE(stopped) << "1.1x the linear limit was expected to go unstable";
    }
}

TEST(MembraneModule, VelocityVerletRelaxesToo)
{
    const std::string lines =
        "    mesh: {vertices: 162, perturbation: 0.05}\n    drag: 1e-12 N*s/m\n    integrator: velocity_verlet\n";
    const double b = bound_of(lines);
    std::ostringstream t;
    t.precision(17);
    t << "dt: " << 0.9 * b << " s, steps: 3000";
    Scene r(deck(lines, t.str()));
    r.sim->setup();
    r.sim->advance(3000);
    EXPECT_LT(r.m->area_volume_errors().second, 0.01);
    EXPECT_LT(r.m->last_stats().max_extension, 0.6);
}

TEST(MembraneModule, WritesTriangleMeshesForParaView)
{
    const std::string dir = ::testing::TempDir() + "membrane_output";
    std::filesystem::remove_all(dir);
    Scene r(deck("    mesh: {vertices: 162}\n    cells: {centres: [0, 0, 0, 9, 0, 0]}\n", "dt: 1e-8 s, steps: 4",
               "snapshots: 2, series: 2"),
          dir);
    r.sim->setup();
    r.sim->run();
    ASSERT_TRUE(std::filesystem::exists(dir + "/rbc.xmf"));
    std::ifstream x(dir + "/rbc.xmf");
    const std::string xml((std::istreambuf_iterator<char>(x)), std::istreambuf_iterator<char>());
    EXPECT_NE(xml.find("TopologyType=\"Triangle\""), std::string::npos);
    EXPECT_NE(xml.find("GeometryType=\"XYZ\""), std::string::npos);
    EXPECT_NE(xml.find("CollectionType=\"Temporal\""), std::string::npos);
    const std::string h5 = dir + "/rbc_000000004.h5";
    ASSERT_TRUE(std::filesystem::exists(h5));
    const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    for (const auto& [name, rows] : std::vector<std::pair<const char*, long>>{{"vertices", 324}, {"triangles", 640}}) {
        const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
        const hid_t s = H5Dget_space(d);
        hsize_t dims[2] = {0, 0};
        H5Sget_simple_extent_dims(s, dims, nullptr);
        EXPECT_EQ(long(dims[0]), rows) << name;
        EXPECT_EQ(long(dims[1]), 3) << name;
        H5Sclose(s);
        H5Dclose(d);
    }
    std::vector<double> v(324 * 3);
    const hid_t d = H5Dopen2(f, "vertices", H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    {   // The unit travels with the data (a variable-length string attribute, as h5py reads it).
        const hid_t a = H5Aopen(d, "units", H5P_DEFAULT);
        ASSERT_GE(a, 0);
        const hid_t t = H5Aget_type(a);
        EXPECT_GT(H5Tis_variable_str(t), 0);
        char* u = nullptr;
        H5Aread(a, t, &u);
        EXPECT_STREQ(u, "um");
        H5free_memory(u);
        H5Tclose(t);
        H5Aclose(a);
    }
    H5Dclose(d);
    H5Fclose(f);
    double mean_x = 0.0;
    for (int i = 162; i < 324; ++i) mean_x += v[3 * i] / 162;
    EXPECT_NEAR(mean_x, 9.0, 0.05) << "um: the second cell is centred at x = 9 um";
    EXPECT_EQ(v[3 * 200 + 1], r.m->positions()(200, 1) * 1e6) << "the file holds the state in micrometres";
}

TEST(MembraneModule, MeshOutputFailureNamesTheFile)
{
    // A directory where the snapshot file should go: HDF5 cannot create it, and the error says
    // which file and why instead of writing nothing silently.
    const std::string dir = ::testing::TempDir() + "membrane_output_blocked";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir + "/rbc_000000002.h5");
    Scene r(deck("    mesh: {vertices: 162}\n", "dt: 1e-8 s, steps: 2", "snapshots: 1, series: 0"), dir);
    r.sim->setup();
    std::string msg;
    try {
        r.sim->run();
    } catch (const Error& e) {
        msg = e.what();
    }
    EXPECT_NE(msg.find("rbc_000000002.h5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("cannot create"), std::string::npos) << msg;
}

TEST(MembraneModule, StateHashIsReproducible)
{
    const std::string text = deck("    mesh: {vertices: 162, perturbation: 0.05}\n", "dt: 2e-8 s, steps: 20");
    Scene a(text), b(text);
    a.sim->setup();
    b.sim->setup();
    const auto h0 = a.m->state_hash();
    a.sim->advance(20);
    b.sim->advance(20);
    EXPECT_NE(a.m->state_hash(), h0);
    EXPECT_EQ(a.m->state_hash(), b.m->state_hash());
}

TEST(MembraneModule, CheckpointRestartIsBitwise)
{
    // 40 steps straight vs 20 steps, checkpoint, a new simulation restarted from it, 20 steps.
    for (const char* integ : {"symplectic_euler", "velocity_verlet"}) {
        const std::string lines = std::string("    mesh: {vertices: 162, perturbation: 0.05}\n    drag: 1e-12 N*s/m\n"
                                              "    load: {force: 30 pN}\n    integrator: ") + integ + "\n";
        const std::string dir = ::testing::TempDir() + "membrane_ckpt_" + integ;
        std::filesystem::remove_all(dir);
        const std::string text = deck(lines, "dt: 1e-7 s, steps: 40");
        Scene a(text, dir + "/a");
        a.sim->setup();
        a.sim->advance(40);
        Scene b(text, dir + "/b");
        b.sim->setup();
        b.sim->advance(20);
        const std::string ck = b.sim->write_checkpoint();
        Deck d2 = Deck::from_string(text, "test.yaml");
        Registry reg;
        register_all(reg);
        RunOptions o;
        o.progress = false;
        o.out_dir = dir + "/c";
        o.restart = ck;
        Simulation c(d2, reg, MPI_COMM_WORLD, o);
        c.setup();
        c.advance(20);
        auto* mc = dynamic_cast<MembraneSL*>(c.scheduler().find("rbc"));
        EXPECT_EQ(mc->state_hash(), a.m->state_hash()) << integ;
        // A deck that builds another mesh is refused.
        Deck d3 = Deck::from_string(deck("    mesh: {vertices: 162, method: spiral, perturbation: 0.05}\n",
                                         "dt: 1e-7 s, steps: 40"),
                                    "test.yaml");
        o.out_dir = dir + "/d";
        Simulation e(d3, reg, MPI_COMM_WORLD, o);
        EXPECT_THROW(e.setup(), Error) << integ;
    }
}

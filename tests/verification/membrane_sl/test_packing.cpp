// hemoscale — tests/verification/membrane_sl/test_packing.cpp
// The tube scene builder (issue 16, docs/scenes.md): random insertion of shrunken cells, growth
// with Morse contact (drivers/pack.cpp), the packing report and its file. The checks are
// independent of the builder: the enclosed volume of every packed cell from its own triangles, an
// exact point-in-closed-mesh test (winding number) of every vertex against every other cell and its
// periodic images, and every vertex's radius against the tube's.
#include "drivers/pack.hpp"
#include "drivers/register_all.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "modules/membrane_sl/packing.hpp"

#include "core/error.hpp"
#include "core/philox.hpp"
#include "core/registry.hpp"
#include "coupling/run/simulation.hpp"
#include "tests/support/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {

// A 12 um tube (cross-section 113.1 um^2) whose length gives a near-whole number of cells of the
// 162-vertex mesh (V0 = 89 um^3) at the target: 3 cells in 24 um at 0.1, 3 in 12 um at 0.2, 4 in
// 10.5 um at 0.3 (the tube is periodic along x). The coarse mesh and few cells keep each packing to
// seconds; the paper's 613-vertex scene is inputs/tube20_hct20.yaml.
double tube_length(double hct) { return hct < 0.15 ? 24.0 : (hct < 0.25 ? 12.0 : 10.5); }

std::string deck(double hct, int seed, const std::string& extra = "", const std::string& contact = "",
                 double length = 0.0)
{
    std::ostringstream o;
    o << "scene: {name: pack_test}\n"
      << "domain: {shape: tube, diameter: 12 um, length: " << (length > 0 ? length : tube_length(hct))
      << " um, dx: 0.5 um}\n"
      << "time: {steps: 10, dt: 1e-7 s}\n"
      << "modules:\n"
      << "  cells:\n"
      << "    type: membrane_sl\n"
      << "    mesh: {vertices: 162}\n"
      << "    cells: {placement: random, hematocrit: " << hct << ", seed: " << seed
      << ", growth_steps: 1500, relax_steps: 500" << extra << "}\n"
      << "  contact: {type: contact_morse, membrane: cells" << contact << "}\n";
    return o.str();
}

struct Packed {
    PackResult r;
    std::vector<TriMesh> meshes;
    double V0 = 0, A0 = 0;
    TubeGeometry tube{6.0, 24.0, 0.0};
};

Packed pack_deck(const std::string& text, const std::string& name, double length, bool check = true)
{
    Registry reg;
    register_all(reg);
    const std::string dir = test_support::shared_temp_dir(name);
    Deck d = Deck::from_string(text, name + ".yaml");
    Packed p;
    p.tube.length = length;
    if (check) {
        p.r = pack(d, "cells", dir + "/cells.h5", reg, MPI_COMM_WORLD, true, dir + "/pack");
        const PackedCells pc = read_packed(dir + "/cells.h5");
        for (std::size_t c = 0; c < pc.x.size(); ++c) {
            TriMesh m;
            m.x = pc.x[c];
            for (const auto& t : pc.t[c]) m.t.push_back({t[0], t[1], t[2]});
            p.meshes.push_back(m);
        }
    }
    // The reference cell: the same generated mesh at full size.
    GeneratorOptions o;
    o.vertices = 162;
    const TriMesh ref = generate_rbc(o);
    p.V0 = mesh_volume(ref);
    p.A0 = mesh_area(ref);
    return p;
}

/// Independent checks of a packing: returns the achieved hematocrit.
double check_packing(const Packed& p, double target)
{
    const double Vt = p.tube.volume();
    const long n = std::lround(target * Vt / p.V0);
    EXPECT_EQ(long(p.meshes.size()), n) << "cells = round(target x lumen / V0)";
    double V = 0.0;
    for (std::size_t c = 0; c < p.meshes.size(); ++c) {
        const TriMesh& m = p.meshes[c];
        const double v = mesh_volume(m), a = mesh_area(m);
        V += v;
        // Growth ends at the reference: the volume and area constraints hold them within 2 %
        // (k_v, k_a of the default set; a cell squeezed by its neighbours loses some volume).
        EXPECT_NEAR(v / p.V0, 1.0, 0.02) << "cell " << c;
        EXPECT_NEAR(a / p.A0, 1.0, 0.02) << "cell " << c;
        for (const auto& q : m.x) EXPECT_LT(std::hypot(q[1], q[2]), p.tube.radius) << "vertex outside the lumen, cell " << c;
        // No vertex inside another cell (or its periodic image along x).
        for (std::size_t b = 0; b < p.meshes.size(); ++b) {
            if (b == c) continue;
            for (int img = -1; img <= 1; ++img) {
                TriMesh mb = p.meshes[b];
                for (auto& q : mb.x) q[0] += img * p.tube.length;
                long inside = 0;
                for (const auto& q : m.x) inside += winding_number(mb, q) > 0.5;
                EXPECT_EQ(inside, 0) << "cell " << c << " in cell " << b << " image " << img;
            }
        }
    }
    const double hct = V / Vt;
    // Tolerance: the rounding to whole cells, |n V0/Vt - target| (at most half a cell, 0.016 here),
    // plus the 2 % volume tolerance of the cells above.
    EXPECT_NEAR(hct, target, std::abs(n * p.V0 / Vt - target) + 0.02 * target);
    // The report says the same as these checks.
    EXPECT_NEAR(p.r.report.hematocrit, hct, 1e-12);
    EXPECT_EQ(p.r.report.vertices_inside_other, 0);
    EXPECT_EQ(p.r.report.vertices_outside_lumen, 0);
    EXPECT_GT(p.r.report.min_gap_wall, 0.0);
    EXPECT_GT(p.r.report.min_gap_cells, 0.0);
    return hct;
}

} // namespace

TEST(PackingGeometry, WindingNumberIsOneInsideZeroOutside)
{
    GeneratorOptions o;
    o.vertices = 162;
    const TriMesh m = generate_rbc(o); // biconcave: the dimple's centre (0,0,0) is inside, (0,0,1.2) outside
    EXPECT_NEAR(winding_number(m, {0, 0, 0}), 1.0, 1e-9);
    EXPECT_NEAR(winding_number(m, {2.5, 0, 0}), 1.0, 1e-9);
    EXPECT_NEAR(winding_number(m, {0, 0, 2.0}), 0.0, 1e-9);
    EXPECT_NEAR(winding_number(m, {5.0, 1.0, 0}), 0.0, 1e-9);
    // The rim's thickness at r = 2.5 um is about 2.4 um (Evans-Fung): 1.5 um above the mid-plane is outside.
    EXPECT_NEAR(winding_number(m, {2.5, 0, 1.5}), 0.0, 1e-9);
}

TEST(PackingGeometry, RandomRotationsAreUniform)
{
    // A uniform rotation sends z to a uniform direction: <n> = 0, <n_z^2> = 1/3 (sd of the mean of
    // n_z^2 over N draws: sqrt(4/45/N) = 0.0030 at N = 1e4; 5 sd).
    const int N = 10000;
    double m[3] = {0, 0, 0}, zz = 0;
    for (int i = 0; i < N; ++i) {
        double u[4];
        uniforms4(7, std::uint64_t(i), 0, 1, Purpose::Placement, u);
        const Vec3 n = rotate(random_rotation(u[0], u[1], u[2]), {0, 0, 1});
        EXPECT_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-12);
        for (int k = 0; k < 3; ++k) m[k] += n[k] / N;
        zz += n[2] * n[2] / N;
    }
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m[k], 0.0, 5 * std::sqrt(1.0 / 3.0 / N));
    EXPECT_NEAR(zz, 1.0 / 3.0, 5 * std::sqrt(4.0 / 45.0 / N));
}

TEST(PackingGeometry, OverlapCheckerFlagsAnOverlappingPair)
{
    // Negative control of the overlap check: two cells 1 um apart along x overlap; 10 um apart do not.
    GeneratorOptions o;
    o.vertices = 162;
    const TriMesh ref = generate_rbc(o);
    const TubeGeometry tube{6.0, 24.0, 0.0};
    auto at = [&](double x) {
        TriMesh m = ref;
        for (auto& q : m.x) q[0] += x;
        return m;
    };
    const PackingReport bad = packing_report({at(5.0), at(6.0)}, tube);
    EXPECT_GT(bad.vertices_inside_other, 10);
    const PackingReport good = packing_report({at(5.0), at(15.0)}, tube);
    EXPECT_EQ(good.vertices_inside_other, 0);
    // Across the periodic end: cells at x = 0.5 and 23.5 are 1 um apart through the image.
    const PackingReport wrap = packing_report({at(0.5), at(23.5)}, tube);
    EXPECT_GT(wrap.vertices_inside_other, 10);
    // A cell through the wall.
    TriMesh out = at(5.0);
    for (auto& q : out.x) q[1] += 4.0;
    EXPECT_GT(packing_report({out}, tube).vertices_outside_lumen, 0);
}

TEST(Packing, ReachesTheTargetHematocritWithoutOverlap)
{
    for (const double target : {0.1, 0.2, 0.3}) {
        SCOPED_TRACE(target);
        const Packed p = pack_deck(deck(target, 1), "pack_hct", tube_length(target));
        std::printf("target %.2f: %s\n", target, p.r.text().c_str());
        check_packing(p, target);
    }
}

TEST(Packing, SeveralSeeds)
{
    for (const int seed : {2, 3}) {
        SCOPED_TRACE(seed);
        const Packed p = pack_deck(deck(0.3, seed), "pack_seed", tube_length(0.3));
        std::printf("seed %d: %s\n", seed, p.r.text().c_str());
        check_packing(p, 0.3);
    }
}

TEST(Packing, StretchGoal45PercentWithSlowerGrowth)
{
    // 13 cells in the 12 um x 24 um tube; 6000 growth steps pack it. Too fast a growth tears a link
    // and the pack stage refuses with the fix: 100 steps here (the default 1500 did before cells met
    // their own opposite sheet, cell_cell.self; with it 1500 packed in its first, signed form and 300
    // packs in the present one).
    std::string slow = deck(0.45, 1, "", "", 24.0);
    slow.replace(slow.find("growth_steps: 1500"), 18, "growth_steps: 6000");
    const Packed p = pack_deck(slow, "pack_45", 24.0);
    std::printf("target 0.45: %s\n", p.r.text().c_str());
    check_packing(p, 0.45);
    try {
        std::string fast = deck(0.45, 1, "", "", 24.0);
        fast.replace(fast.find("growth_steps: 1500"), 18, "growth_steps: 100");
        pack_deck(fast, "pack_45_fast", 24.0);
        ADD_FAILURE() << "expected the fast growth at 45 % to fail";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("raise cells.growth_steps"), std::string::npos) << e.what();
    }
}

TEST(Packing, WithoutCellContactTheGrowingCellsOverlap)
{
    // Negative control: the same growth with the cell-cell pair switched off leaves overlaps,
    // which the pack stage refuses (so the contact is what keeps the cells apart).
    try {
        pack_deck(deck(0.3, 1, "", ", cell_cell: {enabled: false}"), "pack_nocontact", tube_length(0.3));
        FAIL() << "expected overlaps without cell-cell contact";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("inside another cell"), std::string::npos) << e.what();
    }
}

TEST(Packing, RefusesBadInputs)
{
    Registry reg;
    register_all(reg);
    auto refused = [&](const std::string& text, const std::string& what) {
        Deck d = Deck::from_string(text, "refuse.yaml");
        try {
            Simulation sim(d, reg, MPI_COMM_WORLD);
            ADD_FAILURE() << "accepted: " << what;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    refused(deck(-0.1, 1), "hematocrit");              // negative
    refused(deck(0.6, 1), "hematocrit");               // above the schema's bound
    // Reachable in principle but not by insertion at full size: growth_from 1 fills the tube with bounding spheres.
    refused(deck(0.45, 1, ", growth_from: 1.0, insert_attempts: 2000"), "found no place");
    // A tube too short for one cell (6 um < the 7.8 um disc).
    refused(deck(0.2, 1, "", "", 6.0), "too short");
    // Too few cells: 0.01 x 2714 um^3 is a third of a cell.
    refused(deck(0.01, 1, "", "", 24.0), "gives no cell");
    // Not a tube.
    std::string box = deck(0.2, 1);
    box.replace(box.find("shape: tube, diameter: 12 um"), 28, "shape: box, width: 12 um, height: 12 um");
    refused(box, "domain.shape: tube");
    // The keys of the given placement are refused with random.
    refused(deck(0.2, 1, ", centres: [1, 0, 0]"), "cells.placement: given");
}

TEST(Packing, FilePlacementStartsFromThePackedCells)
{
    const std::string dir = test_support::shared_temp_dir("pack_file");
    Registry reg;
    register_all(reg);
    Deck d = Deck::from_string(deck(0.1, 4), "pack_file.yaml");
    pack(d, "cells", dir + "/cells.h5", reg, MPI_COMM_WORLD, true, dir + "/pack");
    Deck s = Deck::from_string(deck(0.1, 4), "study.yaml");
    use_packed(s, "cells", dir + "/cells.h5");
    Simulation sim(s, reg, MPI_COMM_WORLD);
    sim.setup_modules();
    auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("cells"));
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->placement(), "file");
    EXPECT_EQ(m->reference_scale(), 1.0);
    const PackedCells pc = read_packed(dir + "/cells.h5");
    ASSERT_EQ(int(pc.x.size()), m->cells().ncells);
    const TriMesh c0 = m->cell_mesh(0);
    for (int v = 0; v < c0.nv(); ++v)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(c0.x[v][k], pc.x[0][v][k], 1e-12);
    // A file of another mesh is refused.
    Deck other = Deck::from_string(deck(0.1, 4), "other.yaml");
    use_packed(other, "cells", dir + "/cells.h5");
    other.set("modules.cells.mesh.vertices=642");
    try {
        Simulation bad(other, reg, MPI_COMM_WORLD);
        ADD_FAILURE() << "a file of 162-vertex cells accepted for 642-vertex cells";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("unlike the deck's mesh"), std::string::npos) << e.what();
    }
}

TEST(Packing, PerCellOrientations)
{
    // cells.orientations: the quaternion of +90 deg about y is the rotation cells.axis: x applies
    // (z -> x); per cell, so a second cell may keep the disc's z axis (the identity).
    Registry reg;
    register_all(reg);
    auto build = [&](const std::string& cells) {
        Deck d = Deck::from_string("scene: {name: orient}\n"
                                   "domain: {shape: tube, diameter: 12 um, length: 24 um, dx: 0.5 um}\n"
                                   "time: {steps: 1, dt: 1e-7 s}\n"
                                   "modules:\n  cells: {type: membrane_sl, mesh: {vertices: 162}, cells: " +
                                       cells + "}\n",
                                   "orient.yaml");
        auto sim = std::make_unique<Simulation>(d, reg, MPI_COMM_WORLD);
        auto* m = dynamic_cast<MembraneSL*>(sim->scheduler().find("cells"));
        return std::vector<TriMesh>{m->cell_mesh(0), m->cells().ncells > 1 ? m->cell_mesh(1) : TriMesh{}};
    };
    const double h = std::sqrt(0.5);
    const auto ax = build("{centres: [5, 0, 0, 17, 0, 0], axis: x}");
    const auto az = build("{centres: [5, 0, 0, 17, 0, 0]}");
    const auto q = build("{centres: [5, 0, 0, 17, 0, 0], orientations: [" + std::to_string(h) + ", 0, " +
                         std::to_string(h) + ", 0, 2, 0, 0, 0]}"); // the second is normalised to (1, 0, 0, 0)
    double d0 = 0, d1 = 0;
    for (int v = 0; v < ax[0].nv(); ++v)
        for (int k = 0; k < 3; ++k) {
            d0 = std::max(d0, std::abs(q[0].x[v][k] - ax[0].x[v][k]));
            d1 = std::max(d1, std::abs(q[1].x[v][k] - az[1].x[v][k]));
        }
    EXPECT_LT(d0, 1e-5); // um: std::to_string keeps 6 decimals of sqrt(1/2)
    EXPECT_LT(d1, 1e-12);
    // Negative control: the first cell differs from the unrotated one by the disc's size.
    double dz = 0;
    for (int v = 0; v < ax[0].nv(); ++v)
        for (int k = 0; k < 3; ++k) dz = std::max(dz, std::abs(q[0].x[v][k] - az[0].x[v][k]));
    EXPECT_GT(dz, 1.0);
    auto refused = [&](const std::string& cells, const std::string& what) {
        try {
            build(cells);
            ADD_FAILURE() << "accepted " << cells;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    refused("{centres: [5, 0, 0], orientations: [1, 0, 0]}", "four numbers");
    refused("{centres: [5, 0, 0], orientations: [0, 0, 0, 0]}", "zero length");
    refused("{centres: [5, 0, 0], axis: x, orientations: [1, 0, 0, 0]}", "either cells.axis or cells.orientations");
}

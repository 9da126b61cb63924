// hemoscale — tests/unit/membrane_sl/test_mesh.cpp
/*! Membrane meshes: the generator gives closed, consistently outward-oriented genus-0 manifolds
 *  for any vertex count (icosahedral 162, 642, 2562; spiral + convex hull otherwise) with the
 *  vertices on the Evans-Fung surface (validation-data.md section 2); area and volume within 1 % of
 *  134.1 um^2 / 94.1 um^3 for Nv >= 600 (the deficit of the chords below, reported); diameter and
 *  thicknesses within 3 %; a sphere and a cup (stomatocyte-like) shape fail that shape check;
 *  OFF/PLY input round-trips and bad files stop with the file, line and reason.
 */
#include "core/error.hpp"
#include "modules/membrane_sl/mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {

TriMesh rbc(int n)
{
    GeneratorOptions o;
    o.vertices = n;
    return generate_rbc(o);
}

std::string tmp(const std::string& name) { return ::testing::TempDir() + "membrane_mesh_" + name; }

std::string error_of(const std::string& path)
{
    try {
        read_mesh(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(MembraneMesh, GeneratedMeshesAreClosedOrientedManifolds)
{
    for (int n : {100, 162, 613, 642, 1000, 2562, 5000}) {
        const TriMesh m = rbc(n);
        const TopologyCheck c = check_topology(m);
        EXPECT_EQ(m.nv(), n);
        EXPECT_EQ(m.nt(), 2 * n - 4) << "a closed triangulated sphere has 2 Nv - 4 triangles";
        EXPECT_EQ(c.euler, 2) << c.describe();
        EXPECT_EQ(c.non_manifold_edges, 0) << "every edge shared by exactly two triangles";
        EXPECT_EQ(c.inconsistent_edges, 0) << "neighbouring triangles traverse their edge in opposite directions";
        EXPECT_EQ(c.degenerate_triangles, 0);
        EXPECT_GT(c.signed_volume, 0.0) << "consistent and outward";
        // Vertices on the surface: the level set vanishes to Newton round-off.
        EvansFung ef;
        double worst = 0.0;
        for (const auto& p : m.x) worst = std::max(worst, std::abs(ef.level(p)));
        EXPECT_LT(worst, 1e-12) << n;
    }
}

TEST(MembraneMesh, AreaAndVolumeOfTheEvansFungShape)
{
    // validation-data.md section 2: A = 134.1 um^2, V = 94.1 um^3 (numerical integration; the
    // reference values are given to 4 digits, 0.04 %). Chords of a convex surface lie inside it,
    // so coarse meshes fall short; the requirement is 1 % for Nv >= 600.
    double prev_deficit = 1.0;
    for (int n : {162, 300, 613, 642, 1000, 2562}) {
        const MeshQuality q = mesh_quality(rbc(n));
        const double da = q.area / 134.1 - 1.0, dv = q.volume / 94.1 - 1.0;
        std::printf("[ measured ] Nv = %4d: area %.2f um^2 (%+.2f %%), volume %.2f um^3 (%+.2f %%)\n", n, q.area,
                    100 * da, q.volume, 100 * dv);
        if (n >= 600) {
            EXPECT_LT(std::abs(da), 0.01) << n;
            EXPECT_LT(std::abs(dv), 0.01) << n;
        }
        EXPECT_LT(dv, 0.0) << "inscribed mesh: volume deficit";
        EXPECT_LT(-dv, prev_deficit) << "the deficit shrinks with resolution";
        prev_deficit = -dv;
    }
}

TEST(MembraneMesh, QualityStatistics)
{
    for (int n : {162, 613, 642, 2562}) {
        const MeshQuality q = mesh_quality(rbc(n));
        std::printf("[ measured ] Nv = %4d: edges %.3f..%.3f um (mean %.3f, cv %.3f), angles %.1f..%.1f deg, "
                    "area cv %.3f, valence %d..%d\n",
                    n, q.edge_min, q.edge_max, q.edge_mean, q.edge_cv, q.angle_min_deg, q.angle_max_deg, q.area_cv,
                    q.valence_min, q.valence_max);
        // Bounds of a usable membrane mesh: no sliver (smallest angle > 25 deg), no valence-3 or
        // -9 vertex, edge lengths within a factor 3.5 (the rim is refined on purpose).
        EXPECT_GT(q.angle_min_deg, 25.0) << n;
        EXPECT_GE(q.valence_min, 4) << n;
        EXPECT_LE(q.valence_max, 8) << n;
        EXPECT_LT(q.edge_max / q.edge_min, 3.5) << n;
    }
    // The paper's 613-vertex mesh: mean edge about 0.5 um (docs/units.md chooses dx from it).
    EXPECT_NEAR(mesh_quality(rbc(613)).edge_mean, 0.50, 0.03);
}

TEST(MembraneMesh, DiameterAndThicknessesMatchEvansFung)
{
    // validation-data.md section 2: D = 2 R0 = 7.82 um, centre 0.810 um, maximum 2.566 um; 3 %.
    for (int n : {613, 642, 1000, 2562}) {
        const ShapeMetrics s = shape_metrics(rbc(n));
        const BiconcaveCheck c = check_biconcave(s);
        std::printf("[ measured ] Nv = %4d: D = %.3f um, centre %.3f um, max %.3f um\n", n, s.diameter,
                    s.centre_thickness, s.max_thickness);
        EXPECT_TRUE(c.pass(0.03)) << n << ": " << c.describe();
    }
}

TEST(MembraneMesh, TheShapeCheckRejectsASphereAndACup)
{
    const TriMesh disc = rbc(613);
    ASSERT_TRUE(check_biconcave(shape_metrics(disc)).pass(0.03));
    // A sphere of the same area (R = 3.27 um): D = 6.53 um, thickness 6.53 um.
    const TriMesh sphere = generate_sphere(613, std::sqrt(134.1 / (4 * 3.14159265358979)));
    const BiconcaveCheck cs = check_biconcave(shape_metrics(sphere));
    EXPECT_FALSE(cs.pass(0.03)) << cs.describe();
    // A cup with the midsurface rim bent up by 2 um (stomatocyte-like): the check must fail.
    const TriMesh cup = bend_into_cup(disc, 0.5);
    const ShapeMetrics sc = shape_metrics(cup);
    const BiconcaveCheck cc = check_biconcave(sc);
    std::printf("[ measured ] cup: D = %.3f um, centre %.3f um, max %.3f um; %s\n", sc.diameter, sc.centre_thickness,
                sc.max_thickness, cc.describe().c_str());
    EXPECT_FALSE(cc.pass(0.03)) << cc.describe();
    EXPECT_TRUE(check_topology(cup).closed_manifold());
}

TEST(MembraneMesh, SpontaneousAngleSphereAndHull)
{
    // Convex hull of a spiral: every point is a vertex and the triangulation is a closed sphere.
    const auto p = spiral_points(777);
    TriMesh m;
    m.x = p;
    m.t = convex_hull(p);
    EXPECT_EQ(m.nt(), 2 * 777 - 4);
    EXPECT_TRUE(check_topology(m).closed_manifold()) << check_topology(m).describe();
    // Points inside the hull (not strictly convex) are refused with a reason.
    auto q = p;
    q.push_back({0.0, 0.0, 0.0});
    EXPECT_THROW(convex_hull(q), Error);
    int k = 0;
    EXPECT_TRUE(is_icosahedral_count(642, &k));
    EXPECT_EQ(k, 8);
    EXPECT_FALSE(is_icosahedral_count(613));
    GeneratorOptions o;
    o.vertices = 613;
    o.method = "icosahedral";
    EXPECT_THROW(generate_rbc(o), Error);
}

TEST(MembraneMesh, OffAndPlyRoundTrip)
{
    const TriMesh m = rbc(162);
    write_off(m, tmp("a.off"));
    const TriMesh r = read_mesh(tmp("a.off"));
    ASSERT_EQ(r.nv(), m.nv());
    ASSERT_EQ(r.nt(), m.nt());
    for (int i = 0; i < m.nv(); ++i)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(r.x[i][k], m.x[i][k]); // 17 significant digits
    for (int t = 0; t < m.nt(); ++t) EXPECT_EQ(r.t[t], m.t[t]);
    // ASCII PLY with an extra vertex property and comments; scaled from nm to um.
    {
        std::ofstream o(tmp("a.ply"));
        o.precision(17);
        o << "ply\nformat ascii 1.0\ncomment made by the test\nelement vertex " << m.nv()
          << "\nproperty double x\nproperty double y\nproperty double z\nproperty float quality\nelement face "
          << m.nt() << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (const auto& p : m.x) o << p[0] * 1000 << " " << p[1] * 1000 << " " << p[2] * 1000 << " 1\n";
        for (const auto& t : m.t) o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    }
    const TriMesh a = read_mesh(tmp("a.ply"), 1e-3);
    EXPECT_NEAR(mesh_volume(a), mesh_volume(m), 1e-9 * mesh_volume(m));
    // Binary little-endian PLY, float coordinates, triangles listed inward: turned outward.
    {
        std::ofstream o(tmp("b.ply"), std::ios::binary);
        o << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.nv()
          << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.nt()
          << "\nproperty list uchar int vertex_indices\nend_header\n";
        for (const auto& p : m.x)
            for (int k = 0; k < 3; ++k) {
                const float f = float(p[k]);
                o.write(reinterpret_cast<const char*>(&f), 4);
            }
        for (const auto& t : m.t) {
            const unsigned char three = 3;
            o.write(reinterpret_cast<const char*>(&three), 1);
            const int idx[3] = {t[0], t[2], t[1]};
            o.write(reinterpret_cast<const char*>(idx), 12);
        }
    }
    const TriMesh b = read_mesh(tmp("b.ply"));
    EXPECT_GT(mesh_volume(b), 0.0);
    EXPECT_NEAR(mesh_volume(b), mesh_volume(m), 1e-5 * mesh_volume(m)); // float coordinates
}

TEST(MembraneMesh, BadFilesStopWithTheReason)
{
    EXPECT_NE(error_of(tmp("missing.off")).find("cannot open"), std::string::npos);
    {
        std::ofstream o(tmp("bad.txt"));
        o << "hello\n";
    }
    EXPECT_NE(error_of(tmp("bad.txt")).find("not an OFF or PLY"), std::string::npos);
    {
        std::ofstream o(tmp("range.off"));
        o << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 7\n";
    }
    const std::string e = error_of(tmp("range.off"));
    EXPECT_NE(e.find("range.off:10"), std::string::npos) << e;
    EXPECT_NE(e.find("out of range"), std::string::npos) << e;
    {
        std::ofstream o(tmp("open.off")); // a tetrahedron without one face
        o << "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n";
    }
    EXPECT_NE(error_of(tmp("open.off")).find("closed"), std::string::npos);
    {
        std::ofstream o(tmp("tet.off")); // a closed tetrahedron is accepted
        o << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    }
    EXPECT_EQ(error_of(tmp("tet.off")), "");
    {
        std::ofstream o(tmp("short.off"));
        o << "OFF\n4 4 0\n0 0 0\n1 0 0\n";
    }
    EXPECT_NE(error_of(tmp("short.off")).find("ends after 2 of 4 vertices"), std::string::npos);
}

// hemoscale — tests/unit/core/test_output_scene.cpp: OutputWriter's scene XDMF (docs/output.md,
// "The scene"). Requirement (issue 14): per output time one spatial collection of the writer's
// grid and the grids added by modules, in a temporal collection; the same step twice replaces its
// entry; a time with added grids only is listed in the scene and not in the fields' series; misuse
// is a clear error. The end-to-end check of a real run against its HDF5 files is
// tests/scripts/check_scene_xdmf.py.
#include "core/error.hpp"
#include "core/output.hpp"

#include "tests/support/scene.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace hemoscale;

namespace {

std::string slurp(const fs::path& p)
{
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::size_t count(const std::string& s, const std::string& what)
{
    std::size_t n = 0;
    for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
    return n;
}

/// One output time: a 2x2x2 grid field (rank 0's slab, the others empty) and, on rank 0, a mesh grid.
void write_time(OutputWriter& out, long step, bool with_field, bool with_mesh)
{
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    out.begin(step, 1e-6 * double(step));
    if (with_field) {
        const std::vector<double> u(8, 1.0);
        GridSlab slab{{2, 2, 2}, {0, 0, 0}, rank == 0 ? std::array<long, 3>{2, 2, 2} : std::array<long, 3>{0, 0, 0}};
        out.grid_field("density", u.data(), slab, 1, "kg/m^3", GridGeometry{{0, 0, 0}, 0.5});
    }
    if (with_mesh && rank == 0)
        out.add_grid("    <Grid Name=\"cells\" GridType=\"Uniform\">\n      <Time Value=\"1\"/>\n"
                     "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"1\"/>\n    </Grid>\n");
    out.end();
}

} // namespace

TEST(OutputScene, SpatialCollectionPerTime)
{
    const std::string dir = test_support::shared_temp_dir("hemoscale_test_output_scene");
    {
        OutputWriter out(MPI_COMM_WORLD, dir, "fields");
        out.write_scene("scene");
        EXPECT_EQ(out.scene_path(), dir + "/scene.xmf");
        write_time(out, 0, true, true);
        write_time(out, 5, true, false);  // no module wrote: the fluid alone in that scene
        write_time(out, 5, true, true);   // the same step again replaces its entry
        write_time(out, 7, false, true);  // cells only (a standalone membrane)
    }
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) {
        const std::string scene = slurp(fs::path(dir) / "scene.xmf");
        EXPECT_EQ(count(scene, "CollectionType=\"Temporal\""), 1u) << scene;
        EXPECT_EQ(count(scene, "CollectionType=\"Spatial\""), 3u) << scene; // steps 0, 5, 7
        EXPECT_EQ(count(scene, "<Grid Name=\"fields\""), 2u) << scene;      // steps 0 and 5
        EXPECT_EQ(count(scene, "<Grid Name=\"cells\""), 3u) << scene;
        // The time is on the collection, once per step; the added grids' own <Time> is dropped.
        EXPECT_EQ(count(scene, "<Time "), 3u) << scene;
        EXPECT_NE(scene.find("fields_000000005.h5:/density"), std::string::npos);
        EXPECT_LT(scene.find("scene_000000000"), scene.find("scene_000000005"));
        EXPECT_LT(scene.find("scene_000000005"), scene.find("scene_000000007"));
        // The fields' own series has no step 7 (no field there), the per-time scene file has.
        const std::string fields = slurp(fs::path(dir) / "fields.xmf");
        EXPECT_EQ(fields.find("000000007"), std::string::npos) << fields;
        EXPECT_EQ(count(fields, "GridType=\"Uniform\""), 2u) << fields;
        EXPECT_TRUE(fs::exists(fs::path(dir) / "scene_000000007.xmf"));
        EXPECT_FALSE(fs::exists(fs::path(dir) / "fields_000000007.xmf"));
        // Negative control: a writer without write_scene() writes no scene.
    }
    MPI_Barrier(MPI_COMM_WORLD);
    const std::string plain = test_support::shared_temp_dir("hemoscale_test_output_noscene");
    {
        OutputWriter out(MPI_COMM_WORLD, plain, "fields");
        EXPECT_EQ(out.scene_path(), "");
        write_time(out, 0, true, true);
    }
    if (rank == 0) {
        EXPECT_FALSE(fs::exists(fs::path(plain) / "scene.xmf"));
        EXPECT_TRUE(fs::exists(fs::path(plain) / "fields.xmf"));
        fs::remove_all(dir);
        fs::remove_all(plain);
    }
    MPI_Barrier(MPI_COMM_WORLD);
}

TEST(OutputScene, MisuseIsAClearError)
{
    const std::string dir = test_support::shared_temp_dir("hemoscale_test_output_scene_bad");
    OutputWriter out(MPI_COMM_WORLD, dir, "fields");
    try {
        out.write_scene("fields");
        ADD_FAILURE() << "a scene named like the prefix was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("is the writer's prefix; its files would collide"), std::string::npos)
            << e.what();
    }
    try {
        out.add_grid("<Grid Name=\"cells\"/>");
        ADD_FAILURE() << "add_grid outside begin()/end() was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("add_grid called outside begin()/end()"), std::string::npos) << e.what();
    }
    out.begin(0, 0.0);
    try {
        out.add_grid("not a grid");
        ADD_FAILURE() << "add_grid without a <Grid> was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("add_grid() was given no <Grid> element"), std::string::npos) << e.what();
    }
    out.end();
}

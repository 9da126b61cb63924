// hemoscale — tests/stability/test_stability_hct45.cpp
// Requirement (issue 17 stability suite, "hematocrit 0.45 once the tube builder exists"): red blood
// cells at 45 % tube hematocrit, packed by the tube scene builder (drivers/pack.cpp) and then
// coupled to the plasma (link bounce-back, Morse cell-cell and cell-wall contact), run their length
// with the suite's invariants (tests/stability/cells_watch.hpp) sampled along the run. The deck and
// the reasons for its numbers: tests/decks/hct45_tube12.yaml. Measured numbers: [ measured ] lines.
#include "drivers/pack.hpp"
#include "drivers/register_all.hpp"
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "modules/membrane_sl/packing.hpp"
#include "tests/stability/cells_watch.hpp"
#include "tests/support/scene.hpp"

#include "core/error.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace hemoscale;
using namespace hemoscale::stability_cells;
using hemoscale::test_support::SceneRun;

namespace {

std::string read_text(const std::string& path)
{
    std::FILE* f = std::fopen(path.c_str(), "r");
    if (!f) return "";
    std::string text;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
    std::fclose(f);
    return text;
}

/// `text` with `from` replaced by `to` (once; fails the test if `from` is missing).
std::string replaced(std::string text, const std::string& from, const std::string& to)
{
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the deck";
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

double seconds_since(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The cells' centroids along x (um), followed over the samples through the periodic end.
struct Carried {
    std::vector<double> x0, x;  ///< first and current unwrapped centroid
    void sample(const membrane_sl::MembraneSL& cells, double L)
    {
        const int nc = cells.cells().ncells;
        std::vector<double> now(nc);
        for (int c = 0; c < nc; ++c) {
            const membrane_sl::TriMesh m = cells.cell_mesh(c);
            double s = 0.0;
            for (const auto& v : m.x) s += v[0] - L * std::round((v[0] - m.x[0][0]) / L); // one piece
            now[c] = s / double(m.x.size());
        }
        if (x.empty()) {
            x0 = x = now;
            return;
        }
        // A cell moves far less than L/2 between samples: the minimum image of the step.
        for (int c = 0; c < nc; ++c) x[c] += (now[c] - x[c]) - L * std::round((now[c] - x[c]) / L);
    }
    double mean() const
    {
        double s = 0.0;
        for (std::size_t c = 0; c < x.size(); ++c) s += x[c] - x0[c];
        return s / double(x.size());
    }
    double spread() const // largest minus smallest displacement: cells sliding past each other
    {
        double lo = 1e300, hi = -1e300;
        for (std::size_t c = 0; c < x.size(); ++c) {
            lo = std::min(lo, x[c] - x0[c]);
            hi = std::max(hi, x[c] - x0[c]);
        }
        return hi - lo;
    }
};

double report_value(SceneRun& s, const std::string& module, const std::string& name)
{
    const Report rep = s.sim->report(); // by value: keep it alive over the loop
    for (const auto& it : rep.items())
        if (it.module == module && it.name == name) return it.value;
    ADD_FAILURE() << module << "." << name << " not reported";
    return -1.0;
}

} // namespace

TEST(StabilityHct45, FortyFivePercentHematocritPackedThenCoupledToThePlasma)
{
    const auto t_all = std::chrono::steady_clock::now();
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    const std::string deck_text = read_text(HEMOSCALE_SOURCE_DIR "/tests/decks/hct45_tube12.yaml");
    ASSERT_FALSE(deck_text.empty());

    // 1. The pack stage, as `hemoscale run` does it: 6000 growth + 500 relax steps of membrane and
    // contact only, the cell-wall range at the deck's 0.75 um.
    Registry reg;
    register_all(reg);
    const std::string dir = test_support::shared_temp_dir("hemoscale_stab_hct45");
    const std::string file = dir + "/cells_packed.h5";
    Deck pd = Deck::from_string(deck_text, "hct45_tube12.yaml");
    const PackResult pr = pack(pd, "cells", file, reg, MPI_COMM_WORLD, true, dir + "/pack");
    if (rank == 0) std::printf("[ measured ] pack: %s\n", pr.text().c_str());

    // Independent of the builder's report: the enclosed volumes of the packed file's meshes.
    const membrane_sl::PackedCells pc = membrane_sl::read_packed(file);
    membrane_sl::GeneratorOptions go;
    go.vertices = 162;
    const double V0 = membrane_sl::mesh_volume(membrane_sl::generate_rbc(go)); // um^3
    const double Vt = membrane_sl::TubeGeometry{6.0, 24.0, 0.0}.volume();        // um^3
    const double target = 0.45;
    const long n = std::lround(target * Vt / V0);
    EXPECT_EQ(n, 13);
    ASSERT_EQ(long(pc.x.size()), n) << "cells = round(target x lumen / V0)";
    double V = 0.0;
    for (std::size_t c = 0; c < pc.x.size(); ++c) {
        membrane_sl::TriMesh m;
        m.x = pc.x[c];
        for (const auto& t : pc.t[c]) m.t.push_back({t[0], t[1], t[2]});
        V += membrane_sl::mesh_volume(m);
    }
    const double hct = V / Vt;
    // As test_packing: within the rounding to whole cells, |n V0/Vt - target| = 0.0137, plus 2 % of
    // the target for the cells' volume error (the membrane's constraint holds it within 2 %).
    EXPECT_NEAR(hct, target, std::abs(n * V0 / Vt - target) + 0.02 * target);
    EXPECT_NEAR(pr.report.hematocrit, hct, 1e-12) << "the builder's report agrees";
    EXPECT_EQ(pr.report.vertices_inside_other, 0);
    EXPECT_EQ(pr.report.vertices_outside_lumen, 0);
    if (rank == 0)
        std::printf("[ measured ] packed: %ld cells (V0 %.2f um^3), tube hematocrit %.4f (whole cells: %.4f), gaps "
                    "cell-cell %.3f um, cell-wall %.3f um, in %.1f s\n",
                    n, V0, hct, n * V0 / Vt, pr.report.min_gap_cells, pr.report.min_gap_wall, pr.seconds);

    // 2. The coupled run from the packed file, the deck's length.
    const std::string from_file =
        replaced(deck_text, "placement: random", "placement: file, file: " + file);
    const long steps = std::stol(Deck::from_string(deck_text).scalar("time.steps"));
    const auto t_run = std::chrono::steady_clock::now();
    SceneRun s(from_file, "hemoscale_stab_hct45_run");
    auto* cells = s.module<membrane_sl::MembraneSL>("cells");
    auto* contact = s.module<contact_morse::ContactMorse>("contact");
    ASSERT_TRUE(cells && contact);
    Carried carried;
    long fewest_pressed = 1L << 40; // fewest cell-cell pairs inside r0 at a sample
    double widest_cc = 0.0;         // largest per-sample minimum cell-cell distance (m)
    const Watch w = run(s, steps, 10, "45 % packed tube, coupled", [&] {
        carried.sample(*cells, 24.0);
        fewest_pressed = std::min(fewest_pressed, contact->stats().cell_cell);
        widest_cc = std::max(widest_cc, contact->stats().min_cell_cell);
    });
    const double run_seconds = seconds_since(t_run);
    // The suite's invariants: no NaN; area within 3 % and volume within 2 % of the reference; no
    // vertex inside another cell (winding number) or beyond the wall; minimum distances positive;
    // the fluid's mass kept to 1e-11 relative (the collision's round-off, ~1e-16 per node and step);
    // every counted clamp, fallback and skip zero, among them coupling.wall_links_skipped (no
    // membrane crossing of a fluid-to-wall link: the deck's cell-wall range holds the cells beyond
    // sqrt(2) dx of the wall).
    expect_invariants(s, w);
    const double skipped = report_value(s, "coupling", "wall_links_skipped");
    // The cells were carried, not only relaxed: their mean centroid moved more than a lattice spacing
    // (0.5 um) along the tube.
    EXPECT_GT(carried.mean(), 0.5);
    // ... while pressed together: at every sample some vertex-surface pairs of two cells lay inside
    // the cell-cell range r0 = 0.25 um (the packing leaves the cells at ~0.21 um, in contact).
    EXPECT_GT(fewest_pressed, 0);
    EXPECT_LT(widest_cc, 0.25e-6);
    if (rank == 0)
        std::printf("[ measured ] coupled: %ld steps in %.1f s, cells carried %.2f um on average (spread between cells "
                    "%.2f um), cell-cell pairs inside r0 at least %ld at a sample, per-sample smallest cell-cell gap "
                    "at most %.3f um, wall links skipped %.0f\n",
                    steps, run_seconds, carried.mean(), carried.spread(), fewest_pressed, widest_cc * 1e6, skipped);

    // 3. Negative control: the same packing, the run's cell-wall range back to the default 0.25 um
    // (only the pack stage held the cells 0.75 um off the wall). Pushed wallward by their
    // neighbours, cells come within sqrt(2) dx of the wall and cut fluid-to-wall links, which the
    // coupler leaves to the wall and counts: the counter the case above asserts 0 can fail.
    {
        const long control_steps = 600;
        SceneRun c(replaced(from_file, "cell_wall: {r0: 0.75 um}", "cell_wall: {r0: 0.25 um}"),
                   "hemoscale_stab_hct45_control");
        const Watch wc = run(c, control_steps, 3, "45 % packed tube, coupled, run's cell-wall r0 0.25 um (control)");
        const double skipped_c = report_value(c, "coupling", "wall_links_skipped");
        EXPECT_GT(skipped_c, 0.0) << "control: the packed cells stayed beyond sqrt(2) dx of the wall without the range";
        EXPECT_LT(wc.min_wall, w.min_wall) << "control: without the range the cells come closer to the wall";
        if (rank == 0)
            std::printf("[ measured ] control: wall links skipped %.0f in %ld steps (0 with r0 0.75 um)\n", skipped_c,
                        control_steps);
    }
    if (rank == 0) std::printf("[ measured ] wall time: pack %.1f s, coupled run %.1f s, whole test %.1f s\n", pr.seconds,
                               run_seconds, seconds_since(t_all));
}

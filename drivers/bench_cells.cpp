// hemoscale — drivers/bench_cells.cpp
// `hemoscale bench cells`: red blood cells coupled to the plasma by the link bounce-back (issue 14,
// "Performance"), timed per phase by the scheduler, beside the same lattice without cells in the
// same process (before and after), so that the coupled step is a ratio measured together:
//   hemoscale bench cells [scene = both] [vertices] [update_interval] [--steps N] [--repeats R]
// Scenes (cells in a regular non-overlapping arrangement, discs in the x-y plane stacked in
// layers along z, x-slots 10 um apart):
//   hct20:  the paper's 20 um tube, 30 um long, dx = 0.5 um, 20 cells of 613 vertices (the paper's
//           mesh): 20 x 94 um^3 / (pi 10^2 30 um^3) = 20 % hematocrit;
//   tube25: a 25 um tube, 50 um long, dx = 0.5 um, 36 cells of 642 vertices (~13 %).
// Wall shear rate 1000 1/s (the paper's), fluid and cells as inputs/tube20_hct20.yaml (BGK tau 1,
// Reynolds number relaxed to 0.5, the cells' density raised with the fluid's so that the vertex
// mass stays ~1.2 fluid-node masses: one membrane sub-step), halfway links, the
// membrane's default moduli (membrane mechanics every step), Morse contact between the cells and
// with the wall. The cost per step hardly depends on tau.
#include "bench.hpp"
#include "mpi_bytes.hpp"

#include "core/deck.hpp"
#include "core/environment.hpp"
#include "core/error.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/membrane_sl/mesh.hpp"

#include <algorithm>
#include <chrono>
#include <thread>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <time.h>

namespace hemoscale {

namespace {

/// CPU time of this process (all threads): on a shared machine a step's CPU time is far less
/// sensitive to the other jobs than its wall time.
double cpu_seconds()
{
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// Seconds per step of each "phase/module" over `steps` steps after a 2-step warm-up, best of
/// `repeats` (the repeat with the best wall time); "wall" and "cpu" are the wall and CPU time per step.
std::map<std::string, double> time_phases(const std::string& text, int steps, int repeats, MPI_Comm comm)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::from_string(text, "bench_cells.yaml");
    RunOptions ro;
    ro.progress = false;
    ro.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_bench_cells").string();
    Simulation sim(deck, reg, comm, ro);
    sim.setup();
    sim.advance(2); // warm-up (first touch, the link search's buffers)
    std::map<std::string, double> best;
    for (int r = 0; r < repeats; ++r) {
        std::map<std::string, double> before;
        for (const auto& t : sim.scheduler().timings()) before[t.phase + "/" + t.module] = t.seconds;
        MPI_Barrier(comm);
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_seconds();
        const long long b0 = mpi_bytes::sent();
        sim.advance(steps);
        const double bytes = double(mpi_bytes::sent() - b0) / steps;
        MPI_Barrier(comm);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps;
        std::map<std::string, double> sec;
        sec["wall"] = wall;
        sec["cpu"] = (cpu_seconds() - c0) / steps;
        sec["bytes"] = bytes; // this rank's MPI payload per step (drivers/mpi_bytes.hpp)
        for (const auto& t : sim.scheduler().timings())
            sec[t.phase + "/" + t.module] = (t.seconds - before[t.phase + "/" + t.module]) / steps;
        if (r == 0 || wall < best["wall"]) best = sec; // the repeat with the best wall time, whole
    }
    return best;
}

/// Evans-Fung half thickness (um) at radius fraction rho of a disc of radius R0 (mesh.hpp).
double half_thickness(double rho, double R0)
{
    const double r2 = rho * rho;
    return 0.5 * R0 * std::sqrt(std::max(0.0, 1.0 - r2)) * (0.2072 + 2.0026 * r2 - 1.1228 * r2 * r2);
}

struct Scene {
    std::string name;
    double diameter, length; // um
    int cells, vertices;
    int cell_density; // kg/m^3: the vertex mass kept at ~1.2 fluid-node masses (rho_sim ~ 1/D^2 at fixed Re)
};

/// Centres (um) of `n` discs of radius R0 (um) in the tube: x-slots `pitch_x` apart, layers along
/// z `pitch_z` apart from the axis outwards, in each layer as many discs along y (pitch_y apart,
/// centred) as keep every point of the disc's profile `margin` inside the wall; filled layer by
/// layer (inner first), each layer over all x-slots. Throws when they do not fit.
std::vector<double> arrangement(const Scene& s, double R0, double margin)
{
    const double R = 0.5 * s.diameter - margin, pitch_x = 10.0, pitch_y = 2.0 * R0 + 0.7, pitch_z = 3.2;
    const int slots = int(std::floor(s.length / pitch_x));
    if (2.0 * R0 + 0.7 > pitch_x || slots < 1)
        throw Error("bench cells: the discs (diameter " + std::to_string(2 * R0) + " um) do not fit 10 um x-slots");
    auto fits = [&](double y0, double z0) {
        for (int a = 0; a <= 40; ++a) // the rim and the profile, sampled across y (the disc's extreme in y-z)
            for (int sgn : {-1, 1}) {
                const double rho = a / 40.0, y = y0 + sgn * rho * R0;
                const double h = half_thickness(rho, R0);
                for (double z : {z0 - h, z0 + h})
                    if (y * y + z * z > R * R) return false;
            }
        return true;
    };
    std::vector<double> c;
    for (int layer = 0; long(c.size()) < 3L * s.cells; ++layer) {
        const double z = (layer % 2 ? 1 : -1) * pitch_z * ((layer + 1) / 2);
        if (std::abs(z) > R) throw Error("bench cells: " + std::to_string(s.cells) + " cells do not fit the tube of scene " + s.name);
        int ny = 0;
        for (int k = 4; k >= 1 && ny == 0; --k) {
            bool ok = true;
            for (int i = 0; i < k; ++i) ok = ok && fits((i - 0.5 * (k - 1)) * pitch_y, z);
            if (ok) ny = k;
        }
        for (int sx = 0; sx < slots && long(c.size()) < 3L * s.cells; ++sx)
            for (int i = 0; i < ny && long(c.size()) < 3L * s.cells; ++i)
                c.insert(c.end(), {pitch_x * (sx + 0.5), (i - 0.5 * (ny - 1)) * pitch_y, z});
    }
    return c;
}

std::string deck_text(const Scene& s, const std::vector<double>& centres, int steps, int interval = 1)
{
    std::string text = "scene: {name: bench_" + s.name + "}\n";
    char buf[512];
    std::snprintf(buf, sizeof buf, "domain: {shape: tube, diameter: %g um, length: %g um, dx: 0.5 um}\n", s.diameter, s.length);
    text += buf;
    std::snprintf(buf, sizeof buf, "time: {steps: %d}\n", steps);
    text += buf;
    text += "modules:\n  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0, reynolds_mode: relaxed, reynolds: 0.5, "
            "drive: {wall_shear_rate: 1000 1/s}}\n";
    if (!centres.empty()) {
        std::snprintf(buf, sizeof buf, "  cells:\n    type: membrane_sl\n    mesh: {vertices: %d}\n    cells: {centres: [", s.vertices);
        text += buf;
        for (std::size_t i = 0; i < centres.size(); ++i) {
            std::snprintf(buf, sizeof buf, "%s%.4f", i ? ", " : "", centres[i]);
            text += buf;
        }
        text += "]}\n    cell_density: " + std::to_string(s.cell_density) + " kg/m^3\n";
        if (interval > 1) text += "    update_interval: " + std::to_string(interval) + "\n";
        text += "  contact: {type: contact_morse, membrane: cells}\n";
        text += "  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid}\n";
    }
    text += "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
    return text;
}

} // namespace

int run_bench_cells(const BenchOptions& o, MPI_Comm comm)
{
    if (o.args.size() > 3)
        throw Error("hemoscale bench cells takes at most 3 arguments: [scene = both | hct20 | tube25] [vertices] "
                    "[update_interval]");
    const std::string which = o.args.empty() ? "both" : o.args[0];
    if (which != "both" && which != "hct20" && which != "tube25")
        throw Error("hemoscale bench cells: unknown scene '" + which + "' (known: both, hct20, tube25)");
    const int nv = o.args.size() > 1 ? int(bench_count(o.args[1], "vertices", 12, 100000)) : 0;
    const int interval = o.args.size() > 2 ? int(bench_count(o.args[2], "update_interval", 1, 1000)) : 1;
    if (o.steps < 2) throw Error("--steps must be >= 2");
    int ranks = 1, rank = 0;
    MPI_Comm_size(comm, &ranks);
    MPI_Comm_rank(comm, &rank);
    std::vector<Scene> scenes;
    if (which != "tube25") scenes.push_back({"hct20", 20.0, 30.0, 20, nv ? nv : 613, 6000});
    if (which != "hct20") scenes.push_back({"tube25", 25.0, 50.0, 36, nv ? nv : 642, 3840});
    if (rank == 0)
        std::printf("hemoscale bench cells: MPI ranks %d, threads per rank %d; %d steps after 2 warm-up, best of %d "
                    "repeats; fluid alone timed before and after the coupled run\n",
                    ranks, Environment::threads(), o.steps, o.repeats);
    for (const Scene& s : scenes) {
        membrane_sl::GeneratorOptions g;
        g.vertices = s.vertices;
        const membrane_sl::TriMesh m = membrane_sl::generate_rbc(g);
        double R0 = 0.0;
        for (const auto& p : m.x) R0 = std::max(R0, std::hypot(p[0], p[1]));
        const std::vector<double> centres = arrangement(s, R0, 0.75); // 1.5 dx off the wall
        const double vcell = membrane_sl::mesh_volume(m), vtube = M_PI * 0.25 * s.diameter * s.diameter * s.length;
        const int total_steps = 2 + o.steps * o.repeats;
        const std::string coupled = deck_text(s, centres, total_steps, interval);
        const auto dir = std::filesystem::temp_directory_path() / "hemoscale_bench_cells";
        const std::string path = (dir / (s.name + ".yaml")).string();
        if (rank == 0) {
            std::filesystem::create_directories(dir);
            std::ofstream(path) << coupled;
            std::printf("\n%s: the coupled deck is %s (hemoscale run it to reproduce)\n", s.name.c_str(), path.c_str());
            std::fflush(stdout);
        }
        auto a0 = time_phases(deck_text(s, {}, total_steps), o.steps, o.repeats, comm);
        auto c = time_phases(coupled, o.steps, o.repeats, comm);
        auto a1 = time_phases(deck_text(s, {}, total_steps), o.steps, o.repeats, comm);
        const double alone0 = a0["fluid/fluid"], alone1 = a1["fluid/fluid"];
        const double alone = std::min(alone0, alone1), alone_cpu = std::min(a0["cpu"], a1["cpu"]);
        // Strong scaling measured in this run (the machine is shared: ratios of one run only): the
        // same coupled scene and fluid on rank 0 alone while the others wait, and the memory
        // bandwidth of rank 0 alone against all ranks at once, the ceiling of a memory-bound phase.
        double one_wall = 0.0, one_alone = 0.0, bw_one = 0.0, bw_all = 0.0;
        if (ranks > 1) {
            MPI_Comm one = MPI_COMM_NULL;
            MPI_Comm_split(comm, rank == 0 ? 0 : MPI_UNDEFINED, 0, &one);
            if (rank == 0) {
                const double f0 = time_phases(deck_text(s, {}, total_steps), o.steps, o.repeats, one)["fluid/fluid"];
                one_wall = time_phases(coupled, o.steps, o.repeats, one)["wall"];
                const double f1 = time_phases(deck_text(s, {}, total_steps), o.steps, o.repeats, one)["fluid/fluid"];
                one_alone = std::min(f0, f1); // as the ranks' fluid alone: the better of before and after
                bw_one = triad_bandwidth(one, std::min(3, o.repeats));
                MPI_Comm_free(&one);
            }
            // The others wait asleep: a polling barrier would take the CPU that rank 0 may share
            // with them (two vCPUs of one core), slowing the one-rank timing it is compared with.
            MPI_Request req;
            MPI_Ibarrier(comm, &req);
            for (int done = 0; !done;) {
                MPI_Test(&req, &done, MPI_STATUS_IGNORE);
                if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(2));
            }
            bw_all = triad_bandwidth(comm, std::min(3, o.repeats));
        }
        // Each rank's MPI payload per step, coupled and fluid alone (gathered after the timing).
        const double mine[2] = {c["bytes"], a0["bytes"]};
        std::vector<double> bytes(2 * ranks);
        MPI_Gather(mine, 2, MPI_DOUBLE, bytes.data(), 2, MPI_DOUBLE, 0, comm);
        if (rank != 0) continue;
        const double fluid = c["fluid/fluid"] + c["correct/fluid"];
        const double forces = c["forces/cells"], integrate = c["integrate/cells"];
        const double search = c["spread/coupling"], gather = c["interpolate/coupling"] + c["correct/coupling"];
        double total = 0.0, contact = 0.0;
        for (const auto& [k, v] : c) {
            if (k != "wall" && k != "cpu" && k != "bytes") total += v;
            if (k.size() > 8 && k.compare(k.size() - 8, 8, "/contact") == 0) contact += v; // every phase of module 'contact'
        }
        const double nodes = M_PI * 0.25 * s.diameter * s.diameter * s.length / 0.125; // fluid nodes, about
        std::printf("%s: tube %g um x %g um, dx 0.5 um, %d cells x %d vertices (R0 %.2f um, V %.1f um^3), "
                    "hematocrit %.1f %%, positions published every %d step(s)\n",
                    s.name.c_str(), s.diameter, s.length, s.cells, s.vertices, R0, vcell,
                    100.0 * s.cells * vcell / vtube, interval);
        std::printf("  fluid alone: %.3f ms/step (%.3f before, %.3f after; about %.0f MLUPS)\n", 1e3 * alone,
                    1e3 * alone0, 1e3 * alone1, nodes / alone * 1e-6);
        std::printf("  %-44s %9s %9s\n", "phase (coupled run)", "ms/step", "/fluid");
        auto row = [&](const char* what, double t) { std::printf("  %-44s %9.3f %9.3f\n", what, 1e3 * t, t / alone); };
        row("fluid, with the links' bounce-back + correct", fluid);
        row("  of which beyond the fluid alone", fluid - alone);
        row("link search + inside flags (spread)", search);
        row("gather + wall-velocity update (interp, corr)", gather);
        row("membrane forces", forces);
        row("integrate (eqn:sl2)", integrate);
        row("contact (Morse, cell-cell and cell-wall)", contact);
        row("other phases", total - fluid - search - gather - forces - integrate - contact);
        row("coupled step (sum of phases)", total);
        std::printf("  coupled step / fluid alone: %.2f (wall time %.3f ms/step); by CPU time of the whole step "
                    "(all threads): %.3f / %.3f ms = %.2f\n",
                    total / alone, 1e3 * c["wall"], 1e3 * c["cpu"], 1e3 * alone_cpu, c["cpu"] / alone_cpu);
        std::printf("  membrane forces: %.2f M vertex evaluations/s (%ld vertices per step)\n",
                    double(s.cells) * s.vertices / forces * 1e-6, long(s.cells) * s.vertices);
        if (ranks > 1) {
            for (int r = 0; r < ranks; ++r)
                std::printf("  rank %d sends %.1f kB per step to MPI (fluid alone: %.1f kB)\n", r, bytes[2 * r] / 1e3,
                            bytes[2 * r + 1] / 1e3);
            std::printf("  strong scaling in this run, 1 -> %d ranks: coupled step %.3f -> %.3f ms (wall), speed-up "
                        "%.2fx; fluid alone %.3f -> %.3f ms, %.2fx\n",
                        ranks, 1e3 * one_wall, 1e3 * c["wall"], one_wall / c["wall"], 1e3 * one_alone, 1e3 * alone,
                        one_alone / alone);
            std::printf("  memory bandwidth (STREAM triad) %.1f GB/s on 1 rank, %.1f GB/s on %d at once: %.2fx, "
                        "the most a memory-bound phase can speed up here\n",
                        bw_one * 1e-9, bw_all * 1e-9, ranks, bw_all / bw_one);
        }
    }
    return 0;
}

} // namespace hemoscale

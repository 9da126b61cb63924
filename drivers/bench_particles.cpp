// hemoscale — drivers/bench_particles.cpp
// `hemoscale bench particles`: two-way coupled Langevin particles on a periodic box of the fluid,
// timed per phase by the scheduler, at 1e4 and 1e5 particles (cost of spreading and interpolation
// per particle: it must not grow with the nodes), and the same fluid without particles in the same
// process, so that coupled and uncoupled fluid steps are a ratio measured together (the machine
// may be shared).
#include "bench.hpp"

#include "core/deck.hpp"
#include "core/environment.hpp"
#include "core/error.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace hemoscale {

namespace {

/// Seconds per step of each "phase/module" over `steps` steps after a 2-step warm-up.
std::map<std::string, double> time_phases(const std::string& text, int steps, MPI_Comm comm)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::from_string(text, "bench_particles.yaml");
    RunOptions ro;
    ro.progress = false;
    ro.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_bench_particles").string();
    Simulation sim(deck, reg, comm, ro);
    sim.setup();
    sim.advance(2); // warm-up (first touch, allocation of the spreading scratch)
    std::map<std::string, double> before, sec;
    for (const auto& t : sim.scheduler().timings()) before[t.phase + "/" + t.module] = t.seconds;
    sim.advance(steps);
    for (const auto& t : sim.scheduler().timings())
        sec[t.phase + "/" + t.module] = (t.seconds - before[t.phase + "/" + t.module]) / steps;
    return sec;
}

} // namespace

int run_bench_particles(const BenchOptions& o, MPI_Comm comm)
{
    if (o.steps < 2) throw Error("--steps must be >= 2");
    if (o.particles < 0) throw Error("--particles must be >= 1 (or 0 for the default 1e4 and 1e5)");
    int ranks = 1, rank = 0;
    MPI_Comm_size(comm, &ranks);
    MPI_Comm_rank(comm, &rank);
    // 100 nm particles (noise on, a small pull so that spreading carries forces) on box^3 nodes of
    // 0.5 um, BGK tau = 1; the particles are seeded uniformly.
    const double L = 0.5 * double(o.box);
    auto deck = [&](long count) {
        char text[1024];
        if (count > 0)
            std::snprintf(text, sizeof text, R"(
scene: {name: bench_particles}
domain: {shape: box, length: %g um, width: %g um, height: %g um, dx: 0.5 um}
time: {steps: %d}
modules:
  particles: {type: brownian_ld, count: %ld, diameter: 100 nm, external_force: [0.001, 0, 0]}
  coupling: {type: particle_fluid}
  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0}
output: {snapshots: 0, series: 0, checkpoints: 0}
)",
                          L, L, L, o.steps + 2, count);
        else
            std::snprintf(text, sizeof text, R"(
scene: {name: bench_fluid_alone}
domain: {shape: box, length: %g um, width: %g um, height: %g um, dx: 0.5 um}
time: {steps: %d}
modules:
  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0}
output: {snapshots: 0, series: 0, checkpoints: 0}
)",
                          L, L, L, o.steps + 2);
        return std::string(text);
    };
    const std::vector<long> counts = o.particles > 0 ? std::vector<long>{o.particles} : std::vector<long>{10000, 100000};
    const double nodes = double(o.box) * o.box * o.box;
    // Uncoupled fluid first and last, so that a drift of the machine's load shows.
    const double alone0 = time_phases(deck(0), o.steps, comm)["fluid/fluid"];
    std::vector<std::map<std::string, double>> runs;
    for (const long c : counts) runs.push_back(time_phases(deck(c), o.steps, comm));
    const double alone1 = time_phases(deck(0), o.steps, comm)["fluid/fluid"];
    const double alone = std::min(alone0, alone1);
    if (rank != 0) return 0;
    std::printf("MPI ranks: %d, threads per rank: %d; two-way 100 nm particles on %ld^3 fluid nodes, %d steps each\n",
                ranks, Environment::threads(), o.box, o.steps);
    std::printf("fluid alone: %.3f ms/step (%.1f MLUPS; %.3f and %.3f ms before and after the coupled runs)\n",
                1e3 * alone, nodes / alone * 1e-6, 1e3 * alone0, 1e3 * alone1);
    std::printf("%10s | %9s %9s %9s %9s | %11s %11s | %9s %7s %9s | %8s\n", "particles", "spread", "interp", "integr",
                "forces", "spread/1e5p", "interp/1e5p", "fluid", "MLUPS", "coupled/", "particle");
    std::printf("%10s | %9s %9s %9s %9s | %11s %11s | %9s %7s %9s | %8s\n", "", "ms/step", "ms/step", "ms/step",
                "ms/step", "ms", "ms", "ms/step", "", "alone", "/fluid");
    for (std::size_t r = 0; r < counts.size(); ++r) {
        auto& sec = runs[r];
        const double fluid = sec["fluid/fluid"];
        const double forces = sec["forces/particles"], integrate = sec["integrate/particles"];
        const double spread = sec["spread/coupling"], interp = sec["interpolate/coupling"];
        const double part = forces + integrate + spread + interp;
        const double per = 1e5 / double(counts[r]);
        std::printf("%10ld | %9.3f %9.3f %9.3f %9.3f | %11.3f %11.3f | %9.3f %7.1f %9.3f | %8.3f\n", counts[r],
                    1e3 * spread, 1e3 * interp, 1e3 * integrate, 1e3 * forces, 1e3 * spread * per, 1e3 * interp * per,
                    1e3 * fluid, nodes / fluid * 1e-6, fluid / alone, part / fluid);
    }
    return 0;
}

} // namespace hemoscale

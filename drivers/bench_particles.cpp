// hemoscale — drivers/bench_particles.cpp
// `hemoscale bench particles`: two-way coupled Langevin particles on a periodic box of the fluid,
// timed per phase by the scheduler in one run, so that particle cost and fluid cost are ratios
// measured together (the machine may be shared).
#include "bench.hpp"

#include "core/deck.hpp"
#include "core/environment.hpp"
#include "core/error.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

namespace hemoscale {

int run_bench_particles(const BenchOptions& o, MPI_Comm comm)
{
    if (o.steps < 2) throw Error("--steps must be >= 2");
    if (o.particles < 1) throw Error("--particles must be >= 1");
    int ranks = 1, rank = 0;
    MPI_Comm_size(comm, &ranks);
    MPI_Comm_rank(comm, &rank);
    // 100 nm particles (noise on, a small pull so that spreading carries forces) on box^3 nodes of
    // 0.5 um, BGK tau = 1; the particles are seeded uniformly.
    const double L = 0.5 * double(o.box);
    char text[1024];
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
                  L, L, L, o.steps + 2, o.particles);
    Registry reg;
    register_all(reg);
    Deck deck = Deck::from_string(text, "bench_particles.yaml");
    RunOptions ro;
    ro.progress = false;
    ro.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_bench_particles").string();
    Simulation sim(deck, reg, comm, ro);
    sim.setup();
    sim.advance(2); // warm-up (first-touch, allocation of the spreading scratch)
    std::map<std::string, double> before;
    for (const auto& t : sim.scheduler().timings()) before[t.phase + "/" + t.module] = t.seconds;
    sim.advance(o.steps);
    std::map<std::string, double> sec;
    for (const auto& t : sim.scheduler().timings()) sec[t.phase + "/" + t.module] = t.seconds - before[t.phase + "/" + t.module];
    if (rank != 0) return 0;
    const double n = double(o.steps);
    const double fluid = sec["fluid/fluid"] / n;
    const double forces = sec["forces/particles"] / n, integrate = sec["integrate/particles"] / n;
    const double spread = sec["spread/coupling"] / n, interp = sec["interpolate/coupling"] / n;
    const double part = forces + integrate + spread + interp;
    const double nodes = double(o.box) * o.box * o.box;
    std::printf("MPI ranks: %d, threads per rank: %d; %ld particles (two-way, 100 nm) on %ld^3 fluid nodes, %d steps\n",
                ranks, Environment::threads(), o.particles, o.box, o.steps);
    std::printf("per step (ms): fluid %.3f | particles: forces %.3f, spread %.3f, interpolate %.3f, integrate %.3f, "
                "total %.3f\n",
                1e3 * fluid, 1e3 * forces, 1e3 * spread, 1e3 * interp, 1e3 * integrate, 1e3 * part);
    std::printf("fluid %.1f MLUPS; particles %.3g coupled updates/s (%.3g integrate-only); particle/fluid time %.3f\n",
                nodes / fluid * 1e-6, double(o.particles) / part, double(o.particles) / integrate, part / fluid);
    return 0;
}

} // namespace hemoscale

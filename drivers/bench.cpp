// hemoscale — drivers/bench.cpp
#include "bench.hpp"

#include "core/decomposition.hpp"
#include "core/domain.hpp"
#include "core/environment.hpp"
#include "core/error.hpp"
#include "core/seams.hpp"
#include "modules/fluid_lbm/lattice.hpp"

#include <Kokkos_Core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <vector>

namespace hemoscale {

namespace {

using clk = std::chrono::steady_clock;

} // namespace

double triad_bandwidth(MPI_Comm comm, int repeats)
{
    int ranks = 1;
    MPI_Comm_size(comm, &ranks);
    const long n = 1L << 26;
    Kokkos::View<double*> a("bench::a", n), b("bench::b", n), c("bench::c", n);
    Kokkos::parallel_for("bench::init", n, KOKKOS_LAMBDA(const long i) {
        a(i) = 0.0;
        b(i) = 1.0;
        c(i) = 2.0;
    });
    Kokkos::fence();
    double best = 0.0;
    for (int r = 0; r < repeats; ++r) {
        MPI_Barrier(comm); // every rank streams at once: the bandwidth they share
        const auto t0 = clk::now();
        Kokkos::parallel_for("bench::triad", n, KOKKOS_LAMBDA(const long i) { a(i) = b(i) + 3.0 * c(i); });
        Kokkos::fence();
        double s = std::chrono::duration<double>(clk::now() - t0).count();
        MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_MAX, comm); // until the last rank is done
        best = std::max(best, 24.0 * n * ranks / s);
    }
    return best;
}

namespace {

struct Result {
    double best, median, worst;
};

/// Per-node viscosity of the benchmark (docs/fluid.md): none; a fixed field (ratio 5 on the lower
/// half in y, 1 elsewhere); or the same field with a new version every step, so that the ratios are
/// checked again each step, as under a coupler whose cells move.
enum class Viscosity { none, fixed, every_step };

Result fluid_mlups(const Domain& d, int repeats, int steps, MPI_Comm comm, Viscosity visc = Viscosity::none)
{
    const SlabDecomposition dec(comm, d.nodes()[0]);
    fluid_lbm::AALattice lat(d, 1.0, {0, 0, 0}, &dec);
    const double nodes = dec.sum(double(lat.fluid_nodes()));
    const Kokkos::View<double* [3]> none;
    const double tau = 0.8;
    const auto c = fluid_lbm::Collision::bgk(tau);
    NodeViscosity field;
    if (visc != Viscosity::none) {
        const auto n = lat.n();
        field.ratio = ScalarView("bench::viscosity_ratio", n[0] * n[1] * n[2]);
        auto ratio = field.ratio;
        const long nx = n[0], ny = n[1];
        Kokkos::parallel_for("bench::viscosity_ratio", Kokkos::RangePolicy<>(0, ratio.extent(0)), KOKKOS_LAMBDA(const long i) {
            ratio(i) = (i / nx) % ny < ny / 2 ? 5.0 : 1.0;
        });
        field.version = 1;
        lat.set_viscosity(&field, tau, 0.0);
    }
    lat.step(c, {1e-6, 0, 0}, none);
    lat.step(c, {1e-6, 0, 0}, none);
    Kokkos::fence();
    std::vector<double> v;
    for (int r = 0; r < repeats; ++r) {
        MPI_Barrier(comm);
        const auto t0 = clk::now();
        for (int s = 0; s < steps; ++s) {
            if (visc == Viscosity::every_step) ++field.version;
            lat.step(c, {1e-6, 0, 0}, none);
        }
        Kokkos::fence();
        const double t = dec.max(std::chrono::duration<double>(clk::now() - t0).count());
        v.push_back(nodes * steps / t * 1e-6);
    }
    std::sort(v.begin(), v.end());
    return {v.back(), v[v.size() / 2], v.front()};
}

} // namespace

int run_bench_table(const BenchOptions& o, const std::string& exe)
{
    struct Row {
        int threads;
        std::string json;
    };
    std::vector<Row> rows;
    for (int t : o.threads) {
        const std::string cmd = exe + " bench " + o.what + " --single --json --threads " + std::to_string(t) +
                                " --size " + std::to_string(o.box) + " --repeats " + std::to_string(o.repeats) +
                                " --steps " + std::to_string(o.steps);
        FILE* p = popen(cmd.c_str(), "r");
        if (!p) throw Error("cannot start the benchmark process: " + cmd);
        std::string out;
        char buf[4096];
        while (std::fgets(buf, sizeof buf, p)) out += buf;
        if (pclose(p) != 0) throw Error("the benchmark with " + std::to_string(t) + " threads failed:\n" + out);
        rows.push_back({t, out});
    }
    auto num = [](const std::string& j, const std::string& key, int which = 0) {
        auto p = j.find("\"" + key + "\"");
        if (p == std::string::npos) return std::nan("");
        p = j.find(':', p) + 1;
        while (j[p] == ' ' || j[p] == '[') ++p;
        for (int w = 0; w < which; ++w) p = j.find(',', p) + 1;
        return std::strtod(j.c_str() + p, nullptr);
    };
    if (o.json) {
        std::printf("[");
        for (std::size_t i = 0; i < rows.size(); ++i) std::printf("%s%s", i ? "," : "", rows[i].json.c_str());
        std::printf("]\n");
        return 0;
    }
    std::printf("hemoscale bench fluid: D3Q19 AA pattern, double, best (median, worst) of %d repeats x %d steps\n",
                o.repeats, o.steps);
    std::printf("roofline = triad bandwidth / 304 B per node update, both measured in the same process\n\n");
    std::printf("per-node viscosity: the box with ratio 5 on half the nodes (fixed, and with a new version every step), "
                "best over the best uniform box\n\n");
    std::printf("%-8s %10s %10s | %-30s %8s | %-30s %8s %9s | %11s %13s\n", "threads", "triad GB/s", "roof MLUPS",
                ("box " + std::to_string(o.box) + "^3 MLUPS").c_str(), "of roof", "tube 20 um MLUPS", "of roof",
                "tube/box", "visc/unif", "visc+check/u");
    for (const auto& r : rows) {
        // The tube's "MLUPS" follows the box's in the JSON, so search after "tube".
        const std::string& j = r.json;
        const std::string tube = j.substr(j.find("\"tube\""));
        char b1[64], b2[64];
        std::snprintf(b1, sizeof b1, "%.1f (%.1f, %.1f)", num(j, "MLUPS", 0), num(j, "MLUPS", 1), num(j, "MLUPS", 2));
        std::snprintf(b2, sizeof b2, "%.1f (%.1f, %.1f)", num(tube, "MLUPS", 0), num(tube, "MLUPS", 1),
                      num(tube, "MLUPS", 2));
        std::printf("%-8d %10.1f %10.1f | %-30s %8.2f | %-30s %8.2f %9.2f | %11.3f %13.3f\n", r.threads,
                    num(j, "triad_GBps"), num(j, "roofline_MLUPS_304B"), b1, num(j, "roofline_fraction"), b2,
                    num(tube, "roofline_fraction"), num(tube, "tube_over_box"), num(j, "over_uniform"),
                    num(j, "refresh_over_uniform"));
    }
    return 0;
}

int run_bench(const BenchOptions& o, MPI_Comm comm)
{
    if (o.what == "cells") return run_bench_cells(o, comm);
    if (!o.args.empty())
        throw Error("hemoscale bench " + o.what + " takes no positional arguments (got '" + o.args.front() +
                    "'); its options are --size, --repeats, --steps, --particles (see hemoscale bench --help)");
    if (o.what == "particles") return run_bench_particles(o, comm);
    if (o.what != "fluid") throw Error("unknown benchmark '" + o.what + "' (known: fluid, particles, cells)");
    if (o.steps < 2 || o.steps % 2) throw Error("--steps must be even and >= 2 (the AA pattern pairs steps)");
    if (o.repeats < 1) throw Error("--repeats must be >= 1");
    int ranks = 1, rank = 0;
    MPI_Comm_size(comm, &ranks);
    MPI_Comm_rank(comm, &rank);
    const double bw = triad_bandwidth(comm, o.repeats);
    const double roof = bw / 304.0 * 1e-6; // MLUPS at 304 B per node update
    const Domain box = Domain::make(Shape::Box, 1.0, o.box, o.box, o.box);
    const Domain tube = Domain::make(Shape::Tube, 0.5e-6, 64e-6, 20e-6, 20e-6);
    const Result rb = fluid_mlups(box, o.repeats, o.steps, comm);
    const Result rt = fluid_mlups(tube, o.repeats, o.steps, comm);
    // Per-node viscosity on the same box: a fixed field, then one recomputed every step; the
    // uniform box again after them, so that the ratios use the better of two uniform runs.
    const Result rv = fluid_mlups(box, o.repeats, o.steps, comm, Viscosity::fixed);
    const Result rr = fluid_mlups(box, o.repeats, o.steps, comm, Viscosity::every_step);
    const Result rb2 = fluid_mlups(box, o.repeats, o.steps, comm);
    const double uni = std::max(rb.best, rb2.best);
    const int th = Environment::threads();
    if (rank != 0) return 0;
    if (o.json) {
        std::printf("{\"ranks\": %d, \"threads\": %d, \"triad_GBps\": %.3f, \"roofline_MLUPS_304B\": %.2f,\n"
                    " \"box\": {\"nodes\": %ld, \"MLUPS\": [%.2f, %.2f, %.2f], \"roofline_fraction\": %.3f},\n"
                    " \"tube\": {\"fluid_nodes\": %ld, \"MLUPS\": [%.2f, %.2f, %.2f], \"roofline_fraction\": %.3f, "
                    "\"tube_over_box\": %.3f},\n"
                    " \"viscosity\": {\"MLUPS\": [%.2f, %.2f, %.2f], \"over_uniform\": %.3f, "
                    "\"refresh_MLUPS\": [%.2f, %.2f, %.2f], \"refresh_over_uniform\": %.3f}}\n",
                    ranks, th, bw * 1e-9, roof, box.node_count(), rb.best, rb.median, rb.worst, rb.best / roof,
                    long(tube.fluid_volume() / std::pow(0.5e-6, 3)), rt.best, rt.median, rt.worst, rt.best / roof,
                    rt.best / rb.best, rv.best, rv.median, rv.worst, rv.best / uni, rr.best, rr.median, rr.worst,
                    rr.best / uni);
    } else {
        std::printf("MPI ranks: %d, threads per rank: %d (Kokkos %s)\n", ranks, th, Environment::backend().c_str());
        std::printf("triad bandwidth: %.1f GB/s -> roofline %.1f MLUPS at 304 B/node update\n", bw * 1e-9, roof);
        std::printf("box %ld^3 periodic:  best %.1f  median %.1f  worst %.1f MLUPS  (%.2f of roofline)\n", o.box,
                    rb.best, rb.median, rb.worst, rb.best / roof);
        std::printf("tube 20 um x 64 um:  best %.1f  median %.1f  worst %.1f MLUPS  (%.2f of roofline, %.2f of box)\n",
                    rt.best, rt.median, rt.worst, rt.best / roof, rt.best / rb.best);
        std::printf("box, per-node viscosity (ratio 5 on half the nodes): best %.1f  median %.1f  worst %.1f MLUPS "
                    "(%.3f of uniform %.1f)\n", rv.best, rv.median, rv.worst, rv.best / uni, uni);
        std::printf("box, per-node viscosity, new version every step:     best %.1f  median %.1f  worst %.1f MLUPS "
                    "(%.3f of uniform)\n", rr.best, rr.median, rr.worst, rr.best / uni);
    }
    return 0;
}

long bench_count(const std::string& text, const std::string& what, long lo, long hi)
{
    std::size_t used = 0;
    long n = 0;
    try {
        n = std::stol(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != text.size() || n < lo || n > hi)
        throw Error("hemoscale bench: " + what + " '" + text + "' must be a whole number from " + std::to_string(lo) +
                    " to " + std::to_string(hi) + " (see hemoscale bench --help)");
    return n;
}

} // namespace hemoscale

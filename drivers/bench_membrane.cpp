// hemoscale — drivers/bench_membrane.cpp
// `hemoscale bench membrane`: membrane force evaluations per second (all terms, gathered; not a test),
// with the process's CPU time per evaluation beside the wall time (best of 5 timings each):
//   hemoscale bench membrane [cells = 100] [vertices = 613] [evaluations = 200] [--threads n]
// Without --threads: rounds of 1 then 2 threads (child processes `hemoscale bench membrane ...
// --threads n`, one after the other), the 2-over-1 speed-up of each round and the load average, so
// that on a shared machine the ratio comes from measurements taken together (HEMOSCALE_BENCH_ROUNDS,
// default 3).
#include "bench.hpp"

#include "modules/membrane_sl/forces.hpp"
#include "modules/membrane_sl/model.hpp"

#include "core/environment.hpp"
#include "core/error.hpp"
#include "core/units.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <time.h>
#include <unistd.h>

namespace hemoscale {

using namespace membrane_sl;

namespace {

std::string load_average()
{
    std::ifstream f("/proc/loadavg");
    std::string a, b, c;
    f >> a >> b >> c;
    return a + " " + b + " " + c;
}

/// One child run with `threads` threads: its output line and the ms per evaluation in it.
double child(const std::string& exe, const std::string& args, int threads, std::string& line)
{
    const std::string cmd = exe + args + " --threads " + std::to_string(threads);
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) throw Error("cannot start " + cmd);
    char buf[4096];
    line.clear();
    while (std::fgets(buf, sizeof buf, p)) line += buf;
    if (pclose(p) != 0) throw Error(cmd + " failed:\n" + line);
    const auto k = line.find("): ");
    return k == std::string::npos ? 0.0 : std::strtod(line.c_str() + k + 3, nullptr);
}

} // namespace

int run_bench_membrane_table(const std::vector<std::string>& pos, const std::string& hemoscale)
{
    const std::string exe = hemoscale + " bench membrane";
    std::string args;
    for (const auto& a : pos) args += " " + a;
    const char* r = std::getenv("HEMOSCALE_BENCH_ROUNDS");
    const int rounds = r ? std::max(1, std::atoi(r)) : 3;
    std::printf("load average before: %s (of %u cores)\n", load_average().c_str(),
                unsigned(std::max(1, int(sysconf(_SC_NPROCESSORS_ONLN)))));
    std::vector<double> ratio;
    for (int k = 0; k < rounds; ++k) {
        std::string l1, l2;
        const double t1 = child(exe, args, 1, l1), t2 = child(exe, args, 2, l2);
        std::printf("round %d\n  %s  %s  speed-up 2 over 1 thread: %.2f (load %s)\n", k + 1, l1.c_str(), l2.c_str(),
                    t1 / t2, load_average().c_str());
        ratio.push_back(t1 / t2);
    }
    std::sort(ratio.begin(), ratio.end());
    std::printf("speed-up 2 over 1 thread: median %.2f, range %.2f-%.2f over %d rounds\n", ratio[ratio.size() / 2],
                ratio.front(), ratio.back(), rounds);
    return 0;
}

int run_bench_membrane(const std::vector<std::string>& pos)
{
    if (pos.size() > 3) throw Error("hemoscale bench membrane takes at most 3 numbers: [cells] [vertices] [evaluations]");
    const int ncells = pos.size() > 0 ? bench_count(pos[0], "cells", 1, 10000) : 100;
    const int nv = pos.size() > 1 ? bench_count(pos[1], "vertices", 12, 100000) : 613;
    const int evals = pos.size() > 2 ? bench_count(pos[2], "evaluations", 1, 1000000) : 200;
    GeneratorOptions o;
    o.vertices = nv;
    TriMesh ref = generate_rbc(o);
    std::vector<TriMesh> ms;
    for (int c = 0; c < ncells; ++c) {
        TriMesh m = ref;
        for (auto& p : m.x) p = {(p[0] + 10.0 * (c % 10)) * 1e-6, (p[1] + 10.0 * (c / 10)) * 1e-6, p[2] * 1e-6};
        ms.push_back(m);
    }
    Cells cells = build_cells(ms);
    Positions x("x", cells.nv), f("f", cells.nv);
    positions_from_meshes(ms, x);
    for (int i = 0; i < cells.nv; ++i) x(i, 0) += 1e-8 * std::sin(0.37 * i); // off the stress-free state
    Moduli mod;
    mod.ks = wlc_pow_from_shear_modulus(6.3e-6, 1.0 / 2.2, 2.0, cells.mean_l0, k_boltzmann * 310).ks;
    mod.kb = dihedral_constant(2.4e-19);
    mod.theta0 = spontaneous_angle(nv);
    mod.ka = 139e-6;
    mod.kd = 2.84e-6;
    mod.kv = 140.0;
    Workspace w(cells, mod);
    const char* t = std::getenv("HEMOSCALE_BENCH_TERMS"); // bit mask of forces.hpp's Term, for profiling
    const unsigned terms = t ? unsigned(std::atoi(t)) : AllTerms;
    for (int i = 0; i < 10; ++i) compute_forces(cells, mod, w, terms, x, f); // warm-up
    // Wall time (the figure) and the process's CPU time (all threads) of each timing: on a shared
    // machine a CPU time near threads x wall says the threads ran, far above it that they spun at
    // barriers, far below that they waited for a core.
    auto cpu_now = [] {
        timespec ts;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
    };
    double best = 1e300, best_cpu = 1e300;
    for (int rep = 0; rep < 5; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpu_now();
        for (int i = 0; i < evals; ++i) compute_forces(cells, mod, w, terms, x, f);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        best_cpu = std::min(best_cpu, cpu_now() - c0);
    }
    const double per = best / evals;
    std::printf("membrane force evaluations: %d cells x %d vertices (%d vertices, %d links, %d triangles), %d threads "
                "(%s): %.3f ms per evaluation, %.1f evaluations/s, %.2f M vertex-evaluations/s (CPU %.3f ms per "
                "evaluation, all threads)\n",
                ncells, nv, cells.nv, cells.nl, cells.nt, Environment::threads(), Environment::backend().c_str(),
                per * 1e3, 1.0 / per, cells.nv / per * 1e-6, best_cpu / evals * 1e3);
    return 0;
}

} // namespace hemoscale

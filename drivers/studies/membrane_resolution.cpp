// hemoscale — drivers/studies/membrane_resolution.cpp
// Mesh-resolution study (not a test): the optical-tweezers stretching curve of test_stretching for
// several vertex counts, with the wall time of each; writes <outdir>/stretching_<Nv>.csv.
//   hemoscale_membrane_resolution [outdir = .] [Nv ...]   (default 162 613 2562)
#include "drivers/experiments/stretching.hpp"

#include "core/deck.hpp"
#include "core/error.hpp"
#include "core/environment.hpp"
#include "core/log.hpp"
#include "core/registry.hpp"
#include "coupling/run/simulation.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

int main(int argc, char** argv)
{
    Environment env(argc, argv);
    log::set_quiet(true);
    const std::string out = argc > 1 ? argv[1] : ".";
    std::vector<int> counts;
    for (int i = 2; i < argc; ++i) counts.push_back(std::atoi(argv[i]));
    if (counts.empty()) counts = {162, 613, 2562};
    const double Fpn[] = {0, 15.987, 19.338, 30.754, 38.365, 47.245, 67.964, 87.837, 108.949, 130.513, 150.809,
                          172.374, 192.688};
    std::vector<double> forces;
    for (double F : Fpn) forces.push_back(F * 1e-12);
    Registry reg;
    register_membrane_sl(reg);
    std::printf("| Nv | D_A at 47 pN | D_T at 47 pN | D_A at 88 pN | D_T at 88 pN | D_A at 193 pN | D_T at 193 pN | "
                "steps | wall (s) |\n|---|---|---|---|---|---|---|---|---|\n");
    for (int nv : counts) {
        Deck d = Deck::from_string("scene: {name: resolution}\n"
                                   "domain: {shape: box, length: 24 um, height: 12 um, width: 12 um, dx: 0.5 um}\n"
                                   "time: {dt: 1e-7 s, steps: 1}\n"
                                   "modules:\n  rbc:\n    type: membrane_sl\n    mesh: {vertices: " +
                                   std::to_string(nv) +
                                   "}\n    drag: 3e-12 N*s/m\n    load: {fraction: 0.02}\n"
                                   "    write_meshes: false\noutput: {snapshots: 0, series: 0}\n");
        Simulation sim(d, reg, env.comm());
        sim.setup();
        auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
        const auto t0 = std::chrono::steady_clock::now();
        // Force by force (the continuation of stretch_curve), so that a run stopped by the module
        // (a link at l_m) still reports the forces it reached and why it stopped.
        std::vector<StretchPoint> c;
        std::string stopped;
        for (double F : forces) {
            try {
                c.push_back(stretch_curve(*m, {F}, 0.9 * m->dt_bound()).front());
            } catch (const Error& e) {
                stopped = "stopped at " + std::to_string(F * 1e12) + " pN: " + e.what();
                break;
            }
        }
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        long steps = 0;
        for (const auto& p : c) steps += p.steps;
        write_stretch_csv(c, out + "/stretching_" + std::to_string(nv) + ".csv",
                          "hemoscale membrane_sl, " + std::to_string(nv) + " vertices, 2 % per side" +
                              (stopped.empty() ? std::string() : "; " + stopped));
        auto cell = [&](std::size_t i, bool axial) {
            char b[32];
            if (i < c.size()) std::snprintf(b, sizeof b, "%.2f", (axial ? c[i].axial : c[i].transverse) * 1e6);
            else std::snprintf(b, sizeof b, "-");
            return std::string(b);
        };
        std::printf("| %d | %s | %s | %s | %s | %s | %s | %ld | %.1f |\n", nv, cell(5, true).c_str(),
                    cell(5, false).c_str(), cell(7, true).c_str(), cell(7, false).c_str(), cell(12, true).c_str(),
                    cell(12, false).c_str(), steps, wall);
        if (!stopped.empty()) std::printf("  %d vertices: %s\n", nv, stopped.c_str());
        std::fflush(stdout);
    }
    return 0;
}

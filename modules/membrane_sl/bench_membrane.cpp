// hemoscale — modules/membrane_sl/bench_membrane.cpp
// Membrane force evaluations per second (all terms, gathered; not a test):
//   hemoscale_bench_membrane [cells = 100] [vertices = 613] [evaluations = 200] [--threads n]
#include "forces.hpp"
#include "model.hpp"

#include "core/environment.hpp"
#include "core/units.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

int main(int argc, char** argv)
{
    int threads = -1;
    std::vector<std::string> pos;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--threads" && i + 1 < argc) threads = std::atoi(argv[++i]);
        else pos.push_back(a);
    }
    Environment env(argc, argv, threads);
    const int ncells = pos.size() > 0 ? std::atoi(pos[0].c_str()) : 100;
    const int nv = pos.size() > 1 ? std::atoi(pos[1].c_str()) : 613;
    const int evals = pos.size() > 2 ? std::atoi(pos[2].c_str()) : 200;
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
    double best = 1e300;
    for (int rep = 0; rep < 5; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < evals; ++i) compute_forces(cells, mod, w, terms, x, f);
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const double per = best / evals;
    std::printf("membrane force evaluations: %d cells x %d vertices (%d vertices, %d links, %d triangles), %d threads "
                "(%s): %.3f ms per evaluation, %.1f evaluations/s, %.2f M vertex-evaluations/s\n",
                ncells, nv, cells.nv, cells.nl, cells.nt, Environment::threads(), Environment::backend().c_str(),
                per * 1e3, 1.0 / per, cells.nv / per * 1e-6);
    return 0;
}

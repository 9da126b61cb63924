// hemoscale — drivers/bench_contact.cpp
// `hemoscale bench contact`, not a test. Contact evaluations per second (particles near cells, in one run):
//   hemoscale bench contact [evaluations = 20] [--threads n]
//     50 cells of 613 vertices in a periodic box, 1e4, 2e4 and 4e4 particles of 10 nm within
//     0.1 um of the cells' surfaces; prints the fastest evaluation, evaluations/s and the ratio of the times.
//   hemoscale bench contact hard [steps = 100000] [depth_kT = 1e8] [--threads n]
//     The hard case of tests/verification/contact_morse at full length: 400 particles of 10 nm
//     pushed by 20 pN onto the tube wall at the fluid step; prints the minimum distance and NaNs.
#include "bench.hpp"
#include "register_all.hpp"

#include "core/deck.hpp"
#include "core/error.hpp"
#include "coupling/run/simulation.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

namespace hemoscale {

namespace {

struct Built {
    Registry reg;
    std::unique_ptr<Deck> deck;
    std::unique_ptr<Simulation> sim;
    Built(const std::string& text, MPI_Comm comm)
    {
        register_all(reg);
        deck = std::make_unique<Deck>(Deck::from_string(text, "bench.yaml"));
        RunOptions o;
        o.progress = false;
        o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_bench_contact").string();
        sim = std::make_unique<Simulation>(*deck, reg, comm, o);
        sim->setup();
    }
};

int run_hard(long steps, double depth, MPI_Comm comm)
{
    const std::string d = std::to_string(depth);
    Built b("scene: {name: hard}\ndomain: {shape: tube, diameter: 8 um, length: 20 um, dx: 0.5 um}\n"
            "time: {steps: 1, dt: 3.5e-8 s}\nmodules:\n"
            "  contact: {type: contact_morse, particles: particles, particle_wall: {depth: " + d + "}}\n"
            "  particles: {type: brownian_ld, count: 400, diameter: 10 nm, external_force: [0, 20, 0], "
            "placement: {region: uniform, radius_fraction: 0.95}}\n"
            "output: {snapshots: 0, series: 0, checkpoints: 0}\n", comm);
    auto* c = dynamic_cast<contact_morse::ContactMorse*>(b.sim->scheduler().find("contact"));
    auto* ld = dynamic_cast<brownian_ld::BrownianLD*>(b.sim->scheduler().find("particles"));
    double rmin = 1e300;
    const auto t0 = std::chrono::steady_clock::now();
    for (long s = 0; s < steps; s += 100) {
        b.sim->advance(100);
        rmin = std::min(rmin, c->stats().min_particle_wall);
    }
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto m = c->particle_wall();
    std::printf("hard case: %ld steps, D_e = %g kT, r0 = %.4g nm, minimum distance %.6g nm (r0 - %.4g nm), "
                "NaN positions %ld, %.2f s\n",
                steps, depth, m.r0 * 1e9, rmin * 1e9, (m.r0 - rmin) * 1e9, ld->wall_clearance().second, sec);
    return ld->wall_clearance().second == 0 ? 0 : 1;
}

} // namespace

int run_bench_contact(const std::vector<std::string>& pos, MPI_Comm comm)
{
    if (!pos.empty() && pos[0] == "hard") {
        if (pos.size() > 3) throw Error("hemoscale bench contact hard takes at most 2 numbers: [steps] [depth_kT]");
        double depth = 1e8;
        if (pos.size() > 2) {
            std::size_t used = 0;
            try {
                depth = std::stod(pos[2], &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used != pos[2].size() || !(depth > 0))
                throw Error("hemoscale bench contact hard: depth_kT '" + pos[2] +
                            "' must be a positive number (the Morse depth in k_B T, e.g. 1e8)");
        }
        return run_hard(pos.size() > 1 ? bench_count(pos[1], "steps", 1, 1000000000) : 100000, depth, comm);
    }
    if (pos.size() > 1) throw Error("hemoscale bench contact takes [evaluations] or hard [steps] [depth_kT]");
    {
        const int evals = pos.size() > 0 ? bench_count(pos[0], "evaluations", 1, 1000000) : 20;
        // 50 cells: 5 (x, 9 um) x 2 (y, 10 um) x 5 (z, 6 um) in a 45 x 20 x 30 um periodic box.
        std::string centres;
        for (int i = 0; i < 5; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 5; ++k)
                    centres += (centres.empty() ? "" : ", ") + std::to_string(4.5 + 9.0 * i) + ", " +
                               std::to_string(5.0 + 10.0 * j) + ", " + std::to_string(3.0 + 6.0 * k);
        double t_prev = 0.0;
        for (long n : {10000L, 20000L, 40000L}) {
            Built b("scene: {name: bench}\ndomain: {shape: box, length: 45 um, width: 30 um, height: 20 um, dx: 0.5 um}\n"
                    "time: {steps: 1, dt: 3.5e-8 s}\nmodules:\n"
                    "  contact: {type: contact_morse, particles: particles, membrane: cells}\n"
                    "  particles: {type: brownian_ld, count: " + std::to_string(n) + ", diameter: 10 nm, "
                    "placement: {region: point, point: [0.1, 0.1, 0.1]}}\n"
                    "  cells: {type: membrane_sl, cells: {centres: [" + centres + "]}}\n"
                    "output: {snapshots: 0, series: 0, checkpoints: 0}\n", comm);
            auto* c = dynamic_cast<contact_morse::ContactMorse*>(b.sim->scheduler().find("contact"));
            auto* ld = dynamic_cast<brownian_ld::BrownianLD*>(b.sim->scheduler().find("particles"));
            auto* mem = dynamic_cast<membrane_sl::MembraneSL*>(b.sim->scheduler().find("cells"));
            // Particles within 0.1 um of random triangles (outside), as near cells as a dense suspension.
            auto x = ld->fields().x;
            const auto mx = mem->positions();
            const auto& cl = mem->cells();
            const double dx = b.sim->domain().dx();
            std::mt19937_64 rng(1);
            std::uniform_real_distribution<double> u(0.0, 1.0);
            const double L[3] = {45e-6, 20e-6, 30e-6};
            for (long i = 0; i < n; ++i) {
                const int t = int(u(rng) * cl.nt) % cl.nt;
                const int a = cl.tri(t, 0), bb = cl.tri(t, 1), cc = cl.tri(t, 2);
                double e1[3], e2[3], nn[3];
                for (int k = 0; k < 3; ++k) {
                    e1[k] = mx(bb, k) - mx(a, k);
                    e2[k] = mx(cc, k) - mx(a, k);
                }
                nn[0] = e1[1] * e2[2] - e1[2] * e2[1];
                nn[1] = e1[2] * e2[0] - e1[0] * e2[2];
                nn[2] = e1[0] * e2[1] - e1[1] * e2[0];
                const double ln = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
                const double s = 0.1e-6 * u(rng);
                for (int k = 0; k < 3; ++k) {
                    double p = mx(a, k) + 0.3 * e1[k] + 0.3 * e2[k] + s * nn[k] / ln;
                    p -= L[k] * std::floor(p / L[k]);
                    x(i, k) = p / dx;
                }
            }
            c->evaluate();
            // The fastest of the evaluations: the least disturbed by other work on a shared machine.
            double sec = 1e300;
            for (int e = 0; e < evals; ++e) {
                const auto t0 = std::chrono::steady_clock::now();
                c->evaluate(e);
                sec = std::min(sec, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            }
            std::printf("particles %6ld  cells 50 x 613  pairs %6ld  time per evaluation %.4f ms  "
                        "particle evaluations/s %.3e  (bins %ld, %.1f triangles per filled bin)%s\n",
                        n, c->stats().particle_cell + c->stats().cell_cell, sec * 1e3, n / sec,
                        c->surface()->bins(), c->surface()->mean_candidates(),
                        t_prev > 0 ? (std::string("  time ratio to half the particles ") +
                                      std::to_string(sec / t_prev)).c_str() : "");
            t_prev = sec;
        }
    }
    return 0;
}

} // namespace hemoscale

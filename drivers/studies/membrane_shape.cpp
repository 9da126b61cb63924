// hemoscale — drivers/studies/membrane_shape.cpp
// Relaxed-shape study (not a test): the cell of test_relaxed_shape relaxed with several bending
// settings; prints the shape against Evans-Fung (validation-data.md section 2), the energy terms
// and the drift of the last quarter of the run (is it at equilibrium?).
//   hemoscale_membrane_shape STEPS "Nv|theta0|bending_modulus[|perturbation]" ...
// e.g. hemoscale_membrane_shape 8000 "613|formula|2.4e-19 J" "613|0|2.4e-19 J" "613|5.17|2.4e-19 J"
// Nv may be "file:PATH" (an OFF/PLY mesh in um); HEMOSCALE_SHAPE_OFF=STEM writes STEM_start.off and
// STEM_end.off (the reference and the relaxed cell) for inspection. E_B is 0 for theta0: reference.
#include "modules/membrane_sl/membrane_sl.hpp"

#include "core/deck.hpp"
#include "core/environment.hpp"
#include "core/log.hpp"
#include "core/registry.hpp"
#include "coupling/run/simulation.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

int main(int argc, char** argv)
{
    Environment env(argc, argv);
    log::set_quiet(true);
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s STEPS \"Nv|theta0|bending_modulus[|perturbation]\" ...\n", argv[0]);
        return 2;
    }
    const long steps = std::atol(argv[1]);
    Registry reg;
    register_membrane_sl(reg);
    std::printf("| Nv | theta0 | k_c | area | volume | D (um) | centre (um) | max (um) | errors D/centre/max | E_B (J) | "
                "E_IP (J) | centre drift, last quarter |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 2; i < argc; ++i) {
        std::vector<std::string> f;
        std::stringstream s(argv[i]);
        std::string item;
        while (std::getline(s, item, '|')) f.push_back(item);
        if (f.size() < 3) {
            std::fprintf(stderr, "bad case '%s'\n", argv[i]);
            return 2;
        }
        const std::string pert = f.size() > 3 ? f[3] : "0";
        // "file:PATH" reads an OFF/PLY mesh in micrometres instead of generating Nv vertices.
        const bool file = f[0].rfind("file:", 0) == 0;
        const std::string mesh_key = file ? "source: file, file: '" + f[0].substr(5) + "'" : "vertices: " + f[0];
        Deck d = Deck::from_string("scene: {name: shape}\n"
                                   "domain: {shape: box, length: 12 um, height: 12 um, width: 12 um, dx: 0.5 um}\n"
                                   "time: {dt: 1e-7 s, steps: 1}\n"
                                   "modules:\n  rbc:\n    type: membrane_sl\n    mesh: {" + mesh_key +
                                   ", perturbation: " + pert + "}\n    theta0: '" + f[1] + "'\n    bending_modulus: " +
                                   f[2] + "\n    drag: 3e-12 N*s/m\n    write_meshes: false\n"
                                   "output: {snapshots: 0, series: 0}\n");
        Simulation sim(d, reg, env.comm());
        sim.setup();
        auto* m = dynamic_cast<MembraneSL*>(sim.scheduler().find("rbc"));
        const double dt = 0.9 * m->dt_bound();
        if (const char* w = std::getenv("HEMOSCALE_SHAPE_OFF")) write_off(m->cell_mesh(0), std::string(w) + "_start.off");
        m->advance(3 * steps / 4, dt);
        const double c_mid = shape_metrics(m->cell_mesh(0)).centre_thickness;
        m->advance(steps - 3 * steps / 4, dt);
        const TriMesh mesh = m->cell_mesh(0);
        if (const char* w = std::getenv("HEMOSCALE_SHAPE_OFF")) write_off(mesh, std::string(w) + "_end.off");
        const ShapeMetrics sm = shape_metrics(mesh);
        const BiconcaveCheck c = check_biconcave(sm);
        const auto [ea, ev] = m->area_volume_errors();
        // Energies need the reference angles for theta0: reference (not kept here): reported as 0.
        Energy e;
        if (!m->moduli().theta0_reference) {
            Workspace w(m->cells(), m->moduli());
            e = compute_energy(m->cells(), m->moduli(), w, AllTerms, m->positions());
        }
        std::printf("| %s | %s | %s | %.3f %% | %.3f %% | %.3f | %.3f | %.3f | %+.1f / %+.1f / %+.1f %% | %.3e | %.3e | %+.2e |\n",
                    f[0].c_str(), f[1].c_str(), f[2].c_str(), 100 * ea, 100 * ev, sm.diameter, sm.centre_thickness,
                    sm.max_thickness, 100 * c.diameter_err, 100 * c.centre_err, 100 * c.max_err, e.bending, e.in_plane,
                    sm.centre_thickness / c_mid - 1.0);
        std::fflush(stdout);
    }
    return 0;
}

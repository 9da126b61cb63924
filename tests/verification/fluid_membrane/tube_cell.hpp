// hemoscale — tests/verification/fluid_membrane/tube_cell.hpp
// inputs/rbc_tube10.yaml run to its end with overrides, and what the cell did (test_rbc_tube*.cpp).
#pragma once
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace hemoscale::test_tube {


struct TubeCell {
    double cup = 0.0;        ///< mean x of the vertices near the axis (r < 1 um) minus that of the rim (r > 3 um), um
    double ratio = 0.0;      ///< cell velocity over the fluid's mean velocity
    double area_error = 0.0, volume_error = 0.0;
    double link_searches = -1.0;  ///< the coupler's link searches over the run (coupling.link_searches)
};

/// The deck with the membrane `stiffness` times its own and the overrides `sets` (deck.set lines);
/// `radius_um` is the tube's radius (the mean velocity is the flow rate over its area).
inline TubeCell run(double stiffness, const std::vector<std::string>& sets = {}, double radius_um = 5.0)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::load(std::string(HEMOSCALE_SOURCE_DIR) + "/inputs/rbc_tube10.yaml");
    deck.set("output.snapshots=0");
    deck.set("output.series=0");
    if (stiffness != 1.0) {
        char s[128];
        std::snprintf(s, sizeof s, "modules.cells.shear_modulus=%.6g uN/m", 6.3 * stiffness);
        deck.set(s);
        std::snprintf(s, sizeof s, "modules.cells.bending_modulus=%.6g J", 2.4e-19 * stiffness);
        deck.set(s);
    }
    for (const std::string& line : sets) deck.set(line);
    Simulation sim(deck, reg, MPI_COMM_WORLD);
    sim.setup();
    sim.advance(sim.total_steps());
    auto* fluid = dynamic_cast<fluid_lbm::FluidLBM*>(sim.scheduler().find("fluid"));
    auto* cells = dynamic_cast<membrane_sl::MembraneSL*>(sim.scheduler().find("cells"));
    TubeCell out;
    const SurfaceMesh& m = cells->mesh();
    const double dx_um = 0.5;
    double xa = 0.0, xr = 0.0, vx = 0.0, yc = 0.0, zc = 0.0;
    int na = 0, nr = 0;
    // Mesh positions in lattice units; the cell starts on the tube's axis and stays there by
    // symmetry, so its own centroid in y-z marks the axis.
    for (long v = 0; v < m.nv; ++v) {
        yc += m.x(v, 1) / m.nv;
        zc += m.x(v, 2) / m.nv;
    }
    for (long v = 0; v < m.nv; ++v) {
        const double r = std::hypot(m.x(v, 1) - yc, m.x(v, 2) - zc) * dx_um;
        if (r < 1.0) {
            xa += m.x(v, 0) * dx_um;
            ++na;
        } else if (r > 3.0) {
            xr += m.x(v, 0) * dx_um;
            ++nr;
        }
        vx += m.v(v, 0);
    }
    out.cup = xa / na - xr / nr;
    const double dt = sim.units().dt();
    const double u_cell = vx / m.nv * 0.5e-6 / dt;  // m/s
    const double u_mean = fluid->flow_rate() / (M_PI * radius_um * radius_um * 1e-12);
    out.ratio = u_cell / u_mean;
    const auto [ea, ev] = cells->area_volume_errors();
    out.area_error = ea;
    out.volume_error = ev;
    if (Module* c = sim.scheduler().find("coupling")) {
        std::vector<std::pair<std::string, double>> values;
        std::vector<std::string> units;
        c->diagnostics(values, units);
        for (const auto& [k, v] : values)
            if (k == "coupling.link_searches") out.link_searches = v;
    }
    std::string what;
    for (const std::string& line : sets) what += " " + line;
    std::printf("[ measured ] stiffness x %g%s: centre ahead of the rim by %.3f um, v_cell/U_mean = %.3f, area error %.4f, "
                "volume error %.4f\n",
                stiffness, what.c_str(), out.cup, out.ratio, ea, ev);
    return out;
}


} // namespace hemoscale::test_tube

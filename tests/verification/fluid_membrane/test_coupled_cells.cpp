// hemoscale — tests/verification/fluid_membrane/test_coupled_cells.cpp
/*! The fluid_membrane coupler with a free spectrin-link cell (issue 14), through the module
 *  interface: deck -> scheduler -> fluid_lbm + membrane_sl + fluid_membrane.
 *
 *  1. Momentum: in a periodic box with no external force, the fluid's momentum plus the cell's
 *     (sum of M_v V_v) stays at its initial value 0: the membrane receives exactly what the fluid
 *     loses (fixed-point vertex sums, the reference-pressure terms cancel in pairs, the implicit
 *     drag is matched by the fluid's Gauss-Seidel correction). Negative control: skipping that
 *     correction leaves the implicit drag unmatched and the total drifts.
 *  2. Rest: a stress-free cell in fluid at rest, at a generic position, stays at rest. Negative
 *     control: without subtracting the reference pressure (2 w_q c_q per link), the absolute
 *     pressure squeezes the chords of the cell (links crossed twice) and the cell moves at once.
 */
#include "tests/support/scene.hpp"

#include "coupling/fluid_membrane/fluid_membrane.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

using namespace hemoscale;

namespace {

std::string deck(const std::string& coupling, double perturbation, const std::string& extra_cells = "")
{
    return R"(
scene: {name: coupled_cell}
domain: {shape: box, length: 12 um, height: 12 um, width: 12 um, dx: 0.5 um}
time: {steps: 100}
modules:
  fluid: {type: fluid_lbm}
  cells:
    type: membrane_sl
    mesh: {shape: sphere, radius: 2.5 um, vertices: 162, perturbation: )" +
           std::to_string(perturbation) + R"(}
    cells: {centres: [6.1, 5.9, 6.2]}
)" + extra_cells + R"(
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid)" +
           coupling + R"(}
output: {snapshots: 0, series: 0, checkpoints: 0}
)";
}

struct Totals {
    std::array<double, 3> fluid{0, 0, 0}, cell{0, 0, 0};
    double cell_abs = 0.0;  ///< sum of |M_v V_v|: the scale of the exchanged momentum
    double max_disp = 0.0;  ///< largest vertex displacement from the start (dx)
};

Totals totals(test_support::SceneRun& r, const Kokkos::View<double* [3]>* x0 = nullptr)
{
    auto* fl = r.module<fluid_lbm::FluidLBM>("fluid");
    auto* m = r.module<membrane_sl::MembraneSL>("cells");
    fl->update_macroscopic();
    Totals t;
    const LatticeFields& f = fl->fields();
    for (long i = 0; i < f.layout.nodes(); ++i)
        for (int k = 0; k < 3; ++k) t.fluid[k] += f.rho(i) * f.u(i, k); // no force: u is the momentum / rho
    const SurfaceMesh& s = m->mesh();
    for (long v = 0; v < s.nv; ++v)
        for (int k = 0; k < 3; ++k) {
            t.cell[k] += s.mass(v) * s.v(v, k);
            t.cell_abs += std::abs(s.mass(v) * s.v(v, k));
            if (x0) t.max_disp = std::max(t.max_disp, std::abs(s.x(v, k) - (*x0)(v, k)));
        }
    return t;
}

double imbalance(const Totals& t)
{
    double e = 0.0;
    for (int k = 0; k < 3; ++k) e = std::max(e, std::abs(t.fluid[k] + t.cell[k]));
    return e;
}

double run_momentum(const std::string& coupling, const std::string& extra, bool correction, double* scale)
{
    test_support::SceneRun r(deck(coupling, 0.2, extra), "hemoscale_coupled_momentum");
    auto* c = r.module<coupling::FluidMembrane>("coupling");
    c->set_test_options(correction, true);
    r.sim->advance(60);
    const Totals t = totals(r);
    *scale = t.cell_abs;
    return imbalance(t);
}

} // namespace

TEST(CoupledCell, MomentumOfFluidAndCellIsConserved)
{
    // Implicit drag + Gauss-Seidel correction (default), and the explicit exchange with a heavy
    // membrane (explicit is stable only for beta + g < 2). Each term of the vertex sums is rounded
    // to 2^-50 (8.9e-16); ~3500 links x 3 vertices x 3 components per step over 60 steps gives a
    // random-walk bound of ~1e-12 absolute. The exchanged momentum (sum |M V|) is ~1e-3 or more,
    // so a missing term of one link (~1e-3 x 0.1) would show 8 orders above the tolerance.
    for (const auto& [coupling, extra] : {std::pair<std::string, std::string>{"", ""},
                                         {", vertex_drag: explicit", "    cell_density: 100000 kg/m^3\n"}}) {
        double scale = 0.0;
        const double e = run_momentum(coupling, extra, true, &scale);
        EXPECT_LT(e, 1e-11) << "coupling options '" << coupling << "': fluid + cell momentum " << e;
        EXPECT_GT(scale, 1e-6) << "the cell must move (the test would be empty)";
    }
    // Negative control: the membrane takes the link drag at its new velocity but the fluid is not
    // told, so the exchanged momentum differs by Z (V' - V) per step.
    double scale = 0.0;
    const double e = run_momentum("", "", false, &scale);
    EXPECT_GT(e, 1e-8) << "without the correction the balance must break (imbalance " << e << ")";
}

TEST(CoupledCell, StressFreeCellInFluidAtRestStaysAtRest)
{
    // 150 steps. The fluid starts uniform at rest and the mesh is its own reference: every force is
    // round-off (fixed-point rounding 2^-51 per term, elastic forces ~1e-17 lattice units); a cell
    // left at rest moves ~1e-12 dx at most over the run. Tolerance 1e-9 dx.
    for (bool subtract : {true, false}) {
        test_support::SceneRun r(deck("", 0.0), "hemoscale_coupled_rest");
        auto* c = r.module<coupling::FluidMembrane>("coupling");
        c->set_test_options(true, subtract);
        auto* m = r.module<membrane_sl::MembraneSL>("cells");
        Kokkos::View<double* [3]> x0("x0", m->mesh().nv);
        Kokkos::deep_copy(x0, m->mesh().x);
        if (!subtract) {
            // Negative control: the absolute pressure p0 = 1/3 on unpaired chord crossings squeezes
            // the cell; it either moves by far more than the tolerance or its links reach l_m.
            bool broke = false;
            try {
                r.sim->advance(150);
            } catch (const Error&) {
                broke = true;
            }
            if (!broke) {
                EXPECT_GT(totals(r, &x0).max_disp, 1e-3) << "the reference pressure must act when kept";
            }
            continue;
        }
        r.sim->advance(150);
        const Totals t = totals(r, &x0);
        {
            EXPECT_LT(t.max_disp, 1e-9) << "a stress-free cell in fluid at rest moved " << t.max_disp << " dx";
            EXPECT_LT(c->stability_margin(), 3.0);
        }
    }
}

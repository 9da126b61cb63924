// hemoscale — tests/verification/fluid_membrane/test_rbc_tube.cpp
/*! One red blood cell in a 10 um tube (inputs/rbc_tube10.yaml as it is, 6000 steps), coupled by the paper's
 *  link bounce-back (issue 14). The disc starts across the flow on the axis; in narrow tubes a cell
 *  takes a parachute shape (Skalak & Branemark 1969) and travels faster than the mean flow
 *  (Secomb et al. 1986: cell velocity / mean velocity about 1.1-1.5 in single file [M, from
 *  memory; validation-data.md section 7]).
 *  Asserted after the deck's 5 ms (docs/fluid-membrane.md, "A cell in a 10 um tube"):
 *  1. the centre of the disc moves ahead of its rim (the cup of a parachute opens backwards);
 *  2. the cell is faster than the mean flow, slower than the centreline (2 U_mean in Poiseuille);
 *  3. area and volume within 2 % and 1 % (the constraints hold while the cell folds).
 *  Control for 1: the same cell 20 times stiffer (shear and bending; Ca = 0.028 instead of 0.55)
 *  folds about half as far (measured 0.98 against 1.87 um): the fold is set by the viscous
 *  stresses against the membrane's elasticity (in this tight tube even the stiff cell bends
 *  under the pressure drop across it, so the control is a ratio, not a flat disc).
 */
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace hemoscale;

namespace {

struct TubeCell {
    double cup = 0.0;        ///< mean x of the vertices near the axis (r < 1 um) minus that of the rim (r > 3 um), um
    double ratio = 0.0;      ///< cell velocity over the fluid's mean velocity
    double area_error = 0.0, volume_error = 0.0;
};

TubeCell run(double stiffness)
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
    const double u_mean = fluid->flow_rate() / (M_PI * 25e-12);
    out.ratio = u_cell / u_mean;
    const auto [ea, ev] = cells->area_volume_errors();
    out.area_error = ea;
    out.volume_error = ev;
    std::printf("[ measured ] stiffness x %g: centre ahead of the rim by %.3f um, v_cell/U_mean = %.3f, area error %.4f, "
                "volume error %.4f\n",
                stiffness, out.cup, out.ratio, ea, ev);
    return out;
}

} // namespace

TEST(RbcTube, DiscFoldsIntoAParachuteAndOutrunsTheMeanFlow)
{
    const TubeCell soft = run(1.0);
    // Parachute: the disc's centre moves ahead of its rim by more than 1 um (a quarter of the
    // cell's radius; measured 1.87 um); at the start both are at the same x (a disc across the flow).
    EXPECT_GT(soft.cup, 1.0);
    // Faster than the mean flow (Secomb 1986: 1.1-1.5; measured 1.40) and slower than the
    // centreline (2 U_mean in Poiseuille flow).
    EXPECT_GT(soft.ratio, 1.1);
    EXPECT_LT(soft.ratio, 2.0);
    // The area and volume constraints hold (the link bounce-back's slow area creep of soft
    // membranes, docs/fluid-membrane.md, is measured 1.3 % by 5 ms; volume 0.3 %).
    EXPECT_LT(soft.area_error, 0.02);
    EXPECT_LT(soft.volume_error, 0.01);

    const TubeCell stiff = run(20.0);
    // Control: 20 times stiffer folds less, by more than a third (measured: by half). A model in
    // which the membrane's elasticity did not set the shape would give the same fold.
    EXPECT_LT(stiff.cup, soft.cup / 1.5);
}

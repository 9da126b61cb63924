// hemoscale — tests/stability/cells_watch.hpp
/// \file
/// \brief The invariants of the stability suite's coupled cell scenes (issue 17), shared by its
/// cell tests: a Watch of what a run kept, sampled along the run, and the assertions every case
/// that runs must keep (listed in test_stability_cells.cpp's header).
#pragma once
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "tests/support/scene.hpp"

#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace hemoscale::stability_cells {

using test_support::SceneRun;

/// What a run kept (maxima and minima over the samples).
struct Watch {
    double area = 0.0, volume = 0.0;  ///< largest |A/A0 - 1|, |V/V0 - 1|
    double area0 = -1.0, volume0 = -1.0;  ///< the same at the first sample (a perturbed start is not 0)
    double min_wall = 1e300;          ///< smallest vertex-to-wall distance (m), geometric
    double min_cc_vertex = 1e300;     ///< smallest vertex-to-vertex distance between two cells (m)
    double min_cc = 1e300, min_cw = 1e300;  ///< contact's signed distances (m), when contact is on
    long crossed = 0;                 ///< vertices found inside another cell (largest count at a sample)
    long beyond_wall = 0;             ///< vertices beyond the wall (largest count at a sample)
    bool finite = true;
    double mass0 = 0.0, mass = 0.0, mass_drift = 0.0;  ///< fluid mass, its largest relative change
    double reach = 0.0, reach0 = 0.0; ///< largest vertex distance from its cell's centroid (m): deformed, undeformed
};

inline double fluid_mass(SceneRun& s, bool& finite)
{
    auto* f = s.module<fluid_lbm::FluidLBM>("fluid");
    std::vector<std::pair<std::string, double>> v;
    std::vector<std::string> u;
    f->diagnostics(v, u);
    double m = 0.0;
    for (const auto& [n, x] : v) {
        finite = finite && std::isfinite(x);
        if (n == "fluid.mass") m = x;
    }
    return m;
}

/// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom & Strackee 1983).
inline double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c)
{
    auto dot = [](const Vec3& p, const Vec3& q) { return p[0] * q[0] + p[1] * q[1] + p[2] * q[2]; };
    const double la = std::sqrt(dot(a, a)), lb = std::sqrt(dot(b, b)), lc = std::sqrt(dot(c, c));
    const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                       a[2] * (b[0] * c[1] - b[1] * c[0]);
    const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    return 2.0 * std::atan2(det, den);
}

/// Sample the invariants at the current state.
inline void sample(SceneRun& s, Watch& w)
{
    auto* cells = s.module<membrane_sl::MembraneSL>("cells");
    const Domain& dom = s.sim->domain();
    const auto per = dom.periodic();
    const double L[3] = {dom.nodes()[0] * dom.dx() * 1e6, dom.nodes()[1] * dom.dx() * 1e6,
                         dom.nodes()[2] * dom.dx() * 1e6}; // um
    const int nc = cells->cells().ncells;
    std::vector<membrane_sl::TriMesh> mesh;
    for (int c = 0; c < nc; ++c) {
        membrane_sl::TriMesh m = cells->cell_mesh(c);
        // One piece along the periodic axes: every vertex at the minimum image of vertex 0 (the
        // cells here are shorter than half the box).
        for (auto& x : m.x)
            for (int k = 0; k < 3; ++k)
                if (per[k]) x[k] -= L[k] * std::round((x[k] - m.x[0][k]) / L[k]);
        mesh.push_back(m);
    }
    long beyond = 0, crossed = 0;
    for (int c = 0; c < nc; ++c)
        for (const auto& x : mesh[c].x) {
            for (double xk : x) w.finite = w.finite && std::isfinite(xk);
            const double d = dom.wall_distance({x[0] * 1e-6, x[1] * 1e-6, x[2] * 1e-6});
            w.min_wall = std::min(w.min_wall, d);
            if (d < 0.0) ++beyond;
        }
    for (int a = 0; a < nc; ++a)
        for (int b = 0; b < nc; ++b) {
            if (a == b) continue;
            for (const auto& p0 : mesh[a].x) {
                Vec3 p = p0;
                for (int k = 0; k < 3; ++k)
                    if (per[k]) p[k] -= L[k] * std::round((p[k] - mesh[b].x[0][k]) / L[k]);
                double omega = 0.0;
                for (const auto& t : mesh[b].t) {
                    const Vec3& A = mesh[b].x[t[0]];
                    const Vec3& B = mesh[b].x[t[1]];
                    const Vec3& C = mesh[b].x[t[2]];
                    omega += solid_angle({A[0] - p[0], A[1] - p[1], A[2] - p[2]}, {B[0] - p[0], B[1] - p[1], B[2] - p[2]},
                                         {C[0] - p[0], C[1] - p[1], C[2] - p[2]});
                }
                if (std::abs(omega) > 2.0 * M_PI) ++crossed; // winding number 1 (inside), 0 outside
                if (a < b)
                    for (const auto& q : mesh[b].x) {
                        const double d = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                                   (p[2] - q[2]) * (p[2] - q[2]));
                        w.min_cc_vertex = std::min(w.min_cc_vertex, d * 1e-6);
                    }
            }
        }
    w.beyond_wall = std::max(w.beyond_wall, beyond);
    w.reach = std::max(w.reach, cells->reach());
    w.reach0 = cells->reach_reference();
    w.crossed = std::max(w.crossed, crossed);
    const auto [ea, ev] = cells->area_volume_errors();
    w.finite = w.finite && std::isfinite(ea) && std::isfinite(ev);
    if (w.area0 < 0.0) {
        w.area0 = ea;
        w.volume0 = ev;
    }
    w.area = std::max(w.area, ea);
    w.volume = std::max(w.volume, ev);
    w.mass = fluid_mass(s, w.finite);
    if (w.mass0 == 0.0) w.mass0 = w.mass;
    w.mass_drift = std::max(w.mass_drift, std::abs(w.mass / w.mass0 - 1.0));
    if (auto* c = s.module<contact_morse::ContactMorse>("contact")) {
        c->evaluate();
        const auto& st = c->stats();
        w.min_cc = std::min(w.min_cc, st.min_cell_cell);
        w.min_cw = std::min(w.min_cw, st.min_cell_wall);
    }
}

/// Run `steps` in `chunks`, sampling before and after each chunk; prints the measured numbers.
/// `each` (optional) is called after every sample, for a case's own measurements.
inline Watch run(SceneRun& s, long steps, int chunks, const std::string& what,
                 const std::function<void()>& each = {})
{
    Watch w;
    sample(s, w);
    if (each) each();
    for (int k = 0; k < chunks; ++k) {
        s.sim->advance(steps / chunks);
        sample(s, w);
        if (each) each();
    }
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0)
    std::printf("[ measured ] %s: %ld steps, area error max %.4f (start %.4f), volume error max %.4f (start %.4f), min vertex-wall %.3f um, "
                "min vertex-vertex between cells %.3f um, contact min cell-wall %.3f um, cell-cell %.3f um, "
                "vertices inside another cell %ld, beyond the wall %ld, fluid mass drift %.2e, reach %.3f um "
                "(%.4f x undeformed), finite %d\n",
                what.c_str(), steps, w.area, w.area0, w.volume, w.volume0, w.min_wall * 1e6, w.min_cc_vertex < 1e299 ? w.min_cc_vertex * 1e6 : -1.0,
                w.min_cw < 1e299 ? w.min_cw * 1e6 : -1.0, w.min_cc < 1e299 ? w.min_cc * 1e6 : -1.0, w.crossed,
                w.beyond_wall, w.mass_drift, w.reach * 1e6, w.reach / w.reach0, int(w.finite));
    return w;
}

/// The invariants every case that runs must keep.
/// `known`: counters this case is expected to raise (asserted > 0 instead of 0, printed).
inline void expect_invariants(SceneRun& s, const Watch& w, const std::vector<std::string>& known = {})
{
    EXPECT_TRUE(w.finite) << "NaN in the vertex positions, the cells' area/volume or the fluid's diagnostics";
    // Area within 3 % and volume within 2 % of the reference (the constraints' penalties hold them;
    // the soft RBC in the 10 um tube keeps 1.3 % and 0.3 %, test_rbc_tube).
    EXPECT_LT(w.area, 0.03);
    EXPECT_LT(w.volume, 0.02);
    EXPECT_EQ(w.crossed, 0) << "a vertex of one cell inside another";
    // A cell's reach (its farthest vertex from its centroid) against the undeformed one: the set-up
    // estimate of how far a cell's ghosts must reach over ranks is 1.3 x undeformed plus the
    // couplings' halo (docs/architecture.md, "Cells over ranks"). Measured 2026-12-18 in these cases:
    // 1.000-1.003 for the RBCs in the 10 um tube, 1.045 brushing the wall, 1.057 for the capsule across
    // the slab face, 1.120 for the capsules head on, 1.178 at 45 % packing,
    // 1.198 / 1.247 for the capsule squeezed with / without contact. A case beyond 1.3 breaks the estimate.
    EXPECT_LT(w.reach, 1.3 * w.reach0) << "reach " << w.reach << " m, undeformed " << w.reach0 << " m";
    EXPECT_EQ(w.beyond_wall, 0) << "a vertex beyond the wall";
    EXPECT_GT(w.min_wall, 0.0);
    if (w.min_cc < 1e299) {
        EXPECT_GT(w.min_cc, 0.0);
    }
    if (w.min_cw < 1e299) {
        EXPECT_GT(w.min_cw, 0.0);
    }
    // The fluid's mass: the links conserve it exactly, both directions of a link carrying one wall
    // velocity (LinkSet::vert_far), also across two sheets (the folded cup of a parachute, two cells
    // closer than a spacing); a link skipped into a wall node is bounced by the wall at rest (no
    // mass change). Left: the collision's round-off, ~1e-16 per node and step (test_mass.cpp), so
    // ~4e-13 over 3500 steps; measured 2e-14 to 2e-13 in every case here. Before the shared wall
    // velocity the same cases drifted 1e-5 (Ca = 2), 8.8e-7 (brushing), 2.1e-4 (the collision),
    // 6.3e-6 (squeezed): 1e-11 fails all of them.
    EXPECT_LT(w.mass_drift, 1e-11);
    // Every counted clamp, fallback, reflection or skip any module reports (today the fluid's
    // wall_link_fallbacks and wall_link_fractions_clamped): zero.
    const Report rep = s.sim->report();
    int counters = 0;
    for (const auto& it : rep.items())
        for (const char* word : {"clamp", "fallback", "reflection", "skipped"})
            if (it.name.find(word) != std::string::npos) {
                ++counters;
                if (std::find(known.begin(), known.end(), it.name) != known.end()) {
                    EXPECT_GT(it.value, 0.0) << it.module << "." << it.name << ": this case should raise it";
                    std::printf("[ measured ] %s.%s = %.0f (expected in this case)\n", it.module.c_str(), it.name.c_str(), it.value);
                } else {
                    EXPECT_EQ(it.value, 0.0) << it.module << "." << it.name;
                }
            }
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) std::printf("[ measured ] %d counted clamp/fallback/skip events reported, all asserted 0\n", counters);
}

} // namespace hemoscale::stability_cells

// hemoscale — modules/membrane_sl/membrane_sl.cpp
#include "membrane_sl.hpp"
#include "core/hash.hpp"

#include "model.hpp"

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/output.hpp"
#include "core/registry.hpp"
#include "core/work_split.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <numeric>
#include <random>
#include <type_traits>

namespace hemoscale {

void register_membrane_sl(Registry& r)
{
    r.add("membrane_sl",
          {"membrane",
           "Spectrin-link RBC membranes (WLC-POW, dihedral bending, area and volume constraints; eqn:sl1-sl3)",
           &membrane_sl::MembraneSL::schema,
           [](const std::string& name, const Parameters& p, const Domain& d, const Physics&) {
               return std::make_unique<membrane_sl::MembraneSL>(name, p, d);
           }});
}

} // namespace hemoscale

namespace hemoscale::membrane_sl {

namespace {
constexpr Dimension drag_dim{0, 1, -1, 0}; // N s/m = kg/s
}

ParameterSchema MembraneSL::schema()
{
    ParameterSchema s("membrane_sl",
                      "Spectrin-link red blood cell membranes (the paper's eqn:sl1-eqn:sl3). Alone, a vertex drag stands in "
                      "for the fluid; with a fluid_membrane coupler the plasma moves them.");
    s.choice("mesh.source", {"generated", "file"},
             "generated: a mesh of mesh.vertices on the Evans-Fung biconcave shape (R0 = 3.91 um); file: mesh.file.")
        .default_value("generated");
    s.integer("mesh.vertices", "Vertices of the generated mesh (paper: 613; 10 k^2 + 2 gives icosahedral meshes "
                               "such as 162, 642, 2562; tested from 100 to 5000).")
        .default_value("613")
        .min(12, true, "a closed triangulation needs at least 12 vertices here")
        .max(200000, true, "the generator is O(Nv^2)");
    s.choice("mesh.shape", {"rbc", "sphere"},
             "Generated shape: rbc (the Evans-Fung biconcave disc) or sphere (a spherical capsule of mesh.radius, the "
             "capsule-in-shear verification).")
        .default_value("rbc");
    s.quantity("mesh.radius", dim::length, "um", "Radius of the generated sphere (mesh.shape: sphere).")
        .default_value("3 um")
        .min(0.0, false, "a radius must be positive");
    s.choice("mesh.method", {"auto", "icosahedral", "spiral"},
             "auto: icosahedral when Nv = 10 k^2 + 2, else a Fibonacci spiral with its convex hull.")
        .default_value("auto");
    s.string("mesh.file", "OFF or PLY (ASCII or binary little-endian) closed triangle mesh, for mesh.source: file.");
    s.quantity("mesh.file_unit", dim::length, "um", "Length of one coordinate unit of mesh.file.")
        .default_value("1 um")
        .min(0.0, false, "a length unit must be positive");
    s.real("mesh.perturbation", "Random initial displacement of every vertex, uniform in a ball of this radius in "
                                "units of the mean edge length (the reference stays the unperturbed mesh).")
        .default_value("0")
        .min(0.0, true, "cannot be negative")
        .max(0.3, true, "beyond 30 % of an edge, links can start collapsed");
    s.integer("mesh.seed", "Seed of mesh.perturbation.").default_value("1");
    s.integer("cells.count", "Number of cells, centred along x at cells.spacing (ignored with cells.centres).")
        .default_value("1")
        .min(1, true, "at least one cell");
    s.quantity("cells.spacing", dim::length, "um", "Distance between neighbouring cell centres along x.")
        .default_value("10 um")
        .min(0.0, false, "must be positive");
    s.real_list("cells.centres", 0, "Cell centres as a flat list x0 y0 z0 x1 y1 z1 ... in micrometres.");
    s.choice("cells.axis", {"x", "y", "z"},
             "Direction of every cell's symmetry axis (the generated disc's axis is z; x puts the disc across a "
             "tube's flow, the start of a parachute). A proper rotation of the reference mesh.")
        .default_value("z");
    s.real_list("cells.orientations", 0,
                "Per-cell rotation of the reference disc (axis z) as unit quaternions w x y z, four numbers per cell "
                "(normalised here), instead of cells.axis; with cells.centres or cells.count.");
    s.choice("cells.placement", {"given", "random", "file"},
             "given: cells.centres or cells.count along x; random: the tube scene builder (docs/scenes.md), "
             "shrunken cells inserted at random at cells.hematocrit and grown while contact keeps them apart (run "
             "by `hemoscale pack`, or by `hemoscale run` before the run); file: start from the packed vertex "
             "positions of cells.file.")
        .default_value("given");
    s.real("cells.hematocrit", "cells.placement: random: target tube hematocrit, cell volume over the lumen's "
                               "(pi R^2 L); the cell count is round(target x lumen / cell volume).")
        .default_value("0.2")
        .min(0.0, false, "a hematocrit is positive (no cells: leave the membrane module out)")
        .max(0.5, true, "random insertion then growth is tested to 0.3 (0.45 the stretch goal); beyond 0.5 cells "
                        "jam while growing");
    s.integer("cells.seed", "cells.placement: random: seed of the positions and rotations (Philox, keyed by cell "
                            "and attempt).")
        .default_value("1")
        .min(0, true, "a seed is not negative");
    s.real("cells.growth_from", "cells.placement: random: linear size of the inserted cells relative to the "
                                "reference (lengths s l0, areas s^2 A0, volume s^3 V0; bending is scale free).")
        .default_value("0.5")
        .min(0.2, true, "smaller cells need more growth steps for nothing: bounding spheres at 0.5 already fill "
                        "under 15 % of a tube at 45 % hematocrit")
        .max(1.0, true, "cells are inserted at most at full size");
    s.integer("cells.growth_steps", "cells.placement: random: steps over which the reference scale ramps linearly "
                                    "from cells.growth_from to 1.")
        .default_value("1500")
        .min(1, true, "at least one step");
    s.integer("cells.relax_steps", "cells.placement: random: steps the pack stage runs at full size after the growth.")
        .default_value("500")
        .min(0, true, "cannot be negative");
    s.quantity("cells.packing_dt", dim::time, "s", "cells.placement: random: time step of the pack stage (vertex "
                                                   "drag, no fluid; the membrane sub-steps to its stable step).")
        .default_value("2e-7 s")
        .min(0.0, false, "must be positive");
    s.quantity("cells.packing_drag", drag_dim, "N*s/m",
               "cells.placement: random: vertex drag of the pack stage (replaces drag there; with the default "
               "cell_density, the pack stage's mass). Fictitious dynamics: a fifth of the plasma-like default relaxes "
               "squeezed cells 5x faster per step (docs/scenes.md).")
        .default_value("1e-9 N*s/m")
        .min(0.0, false, "must be positive");
    s.quantity("cells.insert_gap", dim::length, "um", "cells.placement: random: clearance kept between the "
                                                      "shrunken cells' bounding spheres and from the wall.")
        .default_value("0.3 um")
        .min(0.0, true, "cannot be negative");
    s.quantity("cells.wall_gap", dim::length, "um",
               "cells.placement: random: the pack stage keeps the cells' vertices this far from the wall (its "
               "cell-wall contact range r0 raised to this), so that no lattice link from the fluid into the wall "
               "crosses a membrane when the coupled run starts (such a link lies within sqrt(2) dx of the wall). Default: 1.5 domain.dx.")
        .min(0.0, false, "a gap must be positive");
    s.integer("cells.insert_attempts", "cells.placement: random: trial positions per cell before the insertion "
                                       "gives up (with the bound and the fixes).")
        .default_value("100000")
        .min(1, true, "at least one trial");
    s.string("cells.file", "cells.placement: file: HDF5 of packed cells (`hemoscale pack`, or a membrane snapshot): "
                           "datasets vertices [Nv][3] um, triangles, cell_offsets; each cell must have the deck's mesh.");
    s.quantity("shear_modulus", dim::tension, "uN/m",
               "Linear shear modulus mu0 of the network (paper, Fedosov 2010: 6.3 uN/m); sets p and k_p.")
        .default_value("6.3 uN/m")
        .min(0.0, false, "a shear modulus must be positive");
    s.real("x0", "Rest over maximum link length l0/l_m (Fedosov 2010: 1/2.2).")
        .default_value("0.45454545454545453")
        .min(0.0, false, "l0 < l_m")
        .max(1.0, false, "l0 < l_m");
    s.real("pow_exponent", "Exponent m of the repulsive POW term k_p/l^m (Fedosov 2010: 2).")
        .default_value("2")
        .min(1.0, false, "the POW energy k_p/((m-1) l^(m-1)) needs m > 1");
    s.quantity("bending_modulus", dim::energy, "J", "Bending modulus k_c; dihedral constant k_b = 2 k_c/sqrt(3) "
                                                    "(Fedosov 2010: 2.4e-19 J, about 56 kT at 310 K).")
        .default_value("2.4e-19 J")
        .min(0.0, true, "cannot be negative");
    s.string("theta0", "Spontaneous dihedral angle: 'reference' (each edge keeps the reference mesh's angle: "
                       "stress-free bending, so the resting shape is an equilibrium; no uniform angle holds the "
                       "Evans-Fung shape, docs/membrane.md), 'formula' (validation-data.md section 3; 6.275 deg at "
                       "613) or an angle in degrees.")
        .default_value("reference");
    s.quantity("area_modulus", dim::tension, "uN/m",
               "Global area constraint k_a: k_a (A - A0)^2/(2 A0). Default 22.0 mu0 (Mirheo's tested set, "
               "docs/membrane.md).")
        .default_value("139 uN/m")
        .min(0.0, true, "cannot be negative");
    s.quantity("local_area_modulus", dim::tension, "uN/m",
               "Local area constraint k_d: sum_j k_d (A_j - A0_j)^2/(2 A0_j). Default k_a 100/4900, Fedosov 2010's "
               "ratio (docs/membrane.md).")
        .default_value("2.84 uN/m")
        .min(0.0, true, "cannot be negative");
    s.quantity("volume_modulus", dim::pressure, "Pa",
               "Global volume constraint k_v: k_v (V - V0)^2/(2 V0). Default 62.5 mu0/R_V with R_V = 2.82 um "
               "(docs/membrane.md).")
        .default_value("140 Pa")
        .min(0.0, true, "cannot be negative");
    s.quantity("drag", drag_dim, "N*s/m",
               "Drag coefficient per vertex standing in for the fluid (f = -drag v). Default: Stokes drag "
               "3 pi mu l0 of a 0.5 um bead in 1.2 cP plasma.")
        .default_value("5.65e-9 N*s/m")
        .min(0.0, true, "cannot be negative");
    s.quantity("cell_density", dim::density, "kg/m^3",
               "Cell mass density: the fictitious vertex mass is density x V0 / Nv (the paper's M).")
        .default_value("1100 kg/m^3")
        .min(0.0, false, "must be positive");
    s.choice("integrator", {"symplectic_euler", "velocity_verlet"},
             "Vertex update of eqn:sl2: symplectic Euler (velocity first, then position) or velocity Verlet.")
        .default_value("symplectic_euler");
    s.choice("stability", {"substep", "refuse", "unchecked"},
             "Above the stable time step: substep (Integrate runs ceil(dt/bound) sub-steps, and more inside a step "
             "when stretched links stiffen the network), refuse (stop with the bound), unchecked (run anyway; for "
             "verification of the bound only).")
        .default_value("substep");
    s.integer("update_interval",
              "Publish the vertex positions to the couplers and the contact every k fluid steps, as some peers update "
              "their cells every k steps to save cost: the link search, the inside flags and the cells' own contacts "
              "run every k-th step; the vertices (eqn:sl2) and their velocities, with which the fluid bounces back, "
              "move every step. 1: every step (the paper). Link coupling (method: ald) or no fluid; a publication "
              "lagging a vertex by more than 0.5 dx stops the run; docs/fluid-membrane.md, \"Membrane update "
              "interval\".")
        .default_value("1")
        .min(1, true, "at least every step")
        .max(1000, true, "the published positions lag the cells by up to k - 1 steps");
    s.real("stability_safety", "The stable step used is this fraction of the linear stability limit. 0.5 keeps the "
                               "symplectic Euler's amplitude distortion of the stiffest modes, 1/sqrt(1 - (omega dt/2)^2), "
                               "below 1.15 at 0.9x the bound (docs/membrane.md).")
        .default_value("0.5")
        .min(0.0, false, "must be positive")
        .max(1.0, true, "above 1 the step exceeds the linear limit");
    s.quantity("load.force", dim::force, "pN",
               "Optical-tweezers load: total force pulling each side of every cell along load.axis.")
        .default_value("0 pN")
        .min(0.0, true, "a stretching force is not negative");
    s.real("load.fraction", "Fraction of a cell's vertices loaded on each side (the most extreme along the "
                            "axis in the reference mesh; Fedosov 2010: 0.02).")
        .default_value("0.02")
        .min(0.0, false, "at least one vertex per side")
        .max(0.25, true, "a quarter of the cell per side at most");
    s.choice("load.axis", {"x", "y", "z"}, "Direction of the load (the generated disc lies in the x-y plane).")
        .default_value("x");
    s.boolean("write_meshes", "Write the triangulated cells (HDF5 + XDMF) at the output snapshots.")
        .default_value("true");
    return s;
}

double link_stiffness_ratio(double x, double x0, double m)
{
    // d^2U/dl^2 of a stress-free WLC-POW link in units of ks/l_m, at x and at x0 (same l0):
    // WLC 1/(2(1-x)^3) + 1, POW m B(x0) x0^m / x^(m+1).
    auto k = [&](double y) {
        const double q = 1.0 - y;
        return 1.0 / (2.0 * q * q * q) + 1.0 + m * wlc_b(x0) * std::pow(x0, m) / std::pow(y, m + 1.0);
    };
    if (!(x < 1.0)) return 1e300;
    if (!(x > 0.0)) return 1e300;
    return std::max(1.0, k(x) / k(x0)); // compressed links stiffen through the POW term
}

double stable_time_step(Integrator integ, double omega, double gamma)
{
    if (integ == Integrator::SymplecticEuler)
        return 4.0 / (gamma + std::sqrt(gamma * gamma + 4.0 * omega * omega));
    // Velocity Verlet with the drag implicit in the second half kick (see integrate()):
    // amplification of (x, v) for f = -M omega^2 x - M gamma v.
    auto radius = [&](double dt) {
        const double a = omega * omega * dt, g = gamma * dt;
        // v_h = (1 - g/2) v - (a/2) x ; x' = x + dt v_h ; v' = (v_h - (a/2) x') / (1 + g/2)
        const double m00 = 1.0 - a * dt / 2.0, m01 = dt * (1.0 - g / 2.0);
        const double h10 = -a / 2.0, h11 = 1.0 - g / 2.0;
        const double m10 = (h10 - a / 2.0 * m00) / (1.0 + g / 2.0), m11 = (h11 - a / 2.0 * m01) / (1.0 + g / 2.0);
        const double tr = m00 + m11, det = m00 * m11 - m01 * m10;
        const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr - 4.0 * det));
        return std::max(std::abs((tr + disc) / 2.0), std::abs((tr - disc) / 2.0));
    };
    double lo = 0.0, hi = 4.0 / (gamma + std::sqrt(gamma * gamma + 4.0 * omega * omega)) * 4.0;
    while (radius(hi) <= 1.0 + 1e-12) hi *= 2.0;
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (radius(mid) <= 1.0 + 1e-12 ? lo : hi) = mid;
    }
    return lo;
}

MembraneSL::MembraneSL(const std::string& name, const Parameters& p, const Domain& domain)
    : Module(name), params_(p), origin_(domain.origin()), dx_(domain.dx()), nx_(domain.nodes()[0])
{
    // ---- meshes (um): one reference per cell --------------------------------------------------
    TriMesh ref;
    if (p.string("mesh.source") == "file") {
        if (!p.has("mesh.file")) p.fail("mesh.file", "mesh.source: file needs mesh.file (an OFF or PLY mesh)");
        try {
            ref = read_mesh(p.string("mesh.file"), p.real("mesh.file_unit") / 1e-6);
        } catch (const Error& e) {
            p.fail("mesh.file", e.what());
        }
        if (p.given("mesh.vertices")) p.fail("mesh.vertices", "is for mesh.source: generated; the file sets the count");
    } else {
        if (p.given("mesh.file")) p.fail("mesh.file", "is read only with mesh.source: file");
        GeneratorOptions o;
        o.vertices = int(p.integer("mesh.vertices"));
        o.method = p.string("mesh.method");
        const bool sphere = p.string("mesh.shape") == "sphere";
        if (!sphere && p.given("mesh.radius")) p.fail("mesh.radius", "is for mesh.shape: sphere");
        try {
            ref = sphere ? generate_sphere(o.vertices, p.real("mesh.radius") * 1e6) : generate_rbc(o);
        } catch (const Error& e) {
            p.fail(p.given("mesh.method") ? "mesh.method" : "mesh.vertices", e.what());
        }
    }
    centre_mesh(ref);
    const std::string placement = p.string("cells.placement");
    const bool oriented = p.has("cells.orientations");
    if (oriented && p.given("cells.axis")) p.fail("cells.orientations", "give either cells.axis or cells.orientations");
    if (placement != "given")
        for (const char* k : {"cells.centres", "cells.count", "cells.orientations", "cells.axis"})
            if (p.given(k))
                p.fail(k, "is for cells.placement: given; cells.placement: " + placement + " sets the positions and "
                          "rotations itself (remove the key)");
    if (placement != "file" && p.given("cells.file")) p.fail("cells.file", "is read only with cells.placement: file");
    // cells.axis: rotate z onto the chosen axis (proper rotations keep the outward orientation).
    if (!oriented && p.string("cells.axis") == "x")
        for (auto& q : ref.x) q = {q[2], q[1], -q[0]};
    else if (!oriented && p.string("cells.axis") == "y")
        for (auto& q : ref.x) q = {q[0], q[2], -q[1]};
    quality_ = mesh_quality(ref);
    std::vector<Vec3> centres;
    std::vector<Quat> rotations;           // per cell, or none
    std::vector<std::vector<Vec3>> start;  // start positions (um) where they differ from the reference
    placement_ = placement;
    if (domain.shape() == Shape::Tube)
        tube_ = {domain.tube_radius() * 1e6, domain.length() * 1e6, domain.origin()[0] * 1e6};
    if (placement == "random") {
        if (domain.shape() != Shape::Tube)
            p.fail("cells.placement", "random placement fills a tube (domain.shape: tube); this domain is a " +
                                          domain.shape_name());
        growth_from_ = p.real("cells.growth_from");
        growth_steps_ = p.integer("cells.growth_steps");
        const double V0 = mesh_volume(ref), gap = p.real("cells.insert_gap") * 1e6;
        double rb = 0.0; // bounding radius about the centre of the reference
        for (const auto& q : ref.x) rb = std::max(rb, std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
        if (!(tube_.length > 2.0 * rb + gap))
            p.fail("cells.placement", log::fmt("the tube (domain.length ", tube_.length, " um, periodic) is too short "
                                               "for one cell at full size (bounding diameter ", 2.0 * rb, " um + gap ",
                                               gap, " um would touch its own image); lengthen the tube"));
        hematocrit_target_ = p.real("cells.hematocrit");
        const long n = std::lround(hematocrit_target_ * tube_.volume() / V0);
        if (n < 1)
            p.fail("cells.hematocrit", log::fmt("gives no cell in this tube (", hematocrit_target_, " x ", tube_.volume(),
                                                " um^3 / ", V0, " um^3 per cell < 1/2); raise it to at least ",
                                                V0 / (2.0 * tube_.volume()), " or lengthen the tube"));
        Insertion ins;
        try {
            ins = insert_cells(int(n), rb, growth_from_, gap, tube_, std::uint64_t(p.integer("cells.seed")),
                               p.integer("cells.insert_attempts"));
        } catch (const Error& e) {
            p.fail("cells.hematocrit", e.what());
        }
        centres = ins.centres;
        rotations = ins.rotations;
        insert_attempts_ = ins.attempts;
        sphere_fraction_ = ins.sphere_fraction;
    } else if (placement == "file") {
        if (!p.has("cells.file")) p.fail("cells.file", "cells.placement: file needs cells.file (`hemoscale pack` writes one)");
        PackedCells pc;
        try {
            pc = read_packed(p.string("cells.file"));
        } catch (const Error& e) {
            p.fail("cells.file", e.what());
        }
        for (std::size_t c = 0; c < pc.x.size(); ++c) {
            bool same = int(pc.x[c].size()) == ref.nv() && int(pc.t[c].size()) == ref.nt();
            for (int t = 0; same && t < ref.nt(); ++t)
                same = pc.t[c][t][0] == ref.t[t][0] && pc.t[c][t][1] == ref.t[t][1] && pc.t[c][t][2] == ref.t[t][2];
            if (!same)
                p.fail("cells.file", log::fmt("cell ", c, " has ", pc.x[c].size(), " vertices and ", pc.t[c].size(),
                                              " triangles unlike the deck's mesh (", ref.nv(), ", ", ref.nt(),
                                              ") or other triangles; pack with the deck's mesh keys"));
            Vec3 m{0, 0, 0};
            for (const auto& q : pc.x[c])
                for (int k = 0; k < 3; ++k) m[k] += q[k] / double(pc.x[c].size());
            centres.push_back(m);
        }
        start = pc.x;
    } else if (p.has("cells.centres")) {
        const auto& c = p.list("cells.centres");
        if (c.empty() || c.size() % 3 != 0)
            p.fail("cells.centres", "needs x y z for every cell (a multiple of 3 numbers, in micrometres)");
        for (std::size_t i = 0; i < c.size(); i += 3) centres.push_back({c[i], c[i + 1], c[i + 2]});
        if (p.given("cells.count")) p.fail("cells.count", "give either cells.count or cells.centres");
    } else {
        const long n = p.integer("cells.count");
        const double s = p.real("cells.spacing") * 1e6;
        for (long i = 0; i < n; ++i) centres.push_back({(i - 0.5 * (n - 1)) * s, 0.0, 0.0});
    }
    if (oriented) {
        const auto& q = p.list("cells.orientations");
        if (q.size() != 4 * centres.size())
            p.fail("cells.orientations", log::fmt("needs four numbers (w x y z) per cell: ", 4 * centres.size(), " for ",
                                                  centres.size(), " cells, got ", q.size()));
        for (std::size_t i = 0; i < q.size(); i += 4) {
            try {
                rotations.push_back(normalised({q[i], q[i + 1], q[i + 2], q[i + 3]}));
            } catch (const Error& e) {
                p.fail("cells.orientations", log::fmt("cell ", i / 4, ": ", e.what()));
            }
        }
    }
    std::vector<TriMesh> meshes_m;
    for (std::size_t ci = 0; ci < centres.size(); ++ci) {
        const Vec3& c = centres[ci];
        TriMesh m = ref;
        if (!rotations.empty())
            for (auto& q : m.x) q = rotate(rotations[ci], q);
        for (auto& q : m.x) q = {q[0] + c[0], q[1] + c[1], q[2] + c[2]};
        // A cell reaching beyond the wall (a tube or channel narrower than the cell, or a centre too
        // close to the wall): the link bounce-back skips links into the wall and the contact sees
        // the outside vertices as crossed, so nothing would push them back; refused before the run.
        // (Random placement starts shrunken inside the tube; a file's cells are checked as they start.)
        double beyond = 0.0;
        const auto& first = start.empty() ? m.x : start[ci];
        if (placement != "random")
            for (const auto& q : first)
                beyond = std::max(beyond, -domain.wall_distance({q[0] * 1e-6, q[1] * 1e-6, q[2] * 1e-6}));
        if (beyond > 0.0)
            p.fail(placement == "file" ? "cells.file" : (p.has("cells.centres") ? "cells.centres" : "cells.count"),
                   log::fmt("cell ", ci, " centred at (", c[0], ", ", c[1], ", ", c[2], ") um reaches ", beyond * 1e6,
                            " um beyond the wall (every vertex must be inside it); move the centre, turn the cell "
                            "with cells.axis, or widen the tube or channel"));
        meshes_um_.push_back(m);
        for (auto& q : m.x) q = {q[0] * 1e-6, q[1] * 1e-6, q[2] * 1e-6};
        meshes_m.push_back(m);
    }
    cells_ = build_cells(meshes_m);

    // ---- moduli (SI) ------------------------------------------------------------------------------
    mu0_ = p.real("shear_modulus");
    mod_.x0 = p.real("x0");
    mod_.m = p.real("pow_exponent");
    // Effective l0 of an irregular network: the affine shear modulus of links with stiffness
    // ks C / l0,i is ks C sum(l0,i) / (8 A); equal to section 3's formula when all l0,i are equal.
    const double l0_eff = 2.0 * std::sqrt(3.0) * cells_.sum_A0 / cells_.sum_l0;
    const WlcPow w = wlc_pow_from_shear_modulus(mu0_, mod_.x0, mod_.m, l0_eff, k_boltzmann * 310.0);
    mod_.ks = w.ks; // kT/p: kT only converts ks into a persistence length (report)
    mod_.kb = dihedral_constant(p.real("bending_modulus"));
    const std::string th = p.string("theta0");
    if (th == "formula") {
        mod_.theta0 = spontaneous_angle(ref.nv());
    } else if (th == "reference") {
        mod_.theta0_reference = true;
    } else {
        char* end = nullptr;
        const double deg = std::strtod(th.c_str(), &end);
        if (end == th.c_str() || *end != '\0' || !std::isfinite(deg) || std::abs(deg) >= 90.0)
            p.fail("theta0", "is 'formula', 'reference' or an angle in degrees between -90 and 90 (got '" + th + "')");
        mod_.theta0 = deg * pi / 180.0;
    }
    mod_.ka = p.real("area_modulus");
    mod_.kd = p.real("local_area_modulus");
    mod_.kv = p.real("volume_modulus");
    zeta_ = p.real("drag");
    integrator_ = p.string("integrator") == "velocity_verlet" ? Integrator::VelocityVerlet : Integrator::SymplecticEuler;
    stability_ = p.string("stability");
    load_ = p.real("load.force");
    load_fraction_ = p.real("load.fraction");
    axis_ = p.string("load.axis") == "x" ? 0 : (p.string("load.axis") == "y" ? 1 : 2);

    // ---- state ------------------------------------------------------------------------------------
    const int nv = cells_.nv;
    x_ = Positions("membrane_sl::x", nv);
    v_ = Positions("membrane_sl::v", nv);
    f_ = Positions("membrane_sl::f", nv);
    f_ext_ = Positions("membrane_sl::f_ext", nv);
    positions_from_meshes(meshes_m, x_);
    x_ref_ = Positions("membrane_sl::x_ref", nv);
    Kokkos::deep_copy(x_ref_, x_);
    work_ = std::make_unique<Workspace>(cells_, mod_, x_);
    inv_mass_ = Kokkos::View<double*>("membrane_sl::inv_mass", nv);
    {
        auto hm = Kokkos::create_mirror_view(inv_mass_);
        auto V0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cells_.V0_cell);
        for (int c = 0; c < cells_.ncells; ++c) {
            const int n = cells_.vert_off[c + 1] - cells_.vert_off[c];
            mass_.push_back(p.real("cell_density") * V0(c) / n); // the paper's M = cell mass / Nv
            for (int v = cells_.vert_off[c]; v < cells_.vert_off[c + 1]; ++v) hm(v) = 1.0 / mass_.back();
        }
        Kokkos::deep_copy(inv_mass_, hm);
    }

    // ---- stability bound at the reference state ------------------------------------------------
    // omega_max^2 = largest eigenvalue of M^-1 H over all cells (power iteration); per term on cell 0.
    omega_max_ = std::sqrt(std::max(0.0, max_frequency_squared(cells_, mod_, *work_, AllTerms, x_, mass_, 200)));
    {
        const std::pair<unsigned, const char*> terms[] = {{InPlane, "in_plane"},
                                                          {Bending, "bending"},
                                                          {AreaGlobal, "area_global"},
                                                          {AreaLocal, "area_local"},
                                                          {Volume, "volume"}};
        std::vector<TriMesh> one{meshes_m[0]};
        Cells c0 = build_cells(one);
        Positions x0("membrane_sl::x0", c0.nv);
        positions_from_meshes(one, x0);
        Workspace w0(c0, mod_, x0);
        for (const auto& [t, n] : terms) {
            const bool on = (t == InPlane) || (t == Bending && mod_.kb > 0) || (t == AreaGlobal && mod_.ka > 0) ||
                            (t == AreaLocal && mod_.kd > 0) || (t == Volume && mod_.kv > 0);
            const double w2 = on ? max_frequency_squared(c0, mod_, w0, t, x0, {mass_[0]}, 100) : 0.0;
            omega_terms_.push_back({n, std::sqrt(std::max(0.0, w2))});
        }
        omega_in_plane_ = omega_terms_[0].second;
    }
    // Start positions: shrunken about each centre (random placement) or the file's (packed).
    if (placement == "random") {
        for (int c = 0; c < cells_.ncells; ++c) {
            const Vec3 m{centres[c][0] * 1e-6, centres[c][1] * 1e-6, centres[c][2] * 1e-6};
            for (int v = cells_.vert_off[c]; v < cells_.vert_off[c + 1]; ++v)
                for (int k = 0; k < 3; ++k) x_(v, k) = m[k] + growth_from_ * (x_(v, k) - m[k]);
        }
        save_reference();
        set_reference_scale(growth_from_);
        // A cell shrunk by s: in-plane stiffness ~ 1/s, bending ~ 1/s^2, area 1, volume ~ s; omega
        // grows at most by 1/s: the bound at full size over s covers the whole growth.
        omega_max_ /= growth_from_;
        omega_in_plane_ /= growth_from_;
    } else if (placement == "file") {
        for (int c = 0; c < cells_.ncells; ++c)
            for (int v = cells_.vert_off[c]; v < cells_.vert_off[c + 1]; ++v)
                for (int k = 0; k < 3; ++k) x_(v, k) = start[c][v - cells_.vert_off[c]][k] * 1e-6;
    }
    // Perturbed start (the reference stays the generated mesh): the hard cases.
    if (p.real("mesh.perturbation") > 0.0) {
        std::mt19937_64 rng(std::uint64_t(p.integer("mesh.seed")));
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        const double a = p.real("mesh.perturbation") * cells_.mean_l0;
        for (int i = 0; i < nv; ++i) {
            double d[3], r2;
            do { // uniform in the ball of radius a
                for (double& q : d) q = u(rng);
                r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            } while (r2 > 1.0);
            for (int k = 0; k < 3; ++k) x_(i, k) += a * d[k];
        }
        // A rough start is stiffer than the reference (short links, small triangles): the bound
        // takes the larger omega_max of the two states.
        omega_start_ = std::sqrt(std::max(0.0, max_frequency_squared(cells_, mod_, *work_, AllTerms, x_, mass_, 200)));
        omega_max_ = std::max(omega_max_, omega_start_);
    }
    gamma_ = zeta_ / *std::max_element(mass_.begin(), mass_.end());
    dt_linear_ = stable_time_step(integrator_, omega_max_, gamma_);
    safety_ = p.real("stability_safety");
    interval_ = int(p.integer("update_interval"));
    dt_bound_ = safety_ * dt_linear_;
    // Coupled to a fluid, the drag (which stands in for it) goes: the bound is the elastic one alone
    // (the link drag is taken implicitly by eqn:sl2's update, the immersed boundary advects).
    dt_bound_free_ = safety_ * stable_time_step(integrator_, omega_max_, 0.0);

    set_load(load_);
}

MembraneSL::~MembraneSL() = default;

void MembraneSL::save_reference()
{
    auto copy = [](const Kokkos::View<double*>& v, std::vector<double>& out) {
        auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
        out.assign(h.data(), h.data() + h.extent(0));
    };
    copy(cells_.l0, l0_base_);
    copy(cells_.A0, A0_base_);
    copy(cells_.A0_cell, A0c_base_);
    copy(cells_.V0_cell, V0c_base_);
}

void MembraneSL::set_reference_scale(double s)
{
    if (!(s > 0.0) || s > 1.0) throw Error(log::fmt("module '", name(), "': reference scale ", s, " outside (0, 1]"));
    if (l0_base_.empty()) save_reference();
    scale_ = s;
    // The stress-free link constants as Workspace builds them, from the scaled l0 (forces.cpp).
    auto lm = Kokkos::create_mirror_view(work_->lm);
    auto kp = Kokkos::create_mirror_view(work_->kp);
    for (std::size_t l = 0; l < l0_base_.size(); ++l) {
        const double l0 = s * l0_base_[l];
        lm(l) = l0 / mod_.x0;
        kp(l) = pow_coefficient(mod_.ks, mod_.x0, mod_.m, l0);
    }
    Kokkos::deep_copy(work_->lm, lm);
    Kokkos::deep_copy(work_->kp, kp);
    auto put = [](Kokkos::View<double*>& v, const std::vector<double>& base, double f) {
        auto h = Kokkos::create_mirror_view(v);
        for (std::size_t i = 0; i < base.size(); ++i) h(i) = f * base[i];
        Kokkos::deep_copy(v, h);
    };
    put(cells_.A0, A0_base_, s * s);
    put(cells_.A0_cell, A0c_base_, s * s);
    put(cells_.V0_cell, V0c_base_, s * s * s);
    forces_current_ = false;
}

void MembraneSL::update_growth()
{
    // Linear ramp of the linear scale from growth_from to 1: after n completed steps the scale is
    // growth_from + (1 - growth_from) n/growth_steps, full size from n = growth_steps on.
    // The cells grow with their reference: each cell's vertices are scaled about its centroid by
    // s_new/s_old (a stress-free cell stays stress-free; the dynamics only resolve what the contact
    // pushes), so the area and volume constraints need not chase the reference.
    if (placement_ != "random" || scale_ == 1.0) return;
    const double s =
        steps_ >= growth_steps_ ? 1.0 : growth_from_ + (1.0 - growth_from_) * double(steps_) / double(growth_steps_);
    if (s == scale_) return;
    const double f = s / scale_;
    Kokkos::fence();
    for (int c = 0; c < cells_.ncells; ++c) { // host, vertex order: bitwise on any thread count
        const int v0 = cells_.vert_off[c], v1 = cells_.vert_off[c + 1];
        double m[3] = {0, 0, 0};
        for (int v = v0; v < v1; ++v)
            for (int k = 0; k < 3; ++k) m[k] += x_(v, k);
        for (int k = 0; k < 3; ++k) m[k] /= double(v1 - v0);
        for (int v = v0; v < v1; ++v)
            for (int k = 0; k < 3; ++k) x_(v, k) = m[k] + f * (x_(v, k) - m[k]);
    }
    set_reference_scale(s);
}

PackingReport MembraneSL::packing_report(double near) const
{
    if (tube_.radius <= 0.0) throw Error("module '" + name() + "': the packing report needs a tube domain");
    std::vector<TriMesh> m;
    for (int c = 0; c < cells_.ncells; ++c) m.push_back(cell_mesh(c));
    return hemoscale::membrane_sl::packing_report(m, tube_, near);
}

void MembraneSL::write_packed(const std::string& path, const PackingReport& r) const
{
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank != 0) return;
    std::vector<TriMesh> m;
    for (int c = 0; c < cells_.ncells; ++c) m.push_back(cell_mesh(c));
    hemoscale::membrane_sl::write_packed(path, m, r);
}

double MembraneSL::omega_max_now(int iterations)
{
    Kokkos::fence();
    // Forces without the external load: the Hessian of the internal energy.
    return std::sqrt(std::max(0.0, max_frequency_squared(cells_, mod_, *work_, AllTerms, x_, mass_, iterations)));
}

void MembraneSL::set_load(double force)
{
    load_ = force;
    Kokkos::deep_copy(f_ext_, 0.0);
    loaded_.clear();
    if (force <= 0.0) {
        forces_current_ = false;
        return;
    }
    // Per cell: the n most extreme reference vertices on each side along the axis, n = fraction Nv.
    for (int c = 0; c < cells_.ncells; ++c) {
        const TriMesh& m = meshes_um_[c];
        const int nvc = m.nv();
        const int n = std::max(1, int(std::lround(load_fraction_ * nvc)));
        std::vector<int> idx(nvc);
        std::iota(idx.begin(), idx.end(), 0);
        std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return m.x[a][axis_] > m.x[b][axis_]; });
        for (int k = 0; k < n; ++k) {
            loaded_.push_back(cells_.vert_off[c] + idx[k]);
            f_ext_(cells_.vert_off[c] + idx[k], axis_) = force / n;
        }
        for (int k = 0; k < n; ++k) {
            loaded_.push_back(cells_.vert_off[c] + idx[nvc - 1 - k]);
            f_ext_(cells_.vert_off[c] + idx[nvc - 1 - k], axis_) = -force / n;
        }
    }
    forces_current_ = false;
}

std::vector<FieldDecl> MembraneSL::provides() const
{
    return {{name() + ".mesh", "membrane vertex positions, velocities and triangles, lattice units (SurfaceMesh)"}};
}

void MembraneSL::setup(Context& ctx)
{
    dt_ = ctx.units().dt();
    if (!(dt_ > 0.0)) throw Error("module '" + name() + "': the scene has no time step");
    const double ratio = dt_ / dt_bound_;
    if (ratio > 1.0) {
        const std::string why = log::fmt("the time step ", dt_, " s is ", ratio, " x the membrane's stable step ",
                                         dt_bound_, " s (omega_max = ", omega_max_, " 1/s, drag rate ", gamma_,
                                         " 1/s)");
        // Above the drag's bound but not the elastic one: a fluid coupler (known at the first step)
        // removes the drag, so the refusal waits for it.
        // Nobody reading the mesh: no coupler can come, so refuse now.
        const bool elastic = dt_ > dt_bound_free_ || !ctx.is_needed(name() + ".mesh");
        if (stability_ == "refuse") {
            if (elastic) params_.fail("stability", why + "; lower time.dt, or set stability: substep");
            deferred_refusal_ = why + "; lower time.dt, or set stability: substep";
        }
        if (stability_ == "substep") substeps_ = substeps_for(dt_bound_);
        if (stability_ == "unchecked" && elastic) log::warn("module '" + name() + "': " + why + "; running unchecked");
    }
    fscale_ = ctx.units().scale(dim::force);
    kscale_ = ctx.units().scale(dim::tension);
    comm_ = ctx.comm();
    MPI_Comm_size(comm_, &ranks_);
    MPI_Comm_rank(comm_, &rank_);
    slabs_ = SlabDecomposition(comm_, nx_, 1);
    force_counts_.assign(ranks_, 0);
    force_displs_.assign(ranks_, 0);
    for (int r = 0; r < ranks_; ++r) {
        const auto [c0, c1] = even_share(cells_.ncells, r, ranks_);
        force_displs_[r] = 3 * cells_.vert_off[c0];
        force_counts_[r] = 3 * (cells_.vert_off[c1] - cells_.vert_off[c0]);
    }
    const long nv = cells_.nv;
    mesh_.x = Vec3View("membrane_sl::mesh_x", nv);
    mesh_.v = Vec3View("membrane_sl::mesh_v", nv);
    mesh_.tri = cells_.tri;
    mesh_.vert_off = cells_.vert_off;
    mesh_.tri_off = cells_.tri_off;
    mesh_.vertex_id = IdView("membrane_sl::vertex_id", nv);
    for (long i = 0; i < nv; ++i) mesh_.vertex_id(i) = i;
    mesh_.f = Vec3View("membrane_sl::mesh_f", nv);
    mesh_.mass = ScalarView("membrane_sl::mesh_mass", nv);
    for (int c = 0; c < cells_.ncells; ++c)
        for (int v = cells_.vert_off[c]; v < cells_.vert_off[c + 1]; ++v) mesh_.mass(v) = mass_[c] / ctx.units().mass_unit();
    mesh_.omega_dt = omega_max_ * dt_;
    mesh_.nv = nv;
    mesh_.nt = long(cells_.tri.extent(0));
    mesh_.ncells = cells_.ncells;
    refresh_mesh();
    ctx.fields().publish(name() + ".mesh", &mesh_, name());
    setup_done_ = true;
}

void MembraneSL::refresh_mesh(bool positions)
{
    if (mesh_.x.extent(0) != x_.extent(0)) return; // not set up yet (stand-alone use)
    // update_interval: the positions others see move every k-th step only (the velocities every step)
    if (positions) ++mesh_.position_version;
    const auto x = x_, v = v_, X = mesh_.x, V = mesh_.v;
    const double o[3] = {origin_[0], origin_[1], origin_[2]}, idx = 1.0 / dx_, vs = dt_ / dx_;
    Kokkos::parallel_for("membrane_sl::mesh_mirror", Kokkos::RangePolicy<ExecSpace>(0, long(x.extent(0))),
                         KOKKOS_LAMBDA(const long i) {
        for (int k = 0; k < 3; ++k) {
            if (positions) X(i, k) = (x(i, k) - o[k]) * idx;
            V(i, k) = v(i, k) * vs;
        }
    });
    Kokkos::fence();
}

void MembraneSL::connect(Context& ctx)
{
    // Contact forces on these vertices (core/entity_forces.hpp), in name order.
    for (const auto& n : ctx.fields().matching("vertex_force")) {
        const EntityForces* e = ctx.fields().get<EntityForces*>(n);
        if (e->target == name()) contact_.push_back(e);
    }
    if (!contact_.empty() && integrator_ != Integrator::SymplecticEuler)
        params_.fail("integrator", "contact forces need symplectic_euler (its linearly implicit contact step)");
    if (!contact_.empty()) {
        fc_ = Positions("membrane_sl::contact_force", cells_.nv);
        x0_ = Positions("membrane_sl::contact_x0", cells_.nv);
        kc_ = Kokkos::View<double* [6]>("membrane_sl::contact_stiffness", cells_.nv);
    }
}

std::vector<Access> MembraneSL::access() const
{
    // Forces: internal forces plus the contact forces; Integrate: moves the vertices.
    return {Access::reads(Phase::Forces, "*.vertex_force"), Access::writes(Phase::Forces, name() + ".mesh:f"),
            Access::writes(Phase::Integrate, name() + ".mesh:x")};
}

void MembraneSL::compute_all_forces(Positions x, Positions f)
{
    if (ranks_ <= 1 || cells_.ncells < 2) {
        stats_ = compute_forces(cells_, mod_, *work_, AllTerms, x, f, f_ext_);
        return;
    }
    // Every rank holds every cell (SurfaceMesh::distributed false) and integrates it from the same
    // forces: each evaluates the cells [c_r, c_r+1) of an even split by index, and the vertex forces
    // are gathered in vertex order. A cell's forces are the same bits on any rank (one kernel, the
    // same inputs), so the result does not depend on the rank count; the stats are a min / max.
    const auto share = even_share(cells_.ncells, rank_, ranks_);
    work_->cell_begin = int(share.first);
    work_->cell_end = int(share.second);
    ForceStats s = compute_forces(cells_, mod_, *work_, AllTerms, x, f, f_ext_);
    if (work_->cell_end <= work_->cell_begin) s.min_extension = 1e300; // the identities of the min / max
    work_->cell_begin = 0;
    work_->cell_end = -1;
    static_assert(std::is_same_v<Positions::array_layout, Kokkos::LayoutRight>, "f rows contiguous in vertex order");
    Kokkos::fence();
    MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, f.data(), force_counts_.data(), force_displs_.data(),
                   MPI_DOUBLE, comm_);
    double mx[2] = {s.max_extension, -s.min_extension};
    MPI_Allreduce(MPI_IN_PLACE, mx, 2, MPI_DOUBLE, MPI_MAX, comm_);
    stats_.max_extension = mx[0];
    stats_.min_extension = -mx[1];
}

void MembraneSL::check_state(const char* where) const
{
    if (!(stats_.max_extension < 1.0))
        throw Error(log::fmt("module '", name(), "' (", where, "): a link reached its maximum length l_m (l/l_m = ",
                             stats_.max_extension, "); the WLC force diverges there. The load is too large for "
                             "the network or the time step too long (stable step ", dt_bound_, " s)"));
}

void MembraneSL::integrate(double dt)
{
    if (coupling_ == Coupling::Links) add_coupling_force();
    auto x = x_, v = v_, f = f_;
    auto im = inv_mass_;
    const double zeta = zeta_;
    const int n = cells_.nv;
    if (coupling_ == Coupling::Links && mesh_.z_coupling.extent(0) > 0) {
        // eqn:sl2 with the link force linear in the new velocity, f_c(v') = f_c - Z (v' - v), and
        // contact as below: (I + dt/M (dt K + Z)) v' = v + dt/M (f + F_c0 - K (x - x0) + Z v).
        // The link drag is then stable for any vertex mass (docs/fluid-membrane.md).
        const auto Z = mesh_.z_coupling;
        const bool contact = fc_.extent(0) > 0;
        const auto fc = fc_, x0 = x0_;
        const auto kc = kc_;
        const double zs = kscale_ * dt_; // m_u/dt -> kg/s (N s/m)
        // The links were built with the velocities of the step's start (the mirror, dx/dt).
        const auto V = mesh_.v;
        const double vs = dx_ / dt_;
        Kokkos::parallel_for(
            "membrane_sl::symplectic_euler_links", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
                double A[6], b[3], vn[3];
                for (int k = 0; k < 6; ++k) A[k] = Z(i, k) * zs + (contact ? dt * kc(i, k) : 0.0);
                const double z[6] = {Z(i, 0) * zs, Z(i, 1) * zs, Z(i, 2) * zs, Z(i, 3) * zs, Z(i, 4) * zs, Z(i, 5) * zs};
                const double u[3] = {V(i, 0) * vs, V(i, 1) * vs, V(i, 2) * vs};
                const double zv[3] = {z[0] * u[0] + z[3] * u[1] + z[4] * u[2], z[3] * u[0] + z[1] * u[1] + z[5] * u[2],
                                      z[4] * u[0] + z[5] * u[1] + z[2] * u[2]};
                double kd[3] = {0, 0, 0}, fcon[3] = {0, 0, 0};
                if (contact) {
                    const double d[3] = {x(i, 0) - x0(i, 0), x(i, 1) - x0(i, 1), x(i, 2) - x0(i, 2)};
                    kd[0] = kc(i, 0) * d[0] + kc(i, 3) * d[1] + kc(i, 4) * d[2];
                    kd[1] = kc(i, 3) * d[0] + kc(i, 1) * d[1] + kc(i, 5) * d[2];
                    kd[2] = kc(i, 4) * d[0] + kc(i, 5) * d[1] + kc(i, 2) * d[2];
                    for (int k = 0; k < 3; ++k) fcon[k] = fc(i, k);
                }
                for (int k = 0; k < 3; ++k) b[k] = v(i, k) + dt * im(i) * (f(i, k) + fcon[k] - kd[k] + zv[k]);
                solve_i_plus_k(A, dt * im(i), b, vn);
                for (int k = 0; k < 3; ++k) {
                    v(i, k) = vn[k];
                    x(i, k) += dt * v(i, k);
                }
            });
        Kokkos::fence();
        forces_current_ = false;
        return;
    }
    if (fc_.extent(0) > 0 && integrator_ == Integrator::SymplecticEuler) {
        // With contact: its force linearized about the positions x0 it was evaluated at,
        // F_c(x) = F_c0 - K (x - x0), and taken at the new position x + dt v' (linearly implicit):
        // (I + dt^2 K/M) v' = v + dt/M (f + F_c0 - K (x - x0) - zeta v), then x += dt v'.
        // Stable for any positive-semidefinite K (docs/contact.md).
        const auto fc = fc_, x0 = x0_;
        const auto kc = kc_;
        Kokkos::parallel_for(
            "membrane_sl::symplectic_euler_contact", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
                const double K[6] = {kc(i, 0), kc(i, 1), kc(i, 2), kc(i, 3), kc(i, 4), kc(i, 5)};
                const double d[3] = {x(i, 0) - x0(i, 0), x(i, 1) - x0(i, 1), x(i, 2) - x0(i, 2)};
                const double Kd[3] = {K[0] * d[0] + K[3] * d[1] + K[4] * d[2], K[3] * d[0] + K[1] * d[1] + K[5] * d[2],
                                      K[4] * d[0] + K[5] * d[1] + K[2] * d[2]};
                double b[3], vn[3];
                for (int k = 0; k < 3; ++k) b[k] = v(i, k) + dt * im(i) * (f(i, k) + fc(i, k) - Kd[k] - zeta * v(i, k));
                solve_i_plus_k(K, dt * dt * im(i), b, vn);
                for (int k = 0; k < 3; ++k) {
                    v(i, k) = vn[k];
                    x(i, k) += dt * v(i, k);
                }
            });
        forces_current_ = false;
    } else if (integrator_ == Integrator::SymplecticEuler) {
        // eqn:sl2, semi-implicit: v += dt/M (f - zeta v), then x += dt v.
        Kokkos::parallel_for(
            "membrane_sl::symplectic_euler", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
                for (int k = 0; k < 3; ++k) {
                    v(i, k) += dt * im(i) * (f(i, k) - zeta * v(i, k));
                    x(i, k) += dt * v(i, k);
                }
            });
        forces_current_ = false;
    } else {
        // Velocity Verlet; the drag of the second half kick is implicit (v appears on both sides).
        Kokkos::parallel_for(
            "membrane_sl::verlet_kick_drift", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
                for (int k = 0; k < 3; ++k) {
                    v(i, k) += 0.5 * dt * im(i) * (f(i, k) - zeta * v(i, k));
                    x(i, k) += dt * v(i, k);
                }
            });
        compute_all_forces(x_, f_);
        Kokkos::parallel_for(
            "membrane_sl::verlet_kick", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const int i) {
                const double c = 0.5 * dt * im(i);
                for (int k = 0; k < 3; ++k) v(i, k) = (v(i, k) + c * f(i, k)) / (1.0 + c * zeta);
            });
        forces_current_ = true;
    }
    Kokkos::fence();
}

void MembraneSL::detect_coupling()
{
    // A fluid coupler sizes its slot of the mesh in its connect(): f_coupling (link momentum
    // exchange, eqn:sl2's f^LB) or u_fluid (immersed boundary: the vertices move with the fluid).
    coupling_checked_ = true;
    const bool ald = mesh_.f_coupling.extent(0) > 0, ibm = mesh_.u_fluid.extent(0) > 0;
    if (ald && ibm)
        throw Error("module '" + name() + "': two fluid couplers fill this membrane's mesh (a link bounce-back and an "
                    "immersed boundary); keep one");
    coupling_ = ald ? Coupling::Links : (ibm ? Coupling::Advected : Coupling::None);
    if (coupling_ == Coupling::None) {
        if (!deferred_refusal_.empty()) params_.fail("stability", deferred_refusal_);
        if (stability_ == "unchecked" && dt_ > dt_bound_)
            log::warn(log::fmt("module '", name(), "': the time step ", dt_, " s is above the stable step ", dt_bound_,
                               " s (drag rate ", gamma_, " 1/s); running unchecked"));
        return;
    }
    // The fluid replaces the drag that stands in for it: both would count the plasma twice.
    if (params_.given("drag") && zeta_ > 0.0)
        params_.fail("drag", "stands in for the fluid and must not be set when a fluid coupler moves the cells "
                             "(remove the key)");
    if (coupling_ == Coupling::Links && integrator_ != Integrator::SymplecticEuler)
        params_.fail("integrator", "the link coupling gives each vertex the fluid's momentum once per fluid step; "
                                   "use symplectic_euler (the paper's first-order update, eqn:sl2)");
    if (coupling_ == Coupling::Advected && interval_ > 1)
        params_.fail("update_interval", "above 1 is implemented for the link coupling (method: ald) and for cells "
                                        "without fluid; with the immersed boundary set it to 1");
    zeta_ = 0.0;
    gamma_ = 0.0;
    // Without the drag the bound is the elastic one (the stand-alone drag made rbc_tube10 sub-step
    // twice at omega_max dt = 0.15).
    dt_linear_ = stable_time_step(integrator_, omega_max_, 0.0);
    dt_bound_ = dt_bound_free_;
    substeps_ = substeps_for(dt_bound_);
}

int MembraneSL::substeps_for(double bound) const
{
    if (stability_ != "substep" || !(dt_ > bound)) return 1;
    return int(std::ceil(dt_ / bound * (1.0 + 1e-12)));
}

void MembraneSL::run(Phase phase, const StepInfo& step)
{
    if (!coupling_checked_) detect_coupling();
    if (phase == Phase::Forces) {
        if (!forces_current_) compute_all_forces(x_, f_);
        check_state("forces");
        forces_current_ = true;
        gather_contact(step);
        if (coupling_ == Coupling::Advected) publish_force();
        return;
    }
    if (phase != Phase::Integrate) return;
    if (coupling_ == Coupling::Advected) {
        // Immersed boundary: x += dt u(x) with the interpolated fluid velocity (one update per
        // fluid step, split evenly over sub-steps; the velocity is fixed over the step).
        advect(step.dt / step.substeps);
        if (step.substep + 1 == step.substeps) {
            ++steps_;
            update_growth();
        }
        refresh_mesh();
        return;
    }
    const double h = step.dt / step.substeps;
    const int inner = inner_steps(h);
    for (int k = 0; k < inner; ++k) {
        if (!forces_current_) {
            compute_all_forces(x_, f_);
            check_state("sub-step forces");
        }
        integrate(h / inner);
    }
    max_inner_ = std::max(max_inner_, inner);
    if (step.substep + 1 == step.substeps) {
        ++steps_;
        update_growth();
    }
    // The mirror is refreshed once per step, after the last sub-step: the link coupling's implicit
    // drag, f_c - Z (v' - V), needs V = the velocities the links were built with (the step's start)
    // in every sub-step. Refreshed in between, sub-step 2 took f_c - Z (v' - v_1), an explicit error
    // Z (v_1 - V) that made light vertices diverge (docs/fluid-membrane.md, "Light vertices").
    if (step.substep + 1 != step.substeps) return;
    const bool publish = !holding() || steps_ % interval_ == 0;
    if (holding() && publish) check_publish_lag();
    refresh_mesh(publish);
}

void MembraneSL::check_publish_lag()
{
    // update_interval: the published positions lag the vertices by up to k - 1 steps of motion.
    // The links, the inside flags and the contact take them as the membrane's place; a lag near a
    // lattice spacing would misplace the bounce-back by a node. Measured before each publication.
    const auto x = x_, X = mesh_.x;
    const double o[3] = {origin_[0], origin_[1], origin_[2]}, idx = 1.0 / dx_;
    double lag = 0.0;
    Kokkos::parallel_reduce(
        "membrane_sl::publish_lag", Kokkos::RangePolicy<ExecSpace>(0, long(x.extent(0))),
        KOKKOS_LAMBDA(const long i, double& m) {
            for (int k = 0; k < 3; ++k) {
                const double d = std::abs((x(i, k) - o[k]) * idx - X(i, k));
                if (d > m) m = d;
            }
        },
        Kokkos::Max<double>(lag));
    if (lag > lag_max_) lag_max_ = lag;
    if (lag > kLagLimit)
        throw Error(log::fmt("module '", name(), "' (step ", steps_, "): with update_interval ", interval_,
                             " a vertex moved ", lag, " lattice spacings between two publications of the positions "
                             "(bound ", kLagLimit, "): the links and inside flags would lag the membrane by a node. "
                             "Lower update_interval (to about ", std::max(1, int(interval_ * kLagLimit / lag)), ")"));
}

void MembraneSL::add_coupling_force()
{
    // eqn:sl2's f^LB: the link momentum the coupler gathered on each vertex (lattice units), in N.
    // Added to f_ (the forces of this sub-step); f_ is recomputed before the next one.
    const auto f = f_;
    const auto fc = mesh_.f_coupling;
    const double s = fscale_;
    Kokkos::parallel_for("membrane_sl::add_coupling", Kokkos::RangePolicy<ExecSpace>(0, cells_.nv), KOKKOS_LAMBDA(const int i) {
        for (int k = 0; k < 3; ++k) f(i, k) += fc(i, k) * s;
    });
    Kokkos::fence();
    forces_current_ = false;
}

void MembraneSL::publish_force()
{
    // The force the membrane exerts on the fluid in an immersed-boundary coupling: internal + load
    // + contact (N -> lattice units).
    const auto f = f_, F = mesh_.f, fc = fc_;
    const bool contact = fc_.extent(0) > 0;
    const double s = 1.0 / fscale_;
    Kokkos::parallel_for("membrane_sl::publish_force", Kokkos::RangePolicy<ExecSpace>(0, cells_.nv), KOKKOS_LAMBDA(const int i) {
        for (int k = 0; k < 3; ++k) F(i, k) = (f(i, k) + (contact ? fc(i, k) : 0.0)) * s;
    });
    Kokkos::fence();
}

void MembraneSL::advect(double h)
{
    const auto x = x_, v = v_;
    const auto u = mesh_.u_fluid;
    const double vs = dx_ / dt_; // dx/dt -> m/s
    Kokkos::parallel_for("membrane_sl::advect", Kokkos::RangePolicy<ExecSpace>(0, cells_.nv), KOKKOS_LAMBDA(const int i) {
        for (int k = 0; k < 3; ++k) {
            v(i, k) = u(i, k) * vs;
            x(i, k) += h * v(i, k);
        }
    });
    Kokkos::fence();
    forces_current_ = false;
}

void MembraneSL::gather_contact(const StepInfo&)
{
    if (contact_.empty()) return;
    Kokkos::deep_copy(fc_, 0.0);
    Kokkos::deep_copy(kc_, 0.0);
    Kokkos::deep_copy(x0_, x_); // where the contact was evaluated (this step's positions)
    double w2 = 0.0;
    for (const EntityForces* e : contact_) {
        const bool hasK = e->K.extent(0) > 0;
        // Lattice units on the seam (m_u dx/dt^2, m_u/dt^2) to SI (N, N/m).
        for (int i = 0; i < cells_.nv; ++i) { // host, vertex order: bitwise across threads
            for (int k = 0; k < 3; ++k) fc_(i, k) += e->f(i, k) * fscale_;
            if (hasK)
                for (int k = 0; k < 6; ++k) kc_(i, k) += e->K(i, k) * kscale_;
        }
    }
    // For information: the contact frequency an explicit update would have to resolve.
    for (int i = 0; i < cells_.nv; ++i) w2 = std::max(w2, (kc_(i, 0) + kc_(i, 1) + kc_(i, 2)) * inv_mass_(i));
    contact_omega_ = std::max(contact_omega_, std::sqrt(w2));
}

int MembraneSL::inner_steps(double h)
{
    if (stability_ == "unchecked") return 1;
    // Stretched links stiffen (the WLC diverges at l_m), compressed ones too (POW ~ 1/l^(m+1)):
    // scale the in-plane part of omega_max^2 by the stiffness ratio of the most extended or most
    // compressed link (an upper estimate; the other terms keep their omega^2), from the last forces.
    const double r = std::max(link_stiffness_ratio(stats_.max_extension, mod_.x0, mod_.m),
                              link_stiffness_ratio(stats_.min_extension, mod_.x0, mod_.m));
    const double w2 = omega_max_ * omega_max_ + omega_in_plane_ * omega_in_plane_ * (r - 1.0);
    const double limit = safety_ * stable_time_step(integrator_, std::sqrt(w2), gamma_);
    if (h <= limit) return 1;
    if (stability_ == "refuse")
        throw Error(log::fmt("module '", name(), "': stretched links (l/l_m = ", stats_.max_extension,
                             ") lowered the stable step to ", limit, " s, below the step ", h,
                             " s (stability: refuse); lower time.dt or use stability: substep"));
    const double n = std::ceil(h / limit * (1.0 + 1e-12));
    if (n > 1000.0)
        throw Error(log::fmt("module '", name(), "': links at l/l_m = ", stats_.min_extension, " .. ",
                             stats_.max_extension, " would need ", n, " inner sub-steps of ", h,
                             " s; the state is too far from the reference (lower time.dt or the perturbation)"));
    return int(n);
}

void MembraneSL::advance(long n, double dt)
{
    const int subs = (stability_ == "substep" && dt > dt_bound_) ? int(std::ceil(dt / dt_bound_ * (1.0 + 1e-12))) : 1;
    if (stability_ == "refuse" && dt > dt_bound_)
        throw Error(log::fmt("module '", name(), "': dt = ", dt, " s is above the stable step ", dt_bound_, " s"));
    for (long s = 0; s < n; ++s) {
        run(Phase::Forces, {s, s * dt, dt, 0, subs});
        for (int k = 0; k < subs; ++k) run(Phase::Integrate, {s, s * dt, dt, k, subs});
    }
}

TriMesh MembraneSL::cell_mesh(int c) const
{
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x_);
    return cell_mesh_um(cells_, hx, c);
}

std::pair<double, double> MembraneSL::diameters(int c) const
{
    // Axial: extent along the load axis; transverse: the larger in-plane extent across it (the
    // generated disc lies in x-y, so with a load along x this is the y extent).
    const int t = axis_ == 0 ? 1 : 0;
    double amin = 1e300, amax = -1e300, tmin = 1e300, tmax = -1e300;
    for (int v = cells_.vert_off[c]; v < cells_.vert_off[c + 1]; ++v) {
        amin = std::min(amin, x_(v, axis_));
        amax = std::max(amax, x_(v, axis_));
        tmin = std::min(tmin, x_(v, t));
        tmax = std::max(tmax, x_(v, t));
    }
    return {amax - amin, tmax - tmin};
}

std::pair<double, double> MembraneSL::area_volume_errors()
{
    cell_area_volume(cells_, *work_, x_);
    Kokkos::fence();
    double ea = 0.0, ev = 0.0;
    for (int c = 0; c < cells_.ncells; ++c) {
        ea = std::max(ea, std::abs(work_->cell_area(c) / cells_.A0_cell(c) - 1.0));
        ev = std::max(ev, std::abs(work_->cell_vol(c) / cells_.V0_cell(c) - 1.0));
    }
    return {ea, ev};
}

std::vector<std::array<double, 3>> MembraneSL::centroids() const
{
    Kokkos::fence();
    std::vector<std::array<double, 3>> m(cells_.ncells, {0.0, 0.0, 0.0});
    for (int c = 0; c < cells_.ncells; ++c) { // host, vertex order: the same bits on every rank
        const int v0 = cells_.vert_off[c], v1 = cells_.vert_off[c + 1];
        for (int v = v0; v < v1; ++v)
            for (int k = 0; k < 3; ++k) m[c][k] += x_(v, k);
        for (double& q : m[c]) q /= double(v1 - v0);
    }
    return m;
}

double MembraneSL::reach() const
{
    const auto m = centroids();
    double r = 0.0;
    for (int c = 0; c < cells_.ncells; ++c)
        for (int v = cells_.vert_off[c]; v < cells_.vert_off[c + 1]; ++v)
            r = std::max(r, std::hypot(x_(v, 0) - m[c][0], x_(v, 1) - m[c][1], x_(v, 2) - m[c][2]));
    return r;
}

long MembraneSL::count_owner_changes()
{
    // The rank whose slab holds a cell's centroid (the owner distributed cells would have, #15):
    // plane floor((x - origin) / dx), wrapped on the periodic flow axis.
    const auto m = centroids();
    long changes = 0;
    owner_.resize(cells_.ncells, -1);
    for (int c = 0; c < cells_.ncells; ++c) {
        const long nx = slabs_.nx_global();
        long i = long(std::floor((m[c][0] - origin_[0]) / dx_)) % nx;
        if (i < 0) i += nx;
        const int o = slabs_.owner(i);
        if (owner_[c] >= 0 && owner_[c] != o) ++changes;
        owner_[c] = o;
    }
    return changes;
}

double MembraneSL::reach_reference() const
{
    double r = 0.0;
    for (const TriMesh& mesh : meshes_um_) {
        double m[3] = {0, 0, 0};
        for (const auto& p : mesh.x)
            for (int k = 0; k < 3; ++k) m[k] += p[k];
        for (double& q : m) q /= double(mesh.nv());
        for (const auto& p : mesh.x) r = std::max(r, std::hypot(p[0] - m[0], p[1] - m[1], p[2] - m[2]));
    }
    return r * 1e-6;
}

void MembraneSL::diagnostics(std::vector<std::pair<std::string, double>>& values, std::vector<std::string>& units)
{
    const auto [ea, ev] = area_volume_errors();
    const Energy E = compute_energy(cells_, mod_, *work_, AllTerms, x_);
    double ke = 0.0;
    for (int c = 0; c < cells_.ncells; ++c)
        for (int v = cells_.vert_off[c]; v < cells_.vert_off[c + 1]; ++v)
            ke += 0.5 * mass_[c] * (v_(v, 0) * v_(v, 0) + v_(v, 1) * v_(v, 1) + v_(v, 2) * v_(v, 2));
    const auto [da, dt] = diameters(0);
    const std::string m = name();
    values.push_back({m + ".area_error", ea});
    units.push_back("1");
    values.push_back({m + ".volume_error", ev});
    units.push_back("1");
    values.push_back({m + ".max_link_extension", stats_.max_extension});
    units.push_back("1");
    values.push_back({m + ".energy", E.total()});
    units.push_back("J");
    values.push_back({m + ".kinetic_energy", ke});
    units.push_back("J");
    values.push_back({m + ".diameter_axial", da});
    units.push_back("m");
    values.push_back({m + ".diameter_transverse", dt});
    units.push_back("m");
    // Mean vertex velocity along the flow axis, all cells (m/s): a cell's speed beside the fluid's
    // mean velocity (fluid.flow_rate / cross-section) gives the tube's velocity ratio.
    double vx = 0.0;
    for (int v = 0; v < cells_.nv; ++v) vx += v_(v, 0);
    values.push_back({m + ".velocity_x", cells_.nv ? vx / cells_.nv : 0.0});
    units.push_back("m/s");
    values.push_back({m + ".inner_substeps", double(max_inner_)});
    units.push_back("1");
    values.push_back({m + ".reach_max", reach()}); // largest vertex distance from its cell's centroid
    units.push_back("m");
    // Cells whose centroid moved to another rank's slab since the start of the run, counted at each
    // sample: the migrations that distributed cells would make (0 on one rank by construction).
    owner_changes_ += count_owner_changes();
    values.push_back({m + ".owner_changes", double(owner_changes_)});
    units.push_back("1");
    if (interval_ > 1) {
        values.push_back({m + ".publish_lag_max", lag_max_}); // update_interval: dx
        units.push_back("dx");
    }
}

void MembraneSL::write_output(OutputWriter& out, const StepInfo& step)
{
    if (!params_.boolean("write_meshes")) return;
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank != 0) return; // serial output from rank 0 until cells are distributed
    write_mesh_output(out.dir(), name(), step.step, step.time, cells_, x_, v_, f_, written_, written_times_);
    out.add_grid(written_.back()); // beside the fluid in the scene XDMF (docs/output.md)
}

void MembraneSL::report(Report& r) const
{
    const std::string m = name();
    r.add(m, "cells", cells_.ncells);
    r.add(m, "vertices_per_cell", quality_.nv);
    r.add(m, "triangles_per_cell", quality_.nt);
    r.add(m, "mesh_area", quality_.area * 1e-12, "m^2", "reference area of one cell (the mesh's own)");
    r.add(m, "mesh_volume", quality_.volume * 1e-18, "m^3", "reference volume of one cell");
    r.add(m, "mesh_area_deficit", 1.0 - quality_.area / 134.1, "", "vs Evans-Fung 134.1 um^2 (generated meshes)");
    r.add(m, "mesh_volume_deficit", 1.0 - quality_.volume / 94.1, "", "vs Evans-Fung 94.1 um^3");
    r.add(m, "edge_min", quality_.edge_min * 1e-6, "m");
    r.add(m, "edge_mean", quality_.edge_mean * 1e-6, "m");
    r.add(m, "edge_max", quality_.edge_max * 1e-6, "m");
    r.add(m, "edge_cv", quality_.edge_cv, "", "std/mean of the edge lengths");
    r.add(m, "angle_min", quality_.angle_min_deg, "deg", "smallest triangle angle");
    r.add(m, "angle_max", quality_.angle_max_deg, "deg", "largest triangle angle");
    r.add(m, "valence_min", quality_.valence_min);
    r.add(m, "valence_max", quality_.valence_max);
    r.add(m, "shear_modulus", mu0_, "N/m", "mu0");
    r.add(m, "ks", mod_.ks, "N", "kT/p");
    r.add(m, "persistence_length", k_boltzmann * 310.0 / mod_.ks, "m", "p at 310 K");
    r.add(m, "l0_effective", 2.0 * std::sqrt(3.0) * cells_.sum_A0 / cells_.sum_l0, "m",
          "2 sqrt(3) A / sum l0,i: the l0 of the mu0 formula");
    r.add(m, "kp_mean_link", pow_coefficient(mod_.ks, mod_.x0, mod_.m, cells_.mean_l0), "N m^m",
          "k_p of a link of mean length");
    r.add(m, "x0", mod_.x0);
    r.add(m, "pow_exponent", mod_.m);
    r.add(m, "kb", mod_.kb, "J", "dihedral constant 2 k_c/sqrt(3)");
    if (mod_.theta0_reference) {
        auto h0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), work_->theta0);
        double s = 0.0;
        for (int d = 0; d < cells_.nd; ++d) s += h0(d);
        r.add(m, "theta0", cells_.nd ? s / cells_.nd * 180.0 / pi : 0.0, "deg",
              "mean of the per-edge reference angles (theta0: reference)");
    } else {
        r.add(m, "theta0", mod_.theta0 * 180.0 / pi, "deg", "spontaneous dihedral angle");
    }
    r.add(m, "ka", mod_.ka, "N/m", "global area");
    r.add(m, "kd", mod_.kd, "N/m", "local area");
    r.add(m, "kv", mod_.kv, "Pa", "global volume");
    const double K = 2.0 * mu0_ + mod_.ka + mod_.kd;
    r.add(m, "area_compression_modulus", K, "N/m", "K = 2 mu0 + k_a + k_d");
    r.add(m, "young_modulus", 4.0 * K * mu0_ / (K + mu0_), "N/m", "Y = 4 K mu0/(K + mu0)");
    r.add(m, "vertex_mass", mass_[0], "kg", "M = cell mass / Nv");
    // A fluid coupler replaces the drag (detect_coupling, at the first step; info sees the coupler's slot).
    const bool fluid = !coupling_checked_ && fluid_coupled();
    const double zeta = fluid ? 0.0 : zeta_, gamma = fluid ? 0.0 : gamma_;
    r.add(m, "drag", zeta, "N s/m", fluid || coupling_ != Coupling::None ? "per vertex; 0: the fluid replaces it" : "per vertex");
    r.add(m, "drag_rate", gamma, "1/s", "drag / M");
    for (const auto& [t, w] : omega_terms_) r.add(m, "omega_" + t, w, "1/s", "largest frequency of this term alone");
    std::string stiffest;
    double wmax = -1.0;
    for (const auto& [t, w] : omega_terms_)
        if (w > wmax) { wmax = w; stiffest = t; }
    r.text(m, "stiffest_term", stiffest);
    r.add(m, "omega_max", omega_max_, "1/s", "all terms, all cells (power iteration; the larger of reference and start)");
    if (omega_start_ > 0) r.add(m, "omega_max_start", omega_start_, "1/s", "at the perturbed start");
    r.add(m, "dt_linear_limit", fluid ? stable_time_step(integrator_, omega_max_, 0.0) : dt_linear_, "s",
          "linear stability limit with the drag (none once a fluid coupler replaces it), reference state");
    r.add(m, "dt_stable", fluid ? dt_bound_free_ : dt_bound_, "s", "stability_safety x the linear limit: the bound sub-stepping uses");
    r.text(m, "integrator", integrator_ == Integrator::SymplecticEuler ? "symplectic_euler" : "velocity_verlet");
    r.text(m, "stability", stability_);
    if (setup_done_) r.add(m, "substeps", substeps(), "", "Integrate sub-steps per step");
    r.add(m, "update_interval", interval_, "", "positions published to couplers and contact every k steps");
    r.add(m, "reach_reference", reach_reference(), "m",
          "largest vertex distance from its cell's centroid, undeformed (series: reach_max, deformed)");
    if (placement_ != "given") r.text(m, "placement", placement_);
    if (tube_.radius > 0.0 && placement_ != "given") {
        auto V0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cells_.V0_cell);
        double v = 0.0;
        for (int c = 0; c < cells_.ncells; ++c) v += (V0c_base_.empty() ? V0(c) : V0c_base_[c]) * 1e18;
        r.add(m, "tube_hematocrit", v / tube_.volume(), "", "cells x reference volume / lumen (pi R^2 L)");
    }
    if (placement_ == "random") {
        r.add(m, "hematocrit_target", hematocrit_target_, "", "cells.hematocrit");
        r.add(m, "insert_attempts", double(insert_attempts_), "", "random insertion trials, all cells");
        r.add(m, "insert_sphere_fraction", sphere_fraction_, "", "shrunken bounding spheres / lumen");
        r.add(m, "growth_from", growth_from_, "", "initial linear scale");
        r.add(m, "growth_steps", double(growth_steps_));
    }
    r.add(m, "load_per_side", load_, "N");
    r.add(m, "loaded_vertices_per_side", double(loaded_.size()) / (2.0 * cells_.ncells));
}

double MembraneSL::memory_bytes() const
{
    const double nv = cells_.nv, nl = cells_.nl, nt = cells_.nt, nd = cells_.nd;
    return nv * (6 * 3 * 8.0 + 8 + 3 * 4 * 6) + nl * (2 * 4 + 4 * 8 + 3 * 8) + nt * (3 * 4 + 4 + 8 * 4 + 9 * 8) +
           nd * (4 * 4 + 8 * 3 + 12 * 8);
}

void MembraneSL::write_checkpoint(CheckpointWriter& w)
{
    // Cells are replicated on every rank for now: rank 0 writes them all.
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    const long nv = cells_.nv, mine = rank == 0 ? nv : 0;
    w.attribute(name(), "steps", double(steps_));
    w.attribute(name(), "cells", double(cells_.ncells));
    w.attribute(name(), "vertices", double(nv));
    // The migration count so far, and each cell's owner at the last sample when the next run has
    // the same ranks (another split starts the owners afresh: no spurious change at its first sample).
    w.attribute(name(), "owner_changes", double(owner_changes_));
    w.attribute(name(), "owner_ranks", double(ranks_));
    std::vector<double> owner(cells_.ncells, -1.0);
    for (std::size_t c = 0; c < owner_.size() && c < owner.size(); ++c) owner[c] = owner_[c];
    w.slab(name(), "owner", owner.data(), {long(cells_.ncells)}, {0}, {rank == 0 ? long(cells_.ncells) : 0});
    Kokkos::fence();
    w.slab(name(), "position", x_.data(), {nv, 3}, {0, 0}, {mine, 3});
    w.slab(name(), "velocity", v_.data(), {nv, 3}, {0, 0}, {mine, 3});
    w.slab(name(), "reference_position", x_ref_.data(), {nv, 3}, {0, 0}, {mine, 3});
    if (interval_ > 1) {
        // update_interval: the published positions (lattice units) of the last k-th step, so that
        // a restart between two publications continues bit for bit
        w.attribute(name(), "update_interval", double(interval_));
        w.attribute(name(), "publish_lag_max", lag_max_); // a maximum over the whole run (series)
        Kokkos::fence();
        auto X = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), mesh_.x);
        w.slab(name(), "published_position", X.data(), {nv, 3}, {0, 0}, {mine, 3});
    }
}

void MembraneSL::read_checkpoint(const CheckpointReader& r)
{
    if (!r.has(name(), "position"))
        throw Error("checkpoint '" + r.path() + "' has no membrane state of module '" + name() + "'");
    const long nv = cells_.nv;
    if (long(r.attribute_real(name(), "vertices")) != nv || long(r.attribute_real(name(), "cells")) != cells_.ncells)
        throw Error(log::fmt("checkpoint '", r.path(), "' holds ", long(r.attribute_real(name(), "cells")), " cells of ",
                             long(r.attribute_real(name(), "vertices")), " vertices for '", name(),
                             "'; the deck makes ", cells_.ncells, " cells of ", nv, " vertices"));
    // The reference geometry comes from the deck (generator or file): it must be the checkpoint's, bit for bit.
    Positions ref("membrane_sl::ref_read", nv);
    r.slab(name(), "reference_position", ref.data(), {nv, 3}, {0, 0}, {nv, 3});
    if (std::memcmp(ref.data(), x_ref_.data(), sizeof(double) * 3 * nv) != 0)
        throw Error("checkpoint '" + r.path() + "': the reference mesh of '" + name() +
                    "' differs from the one this deck builds (another mesh, generator or cell layout)");
    r.slab(name(), "position", x_.data(), {nv, 3}, {0, 0}, {nv, 3});
    r.slab(name(), "velocity", v_.data(), {nv, 3}, {0, 0}, {nv, 3});
    steps_ = long(r.attribute_real(name(), "steps"));
    forces_current_ = false; // recomputed from the restored positions: the same bits as before
    owner_.assign(cells_.ncells, -1); // set-up sampled the deck's start, not this state
    owner_changes_ = 0;
    if (r.has(name(), "owner_changes")) {
        owner_changes_ = long(r.attribute_real(name(), "owner_changes"));
        if (long(r.attribute_real(name(), "owner_ranks")) == ranks_) {
            std::vector<double> owner(cells_.ncells);
            r.slab(name(), "owner", owner.data(), {long(cells_.ncells)}, {0}, {long(cells_.ncells)});
            for (int c = 0; c < cells_.ncells; ++c) owner_[c] = int(owner[c]);
        }
    }
    if (interval_ > 1) {
        if (!r.has(name(), "published_position") || long(r.attribute_real(name(), "update_interval")) != interval_)
            throw Error(log::fmt("checkpoint '", r.path(), "' was not written with update_interval ", interval_,
                                 " for '", name(), "': restart with the interval it was written with"));
        // The run's largest lag so far (checkpoints before 2026-12-18 lack it: it starts again).
        lag_max_ = r.has(name(), "publish_lag_max") ? r.attribute_real(name(), "publish_lag_max") : 0.0;
        refresh_mesh(true);
        // (control: without this read the continuation differs from the uninterrupted run)
        auto X = Kokkos::create_mirror_view(mesh_.x);
        r.slab(name(), "published_position", X.data(), {nv, 3}, {0, 0}, {nv, 3});
        Kokkos::deep_copy(mesh_.x, X);
        return;
    }
    refresh_mesh();
}

std::uint64_t MembraneSL::state_hash()
{
    Fnv1a h;
    h.add(std::uint64_t(steps_));
    for (const Positions& a : {x_, v_})
        for (int i = 0; i < cells_.nv; ++i)
            for (int k = 0; k < 3; ++k) h.add_bits(a(i, k));
    return h.value();
}

} // namespace hemoscale::membrane_sl

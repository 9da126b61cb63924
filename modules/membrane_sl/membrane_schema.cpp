// hemoscale — modules/membrane_sl/membrane_schema.cpp
/// \file
/// \brief The membrane_sl module's deck schema: every key, its unit, default and bound.
#include "membrane_sl.hpp"

#include "core/units.hpp"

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

} // namespace hemoscale::membrane_sl

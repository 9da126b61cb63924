// hemoscale — modules/membrane_sl/membrane_io.cpp
/// \file
/// \brief What the membrane module tells: its series diagnostics, its output, its report, its
/// checkpoint and restart, its state hash.
#include "membrane_sl.hpp"

#include "model.hpp"

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/log.hpp"
#include "core/output.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace hemoscale::membrane_sl {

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
    // The fastest vertex at the sample (m/s): beside the flow's speed (fluid.max_velocity), a vertex
    // kicked by a force the membrane cannot resolve shows here first (docs/contact.md).
    double vmax = 0.0;
    for (int v = 0; v < cells_.nv; ++v) {
        const double s2 = v_(v, 0) * v_(v, 0) + v_(v, 1) * v_(v, 1) + v_(v, 2) * v_(v, 2);
        if (!(s2 <= vmax)) vmax = s2; // NaN shows
    }
    values.push_back({m + ".vertex_speed_max", std::sqrt(vmax)});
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
    r.add(m, "omega_max", omega_max_, "1/s", "all terms (power iteration: cell 0 at the reference state, all cells at a perturbed start; the larger)");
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

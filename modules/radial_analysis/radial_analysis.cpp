// hemoscale — modules/radial_analysis/radial_analysis.cpp
#include "radial_analysis.hpp"
#include "equilibrium.hpp"

#include "radial_io.hpp"

#include "core/checkpoint.hpp"
#include "core/decomposition.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/log.hpp"
#include "core/output.hpp"
#include "core/registry.hpp"
#include "core/seams.hpp"

#include <Kokkos_Core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#ifndef HEMOSCALE_PLOT_RADIAL
#define HEMOSCALE_PLOT_RADIAL "tools/plot_radial.py"
#endif

namespace hemoscale {

void register_radial_analysis(Registry& r)
{
    r.add("radial_analysis",
          {"analysis",
           "Radial concentration C_n(r)/<C_n> (eqn:radcon), n(r)/N and radial diffusivity D_rr(r) (eqn:raddiff) of "
           "a particle module's particles in a tube, with block-average errors",
           &radial::RadialAnalysis::schema,
           [](const std::string& name, const Parameters& p, const Domain& d, const Physics&) {
               return std::make_unique<radial::RadialAnalysis>(name, p, d);
           }});
}

} // namespace hemoscale

namespace hemoscale::radial {

ParameterSchema RadialAnalysis::schema()
{
    ParameterSchema s("radial_analysis",
                      "The paper's radial number concentration (eqn:radcon, bins of R/bins) and moving-origin radial "
                      "diffusivity (eqn:raddiff) of `<particles>.points` in a tube, sampled during the run; HDF5 and "
                      "CSV results in the output folder (docs/analysis.md).");
    s.string("particles", "Name of the particle module (its `<name>.points`).").default_value("particles");
    s.quantity("interval", dim::time, "s",
               "Sampling interval, rounded to whole steps (`hemoscale info` prints the step count). Default: "
               "interval_steps = 1000, the paper's Delta t of 1000 lattice steps.")
        .group("interval")
        .min(0.0, false, "must be positive");
    s.integer("interval_steps", "Sampling interval in steps (instead of interval).")
        .group("interval")
        .min(1, true, "at least one step");
    s.integer("lag", "Delta t of the radial MSD in sampling intervals (paper: 1, Delta t = the sampling interval).")
        .default_value("1")
        .min(1, true)
        .max(100000, true, "at least one interval; at most 1e5, the samples of positions kept in memory");
    s.integer("bins", "Radial bins of width R/bins (paper: 10).").default_value("10").min(1, true)
        .max(10000, true, "at least one bin, at most 1e4");
    s.integer("blocks", "Blocks of the block-average error bars (each block must be much longer than the time over "
                        "which samples are correlated).")
        .default_value("10")
        .min(2, true)
        .max(100000, true, "an error bar needs at least two blocks; at most 1e5");
    s.quantity("average_from", dim::time, "s", "Averages (and D_rr) over samples at t >= this time (equilibrium window).")
        .default_value("0 s")
        .min(0.0, true, "cannot be negative");
    s.choice("equilibrium", {"off", "detect"},
             "detect: the averages cover the equilibrium window only, found as the paper does (Fig. evl: n(r)/N "
             "and D_rr(r) of every layer unchanged in time; modules/radial_analysis/equilibrium.hpp, docs/analysis.md), "
             "starting no earlier than average_from; the run prints when and on what evidence. off: t >= average_from.")
        .default_value("off");
    s.real("equilibrium_tolerance", "equilibrium: detect: the largest accepted change of a layer's n(r)/N over the "
                                    "window, as a fraction of 1/bins (0.05 with 10 bins: 0.5 % of the particles).")
        .default_value("0.05")
        .min(0.0, false, "a tolerance is positive")
        .max(1.0, true, "a change of more than the whole scale is no plateau");
    s.real("equilibrium_drr_tolerance", "equilibrium: detect: the largest accepted change of a layer's D_rr over the "
                                        "window, as a fraction of its mean (looser: a layer's D_rr per time origin "
                                        "averages over few particles; the paper's Fig. evl b varies by ~20 %).")
        .default_value("0.2")
        .min(0.0, false, "a tolerance is positive")
        .max(1.0, true, "a change of more than the whole mean is no plateau");
    s.boolean("plot", "Run tools/plot_radial.py at the end when python3 with matplotlib is present.").default_value("true");
    // Tube statistics of a run with cells (issue 16; docs/analysis.md, "Tube statistics").
    s.string("membrane", "Membrane module instance (its `<name>.mesh`, closed outward cells): local hematocrit phi(r), "
                         "tube and discharge hematocrit, cell-free layer delta_CFL and the margination ratio. "
                         "Without it: none of these.");
    s.string("fluid", "Fluid module instance (its `<name>.lattice`): axial velocity u(r), local shear rate, flow rate "
                      "and apparent viscosity (and, with `membrane`, the discharge hematocrit).");
    s.integer("phi_lines", "Lines parallel to the axis per bin width along y and z for phi(r) (spacing R/(bins "
                           "phi_lines)); the inside length of each is exact for the triangulated cells.")
        .default_value("4")
        .min(1, true)
        .max(1000, true, "at least one line per bin width; at most 1000");
    s.quantity("cfl_slice", dim::length, "um", "Axial slice width of the cell-free-layer edge (the tube is cut into "
                                               "round(L/cfl_slice) equal slices).")
        .default_value("1 um")
        .min(0.0, false, "must be positive");
    s.integer("cfl_sectors", "Angular sectors of the cell-free-layer edge.").default_value("12").min(1, true)
        .max(3600, true, "at least one sector, at most 3600");
    s.quantity("plasma_viscosity", dim::dynamic_viscosity, "cP",
               "The viscosity the apparent viscosity is relative to. Default: physics.viscosity (the plasma's).")
        .min(0.0, false, "must be positive");
    return s;
}

RadialAnalysis::RadialAnalysis(const std::string& name, const Parameters& p, const Domain& domain)
    : Module(name), params_(p), domain_(domain)
{
    if (domain.shape() != Shape::Tube)
        p.fail("particles", "the radial analysis needs a tube (domain.shape: tube); this scene is a " + domain.shape_name());
    particles_ = p.string("particles");
    lag_ = int(p.integer("lag"));
    bins_ = int(p.integer("bins"));
    blocks_ = int(p.integer("blocks"));
    average_from_ = p.real("average_from");
    plot_ = p.boolean("plot");
    detect_ = p.string("equilibrium") == "detect";
    tolerance_ = p.real("equilibrium_tolerance");
    drr_tolerance_ = p.real("equilibrium_drr_tolerance");
    if (p.given("interval_steps")) every_ = p.integer("interval_steps");
    if (p.given("membrane")) membrane_ = p.string("membrane");
    if (p.given("fluid")) fluid_ = p.string("fluid");
    phi_lines_ = int(p.integer("phi_lines"));
    cfl_sectors_ = int(p.integer("cfl_sectors"));
    cfl_slices_ = std::max(1, int(std::lround(domain.length() / p.real("cfl_slice"))));
    if (p.given("plasma_viscosity")) plasma_viscosity_ = p.real("plasma_viscosity");
}

RadialConfig RadialAnalysis::settings() const
{
    RadialConfig c;
    c.radius = domain_.tube_radius();
    c.length = domain_.length();
    c.bins = bins_;
    c.lag = lag_;
    c.blocks = blocks_;
    c.average_from = average_from_;
    c.detect_equilibrium = detect_;
    c.equilibrium_tolerance = tolerance_;
    c.equilibrium_drr_tolerance = drr_tolerance_;
    return c;
}

std::vector<FieldDecl> RadialAnalysis::needs() const
{
    std::vector<FieldDecl> n{{particles_ + ".points", "particles whose radial statistics are measured"}};
    if (!membrane_.empty()) n.push_back({membrane_ + ".mesh", "cells whose hematocrit and cell-free layer are measured"});
    if (!fluid_.empty()) n.push_back({fluid_ + ".lattice", "fluid velocity for u(r), the shear rate and the flow rate"});
    return n;
}

std::vector<FieldDecl> RadialAnalysis::provides() const
{
    if (fluid_.empty()) return {};
    // The fluid refreshes u every step only at listed nodes: every fluid node on the step before a
    // sample, none otherwise (so the analysis costs the fluid nothing between samples).
    return {{name() + ".velocity_nodes", "every fluid node on the step before a sample (u(r), flow rate)"}};
}

std::vector<Phase> RadialAnalysis::phases() const
{
    if (fluid_.empty()) return {Phase::Forces};
    return {Phase::Forces, Phase::Spread};
}

void RadialAnalysis::time_step_known(double dt)
{
    dt_ = dt;
    if (params_.given("interval")) {
        const double want = params_.real("interval");
        const double n = std::round(want / dt);
        if (n < 1.0)
            params_.fail("interval", log::fmt("the sampling interval (", want, " s) is shorter than the time step (", dt,
                                              " s); use at least one step"));
        if (n > 1e12) params_.fail("interval", "the sampling interval is more than 1e12 steps");
        every_ = long(n);
    }
}

void RadialAnalysis::setup(Context& ctx)
{
    comm_ = ctx.comm();
    MPI_Comm_rank(comm_, &rank_);
    if (!fluid_.empty()) ctx.fields().publish<NodeList*>(name() + ".velocity_nodes", &velocity_nodes_, name());
}

std::vector<Access> RadialAnalysis::access() const
{
    // Samples the positions at the start of a step, which the particles move in Integrate.
    std::vector<Access> a{Access::reads_lagged(Phase::Forces, particles_ + ".points:x")};
    // The cells move in Integrate and the fluid's fields are refreshed in Fluid: a sample at the
    // start of step s sees both after s steps.
    if (!membrane_.empty()) a.push_back(Access::reads_lagged(Phase::Forces, membrane_ + ".mesh:x"));
    if (!fluid_.empty()) {
        a.push_back(Access::reads_lagged(Phase::Forces, fluid_ + ".lattice"));
        a.push_back(Access::writes(Phase::Spread, name() + ".velocity_nodes"));
    }
    return a;
}

void RadialAnalysis::connect(Context& ctx)
{
    pf_ = ctx.fields().get<PointSet*>(particles_ + ".points");
    // D_B = kT / zeta (Stokes-Einstein) for the D_rr/D_B columns.
    const double zeta = ctx.units().to_si(pf_->zeta, Dimension{0, 1, -1, 0});
    diffusivity_ = zeta > 0 ? ctx.physics().kT() / zeta : 0.0;
    RadialConfig c = settings();
    c.count = pf_->n_global;
    c.diffusivity = diffusivity_;
    acc_ = std::make_unique<RadialAccumulator>(c);
    if (membrane_.empty() && fluid_.empty()) return;

    TubeConfig t;
    t.radius = c.radius;
    t.length = c.length;
    t.bins = bins_;
    t.blocks = blocks_;
    t.lag = lag_;
    t.average_from = average_from_;
    t.viscosity = plasma_viscosity_ > 0 ? plasma_viscosity_ : ctx.physics().viscosity;
    t.mesh = !membrane_.empty();
    t.fluid = !fluid_.empty();
    vel_unit_ = ctx.units().to_si(1.0, dim::velocity);
    if (t.mesh) {
        mesh_ = ctx.fields().get<SurfaceMesh*>(membrane_ + ".mesh");
        if (mesh_->distributed)
            throw Error("module '" + name() + "': the cells of '" + membrane_ +
                        "' are distributed over the ranks; the tube statistics need every cell on every rank "
                        "(replicated cells) for now: run the membrane replicated or drop `membrane:` here");
        if (mesh_->ncells < 1)
            throw Error("module '" + name() + "': membrane '" + membrane_ + "' has no cells; drop `membrane:` here");
        lines_ = std::make_unique<HematocritLines>(c.radius, bins_, phi_lines_);
    }
    if (t.fluid) {
        lattice_ = ctx.fields().get<LatticeFields*>(fluid_ + ".lattice");
        t.pressure_gradient = ctx.units().to_si(lattice_->body_force[0], dim::pressure_gradient);
        const LatticeLayout& lay = lattice_->layout;
        const auto o = domain_.origin();
        fluid_bins_ = FluidBins(c.radius, bins_, lay.n, o[1], o[2], domain_.dx(), [&](long n) { return lay.solid(n) != 0; });
        const std::vector<long> fluid = fluid_bins_.fluid_nodes();
        fluid_nodes_ = Kokkos::View<long*>("radial_analysis::fluid_nodes", fluid.size());
        auto h = Kokkos::create_mirror_view(fluid_nodes_);
        for (std::size_t q = 0; q < fluid.size(); ++q) h(q) = fluid[q];
        Kokkos::deep_copy(fluid_nodes_, h);
        bin_nodes_.assign(bins_, 0);
        MPI_Allreduce(fluid_bins_.nodes_per_bin().data(), bin_nodes_.data(), bins_, MPI_LONG, MPI_SUM,
                      comm_); // integers: exact
        for (int b = 0; b < bins_; ++b)
            if (bin_nodes_[b] == 0)
                throw Error(log::fmt("module '", name(), "': radial bin ", b, " holds no fluid node (", bins_,
                                     " bins of ", c.radius / bins_, " m at dx = ", domain_.dx(), " m); use fewer bins"));
        velocity_nodes_.nodes = fluid_nodes_;
        velocity_nodes_.n = 0;
    }
    t.particles = true;
    tube_ = std::make_unique<TubeAccumulator>(t);
}

void RadialAnalysis::sample_fluid(const StepInfo& step, TubeSample& s)
{
    const LatticeFields& lf = *lattice_;
    if (lf.step != step.step)
        throw Error(log::fmt("module '", name(), "': the fluid's velocity field belongs to step ", lf.step,
                             ", the sample to step ", step.step, " (the fluid did not refresh it at the listed nodes)"));
    const LatticeLayout& lay = lf.layout;
    const auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), lf.u);
    // Per owned plane and bin, the sum of u_x in a fixed (k, j) order; rank 0 gathers the planes by
    // global index and sums them in plane order: the same bits for any rank or thread count, and
    // the sums `hemoscale analyze` forms from the fields snapshots (FluidBins, fluid_sample).
    const int nb = bins_;
    const std::vector<double> sums = fluid_bins_.plane_sums([&](long n) { return u(n, 0); });
    std::vector<double> rows;
    rows.reserve(std::size_t(lay.n[0]) * (nb + 1));
    for (long i = 0; i < lay.n[0]; ++i) {
        rows.push_back(double(lay.x_offset + i));
        rows.insert(rows.end(), sums.begin() + i * nb, sums.begin() + (i + 1) * nb);
    }
    const std::vector<double> all = gather_by_id(comm_, rows, nb + 1, false);
    if (rank_ != 0) return;
    std::vector<double> planes;
    planes.reserve(all.size() / (nb + 1) * nb);
    for (std::size_t r = 0; r + nb < all.size(); r += nb + 1)
        planes.insert(planes.end(), all.begin() + r + 1, all.begin() + r + 1 + nb);
    fluid_sample(planes, bin_nodes_, vel_unit_, domain_.dx(), domain_.length(), s);
}

void RadialAnalysis::sample_mesh(TubeSample& s)
{
    const SurfaceMesh& m = *mesh_;
    const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.x);
    const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.v);
    const auto tri = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), m.tri);
    HostMesh h;
    const auto o = domain_.origin();
    const double dx = domain_.dx();
    h.x.resize(3 * m.nv);
    h.v.resize(3 * m.nv);
    for (long i = 0; i < m.nv; ++i)
        for (int d = 0; d < 3; ++d) {
            h.x[3 * i + d] = o[d] + x(i, d) * dx; // unwrapped, as the membrane publishes them
            h.v[3 * i + d] = v.extent(0) ? v(i, d) * vel_unit_ : 0.0;
        }
    h.tri.resize(3 * m.nt);
    for (long t = 0; t < m.nt; ++t)
        for (int d = 0; d < 3; ++d) h.tri[3 * t + d] = tri(t, d);
    h.vert_off = m.vert_off;
    h.tri_off = m.tri_off;
    const MeshSample ms = mesh_sample(h, *lines_, domain_.tube_radius(), domain_.length(), cfl_slices_, cfl_sectors_);
    s.phi = ms.phi;
    s.phi_lumen = ms.phi_lumen;
    s.hematocrit_tube = ms.hematocrit_tube;
    s.cell_flux = ms.cell_flux;
    s.cfl = ms.cfl;
}

void RadialAnalysis::sample(const StepInfo& step)
{
    // Gather (id, y, z) in metres to rank 0, placed by global id.
    const PointSet& pf = *pf_;
    const auto x = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), pf.x);
    const auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), pf.id);
    const auto o = domain_.origin();
    const double dx = domain_.dx();
    const long N = pf.n_global;
    std::vector<double> yz;
    if (!pf.distributed) {
        if (rank_ == 0) {
            yz.assign(2 * N, 0.0);
            for (long i = 0; i < pf.n; ++i) {
                yz[2 * id(i)] = o[1] + x(i, 1) * dx;
                yz[2 * id(i) + 1] = o[2] + x(i, 2) * dx;
            }
        }
    } else {
        std::vector<double> mine(3 * pf.n);
        for (long i = 0; i < pf.n; ++i) {
            mine[3 * i] = double(id(i)); // ids < 2^53: exact in a double
            mine[3 * i + 1] = o[1] + x(i, 1) * dx;
            mine[3 * i + 2] = o[2] + x(i, 2) * dx;
        }
        const std::vector<double> all = gather_by_id(comm_, mine, 3, false); // on rank 0, by id
        if (rank_ == 0) {
            if (long(all.size()) != 3 * N)
                throw Error(log::fmt("radial analysis: gathered ", all.size() / 3, " particles from the ranks, the scene has ", N));
            yz.assign(2 * N, 0.0);
            std::vector<char> seen(N, 0);
            for (long k = 0; k < N; ++k) {
                const long i = long(all[3 * k]);
                if (i < 0 || i >= N || seen[i]) throw Error(log::fmt("radial analysis: particle id ", i, " is missing or held twice"));
                seen[i] = 1;
                yz[2 * i] = all[3 * k + 1];
                yz[2 * i + 1] = all[3 * k + 2];
            }
        }
    }
    std::string err;
    TubeSample ts;
    if (tube_) {
        try {
            if (!fluid_.empty()) sample_fluid(step, ts); // collective
        } catch (const Error& e) {
            err = e.what();
        }
    }
    if (rank_ == 0) {
        try {
            acc_->add(step.time, yz);
            if (tube_ && err.empty()) {
                if (mesh_) sample_mesh(ts);
                ts.particle_r.resize(N);
                for (long i = 0; i < N; ++i) ts.particle_r[i] = std::hypot(yz[2 * i], yz[2 * i + 1]);
                tube_->add(step.time, ts);
            }
        } catch (const Error& e) {
            if (err.empty()) err = e.what();
        }
    }
    // Every rank stops with the same error.
    int len = int(err.size());
    MPI_Bcast(&len, 1, MPI_INT, 0, comm_);
    if (len > 0) {
        err.resize(len);
        MPI_Bcast(err.data(), len, MPI_CHAR, 0, comm_);
        throw Error(err);
    }
    last_sampled_ = step.step;
}

void RadialAnalysis::run(Phase phase, const StepInfo& step)
{
    if (phase == Phase::Spread && step.substep == 0 && !fluid_.empty()) {
        // The fluid refreshes u after this step's Fluid phase, which the sample of step + 1 reads.
        const long want = (step.step + 1) % every_ == 0 ? long(fluid_nodes_.extent(0)) : 0;
        if (velocity_nodes_.n != want) {
            velocity_nodes_.n = want;
            ++velocity_nodes_.version;
        }
        return;
    }
    if (phase != Phase::Forces || step.substep != 0) return;
    if (step.step % every_ == 0 && step.step != last_sampled_) sample(step);
}

std::uint64_t RadialAnalysis::state_hash()
{
    if (rank_ != 0) return 0;
    if (!tube_) return acc_->hash(); // particle-only: the hash as before the tube statistics
    Fnv1a h(acc_->hash());
    h.add(tube_->hash());
    return h.value();
}

namespace {
// One accumulator's named arrays into a checkpoint group: rank 0 holds them (others write an
// empty block); each array's length is an attribute so the reader can size it first.
void write_state(CheckpointWriter& w, const std::string& group, const std::string& prefix,
                 const RadialAccumulator::State& s, int rank, MPI_Comm comm)
{
    for (const auto& e : s) {
        double n = double(e.second.size());
        MPI_Bcast(&n, 1, MPI_DOUBLE, 0, comm);
        w.attribute(group, prefix + e.first + "_size", n);
        if (n > 0) w.slab(group, prefix + e.first, e.second.data(), {long(n)}, {0}, {rank == 0 ? long(n) : 0});
    }
}
RadialAccumulator::State read_state(const CheckpointReader& r, const std::string& group, const std::string& prefix,
                                    const RadialAccumulator::State& names, int rank)
{
    RadialAccumulator::State s;
    for (const auto& e : names) {
        if (!r.has(group, prefix + e.first + "_size"))
            throw Error("module '" + group + "': the checkpoint '" + r.path() + "' holds no accumulated samples '" +
                        prefix + e.first + "' (written by a run without them); restart without this module's new keys");
        const long n = long(r.attribute_real(group, prefix + e.first + "_size"));
        std::vector<double> v(rank == 0 ? n : 0);
        if (n > 0) r.slab(group, prefix + e.first, v.data(), {n}, {0}, {rank == 0 ? n : 0});
        s.push_back({e.first, std::move(v)});
    }
    return s;
}
} // namespace

void RadialAnalysis::write_checkpoint(CheckpointWriter& w)
{
    const RadialAccumulator::State empty_radial = RadialAccumulator(acc_->config()).state();
    write_state(w, name(), "radial_", rank_ == 0 ? acc_->state() : empty_radial, rank_, comm_);
    if (tube_) write_state(w, name(), "tube_", rank_ == 0 ? tube_->state() : TubeAccumulator(tube_->config()).state(), rank_, comm_);
    w.attribute(name(), "last_sampled", double(last_sampled_));
}

void RadialAnalysis::read_checkpoint(const CheckpointReader& r)
{
    if (!r.has(name(), "last_sampled")) return; // a checkpoint of a run before the analysis kept its samples
    const auto s = read_state(r, name(), "radial_", acc_->state(), rank_);
    if (rank_ == 0) acc_->restore(s);
    if (tube_) {
        const auto t = read_state(r, name(), "tube_", tube_->state(), rank_);
        if (rank_ == 0) tube_->restore(t);
    }
    last_sampled_ = long(r.attribute_real(name(), "last_sampled"));
}

void RadialAnalysis::report(Report& r) const
{
    const std::string& m = name();
    r.add(m, "interval_steps", double(every_), "", "sampling interval in steps");
    if (dt_ > 0) {
        r.add(m, "interval", every_ * dt_, "s", "sampling interval");
        r.add(m, "msd_dt", lag_ * every_ * dt_, "s", "Delta t of the radial MSD (eqn:raddiff)");
    }
    r.add(m, "bin_width", domain_.tube_radius() / bins_, "m", "R / bins (eqn:radcon)");
    if (diffusivity_ > 0) r.add(m, "diffusivity_brownian", diffusivity_, "m^2/s", "D_B = kT/(3 pi mu d_p)");
}

std::vector<std::string> RadialAnalysis::write(const std::string& dir) const
{
    if (rank_ != 0) return {};
    std::string note = log::fmt("in-run samples of '", particles_, "' every ", every_, " steps");
    if (detect_) {
        evidence_ = apply_equilibrium(*acc_).evidence;
        note += "; " + evidence_;
    }
    auto files = write_results(dir, name() + "_analysis", acc_->results(), note);
    if (tube_) {
        tube_->set_average_from(acc_->config().average_from); // the same (equilibrium) window
        write_tube_results(files[0], tube_->results());
    }
    return files;
}

void RadialAnalysis::write_output(OutputWriter& out, const StepInfo& /*step*/)
{
    out_dir_ = out.dir();
    if (rank_ == 0 && acc_->samples() > 0) write(out.dir()); // interim results of a long run
}

void RadialAnalysis::finish(const StepInfo& step, const std::string& out_dir)
{
    if (step.step % every_ == 0 && step.step != last_sampled_) sample(step);
    if (rank_ != 0) return;
    const auto files = write(out_dir);
    std::string msg = log::fmt("radial analysis '", name(), "': ", acc_->samples(), " samples every ", every_,
                               " steps; results in ", files[0], ", ", files[2], " (averages), ", files[1],
                               " (profiles over time), ", files[3]);
    if (detect_) msg += "\n  " + evidence_;
    if (tube_) msg += tube_summary(tube_->results());
    if (acc_->samples() < lag_ + 1)
        msg += log::fmt("\n  (fewer than lag + 1 = ", lag_ + 1, " samples: no radial MSD; run longer or sample more often)");
    log::info(msg);
    log::info(plot_ ? plot_or_hint(files[0]) : "plot with: /usr/bin/python3 " + std::string(HEMOSCALE_PLOT_RADIAL) + " " + files[0]);
}

std::string RadialAnalysis::tube_summary(const TubeResults& t) const
{
    auto pm = [](double v, double e, double scale, const char* unit) {
        if (!std::isfinite(v)) return log::fmt("undefined ", unit);
        if (!std::isfinite(e)) return log::fmt(v * scale, " +- n/a (too few blocks, or a block without the quantity, e.g. no cell flux) ", unit);
        return log::fmt(v * scale, " +- ", e * scale, " ", unit);
    };
    std::string m = log::fmt("\n  tube statistics over ", t.window_samples, " samples (block errors, ", blocks_, " blocks):");
    if (t.config.mesh) {
        m += "\n    tube hematocrit H_T = " + pm(t.ht, t.ht_err, 1.0, "(enclosed cell volumes)") +
             "; phi over the lumen = " + pm(t.phi_tube, t.phi_tube_err, 1.0, "(x-line integrals)");
        m += "\n    cell-free layer delta_CFL = " + pm(t.cfl_avg, t.cfl_err, 1e6, "um (from cell vertices)");
        m += "\n    margination ratio C_n^CFL/<C_n>^non-CFL = " + pm(t.margination, t.margination_err, 1.0, "");
        m += log::fmt(" (", t.cfl_particles, " CFL and ", t.core_particles, " core particle-samples)");
        if (std::isfinite(t.drr_core))
            m += "\n    bulk <D_rr>: core " + pm(t.drr_core, t.drr_core_err, 1.0, "m^2/s") + ", CFL " +
                 pm(t.drr_cfl, t.drr_cfl_err, 1.0, "m^2/s");
    }
    if (t.config.fluid) {
        m += "\n    flow rate Q = " + pm(t.q, t.q_err, 1.0, "m^3/s") + log::fmt(" (Poiseuille at G = ", t.config.pressure_gradient,
                                                                            " Pa/m: ", t.q_poiseuille, " m^3/s)");
        m += "\n    apparent viscosity mu_app/mu = " + pm(t.mu_app, t.mu_app_err, 1.0, "") +
             log::fmt(" (mu = ", t.config.viscosity, " Pa s)");
        m += log::fmt("\n    shear rate at the wall bin ", t.gamma_avg.back(), " +- ", t.gamma_err.back(), " 1/s");
    }
    if (t.config.mesh && t.config.fluid)
        m += "\n    discharge hematocrit H_D = " + pm(t.hd, t.hd_err, 1.0, "") + "; H_T/H_D = " + pm(t.ht_hd, t.ht_hd_err, 1.0, "");
    return m;
}

std::string plot_or_hint(const std::string& h5)
{
    const std::string script = HEMOSCALE_PLOT_RADIAL;
    const std::string cmd = "/usr/bin/python3 " + script + " " + h5;
    if (!std::filesystem::exists(script)) return "plot with tools/plot_radial.py of the hemoscale sources: python3 tools/plot_radial.py " + h5;
    if (!std::filesystem::exists("/usr/bin/python3") ||
        std::system("/usr/bin/python3 -c 'import matplotlib, h5py' > /dev/null 2>&1") != 0)
        return "no python3 with matplotlib and h5py here; plot elsewhere with: " + cmd;
    if (std::system((cmd + " > /dev/null").c_str()) != 0) return "the plot script failed; run it by hand: " + cmd;
    const std::string png = std::filesystem::path(h5).replace_extension("").string();
    std::string msg = "plots: " + png + "_concentration.png, " + png + "_fraction.png, " + png + "_drr.png";
    if (std::filesystem::exists(png + "_tube.png")) msg += ", " + png + "_tube.png (phi(r), gamma(r))";
    return msg;
}

} // namespace hemoscale::radial

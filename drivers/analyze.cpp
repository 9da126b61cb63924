// hemoscale — drivers/analyze.cpp
#include "analyze.hpp"

#include "core/deck.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "coupling/run/simulation.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/radial_analysis/radial_analysis.hpp"
#include "modules/radial_analysis/radial_io.hpp"
#include "modules/radial_analysis/equilibrium.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <filesystem>

namespace hemoscale {

int run_analyze(const AnalyzeOptions& o, const Registry& /*registry*/, MPI_Comm comm)
{
    namespace fs = std::filesystem;
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    const std::string deck_path = o.dir + "/resolved.yaml";
    if (!fs::exists(deck_path))
        throw Error("analyze: '" + o.dir + "' holds no resolved.yaml; give the output folder of a `hemoscale run`");
    // The run's sections, read from its resolved deck (only what the analysis needs: the whole deck
    // is not rebuilt, since resolved decks list defaults of options a module does not use).
    Deck deck = Deck::load(deck_path);
    const ParameterSchema dschema = Domain::schema(), rschema = radial::RadialAnalysis::schema(),
                          pschema = brownian_ld::BrownianLD::schema();
    ParameterSchema physschema;
    for (auto& sc : Simulation::scene_schemas())
        if (sc.section() == "physics") physschema = sc;
    const Domain domain(deck.validate("domain", dschema));
    if (domain.shape() != Shape::Tube)
        throw Error("analyze: the run's domain is a " + domain.shape_name() + "; the radial analysis needs a tube");
    const Parameters phys = deck.validate("physics", physschema);
    std::unique_ptr<radial::RadialAnalysis> ra;
    std::vector<std::string> ld_names;
    for (const auto& m : deck.keys("modules")) {
        const std::string type = deck.scalar("modules." + m + ".type");
        if (type == "radial_analysis" && !ra)
            ra = std::make_unique<radial::RadialAnalysis>(m, deck.validate("modules." + m, rschema, {"type"}), domain);
        if (type == "brownian_ld") ld_names.push_back(m);
    }
    std::string particles = o.particles;
    if (particles.empty() && ra) particles = ra->particles();
    if (particles.empty()) {
        if (ld_names.size() != 1) {
            std::string list;
            for (const auto& p : ld_names) list += " " + p;
            throw Error("analyze: the run has " + std::string(ld_names.empty() ? "no brownian_ld module" : "several brownian_ld modules (") +
                        list + (ld_names.empty() ? "" : ")") + "; name one with --particles");
        }
        particles = ld_names[0];
    }
    if (std::find(ld_names.begin(), ld_names.end(), particles) == ld_names.end())
        throw Error("analyze: the run has no brownian_ld module named '" + particles + "'");
    const Parameters pp = deck.validate("modules." + particles, pschema, {"type"});
    const auto files = radial::snapshot_files(o.dir, particles);
    if (files.size() < 2)
        throw Error("analyze: '" + o.dir + "' holds " + std::to_string(files.size()) + " snapshot(s) " + particles +
                    "_<step>.h5; at least 2 are needed (set output.snapshots)");

    radial::RadialConfig c = ra ? ra->settings() : radial::RadialConfig{};
    c.radius = domain.tube_radius();
    c.length = domain.length();
    // D_B = kT / (3 pi mu d_p) (Stokes-Einstein, as brownian_ld).
    c.diffusivity = k_boltzmann * phys.real("temperature") / (3.0 * pi * phys.real("viscosity") * pp.real("diameter"));
    if (o.blocks > 0) c.blocks = o.blocks;
    if (o.average_from >= 0) c.average_from = o.average_from;
    if (o.equilibrium == "detect") c.detect_equilibrium = true;
    else if (o.equilibrium == "off") c.detect_equilibrium = false;
    else if (!o.equilibrium.empty())
        throw Error("analyze: --equilibrium " + o.equilibrium + ": must be detect or off (default: the deck's)");

    std::vector<radial::Snapshot> snaps;
    for (const auto& f : files) snaps.push_back(radial::read_snapshot(f));
    // Cadence: the snapshots are evenly spaced except possibly the last (written at the run's end).
    const long every = snaps[1].step - snaps[0].step;
    if (every <= 0) throw Error("analyze: snapshots " + files[0] + " and " + files[1] + " have no step between them");
    const double dt = (snaps[1].time - snaps[0].time) / double(every); // the run's time step
    if (ra) ra->time_step_known(dt);
    std::string note;
    if (snaps.size() > 2 && snaps.back().step - snaps[snaps.size() - 2].step != every) {
        note = log::fmt("the last snapshot (step ", snaps.back().step, ") is off the cadence of ", every,
                        " steps and is left out; ");
        snaps.pop_back();
    }
    for (std::size_t k = 1; k < snaps.size(); ++k)
        if (snaps[k].step - snaps[k - 1].step != every)
            throw Error(log::fmt("analyze: snapshots of '", particles, "' are not evenly spaced (steps ", snaps[k - 1].step,
                                 " and ", snaps[k].step, " after a cadence of ", every, ")"));
    const double cadence = every * dt;
    // Delta t of the MSD: the run's (lag x in-run interval), in snapshot intervals, at least one.
    const double want = ra ? ra->settings().lag * ra->interval_steps() * dt : cadence;
    c.lag = o.lag > 0 ? o.lag : std::max(1, int(std::lround(want / cadence)));
    if (c.lag * cadence > want * (1.0 + 1e-9))
        note += log::fmt("snapshots every ", every, " steps (", cadence, " s) limit Delta t to ", c.lag * cadence,
                         " s; the run's analysis used ", want, " s (write snapshots every ", long(std::lround(want / dt)),
                         " steps to match)");
    c.count = long(snaps[0].id.size());
    radial::RadialAccumulator acc(c);
    const double o1 = 0.0; // domain coordinates: tube axis at y = z = 0
    for (const auto& s : snaps) {
        if (long(s.id.size()) != c.count)
            throw Error(log::fmt("analyze: snapshot at step ", s.step, " holds ", s.id.size(), " particles, the first ", c.count));
        std::vector<double> yz(2 * c.count, 0.0);
        std::vector<char> seen(c.count, 0);
        for (long i = 0; i < c.count; ++i) {
            const long id = long(s.id[i]);
            if (id < 0 || id >= c.count || seen[id])
                throw Error(log::fmt("analyze: snapshot at step ", s.step, " has a missing or repeated particle id ", id));
            seen[id] = 1;
            yz[2 * id] = o1 + s.position_um[3 * i + 1] * 1e-6;
            yz[2 * id + 1] = o1 + s.position_um[3 * i + 2] * 1e-6;
        }
        acc.add(s.time, yz);
    }
    // The tube statistics as the run computes them in-run, at the particles' snapshot steps: the
    // cells' part (phi(r), H_T, delta_CFL, margination, region D_rr) from the membrane's snapshots,
    // the fluid's (u(r), gamma(r), Q, mu_app and, with cells, H_D) from the fields snapshots.
    std::unique_ptr<radial::TubeAccumulator> tube;
    std::string cells_note;
    if (ra && (!ra->membrane().empty() || !ra->fluid().empty()) && rank == 0) {
        const std::string mem = ra->membrane(), fluid = ra->fluid();
        auto snapshot_path = [&](const std::string& prefix, long step) {
            char num[16];
            std::snprintf(num, sizeof num, "%09ld", step);
            return o.dir + "/" + prefix + "_" + num + ".h5";
        };
        radial::TubeConfig t;
        t.radius = c.radius;
        t.length = c.length;
        t.bins = c.bins;
        t.blocks = c.blocks;
        t.lag = c.lag;
        t.average_from = c.average_from;
        t.viscosity = ra->plasma_viscosity() > 0 ? ra->plasma_viscosity() : phys.real("viscosity");
        t.mesh = !mem.empty();
        t.fluid = !fluid.empty();
        t.particles = true;
        std::unique_ptr<radial::HematocritLines> lines;
        if (t.mesh) lines = std::make_unique<radial::HematocritLines>(c.radius, c.bins, ra->phi_lines());
        // The fluid's nodes in the run's bins over the whole lattice (the fluid's solid mask is the
        // domain's), summed per plane as each rank sums its slab in-run.
        radial::FluidBins bins;
        if (t.fluid) {
            const auto n = domain.nodes();
            const auto org = domain.origin();
            bins = radial::FluidBins(c.radius, c.bins, n, org[1], org[2], domain.dx(), [&](long q) {
                return domain.solid(q % n[0], (q / n[0]) % n[1], q / (n[0] * n[1]));
            });
        }
        auto fluid_snapshot = [&](long step) {
            const std::string path = snapshot_path("fields", step);
            if (!fs::exists(path))
                throw Error(log::fmt("analyze: the run's radial analysis has `fluid: ", fluid, "` but '", path,
                                     "' is missing: the tube statistics need the fluid's fields snapshot at every "
                                     "particle snapshot step (both are written at output.snapshots)"));
            radial::FluidSnapshot snap = radial::read_fluid_snapshot(path, fluid);
            if (snap.nodes != domain.nodes())
                throw Error(log::fmt("analyze: '", path, "' holds ", snap.nodes[0], " x ", snap.nodes[1], " x ", snap.nodes[2],
                                     " nodes; the run's domain has ", domain.nodes()[0], " x ", domain.nodes()[1],
                                     " x ", domain.nodes()[2]));
            return snap;
        };
        // G as the fluid reported it (drive.pressure_gradient, or from drive.wall_shear_rate).
        if (t.fluid) t.pressure_gradient = fluid_snapshot(snaps[0].step).pressure_gradient;
        tube = std::make_unique<radial::TubeAccumulator>(t);
        for (const auto& s : snaps) {
            radial::TubeSample ts;
            if (t.mesh) {
                const std::string path = snapshot_path(mem, s.step);
                if (!fs::exists(path))
                    throw Error(log::fmt("analyze: the run's radial analysis has `membrane: ", mem, "` but '", path,
                                         "' is missing: the tube statistics need the cells' snapshot at every particle "
                                         "snapshot step (both are written at output.snapshots)"));
                const radial::CellSnapshot cs = radial::read_cell_snapshot(path);
                const radial::MeshSample ms = radial::mesh_sample(cs.mesh, *lines, c.radius, c.length, ra->cfl_slices(),
                                                                  ra->cfl_sectors());
                ts.phi = ms.phi;
                ts.phi_lumen = ms.phi_lumen;
                ts.hematocrit_tube = ms.hematocrit_tube;
                ts.cell_flux = ms.cell_flux;
                ts.cfl = ms.cfl;
            }
            if (t.fluid) {
                const radial::FluidSnapshot fl = fluid_snapshot(s.step);
                // The snapshot's velocities are in m/s already: unit 1.
                radial::fluid_sample(bins.plane_sums([&](long q) { return fl.ux[q]; }), bins.nodes_per_bin(), 1.0,
                                     domain.dx(), c.length, ts);
            }
            ts.particle_r.assign(c.count, 0.0);
            for (long i = 0; i < c.count; ++i) {
                const long id = long(s.id[i]);
                ts.particle_r[id] = std::hypot(s.position_um[3 * i + 1] * 1e-6, s.position_um[3 * i + 2] * 1e-6);
            }
            tube->add(s.time, ts);
        }
        cells_note = "; tube statistics from the snapshots of " +
                     (t.mesh ? "'" + mem + "'" + (t.fluid ? " and " : "") : std::string()) +
                     (t.fluid ? "the fluid '" + fluid + "' (fields_<step>.h5)" : std::string());
    }
    if (rank != 0) return 0;
    const std::string out = o.out.empty() ? o.dir + "/analyze" : o.out;
    const std::string stem = (ra ? ra->name() : std::string("radial")) + "_analysis";
    if (acc.config().detect_equilibrium) note += radial::apply_equilibrium(acc).evidence + "; ";
    const auto paths = radial::write_results(out, stem, acc.results(),
                                             note + log::fmt("from ", snaps.size(), " snapshots of '", particles, "' every ",
                                                             every, " steps") + cells_note);
    std::string summary;
    if (tube) {
        tube->set_average_from(acc.config().average_from); // the same (equilibrium) window
        const radial::TubeResults tr = tube->results();
        radial::write_tube_results(paths[0], tr);
        summary = ra->tube_summary(tr);
    }
    log::info(log::fmt("analyze: ", snaps.size(), " snapshots of '", particles, "' every ", every, " steps (", cadence,
                       " s), Delta t = ", c.lag, " x ", cadence, " s"));
    if (!note.empty()) log::info("note: " + note);
    if (!summary.empty()) log::info("analyze:" + summary);
    log::info("results in " + paths[0] + ", " + paths[2] + " (averages), " + paths[1] + " (profiles over time), " + paths[3]);
    log::info(o.plot ? radial::plot_or_hint(paths[0]) : "plot with: /usr/bin/python3 tools/plot_radial.py " + paths[0]);
    return 0;
}

} // namespace hemoscale

// hemoscale — coupling/simulation.cpp
#include "simulation.hpp"

#include "core/checkpoint.hpp"
#include "core/environment.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/output.hpp"

#include <Kokkos_Core.hpp>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace hemoscale {

namespace {

ParameterSchema scene_schema()
{
    ParameterSchema s("scene", "Names the scene.");
    s.string("name", "Scene name: names the output folder out/<name> unless output.dir is set.").default_value("scene");
    s.string("description", "Free text, copied into the output's attributes.");
    return s;
}

ParameterSchema physics_schema()
{
    ParameterSchema s("physics", "Scene-wide physical settings.");
    s.quantity("temperature", dim::temperature, "K", "Temperature of the suspension (paper: body temperature).")
        .default_value("310 K")
        .min(0.0, false, "an absolute temperature must be positive");
    s.quantity("viscosity", dim::dynamic_viscosity, "cP",
               "Dynamic viscosity mu of the plasma (paper: 1.2 cP), one for the scene: the fluid's relaxation "
               "(with tau and dx it sets dt) and the particles' friction zeta = 3 pi mu d_p both read it.")
        .default_value("1.2 cP")
        .min(0.0, false, "a viscosity must be positive");
    return s;
}

ParameterSchema time_schema()
{
    ParameterSchema s("time", "How long to simulate: exactly one of duration, strain or steps.");
    s.quantity("duration", dim::time, "s", "Simulated time.").group("length").min(0.0, false, "must be positive");
    s.real("strain", "Simulated time in units of the inverse wall shear rate, t * gamma_w (paper: 2000).")
        .group("length")
        .min(0.0, false, "must be positive");
    s.integer("steps", "Number of time steps.").group("length").min(1, true, "at least one step");
    s.require_one_of("length");
    s.quantity("dt", dim::time, "s", "Time step for scenes without a fluid (the fluid sets dt otherwise).")
        .min(0.0, false, "must be positive");
    return s;
}

ParameterSchema output_schema()
{
    ParameterSchema s("output", "What is written, where and how often.");
    s.string("dir", "Output folder (default out/<scene.name>); `run --out` overrides it.");
    s.integer("snapshots", "Field snapshots over the run, evenly spaced, the last at the end (0: none).")
        .default_value("5")
        .min(0, true, "cannot be negative")
        .max(100000, true, "more snapshots than that fill disks; write fewer");
    s.integer("series", "Points of the scalar time series over the run (0: none).")
        .default_value("100")
        .min(0, true, "cannot be negative")
        .max(10000000, true, "too many points");
    s.integer("checkpoints", "Checkpoints over the run, evenly spaced, the last at the end (0: none). SIGINT "
                             "and SIGTERM always write one.")
        .default_value("1")
        .min(0, true, "cannot be negative")
        .max(100000, true, "too many checkpoints");
    s.integer("keep_checkpoints", "How many of the newest checkpoints to keep.").default_value("3").min(1, true,
        "at least the newest one is kept");
    return s;
}

std::string fmt_time(double s)
{
    char b[64];
    if (!std::isfinite(s) || s < 0) return "?";
    if (s < 60) std::snprintf(b, sizeof b, "%.0fs", s);
    else if (s < 3600) std::snprintf(b, sizeof b, "%dm%02ds", int(s / 60), int(s) % 60);
    else std::snprintf(b, sizeof b, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
    return b;
}

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }
bool g_handlers = false; // installed by catch_signals() (the driver, before set-up) or by run()

std::string json_escape(const std::string& s)
{
    std::string o;
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        if (c == '\n') { o += "\\n"; continue; }
        o += c;
    }
    return o;
}

} // namespace

std::vector<std::string> Simulation::sections() { return {"scene", "domain", "physics", "time", "modules", "output"}; }

std::vector<ParameterSchema> Simulation::scene_schemas()
{
    return {scene_schema(), Domain::schema(), physics_schema(), time_schema(), output_schema()};
}

Simulation::Simulation(Deck& deck, const Registry& registry, MPI_Comm comm, RunOptions options)
    : deck_(deck), comm_(comm), options_(std::move(options))
{
    static const ParameterSchema ssc = scene_schema(), dsc = Domain::schema(), psc = physics_schema(),
                                 tsc = time_schema(), osc = output_schema();
    const Parameters scene = deck.validate("scene", ssc);
    name_ = scene.string("name");
    description_ = scene.has("description") ? scene.string("description") : "";
    domain_ = Domain(deck.validate("domain", dsc));
    const Parameters phys = deck.validate("physics", psc);
    physics_.temperature = phys.real("temperature");
    physics_.viscosity = phys.real("viscosity");
    const Parameters time = deck.validate("time", tsc);
    const Parameters out = deck.validate("output", osc);

    if (!deck.has("modules") || deck.keys("modules").empty())
        throw DeckError(deck.where("modules"), "modules",
                        "the deck builds no module; add e.g. modules: {fluid: {type: fluid_lbm}}" + registry.known());
    deck.consume("modules");
    for (const auto& mname : deck.keys("modules")) {
        const std::string path = "modules." + mname;
        const std::string type = deck.scalar(path + ".type");
        if (type.empty())
            throw DeckError(deck.where(path), path + ".type",
                            "every module needs a type" + registry.known());
        if (!registry.has(type))
            throw DeckError(deck.where(path + ".type"), path + ".type",
                            "unknown module type '" + type + "'" + registry.suggestion(type) + registry.known());
        const auto& entry = registry.at(type);
        // The plasma viscosity is physics.viscosity; a module key of it (older decks) is refused with the fix.
        if (deck.has(path + ".viscosity") && !entry.schema().find("viscosity"))
            throw DeckError(deck.where(path + ".viscosity"), path + ".viscosity",
                            "the plasma viscosity is one value for the scene, physics.viscosity (" +
                                (phys.given("viscosity") ? "given at " + phys.where("viscosity").str()
                                                         : std::string("default 1.2 cP")) +
                                "), which the fluid and the particles both read; move this value there "
                                "(physics: {viscosity: ...}) and remove it here");
        schemas_.push_back(std::make_unique<ParameterSchema>(entry.schema())); // Parameters keep a pointer
        const Parameters p = deck.validate(path, *schemas_.back(), {"type"});
        // What the capillary number needs beyond the modules' reports (report_dimensionless).
        if (type == "membrane_sl" && p.string("mesh.source") == "generated" && p.string("mesh.shape") == "sphere")
            sphere_radius_[mname] = p.real("mesh.radius");
        if (type == "fluid_lbm" && !fluid_seen_) {
            fluid_seen_ = true;
            wall_top_ = p.real("walls.top_velocity");
            wall_bottom_ = p.real("walls.bottom_velocity");
            fluid_driven_ = p.given("drive.wall_shear_rate") || p.given("drive.pressure_gradient");
        }
        scheduler_.add(entry.factory(mname, p, domain_, physics_));
    }
    deck.check_consumed(sections());

    // Time scale: proposed by a module (the fluid) or given as time.dt.
    double dt = 0.0, rho_ref = 0.0;
    std::string dt_owner;
    for (const auto& m : scheduler_.modules()) {
        if (m->propose_dt() <= 0.0) continue;
        if (dt > 0.0 && std::abs(m->propose_dt() - dt) > 1e-12 * dt)
            throw Error("modules '" + dt_owner + "' and '" + m->name() + "' propose different time steps (" +
                        log::fmt(dt) + " s and " + log::fmt(m->propose_dt()) + " s); keep one fluid module");
        dt = m->propose_dt();
        rho_ref = m->propose_rho_ref();
        dt_owner = m->name();
    }
    if (time.given("dt")) {
        if (dt > 0.0)
            time.fail("dt", "the fluid module '" + dt_owner + "' sets the time step (" + log::fmt(dt) +
                                " s from dx, tau and the viscosity); remove time.dt");
        dt = time.real("dt");
    }
    if (dt <= 0.0)
        throw DeckError(deck.where("time"), "time.dt", "no module sets the time step; give time.dt");
    if (rho_ref <= 0.0) rho_ref = 1000.0;
    units_ = UnitSystem(domain_.dx(), dt, rho_ref);
    for (const auto& m : scheduler_.modules()) m->time_step_known(dt);

    if (time.given("steps")) {
        total_steps_ = time.integer("steps");
    } else {
        double t = 0.0;
        if (time.given("duration")) {
            t = time.real("duration");
        } else {
            const Report r = report();
            double rate = 0.0;
            for (const auto& it : r.items())
                if (it.name == "wall_shear_rate" && it.value > 0) rate = it.value;
            if (rate <= 0.0)
                time.fail("strain", "needs a wall shear rate, and no module of this scene has one "
                                    "(set modules.<fluid>.drive.wall_shear_rate, or use time.duration)");
            t = time.real("strain") / rate;
        }
        const double n = std::ceil(t / dt - 1e-9);
        if (n > 1e12)
            time.fail(time.given("duration") ? "duration" : "strain",
                      log::fmt("needs ", n, " steps of dt = ", dt, " s; shorten the run or coarsen dx"));
        total_steps_ = std::max(1L, static_cast<long>(n));
    }
    if (options_.steps > 0) total_steps_ = options_.steps;
    duration_ = total_steps_ * dt;
    out_dir_ = !options_.out_dir.empty() ? options_.out_dir
                                         : (out.has("dir") ? out.string("dir") : "out/" + name_);
    const long snaps = out.integer("snapshots"), pts = out.integer("series"), ckpts = out.integer("checkpoints");
    checkpoint_every_ = ckpts > 0 ? std::max(1L, total_steps_ / ckpts) : 0;
    keep_checkpoints_ = int(out.integer("keep_checkpoints"));
    write_fields_ = snaps > 0;
    output_every_ = snaps > 0 ? std::max(1L, total_steps_ / snaps) : 0;
    series_every_ = pts > 0 ? std::max(1L, total_steps_ / pts) : 0;
}

Simulation::~Simulation() = default;

void Simulation::setup_modules()
{
    if (ctx_) return;
    ctx_ = std::make_unique<Context>(domain_, units_, physics_, fields_, comm_);
    scheduler_.setup(*ctx_);
}

double Simulation::memory_estimate() const
{
    double mem = 0.0;
    for (const auto& m : scheduler_.modules()) mem += m->memory_bytes();
    return mem;
}

void Simulation::setup()
{
    setup_modules();
    if (options_.progress) log::info(scheduler_.schedule());
    std::error_code ec;
    if (log::rank() == 0) std::filesystem::create_directories(out_dir_, ec);
    MPI_Barrier(comm_);
    if (ec) throw Error("cannot create the output folder '" + out_dir_ + "': " + ec.message());
    if (log::rank() == 0) deck_.write_resolved(out_dir_ + "/resolved.yaml");
    writer_ = std::make_unique<OutputWriter>(comm_, out_dir_, "fields");
    writer_->write_scene("scene"); // scene.xmf: the fluid, cells and particles of each time together
    writer_->set_run_attribute("deck", deck_.resolved_yaml());
    writer_->set_run_attribute("scene", name_);
    const Report rep = report();
    for (const auto& it : rep.items()) writer_->set_run_attribute(it.module + "." + it.name, it.value);
    std::vector<std::pair<std::string, double>> v;
    std::vector<std::string> u;
    for (const auto& m : scheduler_.modules()) m->diagnostics(v, u);
    std::vector<std::string> cols{"step", "time"}, units{"1", "s"};
    for (std::size_t i = 0; i < v.size(); ++i) {
        cols.push_back(v[i].first);
        units.push_back(u[i]);
    }
    if (series_every_ > 0 && options_.restart.empty())
        series_ = std::make_unique<TimeSeries>(comm_, out_dir_ + "/series", cols, units);
    if (!options_.restart.empty()) {
        restart(options_.restart);
        // The continued run's scalars go beside the first run's, not over them.
        if (series_every_ > 0)
            series_ = std::make_unique<TimeSeries>(comm_, out_dir_ + "/series_from_" + std::to_string(step_), cols,
                                                   units);
    }
}

std::string Simulation::write_checkpoint()
{
    const auto t0 = std::chrono::steady_clock::now();
    CheckpointWriter w(comm_, out_dir_, step_, step_ * units_.dt());
    w.attribute("", "deck", deck_.resolved_yaml());
    for (const auto& m : scheduler_.modules()) m->write_checkpoint(w);
    const std::string path = w.commit(keep_checkpoints_);
    scheduler_.add_timing("output", "checkpoint", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return path;
}

void Simulation::restart(const std::string& path)
{
    CheckpointReader r(comm_, path);
    if (r.step() > total_steps_)
        throw Error("checkpoint " + path + " is at step " + std::to_string(r.step()) + ", beyond the run's " +
                    std::to_string(total_steps_) + " steps; lengthen time.* or use --steps");
    if (!r.deck().empty() && r.deck() != deck_.resolved_yaml())
        log::warn("the deck differs from the one checkpoint " + path +
                  " was written with; continuing (modules check that their state fits)");
    for (const auto& m : scheduler_.modules()) m->read_checkpoint(r);
    step_ = r.step();
    log::info(log::fmt("restarted from ", path, " at step ", step_, " (t = ", step_ * units_.dt(), " s)"));
}

void Simulation::write_output()
{
    const auto t0 = std::chrono::steady_clock::now();
    StepInfo s{step_, step_ * units_.dt(), units_.dt(), 0, 1};
    writer_->begin(step_, s.time);
    for (const auto& m : scheduler_.modules()) m->write_output(*writer_, s);
    writer_->end();
    scheduler_.add_timing("output", "fields", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void Simulation::write_series()
{
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::pair<std::string, double>> v;
    std::vector<std::string> u;
    for (const auto& m : scheduler_.modules()) m->diagnostics(v, u);
    std::vector<double> row{double(step_), step_ * units_.dt()};
    for (const auto& [n, x] : v) {
        if (!std::isfinite(x))
            throw Error("the simulation diverged: " + n + " is " + log::fmt(x) + " at step " + std::to_string(step_) +
                        " (t = " + log::fmt(step_ * units_.dt()) +
                        " s); lower the lattice Mach number (smaller tau or Reynolds target) or check the forces");
        row.push_back(x);
    }
    if (series_) series_->append(row);
    scheduler_.add_timing("output", "series", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void Simulation::advance(long n)
{
    for (long i = 0; i < n; ++i) {
        scheduler_.step({step_, step_ * units_.dt(), units_.dt(), 0, 1});
        ++step_;
    }
}

void Simulation::catch_signals()
{
    if (g_handlers) return;
    g_signal = 0;
    // std::signal replaces an inherited SIG_IGN too (a script's background job ignores SIGINT).
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    g_handlers = true;
}

long Simulation::run()
{
    using clock = std::chrono::steady_clock;
    double work = 0.0;
    for (const auto& m : scheduler_.modules()) work += m->work_per_step();
    const bool tty = log::is_terminal();
    // Handlers installed here only if the driver did not install them before set-up; then they
    // are restored at the end.
    const bool own_handlers = !g_handlers;
    using handler = void (*)(int);
    handler old_int = SIG_DFL, old_term = SIG_DFL;
    if (own_handlers) {
        g_signal = 0;
        old_int = std::signal(SIGINT, on_signal);
        old_term = std::signal(SIGTERM, on_signal);
    }
    int nranks = 1;
    MPI_Comm_size(comm_, &nranks);
    {
        // A signal during set-up stops the run before its first step (and its initial output):
        // nothing was computed, so no checkpoint is written.
        int sig = int(g_signal), any = sig;
        if (nranks > 1) MPI_Allreduce(&sig, &any, 1, MPI_INT, MPI_MAX, comm_);
        if (any) {
            interrupted_ = any;
            g_signal = 0; // consumed: this run stops for it
            if (own_handlers) {
                std::signal(SIGINT, old_int);
                std::signal(SIGTERM, old_term);
            }
            log::info(log::fmt("stopped by signal ", any, " during set-up, before step ", step_,
                               "; no checkpoint written (nothing was computed); run the command again to start"));
            return 0;
        }
    }
    log::info(log::fmt("running ", total_steps_, " steps of dt = ", units_.dt(), " s (", duration_,
                       " s simulated) -> ", out_dir_));
    const bool fresh = options_.restart.empty();
    if (write_fields_ && fresh) write_output();
    if (series_ && fresh) write_series();
    const auto t0 = clock::now();
    auto last = t0;
    const long start = step_;
    long next_log_pct = 10;
    while (step_ < total_steps_) {
        scheduler_.step({step_, step_ * units_.dt(), units_.dt(), 0, 1});
        ++step_;
        const bool last_step = step_ == total_steps_;
        if (series_ && (step_ % series_every_ == 0 || last_step)) write_series();
        if (write_fields_ && (step_ % output_every_ == 0 || last_step)) write_output();
        if (checkpoint_every_ > 0 && (step_ % checkpoint_every_ == 0 || last_step)) write_checkpoint();
        // A signal stops every rank at the same step: agreed on every 8 steps (and at the end).
        if (step_ % 8 == 0 || last_step) {
            int sig = int(g_signal), any = sig;
            if (nranks > 1) MPI_Allreduce(&sig, &any, 1, MPI_INT, MPI_MAX, comm_);
            if (any && !last_step) {
                const std::string path = write_checkpoint();
                interrupted_ = any;
                g_signal = 0; // consumed: this run stops for it
                if (tty && options_.progress && log::rank() == 0) std::cout << std::endl;
                log::info(log::fmt("stopped by signal ", any, " at step ", step_, "; checkpoint ", path,
                                   "\ncontinue with: hemoscale run ", deck_.file(), " --restart ", path,
                                   options_.out_dir.empty() ? "" : " --out " + options_.out_dir));
                break;
            }
        }
        if (!options_.progress) continue;
        const auto now = clock::now();
        const double since = std::chrono::duration<double>(now - last).count();
        const long pct = 100 * step_ / total_steps_;
        if ((tty && since > 0.5) || (!tty && (pct >= next_log_pct || last_step)) || (!tty && since > 60)) {
            const double el = std::chrono::duration<double>(now - t0).count();
            const double sps = (step_ - start) / std::max(el, 1e-9);
            char line[256];
            std::snprintf(line, sizeof line, "step %ld/%ld (%3ld%%)  t = %.4g s  %.1f steps/s  %.1f MLUPS  ETA %s",
                          step_, total_steps_, pct, step_ * units_.dt(), sps, sps * work * 1e-6,
                          fmt_time((total_steps_ - step_) / std::max(sps, 1e-9)).c_str());
            if (tty && log::rank() == 0) {
                std::cout << "\r" << line << "   " << std::flush;
            } else {
                log::info(line);
            }
            last = now;
            while (next_log_pct <= pct) next_log_pct += 10;
        }
    }
    if (own_handlers) {
        std::signal(SIGINT, old_int);
        std::signal(SIGTERM, old_term);
    }
    {
        const StepInfo end{step_, step_ * units_.dt(), units_.dt(), 0, 1};
        for (const auto& m : scheduler_.modules()) m->finish(end, out_dir_);
    }
    if (interrupted_) {
        if (series_) series_->flush();
        return step_ - start;
    }
    if (tty && options_.progress && log::rank() == 0) std::cout << std::endl;
    if (series_) series_->flush();
    const double el = std::chrono::duration<double>(clock::now() - t0).count();
    log::info(log::fmt("done: ", step_ - start, " steps in ", el, " s (",
                       (step_ - start) * work / std::max(el, 1e-9) * 1e-6, " MLUPS)"));
    log::info(scheduler_.timing_table(step_ - start));
    log::info("results in " + out_dir_ + ": scene.xmf (open in ParaView: the fluid with the cells and particles), "
              "fields_*.h5, series.csv, resolved.yaml, checkpoint_*.h5 (continue with --restart)");
    return step_ - start;
}

std::string Simulation::state_hashes()
{
    std::string s;
    char line[128];
    for (const auto& m : scheduler_.modules()) {
        std::snprintf(line, sizeof line, "state hash %s: %016llx\n", m->name().c_str(),
                      static_cast<unsigned long long>(m->state_hash()));
        s += line;
    }
    return s;
}

Report Simulation::report() const
{
    Report r;
    r.add("scene", "dx", units_.dx(), "m", "lattice spacing");
    r.add("scene", "dt", units_.dt(), "s", "time step");
    if (domain_.shape() != Shape::Box) r.add("scene", "width", domain_.width(), "m", "tube diameter or channel height");
    r.add("scene", "steps", double(total_steps_), "", "steps of the run");
    r.add("scene", "duration", total_steps_ * units_.dt(), "s", "simulated time");
    r.add("scene", "temperature", physics_.temperature, "K");
    r.add("scene", "kT", physics_.kT(), "J");
    r.add("scene", "viscosity", physics_.viscosity, "Pa s", "plasma (physics.viscosity)");
    for (const auto& m : scheduler_.modules()) m->report(r);
    report_dimensionless(r);
    return r;
}

void Simulation::report_dimensionless(Report& r) const
{
    // The paper's numbers (its physical-problem section), read from what the modules reported:
    // mu from the first fluid, G_s from the first membrane (else the paper's), d_p from the first
    // particles. The shear rate: a pressure-driven tube or channel's wall shear rate gamma_w; a
    // channel sheared by moving walls (no drive), the Couette rate (U_top - U_bottom)/H. The length:
    // the paper's a_RBC = 2.9 um ("the effective hydrodynamic radius of RBC", its Setup section)
    // for red blood cells; a spherical capsule's radius for a sphere mesh. Left out without a
    // shear rate.
    const Module *fluid = nullptr, *cells = nullptr, *particles = nullptr;
    for (const auto& m : scheduler_.modules()) {
        if (!fluid && m->type() == "fluid_lbm") fluid = m.get();
        if (!cells && m->type() == "membrane_sl") cells = m.get();
        if (!particles && m->type() == "brownian_ld") particles = m.get();
    }
    if (!fluid) return;
    const auto* mu = r.find(fluid->name(), "viscosity");
    const auto* gw = r.find(fluid->name(), "wall_shear_rate");
    const bool couette = !fluid_driven_ && (wall_top_ != 0.0 || wall_bottom_ != 0.0) &&
                         domain_.shape() == Shape::Channel && domain_.channel_height() > 0;
    const double gamma = couette ? std::abs(wall_top_ - wall_bottom_) / domain_.channel_height() : gw ? gw->value : 0.0;
    if (!mu || !(gamma > 0)) return;
    const auto* gs = cells ? r.find(cells->name(), "shear_modulus") : nullptr;
    DimensionlessInput in;
    in.viscosity = mu->value;
    in.wall_shear_rate = gamma;
    in.shear_modulus = gs ? gs->value : in.shear_modulus;
    const auto sphere = cells ? sphere_radius_.find(cells->name()) : sphere_radius_.end();
    if (sphere != sphere_radius_.end()) in.a_rbc = sphere->second;
    in.kT = physics_.kT();
    if (domain_.shape() != Shape::Box) in.vessel = domain_.width();
    if (particles)
        if (const auto* dp = r.find(particles->name(), "diameter")) in.particle = dp->value;
    const Dimensionless d = dimensionless_numbers(in);
    const std::string g = "dimensionless";
    const bool capsule = sphere != sphere_radius_.end();
    r.add(g, "a_RBC", in.a_rbc, "m",
          capsule ? "radius of the spherical capsules of '" + cells->name() + "' (mesh.radius)"
                  : "the paper's effective hydrodynamic radius of an RBC");
    r.add(g, "G", in.shear_modulus, "N/m", gs ? "shear modulus of membrane '" + cells->name() + "'"
                                              : "the paper's shear modulus (no cells in the scene)");
    r.add(g, "shear_rate", gamma, "1/s",
          couette ? "(U_top - U_bottom)/H of the moving walls" : "wall shear rate gamma_w of the drive");
    r.add(g, "Ca", d.ca, "", "mu gamma a_RBC / G");
    if (in.particle > 0) {
        r.add(g, "Pe", d.pe, "", "3 pi mu gamma_w d_p a_RBC^2 / kT");
        r.add(g, "dp_star", d.dp_star, "", "d_p / a_RBC");
    }
    if (in.vessel > 0) r.add(g, "dv_star", d.dv_star, "", "a_RBC / d_v");
    r.text(g, "G_source", gs ? "membrane " + cells->name() : "paper (no cells)");
    r.text(g, "a_source", capsule ? "sphere radius of membrane " + cells->name() : "paper (a_RBC = 2.9 um)");
    r.text(g, "shear_rate_source",
           couette ? "Couette, moving walls (U_top - U_bottom)/H"
                   : (wall_top_ != 0.0 || wall_bottom_ != 0.0
                          ? "the drive's wall shear rate (the moving walls' Couette part not counted)"
                          : "the drive's wall shear rate"));
}

Dimensionless dimensionless_numbers(const DimensionlessInput& in)
{
    Dimensionless d;
    d.ca = in.viscosity * in.wall_shear_rate * in.a_rbc / in.shear_modulus;
    d.pe = in.particle > 0 && in.kT > 0
               ? 3.0 * M_PI * in.viscosity * in.wall_shear_rate * in.particle * in.a_rbc * in.a_rbc / in.kT
               : 0.0;
    d.dp_star = in.particle / in.a_rbc;
    d.dv_star = in.vessel > 0 ? in.a_rbc / in.vessel : 0.0;
    return d;
}

std::string Simulation::info(bool json) const
{
    const Report r = report();
    const auto n = domain_.nodes();
    double mem = 0.0, work = 0.0, per_step = 0.0;
    for (const auto& m : scheduler_.modules()) {
        mem += m->memory_bytes();
        const double s = m->nominal_step_seconds();
        if (s > 0) per_step += s;
        else work += m->work_per_step();
    }
    int ranks = 1;
    MPI_Comm_size(comm_, &ranks);
    // Wall-time estimate from a nominal fluid throughput (`hemoscale bench fluid` measures it here)
    // and the modules' own per-step costs on 2 threads (cells: `hemoscale bench cells`).
    const double nominal_mlups = 40.0 * std::min(Environment::threads(), 2);
    const double est = total_steps_ * (work / (nominal_mlups * 1e6) + per_step * 2.0 / std::min(Environment::threads(), 2));
    std::ostringstream o;
    o.precision(6);
    if (json) {
        o << "{\n  \"scene\": \"" << json_escape(name_) << "\",\n  \"domain\": {\"shape\": \"" << domain_.shape_name()
          << "\", \"nodes\": [" << n[0] << ", " << n[1] << ", " << n[2] << "], \"dx\": " << domain_.dx() << "},\n"
          << "  \"modules\": [";
        for (std::size_t i = 0; i < scheduler_.modules().size(); ++i) {
            const auto& m = scheduler_.modules()[i];
            o << (i ? ", " : "") << "{\"name\": \"" << m->name() << "\", \"type\": \"" << m->type() << "\"}";
        }
        o << "],\n  \"derived\": {";
        bool first = true;
        for (const auto& it : r.items()) {
            o << (first ? "\n" : ",\n") << "    \"" << it.module << "." << it.name << "\": {\"value\": " << it.value
              << ", \"unit\": \"" << it.unit << "\"}";
            first = false;
        }
        for (const auto& t : r.texts()) o << ",\n    \"" << t.module << "." << t.name << "\": \"" << t.value << "\"";
        o << "\n  },\n  \"memory_bytes\": " << mem << ",\n  \"estimated_wall_time_s\": " << est
          << ",\n  \"kokkos\": {\"backend\": \"" << Environment::backend() << "\", \"version\": \""
          << Environment::kokkos_version() << "\", \"threads\": " << Environment::threads() << "},\n  \"mpi_ranks\": "
          << ranks << "\n}\n";
        return o.str();
    }
    o << "scene '" << name_ << "'" << (description_.empty() ? "" : ": " + description_) << "\n";
    o << "domain: " << domain_.shape_name() << ", lattice " << n[0] << " x " << n[1] << " x " << n[2] << " nodes ("
      << domain_.node_count() << "), dx = " << domain_.dx() * 1e6 << " um\n";
    o << "modules:";
    for (const auto& m : scheduler_.modules()) o << " " << m->name() << " [" << m->type() << "]";
    o << "\n" << scheduler_.schedule();
    o << "\nderived numbers:\n";
    std::string mod;
    for (const auto& it : r.items()) {
        // the note after the fixed columns, whole (a fixed buffer cut long notes and their newline)
        char line[256];
        std::snprintf(line, sizeof line, "  %-10s %-22s %14.6g %-8s ", it.module.c_str(), it.name.c_str(), it.value,
                      it.unit.c_str());
        o << line << it.note << "\n";
    }
    for (const auto& t : r.texts()) o << "  " << t.module << " " << t.name << ": " << t.value << "\n";
    char line[256];
    std::snprintf(line, sizeof line, "memory: %.1f MiB\n", mem / (1 << 20));
    o << line;
    std::snprintf(line, sizeof line,
                  "estimated wall time: %s for %ld steps (fluid at a nominal %.0f MLUPS%s; measure with `hemoscale "
                  "bench fluid`%s)\n",
                  fmt_time(est).c_str(), total_steps_, nominal_mlups,
                  per_step > 0 ? log::fmt(", cells and particles at ", per_step * 1e3, " ms per step on 2 threads").c_str() : "",
                  per_step > 0 ? " and `hemoscale bench cells`" : "");
    o << line;
    o << "Kokkos " << Environment::kokkos_version() << ", backend " << Environment::backend() << ", "
      << Environment::threads() << " threads; MPI ranks: " << ranks << "\n";
    return o.str();
}

} // namespace hemoscale

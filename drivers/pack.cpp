// hemoscale — drivers/pack.cpp
#include "pack.hpp"

#include "modules/membrane_sl/membrane_sl.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/units.hpp"
#include "coupling/run/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>

namespace hemoscale {

std::vector<std::string> random_membranes(const Deck& deck)
{
    std::vector<std::string> out;
    if (!deck.has("modules")) return out;
    for (const auto& m : deck.keys("modules"))
        if (deck.scalar("modules." + m + ".type") == "membrane_sl" &&
            deck.scalar("modules." + m + ".cells.placement") == "random")
            out.push_back(m);
    return out;
}

void make_pack_deck(Deck& deck, const std::string& membrane, const std::string& out_dir)
{
    const std::string mp = "modules." + membrane;
    std::string contact;
    for (const auto& m : deck.keys("modules")) {
        const std::string path = "modules." + m, type = deck.scalar(path + ".type");
        if (m == membrane) continue;
        if (type == "contact_morse" && deck.scalar(path + ".membrane") == membrane && contact.empty()) {
            deck.erase(path + ".particles"); // cell-cell and cell-wall pairs only
            contact = path;
            continue;
        }
        deck.erase(path); // the fluid, couplers, particles, analyses, other membranes
    }
    // Without a contact module in the study the pack stage still needs one (the default pairs).
    if (contact.empty()) {
        contact = "modules.pack_contact";
        deck.set(contact + ".type=contact_morse");
        deck.set(contact + ".membrane=" + membrane);
    }
    // The wall margin: vertices nearer the wall than a lattice spacing would cut links from the
    // last fluid nodes into the wall, which the link search leaves to the wall treatment
    // (coupling.wall_links_skipped). The pack stage's cell-wall range is raised to cells.wall_gap
    // (default 1.5 dx: a link from a fluid node into the wall lies within sqrt(2) dx of it); the run
    // itself keeps the deck's contact.
    {
        const auto parse = [&](const std::string& key, const std::string& text) {
            try {
                return parse_quantity(text, dim::length, "um");
            } catch (const std::exception& e) {
                throw Error("pack: " + key + " '" + text + "': " + e.what());
            }
        };
        const std::string dxt = deck.scalar("domain.dx");
        const std::string gt = deck.scalar("modules." + membrane + ".cells.wall_gap");
        const double gap = !gt.empty() ? parse(membrane + ".cells.wall_gap", gt)
                                       : (!dxt.empty() ? 1.5 * parse("domain.dx", dxt) : 0.0);
        const std::string rt = deck.scalar(contact + ".cell_wall.r0");
        const double r0 = !rt.empty() ? parse("cell_wall.r0", rt) : 0.0;
        if (gap > r0) {
            deck.erase(contact + ".cell_wall.r0");
            deck.set(contact + ".cell_wall.r0=" + format_quantity(gap, "um"));
        }
    }
    // The vertex drag stands in for the fluid: cells.packing_drag, on the default vertex mass (a
    // study's cell_density raised for a relaxed Reynolds number would only slow the packing).
    // A key the deck leaves out takes the membrane schema's default.
    const ParameterSchema schema = membrane_sl::MembraneSL::schema();
    const auto q = [&](const std::string& k) {
        const std::string v = deck.scalar(mp + ".cells." + k);
        return v.empty() ? *schema.find("cells." + k)->default_text : v;
    };
    deck.erase(mp + ".drag");
    deck.erase(mp + ".cell_density");
    deck.set(mp + ".drag=" + q("packing_drag"));
    long growth = 0, relax = 0;
    try {
        growth = std::stol(q("growth_steps"));
        relax = std::stol(q("relax_steps"));
    } catch (const std::exception&) {
        throw Error("pack: cells.growth_steps and cells.relax_steps of '" + membrane + "' must be whole numbers");
    }
    const std::string dt = q("packing_dt");
    deck.erase("time");
    // (Out-of-range counts are refused by the membrane's schema, with its message.)
    deck.set("time.steps=" + std::to_string(std::max(1L, growth + relax)));
    deck.set("time.dt=" + dt);
    deck.erase("output");
    deck.set("output.dir=" + out_dir);
    deck.set("output.snapshots=0");
    deck.set("output.series=0");
    deck.set("output.checkpoints=0");
}

PackResult pack(Deck& deck, const std::string& membrane, const std::string& file, const Registry& registry,
                MPI_Comm comm, bool quiet, const std::string& out_dir)
{
    make_pack_deck(deck, membrane, out_dir);
    RunOptions opt;
    opt.out_dir = out_dir;
    opt.progress = false;
    const bool was_quiet = log::quiet();
    if (quiet) log::set_quiet(true);
    const auto t0 = std::chrono::steady_clock::now();
    Simulation sim(deck, registry, comm, opt);
    auto* m = dynamic_cast<membrane_sl::MembraneSL*>(sim.scheduler().find(membrane));
    if (!m) throw Error("pack: module '" + membrane + "' is not a membrane_sl module");
    sim.setup();
    try {
        sim.run();
    } catch (const Error& e) {
        // Growing too fast for the contact in a dense packing pushes vertices past the contact's
        // range, and the continued Morse branch then tears links (l -> l_m).
        log::set_quiet(was_quiet);
        throw Error(log::fmt("pack: the packing of '", membrane, "' failed at step ", sim.steps_done(), " (scale ",
                             m->reference_scale(), "): ", e.what(), ". Grow more slowly (raise cells.growth_steps, now ",
                             m->growth_steps(), "; 1500 packs 30 %, 6000 packed 45 % in docs/scenes.md), lower "
                             "cells.hematocrit or widen the tube"));
    }
    log::set_quiet(was_quiet);
    PackResult r;
    r.membrane = membrane;
    r.file = file;
    r.steps = sim.steps_done();
    r.attempts = m->insert_attempts();
    r.report = m->packing_report();
    std::tie(r.area_error, r.volume_error) = m->area_volume_errors();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (m->reference_scale() != 1.0)
        throw Error(log::fmt("pack: the cells of '", membrane, "' did not reach full size (scale ", m->reference_scale(),
                             ") in ", r.steps, " steps; cells.growth_steps must not exceed the steps run"));
    if (r.report.vertices_inside_other > 0 || r.report.vertices_outside_lumen > 0)
        throw Error(log::fmt("pack: after growing, ", r.report.vertices_inside_other, " vertices of '", membrane,
                             "' lie inside another cell and ", r.report.vertices_outside_lumen,
                             " outside the lumen (", r.report.text(), "); grow more slowly (raise cells.growth_steps), "
                             "lower cells.hematocrit or lengthen the tube"));
    // Cells still squeezed or not yet relaxed (growth too fast for the drag): the packing is usable,
    // but its hematocrit is below the target by about the volume error.
    if (r.area_error > 0.02 || r.volume_error > 0.02)
        log::warn(log::fmt("pack: after packing '", membrane, "' the largest area error is ", r.area_error,
                           " and volume error ", r.volume_error, " (above 2 %); raise cells.growth_steps or "
                           "cells.relax_steps (the tests reach < 0.5 % with the defaults up to 30 %)"));
    m->write_packed(file, r.report);
    MPI_Barrier(comm);
    return r;
}

void use_packed(Deck& deck, const std::string& membrane, const std::string& file)
{
    const std::string c = "modules." + membrane + ".cells.";
    deck.erase(c + "placement");
    deck.erase(c + "file");
    deck.set(c + "placement=file");
    deck.set(c + "file=" + file);
}

std::string PackResult::text() const
{
    std::ostringstream o;
    o.precision(6);
    o << "packed '" << membrane << "' -> " << file << ": " << report.text() << "; largest area error " << area_error
      << ", volume error " << volume_error << "; " << attempts << " insertion trials; " << steps << " steps in "
      << seconds << " s";
    return o.str();
}

} // namespace hemoscale

// hemoscale — tests/unit/contact_morse/contact_scene.hpp
// A scene built from a deck string with handles on the contact, particle and membrane modules.
#pragma once
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <filesystem>
#include <memory>
#include <string>

namespace contact_test {

struct Scene {
    hemoscale::Registry reg;
    std::unique_ptr<hemoscale::Deck> deck;
    std::unique_ptr<hemoscale::Simulation> sim;
    hemoscale::contact_morse::ContactMorse* contact = nullptr;
    hemoscale::brownian_ld::BrownianLD* ld = nullptr;
    hemoscale::membrane_sl::MembraneSL* cells = nullptr;
    explicit Scene(const std::string& text)
    {
        hemoscale::register_all(reg);
        deck = std::make_unique<hemoscale::Deck>(hemoscale::Deck::from_string(text, "contact.yaml"));
        hemoscale::RunOptions o;
        o.progress = false;
        o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_contact").string();
        sim = std::make_unique<hemoscale::Simulation>(*deck, reg, MPI_COMM_WORLD, o);
        sim->setup();
        contact = dynamic_cast<hemoscale::contact_morse::ContactMorse*>(sim->scheduler().find("contact"));
        ld = dynamic_cast<hemoscale::brownian_ld::BrownianLD*>(sim->scheduler().find("particles"));
        cells = dynamic_cast<hemoscale::membrane_sl::MembraneSL*>(sim->scheduler().find("cells"));
    }
};

/// Tube of `diameter` um, 20 um long, dx 0.5 um, fixed dt (no fluid), with the given module lines.
inline std::string tube_deck(const std::string& modules, const std::string& diameter = "10 um",
                             const std::string& dt = "3.5e-8 s", long steps = 10)
{
    return "scene: {name: contact}\n"
           "domain: {shape: tube, diameter: " + diameter + ", length: 20 um, dx: 0.5 um}\n"
           "time: {steps: " + std::to_string(steps) + ", dt: " + dt + "}\n"
           "modules:\n" + modules +
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

} // namespace contact_test

// hemoscale — tests/support/contact_scene.hpp
// A scene built from a deck string with handles on the contact, particle and membrane modules.
#pragma once
#include "tests/support/scene.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "modules/contact_morse/contact_morse.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"

#include <string>

namespace contact_test {

struct Scene : hemoscale::test_support::SceneRun {
    hemoscale::contact_morse::ContactMorse* contact = nullptr;
    hemoscale::brownian_ld::BrownianLD* ld = nullptr;
    hemoscale::membrane_sl::MembraneSL* cells = nullptr;
    explicit Scene(const std::string& text) : SceneRun(text, "hemoscale_contact", true, "contact.yaml")
    {
        contact = module<hemoscale::contact_morse::ContactMorse>("contact");
        ld = module<hemoscale::brownian_ld::BrownianLD>("particles");
        cells = module<hemoscale::membrane_sl::MembraneSL>("cells");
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

// hemoscale — tests/unit/coupling/test_signals.cpp
// Requirement (issue 13): the SIGINT/SIGTERM handlers are installed before set-up, so a signal that
// arrives while the deck loads or the modules allocate stops the run cleanly before its first step,
// without a checkpoint (negative control: the same scene without a signal runs all its steps, and the
// signal, once a run has stopped for it, does not stop the next). A signal while stepping (stop with
// a checkpoint) is checked on the real driver by tests/scripts/restart.sh.
#include "core/deck.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <string>

using namespace hemoscale;
namespace fs = std::filesystem;

namespace {

const char* kDeck = "scene: {name: signals}\n"
                    "domain: {shape: box, length: 4 um, height: 4 um, width: 4 um, dx: 0.5 um}\n"
                    "time: {steps: 40}\n"
                    "modules:\n  fluid: {type: fluid_lbm, collision: bgk, tau: 0.8}\n"
                    "output: {snapshots: 0, series: 0, checkpoints: 2}\n";

bool any_checkpoint(const fs::path& dir)
{
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().rfind("checkpoint_", 0) == 0) return true;
    return false;
}

struct Scene {
    Registry reg;
    Deck deck;
    fs::path out;
    explicit Scene(const std::string& name)
        : deck(Deck::from_string(kDeck, "signals.yaml")), out(fs::temp_directory_path() / ("hemoscale_signals_" + name))
    {
        register_all(reg);
        fs::remove_all(out);
    }
    RunOptions options() const
    {
        RunOptions o;
        o.progress = false;
        o.out_dir = out.string();
        return o;
    }
};

} // namespace

TEST(Signals, SignalDuringSetupStopsBeforeTheFirstStepWithoutCheckpoint)
{
    Simulation::catch_signals(); // what the driver does before it loads the deck
    Scene r("setup");
    Simulation sim(r.deck, r.reg, MPI_COMM_WORLD, r.options());
    std::raise(SIGINT); // handled (not fatal): the handlers are in place before set-up
    sim.setup();
    EXPECT_EQ(sim.run(), 0);
    EXPECT_EQ(sim.interrupted(), SIGINT);
    EXPECT_FALSE(any_checkpoint(r.out)) << "a stop before any step must not write a checkpoint";
}

TEST(Signals, NegativeControlWithoutSignalRunsEveryStep)
{
    Simulation::catch_signals();
    Scene r("none");
    Simulation sim(r.deck, r.reg, MPI_COMM_WORLD, r.options());
    sim.setup();
    EXPECT_EQ(sim.run(), 40);
    EXPECT_EQ(sim.interrupted(), 0);
}

// hemoscale — tests/unit/fluid_lbm/test_refresh_paths.cpp
// Requirement: the fluid's every-step velocity refresh for a coupler gives the same run whether it
// refreshes only the listed nodes or takes the full (vectorised) pass, which it does past a share
// of the nodes (FluidLBM::set_refresh_dense_fraction): two-way particles in a tube with the
// interpolated wall (boundary rows, Bouzidi links prepared between a refresh and the next step),
// state hashes equal; the count of full passes shows which path ran (control: not vacuous).
#include "core/deck.hpp"
#include "core/registry.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace hemoscale;

namespace {

const char* deck_text = R"(
scene: {name: refresh_paths}
domain: {shape: tube, diameter: 8 um, length: 6 um, dx: 0.5 um}
physics: {temperature: 310 K}
time: {steps: 41}
modules:
  particles:
    type: brownian_ld
    count: 300
    diameter: 200 nm
    placement: {region: uniform, radius_fraction: 0.9}
    external_force: [0.05, 0.05, 0]
  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}
  fluid: {type: fluid_lbm, collision: trt, wall: bouzidi, drive: {wall_shear_rate: 1000 1/s}}
output: {snapshots: 0, series: 0, checkpoints: 0}
)";

std::uint64_t run(double dense_fraction, long* dense)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::from_string(deck_text, "refresh_paths.yaml");
    RunOptions o;
    o.progress = false;
    o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_refresh_paths").string();
    Simulation sim(deck, reg, MPI_COMM_WORLD, o);
    sim.setup();
    auto* f = dynamic_cast<fluid_lbm::FluidLBM*>(sim.scheduler().find("fluid"));
    f->set_refresh_dense_fraction(dense_fraction);
    sim.advance(sim.total_steps());
    *dense = f->dense_refreshes();
    std::uint64_t h = f->state_hash();
    for (const char* m : {"particles", "coupling"}) h = h * 1099511628211ull ^ sim.scheduler().find(m)->state_hash();
    return h;
}

} // namespace

TEST(RefreshPaths, ListedNodesAndTheFullPassGiveTheSameRun)
{
    long dense_full = 0, dense_listed = 0;
    const auto h_full = run(0.0, &dense_full);      // always the full pass
    const auto h_listed = run(1e30, &dense_listed); // never
    EXPECT_EQ(h_full, h_listed);
    EXPECT_EQ(dense_full, 41);
    EXPECT_EQ(dense_listed, 0);
}

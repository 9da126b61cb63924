# The stability suite's dense case (issue 17, tests/stability/test_stability_hct45.cpp): red blood
# cells at 45 % tube hematocrit packed by the tube scene builder (docs/scenes.md), then coupled to
# the plasma (link bounce-back, ald) with Morse cell-cell and cell-wall contact. `hemoscale run`
# packs first and runs from the packed file; the test does the same through drivers/pack.hpp.
# - Lumen: 12 um x 24 um (pi 6^2 24 = 2714 um^3), the tube where the packer's 45 % case was
#   measured (test_packing, StretchGoal45PercentWithSlowerGrowth). 24 um is three cell diameters
#   (7.8 um) and keeps a cell shorter than half the period (the tests' minimum-image unwrapping).
# - 13 cells of the 162-vertex mesh (V0 = 91.1 um^3): round(0.45 x 2714 / 91.1) = round(13.4);
#   whole cells give phi = 13 x 91.1 / 2714 = 0.436. The coarse mesh keeps the pack and the run
#   to seconds (the paper's 613-vertex cell is inputs/tube20_hct20.yaml).
# - growth_steps 6000: with the default 1500 the cells grow faster than the contact resolves them
#   at 45 %, a link reaches l_m and the pack stage stops with the fix; 6000 packs (docs/scenes.md).
# - Fluid as inputs/tube20_hct20.yaml: BGK tau 1, wall shear rate 1000 1/s (u_max 3 mm/s), the
#   Reynolds number relaxed to 0.5. Relaxed Re = rho u_max d / mu with u_max = gamma_w d/4 gives
#   rho ~ 1/d^2: 16667 kg/m^3 here (6000 in the 20 um tube; `hemoscale info` prints
#   fluid.density_simulated), dt = 5.79e-7 s, viscous time R^2/nu = 0.5 ms = 864 steps.
# - cell_density 16667 kg/m^3, raised with the fluid's simulated density (the same ratio to it as
#   tube20_hct20's 6000): a vertex weighs 16667 x 91.1/162 um^3 over a fluid node's 16667 x 0.125
#   um^3 = 4.5 fluid-node masses (0.30 at the physical 1100 kg/m^3, which also runs since the
#   mirror fix of 2026-12-18; docs/fluid-membrane.md, "Vertex mass").
# - cell_wall r0 = 0.75 um = 1.5 dx, the pack stage's wall margin (cells.wall_gap) kept in the run:
#   a link from a fluid node into a wall node lies within sqrt(2) dx = 0.71 um of the wall, so
#   cells held beyond it cut no such link (the coupler would leave those to the wall and count them,
#   coupling.wall_links_skipped). With the default 0.25 um in the run the packed cells, no longer
#   held off, are pushed wallward by their neighbours: measured 0.70 -> 0.50 um from the wall and
#   links skipped from about step 500 (the test's negative control).
# - 1000 steps (0.58 ms, 1.2 viscous times): the flow develops from rest and the cells are carried
#   along the tube while pressed together (cell-cell pairs inside r0 = 0.25 um all along).
scene:
  name: hct45_tube12
  description: red blood cells at 45 % tube hematocrit in a 12 um tube, wall shear rate 1000 1/s
domain: {shape: tube, diameter: 12 um, length: 24 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 1000}
modules:
  fluid:
    type: fluid_lbm
    collision: bgk
    tau: 1.0
    reynolds_mode: relaxed
    reynolds: 0.5
    drive: {wall_shear_rate: 1000 1/s}
  cells:
    type: membrane_sl
    mesh: {vertices: 162}
    cells: {placement: random, hematocrit: 0.45, seed: 1, growth_from: 0.5, growth_steps: 6000}
    cell_density: 16667 kg/m^3
  contact: {type: contact_morse, membrane: cells, cell_wall: {r0: 0.75 um}}
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
output: {snapshots: 0, series: 100, checkpoints: 0}

# The tube scene builder followed by the coupled run (tests/scripts/packed_tube_mass.sh): 613-vertex
# red blood cells packed at random to 20 % tube hematocrit in a 14 um tube with the pack stage's wall
# margin (cells.wall_gap, default 1.5 dx), then 200 steps with the fluid, link bounce-back (ald) and
# cell-cell / cell-wall contact. Flow and densities as inputs/tube20_hct20.yaml.
scene: {name: packed_tube_mass}
domain: {shape: tube, diameter: 14 um, length: 16 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 200}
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
    cells: {placement: random, hematocrit: 0.2, seed: 2, growth_from: 0.5}
    cell_density: 6000 kg/m^3
  contact: {type: contact_morse, membrane: cells}
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
output: {snapshots: 0, series: 200, checkpoints: 0}

# Case c of the tiny study of tools/study.py's test (tests/extra.cmake, study_driver_resume): the
# paper decks' modules in a 12 um tube: 2 cells of the 162-vertex mesh packed at random (phi = 0.1),
# coupled to the fluid, 200 particles of 200 nm seeded among them (placement.avoid), two-way coupled,
# Morse contact, the radial analysis;
# 200 steps, a checkpoint every 25. The cells' density is the fluid's simulated one (16667 kg/m^3).
scene: {name: study_c}
domain: {shape: tube, diameter: 12 um, length: 16 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 200}
modules:
  fluid:
    type: fluid_lbm
    collision: bgk
    wall: bouzidi
    reynolds_mode: relaxed
    reynolds: 0.5
    drive: {wall_shear_rate: 1000 1/s}
  cells:
    type: membrane_sl
    mesh: {vertices: 162}
    cells: {placement: random, hematocrit: 0.1, seed: 3, growth_steps: 1000, relax_steps: 200}
    cell_density: 16667 kg/m^3
  particles: {type: brownian_ld, count: 200, diameter: 200 nm, placement: {region: uniform, radius_fraction: 0.6, avoid: cells}}
  contact: {type: contact_morse, particles: particles, membrane: cells}
  cell_coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
  particle_coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}
  radial: {type: radial_analysis, particles: particles, membrane: cells, fluid: fluid, interval_steps: 10, blocks: 4, plot: false}
output: {snapshots: 0, series: 10, checkpoints: 8}

# Checkpoint and restart with every effect (issue 15: "test 2 -> 1 and 1 -> 2 with cells, particles
# and contact"): the scene of cells_all_tube.yaml (two cells coupled to the fluid by link
# bounce-back, 200 two-way coupled particles, Morse contact of every pair), 303 steps with a
# checkpoint every 101 (tests/scripts/restart.sh); the cells cross the slab face at step ~108.
scene: {name: restart_cells_all}
domain: {shape: tube, diameter: 12 um, length: 16 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 303}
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
    cells: {centres: [7.97, 0, 1.35, 7.97, 0, -1.35]}
    cell_density: 16667 kg/m^3
  particles: {type: brownian_ld, count: 200, diameter: 100 nm, placement: {region: uniform, radius_fraction: 0.6, avoid: cells}}
  contact: {type: contact_morse, particles: particles, membrane: cells}
  cell_coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
  particle_coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}
output: {snapshots: 0, series: 3, checkpoints: 3, keep_checkpoints: 3}

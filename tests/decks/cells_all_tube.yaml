# Every effect at once, for the bitwise 1-vs-2-thread and 1-vs-2-rank checks of issue 15: two red
# blood cells coupled to the plasma (link bounce-back with the implicit drag), 200 particles of
# 100 nm two-way coupled, Morse contact of every pair (particle-wall, particle-cell, cell-cell,
# cell-wall). Two ranks split the 32 planes at x = 8 um: both cells start with their centroid 0.03 um
# upstream of that face and are carried across it by the flow (cells.owner_changes counts it; the
# test requires it positive on 2 ranks; measured: at step 108 of 120). The cells are stacked along z
# with their rims ~0.1 um apart (cell-cell pairs inside r0 for the first ~30 steps, contact energy
# from the first step); the particles are seeded in the core among the cells (placement.avoid).
scene: {name: cells_all_tube}
domain: {shape: tube, diameter: 12 um, length: 16 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 120}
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
output: {snapshots: 0, series: 20, checkpoints: 0}

# Morse particle-wall contact in a tube with two-way coupled Brownian particles (issue 8): the
# block to wire into the tube scene of issue 7 (inputs/tube_hct0.yaml). The modules may be listed
# in any order: the scheduler orders them within each phase from what they read and write
# (`hemoscale info` prints the schedule; tests/extra.cmake runs this deck permuted).
# The paper's parameters are the defaults (D_e = 1e7 kT, beta = 2 1/um, r0 = d_p/2 + 10 nm);
# the particles step linearly implicitly in the contact stiffness (docs/contact.md), so the
# paper's stiffness (dt k/zeta ~ 10 here, ~100 for 10 nm particles) needs no sub-steps.
# With cells, add `membrane: cells` below: particle-cell, cell-cell and cell-wall pairs follow.
# Also used for the bitwise 1-vs-2-thread and 1-vs-2-rank checks (tests/extra.cmake).
scene: {name: contact_tube}
domain: {shape: tube, diameter: 8 um, length: 6 um, dx: 0.5 um}
physics: {temperature: 310 K}
time: {steps: 200}
modules:
  contact:
    type: contact_morse
    particles: particles
    # membrane: cells
    # particle_wall: {depth: 1e7, beta: 2 1/um, gap: 10 nm}   # the paper's set (defaults)
  particles:
    type: brownian_ld
    count: 2000
    diameter: 100 nm
    placement: {region: uniform, radius_fraction: 0.98}
    external_force: [0, 0.2, 0]     # pN, pushes particles onto the +y wall so the contact acts
  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}
  fluid:
    type: fluid_lbm
    collision: trt
    wall: bouzidi           # the fluid's no-slip surface on the true circle, where the particles' Morse wall and reflection are (docs/contact.md)
    drive: {wall_shear_rate: 1000 1/s}
output: {snapshots: 2, series: 10, checkpoints: 0}

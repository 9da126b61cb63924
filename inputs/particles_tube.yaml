# Two-way coupled Brownian particles in tube Poiseuille flow, for bitwise 1-vs-2-thread and
# 1-vs-2-rank checks with `hemoscale run --state-hash` (stencils cross the slab faces). 2000 particles
# of 200 nm seeded at 2r/d_v <= 0.9, pushed across the flow by 0.05 pN so the fluid feels them.
scene: {name: particles_tube}
domain: {shape: tube, diameter: 8 um, length: 6 um, dx: 0.5 um}
physics: {temperature: 310 K}
time: {steps: 200}
modules:
  particles:
    type: brownian_ld
    count: 2000
    diameter: 200 nm
    placement: {region: uniform, radius_fraction: 0.9}
    external_force: [0.05, 0.05, 0]
  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}
  fluid:
    type: fluid_lbm
    collision: trt
    wall: bouzidi           # the fluid's no-slip surface on the true circle, where the particles' Morse wall and reflection are (docs/contact.md)
    drive: {wall_shear_rate: 1000 1/s}
output: {snapshots: 2, series: 10, checkpoints: 0}

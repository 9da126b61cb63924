# Case b of the tiny study of tools/study.py's test (tests/extra.cmake, study_driver_resume): 300
# particles of 200 nm two-way coupled in an 8 um tube, Morse wall contact, the radial analysis with
# equilibrium detection; 300 steps (a second or two), a checkpoint every 50 steps.
scene: {name: study_b}
domain: {shape: tube, diameter: 8 um, length: 4 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 300}
modules:
  fluid:
    type: fluid_lbm
    collision: bgk
    wall: bouzidi
    reynolds_mode: relaxed
    reynolds: 0.5
    drive: {wall_shear_rate: 1000 1/s}
  particles: {type: brownian_ld, count: 300, diameter: 200 nm, placement: {region: uniform, radius_fraction: 0.6}}
  contact: {type: contact_morse, particles: particles}
  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}
  radial: {type: radial_analysis, particles: particles, interval_steps: 10, blocks: 4, equilibrium: detect, plot: false}
output: {snapshots: 0, series: 10, checkpoints: 6}

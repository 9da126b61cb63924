# The cost demonstration of docs/reproduction.md ("A longer run of the same scene"): the paper's
# phi = 0.2, 20 um tube with 1000 particles of 100 nm seeded among the cells, two-way coupled,
# particle-cell contact and the tube statistics every 100 steps, for 3000 steps at the cheaper
# simulated density of inputs/tube20_hct20.yaml (Reynolds relaxed to 0.5: rho_sim 6000 kg/m^3,
# dt 2.08e-7 s) instead of the paper decks' 30000. `hemoscale run` packs the 20 cells first
# (cells.placement: random, as inputs/tube20_hct20.yaml), then runs; the closing profile prints the
# time per phase. Not a result: 3000 steps are t gamma_w = 0.63 from rest.
scene: {name: cost_demo_hct20, description: paper case phi 0.2 d_v 20 um d_p 100 nm (cost demonstration)}
domain: {shape: tube, diameter: 20 um, length: 30 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 3000}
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
    cells: {placement: random, hematocrit: 0.2, seed: 1, growth_from: 0.5}
    cell_density: 6000 kg/m^3
  particles:
    type: brownian_ld
    count: 1000
    diameter: 100 nm
    placement: {region: uniform, radius_fraction: 0.6, avoid: cells}
  pcoupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: two_way}
  contact: {type: contact_morse, membrane: cells, particles: particles}
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
  radial: {type: radial_analysis, particles: particles, membrane: cells, fluid: fluid, interval_steps: 100, lag: 10, plot: false}
output: {snapshots: 2, series: 30, checkpoints: 0}

# Restart of the radial analysis with the tube statistics (issue 16): the module checkpoints its
# accumulated samples (particle radii of the last `lag` samples, counts, squared displacements,
# phi(r), u(r), Q, H_T, the cells' flux, delta_CFL and the margination counts), so a run continued
# from the checkpoints at steps 101 and 202 (on 1 or 2 ranks) ends with the state hash of the
# uninterrupted run (tests/scripts/restart.sh; `radial`'s hash covers every accumulated number).
# One 162-vertex cell across the slab boundary of two ranks in a 10 um tube, 100 particles, lag 2.
scene: {name: restart_tube_stats}
domain: {shape: tube, diameter: 10 um, length: 8 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 303}
modules:
  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0, drive: {wall_shear_rate: 1000 1/s}}
  cells:
    type: membrane_sl
    mesh: {shape: sphere, radius: 2.0 um, vertices: 162}
    cells: {centres: [4.0, 1.0, -0.5]}
    shear_modulus: 6.3 uN/m
    cell_density: 12000 kg/m^3
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid}
  particles: {type: brownian_ld, count: 100, diameter: 100 nm}
  radial: {type: radial_analysis, particles: particles, membrane: cells, fluid: fluid, interval_steps: 10, lag: 2,
           blocks: 2, bins: 5, plot: false}
output: {snapshots: 0, series: 3, checkpoints: 3, keep_checkpoints: 3}

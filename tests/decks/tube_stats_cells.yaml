# The tube statistics of radial_analysis with cells and the fluid (issue 16; docs/analysis.md):
# one 162-vertex spherical cell off the axis across the slab boundary of two ranks in a 10 um
# tube, link bounce-back, 100 particles; 60 steps sampled every 10. (Placed at x = 7 um, across the
# periodic end, the fluid's and the cells' own state hashes differ between 1 and 2 ranks, with or
# without this analysis: a coupler/membrane issue noted in docs/analysis.md, not the analysis's.) The state hash of `radial` covers the
# samples of phi(r), u(r), Q, H_T, the cells' flux, delta_CFL and the margination counts: bitwise
# the same for 1 and 2 threads and for 1 and 2 ranks (tests/extra.cmake).
scene: {name: tube_stats_cells}
domain: {shape: tube, diameter: 10 um, length: 8 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 60}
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
  radial: {type: radial_analysis, particles: particles, membrane: cells, fluid: fluid, interval_steps: 10, blocks: 2,
           bins: 5, plot: false}
output: {snapshots: 0, series: 6, checkpoints: 0}

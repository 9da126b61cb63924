# A coupled cell across the periodic end of the tube, for the 1-vs-2-rank check (tests/extra.cmake):
# one 162-vertex sphere at x = 7 um of an 8 um tube (it spans 5..9 um, i.e. 10..18 nodes of 16),
# link bounce-back in driven flow, 20 steps. On one rank the Correct phase's link values whose
# reader pulls them from a periodic ghost were read stale (the ghosts were not refilled after the
# correction): the fluid after one step differed from the same cell shifted by 8 nodes by 0.57 of
# 24000 in density. Fixed in fluid_lbm's correct_surface_links; 2 ranks were right.
scene: {name: cells_periodic_end}
domain: {shape: tube, diameter: 10 um, length: 8 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 20}
modules:
  fluid: {type: fluid_lbm, collision: bgk, tau: 1.0, drive: {wall_shear_rate: 1000 1/s}}
  cells:
    type: membrane_sl
    mesh: {shape: sphere, radius: 2.0 um, vertices: 162}
    cells: {centres: [7.0, 1.0, -0.5]}
    shear_modulus: 6.3 uN/m
    cell_density: 12000 kg/m^3
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid}
output: {snapshots: 0, series: 5, checkpoints: 0}

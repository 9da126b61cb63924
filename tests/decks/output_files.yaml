# Every file, dataset and attribute docs/output.md documents must exist in this run's output
# (tests/scripts/check_output_doc.py): fluid, particles coupled to it, cells, radial profiles, a
# time series and a checkpoint, in a few steps.
scene: {name: output_files}
domain: {shape: tube, diameter: 12 um, length: 10 um, dx: 0.5 um}
time: {steps: 4}
modules:
  fluid: {type: fluid_lbm, drive: {wall_shear_rate: 1000 1/s}}
  particles: {type: brownian_ld, count: 20, diameter: 100 nm, placement: {region: uniform, radius_fraction: 0.5}}
  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: one_way}
  cells:
    type: membrane_sl
    mesh: {vertices: 162}
    cells: {centres: [5, 0, 0]}
output: {snapshots: 2, series: 2, checkpoints: 1}

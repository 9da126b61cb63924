# Checkpoint and restart of a coupled cell with a cytoplasm 5x as viscous as the plasma (the
# per-node relaxation times follow the inside flags): the scene of restart_cells.yaml. The coupler
# restores the flags from the checkpoint and the viscosity field from them (before the ninth
# session's review fix the field kept the deck's initial cell shape after a restart whose first
# step swept no node).
scene: {name: restart_cells_visc}
domain: {shape: channel, length: 12 um, height: 12 um, width: 12 um, dx: 0.5 um}
time: {steps: 303}
modules:
  fluid:
    type: fluid_lbm
    walls: {top_velocity: 0.06 m/s, bottom_velocity: -0.03 m/s}   # net flow: the flow rate is not a cancellation
  cells:
    type: membrane_sl
    mesh: {shape: sphere, radius: 2.5 um, vertices: 162, perturbation: 0.2}
    cells: {centres: [6.1, 0.1, 6.2]}
    shear_modulus: 720 uN/m
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, viscosity_ratio: 5}
output: {snapshots: 0, series: 3, checkpoints: 3, keep_checkpoints: 3}

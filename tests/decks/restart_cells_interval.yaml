# Restart of a coupled run with the membrane's update_interval (issue 17; tests/scripts/restart.sh):
# tests/decks/restart_cells.yaml with the positions published to the coupler every 4 steps. A
# checkpoint between two publications must carry the published positions (the links and inside
# flags the next steps reuse are built from them), so that the continuation is bitwise.
scene: {name: restart_cells_interval}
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
    update_interval: 4   # checkpoints at 101 and 202: between two publications (101 % 4 = 1, 202 % 4 = 2)
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid}
output: {snapshots: 0, series: 3, checkpoints: 3, keep_checkpoints: 3}

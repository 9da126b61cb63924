# Restart of a fluid-membrane coupled run (issue 14), tests/scripts/restart.sh: bitwise continuation
# from odd and even steps and across rank counts (the coupler keeps nothing between steps; links,
# flags and the Gauss-Seidel correction are rebuilt or applied within each step): a perturbed
# spherical capsule in shear at a generic position, link bounce-back with the implicit drag and the
# Gauss-Seidel correction, every link set rebuilt per step.
scene: {name: restart_cells}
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
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid}
output: {snapshots: 0, series: 3, checkpoints: 3, keep_checkpoints: 3}

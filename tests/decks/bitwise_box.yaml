# Bitwise-reproducibility scene: fully periodic box (every ghost face, edge and corner in use).
scene: {name: bitwise_box}
domain: {shape: box, length: 12 um, height: 10 um, width: 8 um, dx: 0.5 um}
time: {steps: 200}
modules:
  fluid: {type: fluid_lbm, collision: bgk, tau: 0.8}
output: {snapshots: 1, series: 10}

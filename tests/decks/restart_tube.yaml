# Restart scene: TRT, interpolated wall, body force; checkpoints at steps 101 (odd parity), 202, 303.
scene: {name: restart_tube}
domain: {shape: tube, diameter: 10 um, length: 8 um, dx: 0.5 um}
time: {steps: 303}
modules:
  fluid:
    type: fluid_lbm
    collision: trt
    wall: bouzidi
    drive: {wall_shear_rate: 1000 1/s}
output: {snapshots: 3, series: 30, checkpoints: 3, keep_checkpoints: 3}

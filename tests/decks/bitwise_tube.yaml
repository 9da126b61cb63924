# Bitwise-reproducibility scene: TRT, interpolated wall with mass correction, body force, odd step count.
scene: {name: bitwise_tube}
domain: {shape: tube, diameter: 10 um, length: 8 um, dx: 0.5 um}
time: {steps: 301}
modules:
  fluid:
    type: fluid_lbm
    collision: trt
    wall: bouzidi
    drive: {wall_shear_rate: 1000 1/s}
output: {snapshots: 1, series: 10}

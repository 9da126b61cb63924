# The default scene: plasma driven by a body force through a periodic 20 um tube at a wall shear
# rate of 1000 1/s (the flow of the paper's Setup section, without cells or particles).
scene:
  name: default
  description: Poiseuille flow of plasma in a 20 um tube at a wall shear rate of 1000 1/s
domain:
  shape: tube
  diameter: 20 um
  length: 20 um
  dx: 0.5 um
physics:
  temperature: 310 K
  viscosity: 1.2 cP       # plasma: the fluid and any particles read it
time:
  duration: 1 ms          # about 1.7 viscous times R^2/nu at the relaxed Re: the flow is developed
modules:
  fluid:
    type: fluid_lbm
    collision: bgk
    density: 1025 kg/m^3
    tau: 1.0
    reynolds_mode: relaxed
    reynolds: 0.5
    drive:
      wall_shear_rate: 1000 1/s
output:
  snapshots: 5
  series: 100

# One 613-vertex RBC (the paper's mesh) relaxing from a perturbed start with the stand-in vertex drag
# of a 0.5 um bead in plasma; no fluid, so time.dt sets the step (below the membrane's stable step,
# see `hemoscale info`: dt_stable).
scene:
  name: membrane_relax
  description: a spectrin-link RBC relaxing under its own elasticity, vertex drag for the fluid
domain:
  shape: box
  length: 20 um
  height: 20 um
  width: 20 um
  dx: 0.5 um
physics:
  temperature: 310 K
time:
  dt: 2.5e-8 s
  duration: 2e-4 s
modules:
  rbc:
    type: membrane_sl
    mesh:
      vertices: 613
      perturbation: 0.05
    shear_modulus: 6.3 uN/m
    bending_modulus: 2.4e-19 J
output:
  snapshots: 4
  series: 20

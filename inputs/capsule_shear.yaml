# A spherical spectrin-link capsule in simple shear, coupled to the plasma by the paper's link
# bounce-back (issue 14; docs/fluid-membrane.md). Shear between the channel's walls moving at +-U:
# shear rate 2U/H = 1e4 1/s. The shear modulus is chosen for a capillary number
# Ca = mu gamma a / G_s = 1.2e-3 Pa s x 1e4 1/s x 3 um / 720 uN/m = 0.05 (a lattice shear rate of
# 3.6e-4 per step keeps the run short; Re = gamma a^2/nu = 0.075). Radius 6 lattice spacings.
# Swap `method: ald` for `method: ibm` to run the immersed-boundary coupling on the same scene.
# 3000 steps (gamma t = 1.07, ~3.5 min on 2 cores): the capsule tilts and stretches; the Taylor
# deformation settles by gamma t ~ 3-5 (30000 steps).
scene: {name: capsule_shear}
domain: {shape: channel, length: 16 um, height: 16 um, width: 16 um, dx: 0.5 um}
physics: {temperature: 310 K}
time: {steps: 3000}
modules:
  fluid:
    type: fluid_lbm
    walls: {top_velocity: 0.08 m/s, bottom_velocity: -0.08 m/s}
  cells:
    type: membrane_sl
    mesh: {shape: sphere, radius: 3 um, vertices: 642}
    cells: {centres: [8, 0, 8]}
    shear_modulus: 720 uN/m
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
output: {snapshots: 10, series: 100, checkpoints: 0}

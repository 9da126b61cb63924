# The paper's hematocrit-zero case (Dependence on hematocrit, phi = 0): 1000 particles of 100 nm in a
# 20 um tube, seeded at 2r/d_v <= 0.6 (Setup), no cells, plasma driven at a wall shear rate of
# 1000 1/s, for t * gamma_w = 2000 (the paper's equilibrium time). The radial analysis samples every
# 1000 lattice steps (the paper's Delta t) and writes radial_*.h5/.csv and plots at the end.
#
# Cost: 9.6e6 steps of dt = 2.08e-7 s (the fluid's time step at the relaxed Re = 0.5, docs/units.md)
# on 75840 fluid nodes, 7.3e11 node updates: about 1.2 h at the 165 MLUPS measured for the 20 um tube
# on an idle 2-core machine (docs/performance.md; `hemoscale info` says 2.5 h at its nominal 80 MLUPS).
# A demo of the same scene in about a minute (idle machine):
#   hemoscale run inputs/tube_hct0.yaml --set time.strain=20 --set output.snapshots=10
# (t * gamma_w = 20, i.e. 0.02 s: the particles move 2 sqrt(D_B t) ~ 0.55 um across a 10 um radius).
# What this run can and cannot show (docs/analysis.md): radial spreading from the core needs
# ~R^2/D_B = 26 s, while t * gamma_w = 2000 is 2 s; without cells nothing else moves the particles
# across the flow, so C_n(r) at the end is still peaked in the core (D_B t/R^2 = 0.08).
# The wall keeps the particles off by Morse contact (eqn:Morse, the paper's D_e = 1e7 k_BT,
# beta = 2 1/um, r0 = d_p/2 + 10 nm; docs/contact.md); brownian_ld's reflection at d_p/2 stays only
# as a backstop.
scene:
  name: tube_hct0
  description: 1000 particles of 100 nm released from 2r/d_v <= 0.6 in cell-free tube flow at 1000 1/s
domain:
  shape: tube
  diameter: 20 um
  length: 30 um           # L_v >= 10 a_RBC = 29 um (Setup); irrelevant without cells, kept for the paper
  dx: 0.5 um
physics:
  temperature: 310 K
  viscosity: 1.2 cP       # plasma (Setup), for the fluid and the particles: D_B = kT/(3 pi mu d_p) = 3.78e-12 m^2/s at 310 K
time:
  strain: 2000            # t * gamma_w (paper: equilibrium at ~2000)
modules:
  contact:
    type: contact_morse
    particles: particles   # particle-wall pairs only (no cells in this scene)
  particles:
    type: brownian_ld
    count: 1000
    diameter: 100 nm
    placement: {region: uniform, radius_fraction: 0.6}
  coupling: {type: particle_fluid, particles: particles, fluid: fluid, mode: one_way}
  fluid:
    type: fluid_lbm
    collision: bgk
    wall: bouzidi           # the fluid's no-slip surface on the true circle, where the particles' Morse wall and reflection are (docs/contact.md)
    density: 1025 kg/m^3
    tau: 1.0
    reynolds_mode: relaxed
    reynolds: 0.5
    drive: {wall_shear_rate: 1000 1/s}
  radial:
    type: radial_analysis
    particles: particles
    interval_steps: 1000  # the paper's Delta t of 1000 lattice steps (eqn:raddiff)
output:
  snapshots: 20           # fields and particle snapshots; `hemoscale analyze` on them has Delta t = run/20
  series: 200
  checkpoints: 4

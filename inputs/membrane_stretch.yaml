# Optical-tweezers stretching of the paper's 613-vertex RBC at 100 pN per side (Mills et al. 2004;
# docs/membrane.md): 2 % of the vertices on each side carry the load; the weak vertex drag only
# speeds up reaching the equilibrium (no fluid). Diagnostics rbc.diameter_axial/transverse in the
# series; expect D_A ~ 14.0 um and D_T ~ 4.9 um at the end.
scene:
  name: membrane_stretch
  description: RBC stretched by optical tweezers, 100 pN per side
domain: {shape: box, length: 24 um, height: 12 um, width: 12 um, dx: 0.5 um}
physics: {temperature: 310 K}
time:
  dt: 9e-7 s
  steps: 6000
modules:
  rbc:
    type: membrane_sl
    mesh: {vertices: 613}
    drag: 3e-12 N*s/m
    load: {force: 100 pN, fraction: 0.02}
output: {snapshots: 4, series: 60}

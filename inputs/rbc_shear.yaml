# One red blood cell (the paper's 613-vertex spectrin-link membrane, stress-free Evans-Fung shape) in
# simple shear between the channel's walls moving at +-U, coupled to the plasma by the paper's link
# bounce-back (issue 14; docs/fluid-membrane.md, "A red blood cell in shear"). Viscosity ratio 1
# (cytoplasm = plasma, the paper's choice; physiological is about 5).
# Shear rate 2U/H = 2 x 4.98 mm/s / 12 um = 830 1/s, shear stress mu gamma = 1.0 Pa, capillary number
# Ca = mu gamma a_RBC / G_s = 1.2e-3 x 830 x 2.9e-6 / 6.3e-6 = 0.46: the cell tank-treads (swinging):
# the disc starts across the flow, turns to an inclination of ~12-20 deg and stays there while its
# membrane circulates (half a turn takes ~13 strain units; 4 pi f/gamma ~ 0.48). Below ~0.2 Pa
# (Ca < 0.1; try walls at +-1 mm/s, i.e. 166 1/s) it tumbles instead.
# Time step: the Reynolds number U H/nu relaxed to 2 (a cell Reynolds number gamma a^2/nu = 0.4) makes
# the simulated plasma 40000 kg/m^3 (dt = 1.4 us); the cell's density is raised with it, as
# inputs/rbc_tube10.yaml does (a fictitious inertia: the membrane then needs 1 sub-step, not 2 as at
# 1100 kg/m^3; docs/fluid-membrane.md, "Vertex mass").
# 24 ms = 20 strain units = 17200 steps, about 70 s on 1 thread (the fluid starts at rest and
# reaches the Couette profile within ~400 steps). Cells and fluid are in out/rbc_shear/ (ParaView:
# scene.xmf). The inclination and the membrane's phase per snapshot, and 4 pi f/gamma from the last
# half turn: `/usr/bin/python3 tools/rbc_shear_angles.py out/rbc_shear 830` (measured: theta
# settles at 12-20 deg, the marker turns 199 deg, 4 pi f/gamma = 0.487).
scene:
  name: rbc_shear
  description: one red blood cell tank-treading in simple shear at 1 Pa (Ca 0.46), viscosity ratio 1
domain: {shape: channel, length: 16 um, height: 12 um, width: 10 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {duration: 24 ms}
modules:
  fluid:
    type: fluid_lbm
    collision: bgk
    tau: 1.0
    reynolds_mode: relaxed
    reynolds: 2
    walls: {top_velocity: 4.98 mm/s, bottom_velocity: -4.98 mm/s}
  cells:
    type: membrane_sl
    cells: {centres: [8, 0, 5], axis: x}
    cell_density: 40000 kg/m^3
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
output: {snapshots: 24, series: 200, checkpoints: 0}

# One red blood cell (the paper's 613-vertex spectrin-link membrane) in a 10 um tube, coupled to the
# plasma by the paper's link bounce-back (issue 14; docs/fluid-membrane.md, "A cell in a 10 um
# tube"). The disc starts across the flow (cells.axis: x) on the tube's axis and folds into a
# parachute; it travels faster than the mean flow. Wall shear rate 1000 1/s (the paper's), so
# Ca = mu gamma_w a_RBC / G_s = 1.2e-3 x 1000 x 2.9e-6 / 6.3e-6 = 0.55 (the paper's a_RBC = 2.9 um,
# its effective hydrodynamic radius; `hemoscale info` prints it).
# Time step: the Reynolds number relaxed to 0.5 (the tube scenes' choice, docs/fluid.md) raises the
# simulated density to 24000 kg/m^3; the cell's density is raised with it so that the vertex mass
# keeps its ratio to the fluid's (the paper's M is a fictitious inertia: docs/fluid-membrane.md,
# "Vertex mass"). The physical 1100 kg/m^3 runs too (0.056 fluid-node masses per vertex: v/U 1.3954
# against 1.3952 here); the heavier vertex keeps the membrane's stable step above dt in every scene.
# 6000 steps (5 ms). Figures: `hemoscale run inputs/rbc_tube10.yaml` then
# `/usr/bin/python3 tools/plot_cell_profile.py out/rbc_tube10` (side view and velocity ratio).
scene:
  name: rbc_tube10
  description: one red blood cell in a 10 um tube at a wall shear rate of 1000 1/s (parachute)
domain: {shape: tube, diameter: 10 um, length: 20 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {duration: 5 ms}
modules:
  fluid:
    type: fluid_lbm
    collision: bgk
    tau: 1.0
    reynolds_mode: relaxed
    reynolds: 0.5
    drive: {wall_shear_rate: 1000 1/s}
  cells:
    type: membrane_sl
    cells: {centres: [10, 0, 0], axis: x}
    cell_density: 24000 kg/m^3
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
output: {snapshots: 20, series: 200, checkpoints: 0}

# A few red blood cells in the paper's 20 um tube (issue 14's "a few cells in the 20 um tube"),
# coupled to the plasma by the paper's link bounce-back: four 613-vertex cells placed across the
# flow (cells.axis: x), one on the axis and three off it, 7.5 um apart along the tube (tube
# hematocrit 4 x 93.3 um^3 / (pi 10^2 30 um^3) = 4.0 %). The off-axis cells tilt, fold and drift
# toward the axis while the flow carries them. The paper's wall shear rate (1000 1/s, Ca = 0.55)
# and plasma; the Reynolds number relaxed to 0.5 as in inputs/rbc_tube10.yaml, which raises the
# fluid's simulated density to 6000 kg/m^3 in this tube; the cells' density is raised with it
# (vertex mass 1.23 fluid-node masses, a fictitious inertia that keeps the membrane at one sub-step:
# docs/fluid-membrane.md, "Vertex mass"). 5 ms (24000 steps): about 10-20 min on 2 cores. Shorter: --steps N.
# For random placement at a target hematocrit see issue 16's tube builder.
scene:
  name: rbc_tube20_few
  description: four red blood cells in the paper's 20 um tube at a wall shear rate of 1000 1/s
domain: {shape: tube, diameter: 20 um, length: 30 um, dx: 0.5 um}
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
    cells: {centres: [4, 0, 0, 11.5, 4.5, 0, 19, 0, -4.5, 26.5, -4.5, 0], axis: x}
    cell_density: 6000 kg/m^3
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
output: {snapshots: 20, series: 200, checkpoints: 2}

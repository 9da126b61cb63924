# The paper's tube scene at 20 % hematocrit (Setup section; issue 16, docs/scenes.md): a 20 um tube,
# 30 um long (lumen pi 10^2 30 = 9425 um^3), red blood cells of the paper's 613-vertex membrane
# placed at random without overlap by the tube scene builder: `hemoscale run` first packs them
# (shrunken to half size, inserted at random positions and rotations, grown to full size over
# cells.growth_steps with the Morse cell-cell and cell-wall contact keeping them apart, vertex drag
# and no fluid), writes out/tube20_hct20/cells_packed.h5 and starts the coupled run from it.
# `hemoscale pack inputs/tube20_hct20.yaml` runs the packing alone and prints the achieved tube
# hematocrit, the smallest gaps and the cells' area and volume errors.
# Flow and time step as inputs/rbc_tube10.yaml: wall shear rate 1000 1/s (Ca = 0.55 with the
# paper's a_RBC), the Reynolds number relaxed to 0.5 (simulated density 6000 kg/m^3 in this
# 20 um tube: `hemoscale info` prints fluid.density_simulated) and the cells' density raised with
# it, so that the vertex mass keeps its ratio to the fluid's (1.23 fluid-node masses; a fictitious
# inertia that keeps the membrane at one sub-step: docs/fluid-membrane.md, "Vertex mass").
scene:
  name: tube20_hct20
  description: red blood cells at 20 % tube hematocrit in a 20 um tube, wall shear rate 1000 1/s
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
    cells: {placement: random, hematocrit: 0.2, seed: 1, growth_from: 0.5}
    cell_density: 6000 kg/m^3
  contact: {type: contact_morse, membrane: cells}
  coupling: {type: fluid_membrane, membrane: cells, fluid: fluid, method: ald}
output: {snapshots: 20, series: 200, checkpoints: 0}

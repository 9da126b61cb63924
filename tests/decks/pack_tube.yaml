# The tube scene builder for the bitwise 1-vs-2-thread check (tests/extra.cmake): `hemoscale run`
# packs 4 cells of the 162-vertex mesh at random in a 12 um tube (cells.placement: random), then
# runs 20 steps of membrane + contact from the packed file; the state hash covers the packing and the
# particles seeded among the packed cells (placement.avoid; distributed over the ranks' slabs).
scene: {name: pack_tube}
domain: {shape: tube, diameter: 12 um, length: 16 um, dx: 0.5 um}
time: {steps: 20, dt: 1e-7 s}
modules:
  cells:
    type: membrane_sl
    mesh: {vertices: 162}
    cells: {placement: random, hematocrit: 0.2, seed: 3, growth_steps: 1500, relax_steps: 300}
  contact: {type: contact_morse, membrane: cells}
  particles:
    type: brownian_ld
    count: 400
    diameter: 200 nm
    placement: {region: uniform, radius_fraction: 0.9, avoid: cells}
output: {snapshots: 0, series: 5, checkpoints: 0}

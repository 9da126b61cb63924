# Brownian particles in a quiescent solvent (no fluid module: u = 0), for bitwise 1-vs-2-thread and
# 1-vs-2-rank checks (`hemoscale run --state-hash`): 5000 particles of 100 nm crossing the periodic
# faces of a 10 um box, trapped weakly and pushed along x.
scene: {name: particles_box}
domain: {shape: box, length: 10 um, width: 10 um, height: 10 um, dx: 0.5 um}
physics: {temperature: 310 K, viscosity: 1.2 cP}
time: {steps: 200, dt: 1e-3 s}
modules:
  particles:
    type: brownian_ld
    count: 5000
    diameter: 100 nm
    external_force: [0.002, 0, 0]   # pN: drift 1.8 um/s along x
    trap: {stiffness: 1e-9 N/m}
output: {snapshots: 2, series: 10, checkpoints: 0}

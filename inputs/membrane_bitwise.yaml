# Bitwise-reproducibility scene for the membrane (issue 5): two perturbed 613-vertex cells relaxing
# for 300 steps with a 50 pN stretching load; compare `--state-hash` of `--threads 1` and `--threads 2`
# (tests/scripts/compare_runs.sh).
scene: {name: membrane_bitwise}
domain: {shape: box, length: 24 um, height: 12 um, width: 12 um, dx: 0.5 um}
time: {dt: 2e-7 s, steps: 300}
modules:
  rbc:
    type: membrane_sl
    mesh: {vertices: 613, perturbation: 0.1, seed: 7}
    cells: {centres: [-5, 0, 0, 5, 0, 0]}
    drag: 3e-12 N*s/m
    load: {force: 50 pN, fraction: 0.02}
output: {snapshots: 1, series: 10}

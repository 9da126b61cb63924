#!/usr/bin/env bash
# state_hashes.sh HEMOSCALE [OUTDIR]: the state hash of every bitwise deck of tests/ (one thread,
# one rank; RANKS=2 for two MPI ranks), one line each, to compare a refactor's behaviour against the
# code before it.
set -euo pipefail
exe=$1 out=${2:-/tmp/hemoscale_state_hashes}
here=$(cd "$(dirname "$0")/.." && pwd)
for deck in tests/decks/bitwise_tube.yaml tests/decks/bitwise_box.yaml inputs/membrane_bitwise.yaml \
            inputs/particles_box.yaml inputs/particles_tube.yaml tests/decks/radial_tube.yaml \
            inputs/contact_tube.yaml tests/decks/contact_cells.yaml tests/decks/restart_tube.yaml \
            tests/decks/restart_particles.yaml tests/decks/bitwise_cells.yaml tests/decks/restart_cells.yaml \
            tests/decks/cells_all_tube.yaml tests/decks/restart_cells_interval.yaml \
            tests/decks/restart_cells_visc.yaml tests/decks/cells_periodic_end.yaml; do
  name=$(basename "$deck" .yaml)
  launch=()
  [[ ${RANKS:-1} -gt 1 ]] && launch=(mpirun -np "$RANKS" --oversubscribe)
  h=$(OMP_NUM_THREADS=1 "${launch[@]}" "$exe" run "$here/$deck" --quiet --state-hash --threads 1 --out "$out/$name" | grep '^state hash' | tr '\n' ' ' || echo "state hash: FAILED")
  printf '%-22s %s\n' "$name" "$h"
done

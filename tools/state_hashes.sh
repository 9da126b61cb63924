#!/usr/bin/env bash
# state_hashes.sh HEMOSCALE [OUTDIR]: the state hash of every bitwise deck of tests/ (one thread,
# one rank), one line each, to compare a refactor's behaviour against the code before it.
set -euo pipefail
exe=$1 out=${2:-/tmp/hemoscale_state_hashes}
here=$(cd "$(dirname "$0")/.." && pwd)
for deck in tests/decks/bitwise_tube.yaml tests/decks/bitwise_box.yaml inputs/membrane_bitwise.yaml \
            inputs/particles_box.yaml inputs/particles_tube.yaml tests/decks/radial_tube.yaml \
            inputs/contact_tube.yaml tests/decks/contact_cells.yaml tests/decks/restart_tube.yaml \
            tests/decks/restart_particles.yaml tests/decks/bitwise_cells.yaml tests/decks/restart_cells.yaml; do
  name=$(basename "$deck" .yaml)
  h=$(OMP_NUM_THREADS=1 "$exe" run "$here/$deck" --quiet --state-hash --threads 1 --out "$out/$name" | grep '^state hash' || echo "state hash: FAILED")
  printf '%-22s %s\n' "$name" "$h"
done

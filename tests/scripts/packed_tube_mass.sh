#!/usr/bin/env bash
# packed_tube_mass.sh HEMOSCALE DECK OUTDIR "LAUNCH"
# The tube scene builder, then the coupled run (tests/decks/packed_tube_mass.yaml), under LAUNCH
# (e.g. 2 ranks: link pairs split over the slab boundary). Requires, from series.csv:
#  - coupling.wall_links_skipped = 0: the pack stage's wall margin (cells.wall_gap, 1.5 dx) keeps
#    every membrane crossing between two fluid nodes;
#  - the fluid's mass kept to 1e-12 relative over 200 steps: the collision's round-off is ~1e-16
#    per node and step (test_mass.cpp), 200 steps ~2e-14; with each direction of a two-sheet link
#    bounced at its own crossing's velocity (the rule before LinkSet::vert_far) the 20-cell tube
#    (inputs/tube20_hct20.yaml) gained 3.7e-5 in 300 steps;
#  - coupling.link_mass_source = 0 (the links' wall terms, fixed-point, cancel pairwise exactly).
# Negative control: packed with a wall margin of 0.2 um (0.4 dx) the coupled run skips wall links.
set -euo pipefail
exe=$1 deck=$2 out=$3 launch=${4:-}
rm -rf "$out"
$launch $exe run "$deck" --quiet --threads 1 --out "$out/a"
$exe run "$deck" --quiet --set "modules.cells.cells.wall_gap=0.2 um" --out "$out/b"
check() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1] + "/series.csv")))
head, rows = [h.split(" [")[0] for h in rows[0]], rows[1:]
col = lambda name: [float(r[head.index(name)]) for r in rows]
m = col("fluid.mass"); skipped = col("coupling.wall_links_skipped")[-1]; src = col("coupling.link_mass_source")[-1]
drift = max(abs(x - m[0]) for x in m) / m[0]
print(f"{sys.argv[1]}: {len(rows) - 1} steps, fluid mass drift {drift:.3e}, link_mass_source {src:.3e}, wall_links_skipped {skipped:.0f}")
if sys.argv[2] == "margin":
    ok = skipped == 0 and drift < 1e-12 and abs(src) < 1e-12
else:
    ok = skipped > 0
sys.exit(0 if ok else 1)
PY
}
check "$out/a" margin || { echo "FAIL: the packed coupled run skipped wall links or changed the fluid's mass"; exit 1; }
check "$out/b" control || { echo "FAIL: negative control: cells packed 0.2 um from the wall skipped no wall link"; exit 1; }
echo "packed tube: no wall link skipped, mass kept; the control (0.2 um margin) skips wall links"

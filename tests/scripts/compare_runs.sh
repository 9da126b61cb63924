#!/usr/bin/env bash
# compare_runs.sh HEMOSCALE DECK OUTDIR "LAUNCH A" "ARGS A" "LAUNCH B" "ARGS B" [COLUMNS]
# Runs DECK twice (LAUNCH: "" or e.g. "mpirun -np 2 --oversubscribe") and requires identical state
# hashes (bitwise fields) and time-series scalars equal to 1e-12 relative. The columns that depend
# on the run's layout by design (<module>.rank_changes of particles, <module>.owner_changes of
# cells: migrations between ranks) are left out of the comparison. COLUMNS (optional, comma-
# separated): such columns whose last value in run B must be positive (the layout was exercised).
set -euo pipefail
exe=$1 deck=$2 out=$3 la=$4 a=$5 lb=$6 b=$7 skip=${8:-}
ha=$($la $exe run "$deck" --quiet --state-hash --out "$out/a" $a | grep '^state hash')
hb=$($lb $exe run "$deck" --quiet --state-hash --out "$out/b" $b | grep '^state hash')
echo "[$la $a] $ha"
echo "[$lb $b] $hb"
[ -n "$ha" ] || { echo "no state hash printed"; exit 1; }
[ "$ha" = "$hb" ] || { echo "FAIL: states differ"; exit 1; }
echo "fields bitwise identical"
# Scalars: same rows and columns, every value within 1e-12 relative (absolute floor 1e-300).
for name in ${skip//,/ }; do
  case "$name" in *.rank_changes|*.owner_changes) ;; *) echo "FAIL: $name is not a layout column"; exit 1 ;; esac
  col=$(head -1 "$out/b/series.csv" | awk -F, -v s="$name" '{ for (i = 1; i <= NF; i++) { c = $i; sub(/ \[.*$/, "", c); if (c == s) print i } }')
  [ -n "$col" ] || { echo "FAIL: no series column $name"; exit 1; }
  last=$(tail -1 "$out/b/series.csv" | cut -d, -f"$col")
  echo "$name at the end of run B: $last"
  awk -v v="$last" 'BEGIN { exit !(v > 0) }' || { echo "FAIL: $name is not positive in run B"; exit 1; }
done
paste -d, "$out/a/series.csv" "$out/b/series.csv" | awk -F, 'NR == 1 { n = NF / 2;
    for (i = 1; i <= n; i++) { c = $i; sub(/ \[.*$/, "", c); if (c ~ /\.(rank|owner)_changes$/) sk[i] = 1 }; next }
  { for (i = 1; i <= n; i++) { if (i in sk) continue; x = $i; y = $(i + n); d = x - y; if (d < 0) d = -d;
      m = (x < 0 ? -x : x); if ((y < 0 ? -y : y) > m) m = (y < 0 ? -y : y);
      if (d > 1e-12 * m + 1e-300) { printf "FAIL: row %d column %d: %s vs %s\n", NR, i, x, y; bad = 1 } } }
  END { if (bad) exit 1; print "scalars agree to 1e-12" }'

#!/usr/bin/env bash
# radial_run_analyze.sh HEMOSCALE DECK OUTDIR
# `hemoscale run` on a tube deck with a radial_analysis module writes the result files and says
# where they are; `hemoscale analyze` on the run's particle snapshots (taken at the in-run sampling
# cadence) reproduces them: identical counts, every number within 1e-10 relative (the snapshots hold
# positions in um, converted once more: round-off only); coarser snapshots are flagged as limiting
# Delta t; analyze refuses a folder without a run.
set -euo pipefail
exe=$1 deck=$2 out=$3
rm -rf "$out"
log=$($exe run "$deck" --quiet --out "$out/run")
echo "$log" | grep -q "radial analysis 'radial': .* results in $out/run/radial_analysis.h5" \
  || { echo "FAIL: the run does not say where the results are"; echo "$log"; exit 1; }
for f in radial_analysis.h5 radial_analysis_profiles.csv radial_analysis_average.csv radial_analysis_drr_series.csv; do
  [ -s "$out/run/$f" ] || { echo "FAIL: $out/run/$f missing or empty"; exit 1; }
done
alog=$($exe analyze "$out/run" --no-plot)
echo "$alog" | grep -q "results in $out/run/analyze/radial_analysis.h5" || { echo "FAIL: analyze output"; echo "$alog"; exit 1; }
for f in radial_analysis_profiles.csv radial_analysis_average.csv radial_analysis_drr_series.csv; do
  a="$out/run/$f" b="$out/run/analyze/$f"
  [ "$(grep -vc '^#' "$a")" = "$(grep -vc '^#' "$b")" ] || { echo "FAIL: $f: row counts differ"; exit 1; }
  [ "$(grep -vc '^#' "$a")" -gt 2 ] || { echo "FAIL: $f: no data rows"; exit 1; }
  paste -d, <(grep -v '^#' "$a") <(grep -v '^#' "$b") | awk -F, -v f="$f" 'NR == 1 { n = NF / 2; next }
    { for (i = 1; i <= n; i++) { x = $i; y = $(i + n);
        if (x == "nan" || y == "nan") { if (x != y) { printf "FAIL: %s row %d column %d: %s vs %s\n", f, NR, i, x, y; bad = 1 } continue }
        d = x - y; if (d < 0) d = -d; m = (x < 0 ? -x : x); if ((y < 0 ? -y : y) > m) m = (y < 0 ? -y : y);
        if (d > 1e-10 * m) { printf "FAIL: %s row %d column %d: %s vs %s\n", f, NR, i, x, y; bad = 1 } } }
    END { if (bad) exit 1; printf "%s: in-run and analyze agree to 1e-10 relative\n", f }'
done
cmp -s <(grep -v '^#' "$out/run/radial_analysis_profiles.csv") <(grep -v '^#' "$out/run/analyze/radial_analysis_profiles.csv") \
  && echo "profiles bitwise identical" || { echo "FAIL: in-run and analyze profiles are not bitwise identical (docs/analysis.md says they are)"; exit 1; }
# Snapshots coarser than the run's Delta t: analyze says that they limit Delta t.
$exe run "$deck" --quiet --out "$out/coarse" --set output.snapshots=5 > /dev/null
clog=$($exe analyze "$out/coarse" --no-plot)
echo "$clog" | grep -q "limit Delta t to 0.000185185 s; the run's analysis used 4.62963e-05 s" \
  || { echo "FAIL: no note on the snapshot cadence"; echo "$clog"; exit 1; }
# A folder that is not a run's output.
mkdir -p "$out/empty"
if msg=$($exe analyze "$out/empty" 2>&1); then echo "FAIL: analyze accepted an empty folder"; exit 1; fi
echo "$msg" | grep -q "holds no resolved.yaml" || { echo "FAIL: unclear message: $msg"; exit 1; }
echo "ok"

#!/usr/bin/env bash
# tube_stats_analyze.sh HEMOSCALE DECK OUTDIR
# Issue 16: "the analyses of a run and of its saved output agreeing", for the tube statistics of
# the cells. The run (tests/decks/tube_stats_cells.yaml, snapshots at the in-run sampling cadence)
# computes phi(r), phi over the lumen, H_T, delta_CFL, the margination ratio and the region D_rr
# in-run; `hemoscale analyze` recomputes them from the saved cell and particle snapshots: every
# value within 1e-9 relative (the snapshots hold vertices in um, converted once more: round-off).
# Negative control: with one cell snapshot removed analyze refuses and names the missing file.
set -euo pipefail
exe=$1 deck=$2 out=$3
rm -rf "$out"
$exe run "$deck" --quiet --out "$out/run" --set output.snapshots=6 > /dev/null
alog=$($exe analyze "$out/run" --no-plot)
echo "$alog" | grep -q "tube hematocrit H_T" || { echo "FAIL: analyze printed no tube statistics"; echo "$alog"; exit 1; }
/usr/bin/python3 - "$out/run/radial_analysis.h5" "$out/run/analyze/radial_analysis.h5" <<'PY'
import sys, math, h5py
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
bad = 0
# relative to the quantity's scale: an error bar (a difference of block means) carries the round-off
# of the values it is computed from
def close(x, y, scale=0.0):
    if math.isnan(x) or math.isnan(y): return math.isnan(x) and math.isnan(y)
    return abs(x - y) <= 1e-9 * max(abs(x), abs(y), scale, 1e-300)
for name in ("tube_time", "phi", "phi_average", "phi_average_error", "phi_lumen", "hematocrit_tube", "cfl_thickness"):
    x, y = a[name][()].ravel(), b[name][()].ravel()
    scale = max(abs(v) for v in a["phi_average"][()].ravel()) if name == "phi_average_error" else 0.0
    if len(x) != len(y) or len(x) < 2 or not all(close(p, q, scale) for p, q in zip(x, y)):
        print("FAIL: dataset", name, "differs:", x[:4], y[:4]); bad = 1
for name in ("phi_tube", "hematocrit_tube_average", "cfl_thickness_average", "margination_ratio", "drr_core", "drr_cfl"):
    for suffix in ("", "_error"):
        k = name + suffix
        if k not in a.attrs or k not in b.attrs:
            print("FAIL: attribute", k, "missing"); bad = 1; continue
        if not close(float(a.attrs[k]), float(b.attrs[k]), abs(float(a.attrs[name]))):
            print("FAIL: attribute", k, a.attrs[k], b.attrs[k]); bad = 1
print("in-run: H_T %.6g, delta_CFL %.4g um, margination %.4g; analyze: %.6g, %.4g um, %.4g" % (
    a.attrs["hematocrit_tube_average"], 1e6 * a.attrs["cfl_thickness_average"], a.attrs["margination_ratio"],
    b.attrs["hematocrit_tube_average"], 1e6 * b.attrs["cfl_thickness_average"], b.attrs["margination_ratio"]))
sys.exit(bad)
PY
rm "$out/run/cells_000000030.h5"
if msg=$($exe analyze "$out/run" --no-plot 2>&1); then echo "FAIL: analyze ran without a cell snapshot"; exit 1; fi
echo "$msg" | grep -q "cells_000000030.h5' is missing" || { echo "FAIL: unclear message: $msg"; exit 1; }
echo "ok: the tube statistics of the run and of its saved output agree; a missing cell snapshot is refused"

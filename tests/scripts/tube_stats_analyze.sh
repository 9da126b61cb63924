#!/usr/bin/env bash
# tube_stats_analyze.sh HEMOSCALE DECK OUTDIR
# Issue 16: "the analyses of a run and of its saved output agreeing", for the tube statistics. The
# run (tests/decks/tube_stats_cells.yaml, snapshots at the in-run sampling cadence) computes phi(r),
# phi over the lumen, H_T, delta_CFL, the margination ratio and the region D_rr (the cells' part)
# and u(r), gamma(r), Q, mu_app, H_D and H_T/H_D (the fluid's part) in-run; `hemoscale analyze`
# recomputes them from the saved cell, fields and particle snapshots: every value within 1e-9
# relative (round-off only: the snapshots hold vertices in um and velocities u dx/dt summed in m/s,
# where the run sums lattice u and converts the sum; measured 6.5e-15, error bars and gamma(r)
# relative to their profile's largest value).
# Negative controls: with one fields snapshot, then one cell snapshot removed analyze refuses and
# names the missing file.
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
worst = 0.0
def rel(x, y, scale):
    return abs(x - y) / max(abs(x), abs(y), scale, 1e-300) if math.isfinite(x) and math.isfinite(y) else 0.0
# profile errors and gamma(r) (differences of neighbouring bins' u) relative to their profile's scale
scaled = {"phi_average_error": "phi_average", "u_axial_average_error": "u_axial_average",
          "shear_rate_average": "shear_rate_average", "shear_rate_average_error": "shear_rate_average"}
for name in ("tube_time", "phi", "phi_average", "phi_average_error", "phi_lumen", "hematocrit_tube", "cfl_thickness",
             "u_axial", "u_axial_average", "u_axial_average_error", "shear_rate_average", "shear_rate_average_error",
             "flow_rate", "hematocrit_discharge"):
    x, y = a[name][()].ravel(), b[name][()].ravel()
    scale = max(abs(v) for v in a[scaled[name]][()].ravel()) if name in scaled else 0.0
    if len(x) != len(y) or len(x) < 2 or not all(math.isfinite(p) for p in x) or \
       not all(close(p, q, scale) for p, q in zip(x, y)):
        print("FAIL: dataset", name, "differs or is not finite:", x[:4], y[:4]); bad = 1; continue
    worst = max([worst] + [rel(p, q, scale) for p, q in zip(x, y)])
for name in ("phi_tube", "hematocrit_tube_average", "cfl_thickness_average", "margination_ratio", "drr_core", "drr_cfl",
             "flow_rate_average", "apparent_viscosity", "hematocrit_discharge_average", "hematocrit_ratio",
             "flow_rate_poiseuille", "pressure_gradient", "plasma_viscosity"):
    for suffix in ("", "_error") if name not in ("flow_rate_poiseuille", "pressure_gradient", "plasma_viscosity") else ("",):
        k = name + suffix
        if k not in a.attrs or k not in b.attrs:
            print("FAIL: attribute", k, "missing"); bad = 1; continue
        x, y = float(a.attrs[k]), float(b.attrs[k])
        if not math.isfinite(x) or not close(x, y, abs(float(a.attrs[name]))):
            print("FAIL: attribute", k, x, y); bad = 1; continue
        worst = max(worst, rel(x, y, abs(float(a.attrs[name]))))
print("in-run: H_T %.6g, delta_CFL %.4g um, margination %.4g; analyze: %.6g, %.4g um, %.4g" % (
    a.attrs["hematocrit_tube_average"], 1e6 * a.attrs["cfl_thickness_average"], a.attrs["margination_ratio"],
    b.attrs["hematocrit_tube_average"], 1e6 * b.attrs["cfl_thickness_average"], b.attrs["margination_ratio"]))
print("in-run: Q %.6g m^3/s, mu_app/mu %.6g, H_D %.6g; analyze: %.6g, %.6g, %.6g; largest relative difference %.3g" % (
    a.attrs["flow_rate_average"], a.attrs["apparent_viscosity"], a.attrs["hematocrit_discharge_average"],
    b.attrs["flow_rate_average"], b.attrs["apparent_viscosity"], b.attrs["hematocrit_discharge_average"], worst))
sys.exit(bad)
PY
mv "$out/run/fields_000000040.h5" "$out/fields_000000040.h5"
if msg=$($exe analyze "$out/run" --no-plot 2>&1); then echo "FAIL: analyze ran without a fields snapshot"; exit 1; fi
echo "$msg" | grep -q "fields_000000040.h5' is missing" || { echo "FAIL: unclear message: $msg"; exit 1; }
mv "$out/fields_000000040.h5" "$out/run/fields_000000040.h5"
rm "$out/run/cells_000000030.h5"
if msg=$($exe analyze "$out/run" --no-plot 2>&1); then echo "FAIL: analyze ran without a cell snapshot"; exit 1; fi
echo "$msg" | grep -q "cells_000000030.h5' is missing" || { echo "FAIL: unclear message: $msg"; exit 1; }
echo "ok: the tube statistics of the run and of its saved output agree; a missing fields or cell snapshot is refused"

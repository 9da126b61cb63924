#!/usr/bin/env python3
"""Side view of the cells of a run: axial position x against the radial distance from the tube axis
r = sqrt(y^2 + z^2) (um) for every vertex, first and last snapshot, beside the tube wall.
A parachute shows as a cup open towards -x (the flow is +x).

usage: /usr/bin/python3 tools/plot_cell_profile.py OUT_DIR [PNG]   (OUT_DIR holds cells_*.h5)
"""
import glob, sys
import h5py
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]
png = sys.argv[2] if len(sys.argv) > 2 else out.rstrip("/") + "/cell_profile.png"
files = sorted(glob.glob(out + "/cells_*.h5"))
if not files:
    sys.exit(f"no cells_*.h5 in {out}: run a deck with cells and output.snapshots > 0")
fig, ax = plt.subplots(figsize=(6, 4))
for fn, style, label in ((files[0], "o", "start"), (files[-1], ".", "end")):
    with h5py.File(fn, "r") as f:
        x = f["vertices"][:] * 1e6 if f["vertices"][:].max() < 1e-3 else f["vertices"][:]
        t = float(f["time"][0])
    xc = x[:, 0] - x[:, 0].mean()
    r = np.hypot(x[:, 1], x[:, 2])
    ax.plot(xc, r, style, ms=2, label=f"{label} (t = {t * 1e3:.2f} ms)")
    ax.plot(xc, -r, style, ms=2, color=ax.lines[-1].get_color())
ax.set_xlabel("x - x_centroid (um), flow to +x")
ax.set_ylabel("r (um)")
ax.set_aspect("equal")
ax.legend(loc="upper right", fontsize=8)
fig.tight_layout()
fig.savefig(png, dpi=120)
print(png)

# Velocity ratio: the cells' mean vertex velocity over the fluid's mean velocity (flow rate over
# the tube's cross-section), mean over the last tenth of the series.
import csv, math, os, yaml  # noqa: E402
series = os.path.join(out, "series.csv")
resolved = os.path.join(out, "resolved.yaml")
if os.path.exists(series) and os.path.exists(resolved):
    with open(resolved) as f:
        dom = yaml.safe_load(f).get("domain", {})
    d = dom.get("diameter")
    rows = list(csv.DictReader(open(series)))
    cols = [c for c in rows[0] if c.endswith(".velocity_x [m/s]")] if rows else []
    if d is not None and cols and "fluid.flow_rate [m^3/s]" in rows[0]:
        dm = float(str(d).split()[0]) * (1e-6 if "um" in str(d) else 1.0)
        area = math.pi * dm * dm / 4
        tail = rows[-max(1, len(rows) // 10):]
        ratio = sum(float(r[cols[0]]) / (float(r["fluid.flow_rate [m^3/s]"]) / area) for r in tail) / len(tail)
        print(f"velocity ratio v_cell / U_mean = {ratio:.3f} (mean over the last {len(tail)} series rows)")

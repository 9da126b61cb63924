#!/usr/bin/python3
"""Plot the axial-velocity profile of a tube or channel run against Poiseuille flow.

    /usr/bin/python3 tools/plot_tube.py OUTDIR [--png FILE]

Reads the last fields_*.h5 snapshot of OUTDIR (datasets `velocity`, `solid`; attributes
`scene.width`, `fluid.u_max`) and draws (left) u_x against the radius with the analytic parabola
u_max (1 - (r/R)^2), (right) u_x on a cross-section. Writes OUTDIR/profile.png unless --png is given.
"""
import argparse
import glob
import os
import sys

import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--png")
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.outdir, "fields_*.h5")))
    if not files:
        sys.exit(f"plot_tube: no fields_*.h5 in {a.outdir}; run a scene with output.snapshots > 0")
    with h5py.File(files[-1], "r") as f:
        u = f["velocity"][...]          # [nz][ny][nx][3], m/s
        solid = f["solid"][...]         # [nz][ny][nx]
        width = float(f.attrs["scene.width"])
        umax = float(f.attrs["fluid.u_max"])
        dx = float(f.attrs["scene.dx"])
        t = float(f.attrs["time"])
    nz, ny, nx = solid.shape
    y = (np.arange(ny) - 0.5 * (ny - 1)) * dx
    z = (np.arange(nz) - 0.5 * (nz - 1)) * dx
    Z, Y = np.meshgrid(z, y, indexing="ij")
    r = np.sqrt(Y ** 2 + Z ** 2)
    ux = u[..., 0].mean(axis=2)         # average along the periodic axis
    fluid = solid[..., 0] == 0
    R = 0.5 * width
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2))
    rr = np.linspace(0, R, 200)
    ax1.plot(rr * 1e6, umax * (1 - (rr / R) ** 2) * 1e3, "k-", label="Poiseuille, analytic")
    ax1.plot(r[fluid] * 1e6, ux[fluid] * 1e3, ".", ms=3, color="tab:red", label="hemoscale (every fluid node)")
    ax1.set_xlabel("radius r (um)")
    ax1.set_ylabel("axial velocity u_x (mm/s)")
    ax1.set_title(f"t = {t * 1e3:.3g} ms")
    ax1.legend()
    im = ax2.imshow(np.where(fluid, ux * 1e3, np.nan), origin="lower", cmap="viridis",
                    extent=[y[0] * 1e6, y[-1] * 1e6, z[0] * 1e6, z[-1] * 1e6])
    ax2.add_patch(plt.Circle((0, 0), R * 1e6, fill=False, color="w", lw=1))
    ax2.set_xlabel("y (um)")
    ax2.set_ylabel("z (um)")
    ax2.set_title("u_x on a cross-section (mm/s)")
    fig.colorbar(im, ax=ax2)
    fig.tight_layout()
    png = a.png or os.path.join(a.outdir, "profile.png")
    fig.savefig(png, dpi=110)
    print(f"plot_tube: wrote {png}")


if __name__ == "__main__":
    main()

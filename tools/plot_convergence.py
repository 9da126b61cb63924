#!/usr/bin/python3
"""Convergence plots of the fluid verification tests.

    /usr/bin/python3 tools/plot_convergence.py BUILD/tests [--out docs/img]

Reads tube_convergence.csv and taylor_green.csv, written by test_tube_convergence and
test_taylor_green in the folder they run in, and draws tube_convergence.png and taylor_green.png.
"""
import argparse
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read(path):
    if not os.path.exists(path):
        sys.exit(f"plot_convergence: {path} is missing; run the verification tests first (ctest -L verification)")
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("folder")
    ap.add_argument("--out", default="docs/img")
    a = ap.parse_args()
    rows = read(os.path.join(a.folder, "tube_convergence.csv"))
    N = [float(r["N"]) for r in rows]
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    ax.loglog(N, [float(r["l2_bouzidi"]) for r in rows], "o-", label="interpolated wall (Bouzidi), L2 velocity")
    ax.loglog(N, [float(r["l2_staircase"]) for r in rows], "s-", label="staircase wall (half-way), L2 velocity")
    ax.loglog(N, [float(r["flow_staircase"]) for r in rows], "s:", color="tab:orange", label="staircase, flow rate")
    ref = float(rows[0]["l2_bouzidi"])
    ax.loglog(N, [ref * (N[0] / n) ** 2 for n in N], "k--", lw=0.8, label="second order")
    ax.loglog(N, [float(rows[0]["l2_staircase"]) * (N[0] / n) for n in N], "k:", lw=0.8, label="first order")
    ax.set_xlabel("nodes across the tube")
    ax.set_ylabel("relative error")
    ax.set_title("Tube Poiseuille, TRT Lambda = 3/16, tau = 1")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "tube_convergence.png"), dpi=110)
    rows = read(os.path.join(a.folder, "taylor_green.csv"))
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for name, mk in (("bgk", "o-"), ("trt", "s-")):
        rr = [r for r in rows if r["collision"] == name]
        n = [float(r["N"]) for r in rr]
        ax.loglog(n, [abs(float(r["nu_error"])) for r in rr], mk, label=f"{name.upper()}, tau = 0.8")
    n = [16, 32, 64]
    ax.loglog(n, [4e-3 * (16 / x) ** 2 for x in n], "k--", lw=0.8, label="second order")
    ax.set_xlabel("nodes per wavelength")
    ax.set_ylabel("|nu_eff / nu - 1|")
    ax.set_title("Taylor-Green vortex decay")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "taylor_green.png"), dpi=110)
    print(f"plot_convergence: wrote {a.out}/tube_convergence.png and {a.out}/taylor_green.png")


if __name__ == "__main__":
    main()

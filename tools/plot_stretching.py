#!/usr/bin/python3
"""Plot the optical-tweezers stretching curve of membrane_sl against Mills et al. 2004.

usage: tools/plot_stretching.py COMPUTED.csv [MORE.csv ...] [-o docs/img/membrane_stretching.png]
                                [--data tests/data/mills2004_stretching.csv]

COMPUTED.csv is what tests/verification/membrane_sl/test_stretching writes (force_pN, DA_um, DT_um, ...);
several files (e.g. the mesh-resolution study) are drawn as separate curves, labelled by their first
comment line. The experimental band is the inferred error-bar columns of the data file.
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    label, rows = None, []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                label = label or line[1:].strip()
                continue
            rows.append(line)
    return label, list(csv.DictReader(rows))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("computed", nargs="+")
    ap.add_argument("-o", "--output", default=os.path.join(here, "..", "docs", "img", "membrane_stretching.png"))
    ap.add_argument("--data", default=os.path.join(here, "..", "tests", "data", "mills2004_stretching.csv"))
    a = ap.parse_args()
    _, m = read(a.data)
    F = [float(r["force_pN"]) for r in m]
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for key, lo, hi, name, col in (("dA_mean_um", "dA_low_um", "dA_high_um", "axial $D_A$", "C0"),
                                   ("dT_mean_um", "dT_low_um", "dT_high_um", "transverse $D_T$", "C1")):
        ax.fill_between(F, [float(r[lo]) for r in m], [float(r[hi]) for r in m], color=col, alpha=0.15, lw=0)
        ax.plot(F, [float(r[key]) for r in m], "o", color=col, mfc="white", label=f"Mills 2004 {name} (band: inferred)")
    styles = ["-", "--", ":", "-."]
    for i, path in enumerate(a.computed):
        label, c = read(path)
        f = [float(r["force_pN"]) for r in c]
        ls = styles[i % len(styles)]
        short = (label or os.path.basename(path)).replace("hemoscale membrane_sl, ", "")
        ax.plot(f, [float(r["DA_um"]) for r in c], ls, color="C0", label=f"$D_A$ {short}")
        ax.plot(f, [float(r["DT_um"]) for r in c], ls, color="C1", label=f"$D_T$ {short}")
    ax.set_xlabel("force per side (pN)")
    ax.set_ylabel("diameter (µm)")
    ax.set_title("Optical-tweezers stretching of an RBC")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="center right")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.output)), exist_ok=True)
    fig.savefig(a.output, dpi=130)
    print("wrote", a.output)


if __name__ == "__main__":
    main()

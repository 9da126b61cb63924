#!/usr/bin/python3
"""Plot the results of the radial analysis (modules/radial_analysis, `hemoscale analyze`):

    /usr/bin/python3 tools/plot_radial.py OUT/radial_analysis.h5 [--times 5] [--bessel A --wall RE]

writes next to the file:
  <stem>_concentration.png  C_n(r)/<C_n> at several times (binomial error bars) and the window
                            average (block-average error bars)
  <stem>_fraction.png       n(r)/N of every radial layer over time (the paper's Fig. evl a)
  <stem>_drr.png            D_rr(r)/D_B over the window (block-average error bars) and the bulk
                            <D_rr>(t)/D_B per time origin
  <stem>_tube.png           (runs with cells or a fluid: `membrane:` / `fluid:` of the module) the
                            local hematocrit phi(r) and the local shear rate gamma(r) over the window
                            (the paper's Fig. ht2 a, b), with the tube statistics in the titles
--bessel A --wall RE (fractions of R: seeded core radius and reflecting-wall radius) overlays the
analytic release from the core, c/cbar = 1 + sum A_n J0(j_n r/Re) exp(-j_n^2 D t/Re^2)
(docs/analysis.md), with J0, J1 from their integral representation (numpy only).
Needs Debian's python3-matplotlib, python3-h5py and python3-numpy.
"""
import argparse
import os
import sys

try:
    import h5py
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    sys.exit(f"plot_radial.py: {e}; use /usr/bin/python3 with python3-matplotlib and python3-h5py")


def bessel_j(n, x):
    """J_n(x) = (1/pi) int_0^pi cos(n t - x sin t) dt (trapezoid, exact to ~1e-12 for x < 700)."""
    t = np.linspace(0.0, np.pi, 8001)
    x = np.atleast_1d(np.asarray(x, float))
    f = np.cos(n * t[None, :] - x[:, None] * np.sin(t)[None, :])
    return np.trapz(f, t, axis=1) / np.pi


def j1_zeros(k):
    z = []
    for m in range(1, k + 1):
        b = (m + 0.25) * np.pi
        x = b - 3.0 / (8.0 * b)
        for _ in range(30):
            j1 = bessel_j(1, x)[0]
            d = bessel_j(0, x)[0] - j1 / x
            x -= j1 / d
        z.append(x)
    return np.array(z)


def core_release_bins(r_in, r_out, a, re, tau, zeros):
    """Fractions of the particles per bin at tau = D t / Re^2 (lengths in units of R)."""
    if tau <= 0.0:  # the seeded step itself (the series converges slowly there)
        ci = np.minimum(np.asarray(r_in), a) ** 2 / a**2
        co = np.minimum(np.asarray(r_out), a) ** 2 / a**2
        return co - ci

    def cum(r):
        r = np.minimum(r, re)
        s = r * r / re**2
        for j in zeros:
            e = np.exp(-j * j * tau)
            if e < 1e-300:
                break
            j0 = bessel_j(0, j)[0]
            A = 2.0 * re * bessel_j(1, j * a / re)[0] / (a * j * j0 * j0)
            s = s + A * e * 2.0 * r * bessel_j(1, j * r / re) / (j * re)
        return s
    return cum(np.asarray(r_out)) - cum(np.asarray(r_in))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("h5")
    ap.add_argument("--times", type=int, default=5, help="profiles drawn (evenly over the run)")
    ap.add_argument("--bessel", type=float, help="seeded core radius / R: overlay the analytic release")
    ap.add_argument("--wall", type=float, default=1.0, help="reflecting wall radius / R (R - d_p/2 for brownian_ld)")
    a = ap.parse_args()
    stem = os.path.splitext(a.h5)[0]
    with h5py.File(a.h5, "r") as f:
        R = float(f.attrs["tube_radius"])
        DB = float(f.attrs["diffusivity_brownian"])
        t = f["time"][()]
        ri, ro, rm = f["r_in"][()] / R, f["r_out"][()] / R, f["r_mid"][()] / R
        conc, cerr = f["concentration"][()], f["concentration_error"][()]
        frac = f["fraction"][()]
        cavg, cavg_e = f["concentration_average"][()], f["concentration_average_error"][()]
        drr, drr_e = f["drr"][()], f["drr_error"][()]
        to, bulk = f["origin_time"][()], f["bulk_drr_series"][()]
        dt = float(f.attrs["dt_msd"])
        bulk_avg, bulk_err = float(f.attrs["bulk_drr"]), float(f.attrs["bulk_drr_error"])
    if len(t) == 0:
        sys.exit(f"plot_radial.py: {a.h5} holds no sample")
    picks = sorted(set(np.linspace(0, len(t) - 1, min(a.times, len(t))).round().astype(int)))
    zeros = j1_zeros(120) if a.bessel else None

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for k, s in enumerate(picks):
        c = f"C{k}"
        lab = f"t = {t[s]:.4g} s" + (f" (D_B t/R^2 = {DB * t[s] / R**2:.3g})" if DB > 0 else "")
        ax.errorbar(rm, conc[s], yerr=cerr[s], fmt="o", ms=4, capsize=2, color=c, label=lab)
        if a.bessel:
            re = a.wall
            p = core_release_bins(ri, ro, a.bessel, re, DB * t[s] / (re * R) ** 2, zeros)
            ax.step(np.r_[ri, ro[-1]], np.r_[p / (ro**2 - ri**2), p[-1] / (ro[-1]**2 - ri[-1]**2)], where="post",
                    color=c, lw=1)
    if len(t) > 1:
        ax.errorbar(rm, cavg, yerr=cavg_e, fmt="s", mfc="none", color="k", capsize=2, label="window average")
    ax.axhline(1.0, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("2r/d_v")
    ax.set_ylabel("C_n(r) / <C_n>")
    ax.set_title("radial number concentration (eqn:radcon)" + ("; lines: Bessel series" if a.bessel else ""))
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(stem + "_concentration.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    nb = frac.shape[1]
    for b in range(nb):
        ax.plot(t, frac[:, b], label=f"{ri[b]:.1f}-{ro[b]:.1f}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("n(r) / N")
    ax.set_title("particle fraction per radial layer (2r/d_v)")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(stem + "_fraction.png", dpi=120)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    scale = DB if DB > 0 else 1.0
    ok = np.isfinite(drr)
    a1.errorbar(rm[ok], drr[ok] / scale, yerr=np.nan_to_num(drr_e[ok]) / scale, fmt="o", capsize=2)
    a1.axhline(1.0 if DB > 0 else 0.0, color="0.6", lw=0.8, ls=":")
    a1.set_xlabel("2r/d_v")
    a1.set_ylabel("D_rr(r) / D_B" if DB > 0 else "D_rr(r) (m^2/s)")
    a1.set_title(f"radial diffusivity, Delta t = {dt:.3g} s (eqn:raddiff)")
    if len(to):
        a2.plot(to, bulk / scale, lw=0.8)
        a2.axhline(bulk_avg / scale, color="k", lw=1, label=f"<D_rr> = {bulk_avg / scale:.4g} +- {bulk_err / scale:.2g}")
        a2.legend(fontsize=8)
    a2.set_xlabel("time origin (s)")
    a2.set_ylabel("<D_rr>(t) / D_B" if DB > 0 else "<D_rr>(t) (m^2/s)")
    fig.tight_layout()
    fig.savefig(stem + "_drr.png", dpi=120)
    plt.close(fig)
    tube = plot_tube(a.h5, stem)
    print(f"plots: {stem}_concentration.png, {stem}_fraction.png, {stem}_drr.png" + (f", {tube}" if tube else ""))


def plot_tube(h5, stem):
    """phi(r) and gamma(r) panels when the file holds the tube statistics (finite values)."""
    with h5py.File(h5, "r") as f:
        if "phi_average" not in f and "shear_rate_average" not in f:
            return None
        R = float(f.attrs["tube_radius"])
        rm = f["r_mid"][()] / R
        phi, phi_e = f["phi_average"][()], f["phi_average_error"][()]
        gam, gam_e = f["shear_rate_average"][()], f["shear_rate_average_error"][()]
        at = {k: float(f.attrs[k]) for k in ("phi_tube", "hematocrit_discharge_average", "apparent_viscosity",
                                             "cfl_thickness_average", "margination_ratio") if k in f.attrs}
    panels = [(phi, phi_e, "phi(r) (local hematocrit)"), (gam, gam_e, "gamma(r) (1/s)")]
    panels = [p for p in panels if np.isfinite(p[0]).any()]
    if not panels:
        return None
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4.2), squeeze=False)
    for ax, (v, e, lab) in zip(axes[0], panels):
        ok = np.isfinite(v)
        ax.errorbar(rm[ok], v[ok], yerr=np.nan_to_num(e[ok]), fmt="o-", capsize=2)
        ax.set_xlabel("2r/d_v")
        ax.set_ylabel(lab)
    t1 = []
    if np.isfinite(at.get("phi_tube", np.nan)):
        t1.append(f"phi_tube = {at['phi_tube']:.4f}")
    if np.isfinite(at.get("cfl_thickness_average", np.nan)):
        t1.append(f"delta_CFL = {at['cfl_thickness_average'] * 1e6:.3g} um")
    if np.isfinite(at.get("margination_ratio", np.nan)):
        t1.append(f"C_n^CFL/<C_n>^core = {at['margination_ratio']:.3g}")
    axes[0][0].set_title(", ".join(t1), fontsize=8)
    t2 = []
    if np.isfinite(at.get("apparent_viscosity", np.nan)):
        t2.append(f"mu_app/mu = {at['apparent_viscosity']:.4g}")
    if np.isfinite(at.get("hematocrit_discharge_average", np.nan)):
        t2.append(f"H_D = {at['hematocrit_discharge_average']:.4f}")
    axes[0][-1].set_title(", ".join(t2), fontsize=8)
    fig.tight_layout()
    fig.savefig(stem + "_tube.png", dpi=120)
    plt.close(fig)
    return stem + "_tube.png"


if __name__ == "__main__":
    main()

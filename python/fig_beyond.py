#!/usr/bin/python3
"""fig:beyond — the figures of paper/BEYOND.md, from the same reduced results as the report.

  beyond_width      (a, b) late dominant wavelength against the channel width Ly for each
                    u_p/u* (eps = 0.80, 0.95), mean ± SE over realizations, with the box modes
                    lambda = Ly/k (k = 1, 2, 3, 4) as grey lines; (c) the late ensemble transverse
                    spectrum at u_p/u* = 2, eps = 0.80 against the wavelength Ly/k for each Ly
                    (power per mode times the number of modes, so that white noise is flat).
  beyond_mechanism  the vorticity observable at u_p/u* = 2: (a) excess enstrophy over its noise
                    floor, (b) baroclinic production int omega B dA, ± SE, for the paper's channel
                    at eps 0.80/0.95, the elastic control and the quasi-1D channel.
  beyond_pressure   measured (virial) pressure over the Helfand EOS pressure of the same strips,
                    on the plateau and next to the piston, against u_p (Hugoniot sweep, eps 0.95).

Inputs: --paper paper/results --beyond paper/results-beyond --out DIR.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import beyond_report as B  # noqa: E402
from hardshock_plots import common as C  # noqa: E402

import numpy as np  # noqa: E402

plt = C.plt


def width_figure(paper: Path, beyond: Path, out: str) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    lys = np.array([w for w, _ in B.WIDTHS])
    grid = np.linspace(lys.min() * 0.9, lys.max() * 1.1, 50)
    for i, e in enumerate(B.EPS):
        ax = axes[i]
        for k in (1, 2, 3, 4):
            ax.plot(grid, grid / k, color="0.8", lw=0.8, zorder=0)
            ax.text(grid[-1], grid[-1] / k, f" Ly/{k}", fontsize=6, color="0.5", va="center")
        for r, col in zip(B.RATIOS, C.colors(len(B.RATIOS))):
            xs, ys, es = [], [], []
            for ly, _, run in B.width_runs(paper, beyond, r, e):
                if run.ok:
                    w = B.wavelengths(run)
                    xs.append(ly)
                    ys.append(w["mean"])
                    es.append(w["se"])
            if xs:
                ax.errorbar(xs, ys, yerr=es, marker="o", ms=4, capsize=2, color=col,
                            label=f"u_p/u* = {r:g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("channel width Ly (λ1)")
        ax.set_ylabel("late dominant wavelength (λ1)")
        C.panel_title(ax, i, f"ε = {e}")
        ax.legend(fontsize=6)
    ax = axes[2]
    for (ly, _, run), col in zip(B.width_runs(paper, beyond, 2.0, "0.80"), C.colors(3)):
        spec = run.data("transverse/spectrum") if run.ok else None
        t = run.data("piston_frame/time") if run.ok else None
        if spec is None or t is None:
            continue
        s = np.nanmean(spec[B.late_mask(t)], axis=0)
        k = np.arange(1, s.size + 1)
        ax.loglog(ly / k, s * s.size, marker=".", color=col, label=f"Ly = {ly:g}")
    ax.set_xlabel("wavelength Ly/k (λ1)")
    ax.set_ylabel("late power × modes")
    C.panel_title(ax, 2, "u_p/u* = 2, ε = 0.80")
    ax.legend(fontsize=6)
    C.save(fig, out, "beyond_width")


MECH = [
    ("ε 0.80, Ly 17.25", "ly17.25/grid_r2.0_eps0.80"),
    ("ε 0.95, Ly 17.25", "ly17.25/grid_r2.0_eps0.95"),
    ("elastic, Ly 17.25", "control/elastic_r2.0_xp100"),
    ("quasi-1D ε 0.80", "control/quasi1d_r2.0_eps0.80"),
    ("quasi-1D ε 0.95", "control/quasi1d_r2.0_eps0.95"),
]


def mechanism_figure(beyond: Path, out: str) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    for (label, d), col in zip(MECH, C.colors(len(MECH), "tab10")):
        run = B.Run(beyond / d)
        t = run.data("vorticity/time") if run.ok else None
        if t is None:
            continue
        ens = run.data("vorticity/series/enstrophy")
        noise = run.data("vorticity/series/enstrophy_noise")
        prod = run.data("vorticity/series/baroclinic_production")
        prod_se = run.data("vorticity/series/baroclinic_production_stderr")
        with np.errstate(invalid="ignore", divide="ignore"):
            axes[0].plot(t, (ens - noise) / noise, color=col, label=label)
        axes[1].plot(t, prod, color=col, label=label)
        axes[1].fill_between(t, prod - prod_se, prod + prod_se, color=col, alpha=0.2, lw=0)
        tpb = run.analysis.get("pullback_time")
        if isinstance(tpb, (int, float)):
            axes[1].axvline(tpb, color=col, ls=":", lw=0.8)
    axes[0].set_ylabel("(enstrophy − noise floor) / floor")
    axes[1].set_ylabel("∫ ω B dA (λ1²/τ1³)")
    for i, ax in enumerate(axes):
        ax.set_xlabel("t since the piston started (τ1)")
        C.panel_title(ax, i)
    axes[1].axhline(0, color="0.6", lw=0.6)
    axes[0].legend(fontsize=6)
    axes[1].text(0.98, 0.02, "dotted: pull-back time", transform=axes[1].transAxes, ha="right",
                 fontsize=6, color="0.4")
    C.save(fig, out, "beyond_mechanism")


def pressure_figure(beyond: Path, out: str) -> None:
    root = beyond / "pressure/hugoniot"
    fig, ax = plt.subplots(figsize=(5, 3.6))
    rows = []
    if root.exists():
        for d in sorted(root.iterdir(), key=lambda p: B.num_or_name(p.name)):
            run = B.Run(d)
            if run.ok and "virial_pressure_plateau" in run.summary:
                rows.append(run)
    if not rows:
        C.no_data(ax, "no pressure sweep")
    else:
        up = np.array([B.num(r.summary["piston_speed"]) for r in rows])
        for key, label, m in (("plateau", "plateau", "o"), ("piston", "next to the piston", "s")):
            p = np.array([r.s(f"virial_pressure_{key}") for r in rows])
            h = np.array([r.s(f"virial_pressure_{key}_helfand") for r in rows])
            ratio = p[:, 0] / h[:, 0]
            err = ratio * np.hypot(p[:, 1] / p[:, 0], h[:, 1] / h[:, 0])
            ax.errorbar(up, ratio, yerr=err, marker=m, ms=4, capsize=2, label=label)
        ax.axhline(1, color="0.6", lw=0.6)
        ax.set_xlabel("u_p (u_rms1)")
        ax.set_ylabel("p (virial) / p (Helfand EOS)")
        ax.legend(fontsize=7)
    C.save(fig, out, "beyond_pressure")


def main(argv=None):
    p = C.parser("beyond", __doc__)
    p.add_argument("--paper", type=Path, required=True)
    p.add_argument("--beyond", type=Path, required=True)
    a = p.parse_args(argv)
    C.apply_style()
    width_figure(a.paper, a.beyond, a.out)
    mechanism_figure(a.beyond, a.out)
    pressure_figure(a.beyond, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

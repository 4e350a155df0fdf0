#!/usr/bin/python3
"""fig:eps95_u20_evolution_with_labels — evolution of the 1D shock structure (paper: u_p = 20,
u* = 10, eps = 0.95).

(a) ensemble temperature profiles T/T1 against lab x at several times (colour = time), the
    piston positions marked; (b) the peak temperature and the temperature at the piston face
    against time (shock/peak_temperature, shock/piston_temperature of fields.h5, +-1 stderr;
    both end when the front reaches the far wall, where the shock reflects),
    with the elastic jump temperature (`hardshock theory shock --up U`) and the level 8% of
    E_A = u*^2/2 (T/T1 = 0.08 u*^2) for reference.

Inputs: --run DIR (fields.h5). Options: --times (default 8 evenly spaced), --frame lab|piston.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import cm, colors as mcolors  # noqa: E402

from hardshock_plots import common as C  # noqa: E402

LABEL = "eps95_u20_evolution"


def main(argv=None):
    p = C.parser(LABEL, __doc__, run="one")
    p.add_argument("--times", type=float, nargs="+", metavar="T", help="profile times (tau1)")
    p.add_argument("--count", type=int, default=8, help="number of profiles when --times is not given")
    p.add_argument("--frame", choices=("lab", "piston"), default="lab", help="x of panel (a)")
    args = p.parse_args(argv)
    C.apply_style()
    try:
        run = C.Run(args.run)
        frame = "lab_frame" if args.frame == "lab" else "piston_frame"
        t, x, T, _ = run.xt("temperature", frame)
    except C.MissingData as e:
        C.note(str(e))
        return C.EXIT_NOTHING
    count = run.optional("fields.h5", f"{frame}/count")
    if count is not None and count.shape == T.shape:
        T = np.where(count > 0, T, np.nan)
    # Once the front reaches the far wall the shock reflects: nothing after that belongs to the
    # piston-driven shock, so profiles and curves stop at the last sample before it.
    t_wall = run.wall_time()
    t_last = float(t[t < t_wall][-1]) if np.isfinite(t_wall) and (t < t_wall).any() else float(t[-1])
    if np.isfinite(t_wall):
        C.note(f"the front reaches the far wall at t = {t_wall:.3g} τ₁: curves end at t = {t_last:.3g}")
    times = args.times or list(np.linspace(t_last / args.count, t_last, args.count))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(7.4, 3.0), constrained_layout=True,
                                 gridspec_kw={"width_ratios": [1.35, 1]})
    norm = mcolors.Normalize(vmin=0, vmax=max(times))
    cmap = plt.get_cmap("viridis")
    xmax = 0.0
    for tw in times:
        k = int(np.argmin(np.abs(t - tw)))
        ok = np.isfinite(T[k])
        if not ok.any():
            continue
        ax.plot(x[ok], T[k][ok], color=cmap(norm(t[k])), lw=1.0)
        if args.frame == "lab":
            xpis = run.up * t[k]
            ax.axvline(xpis, color=cmap(norm(t[k])), lw=0.5, ls=":")
            f = run.front_at(t[k])
            if np.isfinite(f):
                xmax = max(xmax, xpis + 1.5 * f + 3)
        else:
            f = run.front_at(t[k])
            if np.isfinite(f):
                xmax = max(xmax, 1.5 * f + 3)
    if xmax > 0:
        ax.set_xlim(0 if args.frame == "piston" else max(0.0, run.up * min(times) - 3), min(xmax, x[-1]))
    ax.set_ylim(bottom=0)
    ax.set_xlabel(C.X_LAB if args.frame == "lab" else C.X_PISTON)
    ax.set_ylabel(C.TEMP)
    sm = cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, ax=ax, pad=0.01, fraction=0.05).set_label(C.TIME)
    C.panel_title(ax, 0, "temperature profiles" + (" (dotted: piston)" if args.frame == "lab" else ""))

    drawn = False
    for path, col, lab in (("shock/peak_temperature", "tab:red", "peak"),
                           ("shock/piston_temperature", "tab:blue", "at the piston")):
        try:
            ts, v, se = run.series(path)
        except C.MissingData as e:
            C.note(f"{e}: curve skipped")
            continue
        keep = ts <= t_last + 1e-9
        C.band(bx, ts[keep], v[keep], se[keep] if se is not None else None, col, label=lab)
        drawn = True
    th = C.Theory(args.binary)
    if th.available():
        try:
            j = th("shock", up=run.up, model="elastic", eta1=run.eta1)
            bx.axhline(j["temperature_ratio"], color="0.3", lw=0.8, ls="--")
            bx.text(0.98, j["temperature_ratio"], "elastic jump ", transform=bx.get_yaxis_transform(),
                    ha="right", va="top", fontsize=7, color="0.3")
        except C.MissingData as e:
            C.note(str(e))
    if np.isfinite(run.ustar):
        lvl = 0.08 * run.ustar ** 2
        bx.axhline(lvl, color="0.5", lw=0.7, ls=":")
        bx.text(0.02, lvl, "0.08 E_A", transform=bx.get_yaxis_transform(), ha="left", va="bottom",
                fontsize=7, color="0.4")
    if not drawn:
        C.no_data(bx, "shock/peak_temperature, shock/piston_temperature")
    bx.set_xlabel(C.TIME)
    bx.set_ylabel(C.TEMP)
    bx.set_ylim(0, bx.get_ylim()[1] * 1.04)
    bx.set_xlim(0, t_last)
    bx.legend(loc="upper right", bbox_to_anchor=(1, 0.9))
    C.panel_title(bx, 1, "peak and piston temperature")
    fig.suptitle(run.describe(("up", "ustar", "eps")), fontsize=9)
    C.save(fig, args.out, LABEL)
    run.close()
    return C.EXIT_OK


if __name__ == "__main__":
    sys.exit(main())

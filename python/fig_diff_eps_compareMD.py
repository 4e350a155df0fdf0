#!/usr/bin/python3
"""fig:diff_eps_compareMD — evolution of the shock front for several runs (paper: eps = 0.80,
0.90, 0.95 with u* = 10, u_p = 20).

Curves: shock/front_position of each DIR/fields.h5 (ensemble mean distance of the front from
the piston face; the front is where the strip-mean velocity crosses u_p/2), +-1 stderr band.
When DIR/analysis.h5 holds a detected pull-back (pullback/present = 1), its minimum is marked.

Inputs: --runs DIR1 DIR2 ... [--labels ...]. Options: --lab (lab-frame front x_p + distance),
--tmax.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

from hardshock_plots import common as C  # noqa: E402

LABEL = "diff_eps_compareMD"


def pullback(run):
    """(time, min_distance) of the detected pull-back, or None."""
    try:
        f = run.analysis()
    except C.MissingData:
        return None
    try:
        if "pullback/present" in f and float(f["pullback/present"][()]) > 0.5:
            return float(f["pullback/time"][()]), float(f["pullback/min_distance"][()])
    except (KeyError, TypeError, ValueError):
        return None
    return None


def main(argv=None):
    p = C.parser(LABEL, __doc__, run="many")
    p.add_argument("--lab", action="store_true", help="lab-frame front position instead of the distance from the piston")
    p.add_argument("--tmax", type=float, help="time range (tau1)")
    args = p.parse_args(argv)
    C.apply_style()
    try:
        runs = C.load_runs(args.runs)
    except C.MissingData as e:
        C.note(str(e))
        return C.EXIT_NOTHING
    labels = C.labels_for(runs, args.labels if len(runs) == len(args.runs) else None)
    fig, ax = plt.subplots(figsize=(4.6, 3.2), constrained_layout=True)
    cols = C.colors(len(runs), "tab10")
    drawn = 0
    marked = False
    for r, lab, col in zip(runs, labels, cols):
        try:
            t, f, se = r.series("shock/front_position")
        except C.MissingData as e:
            C.note(f"{e}: run skipped")
            continue
        y = f + r.up * t if args.lab else f
        C.band(ax, t, y, se, col, label=lab)
        pb = pullback(r)
        if pb is not None and not args.lab:
            ax.plot([pb[0]], [pb[1]], marker="v", color=col, ms=5, ls="none")
            marked = True
        drawn += 1
    if not drawn:
        plt.close(fig)
        return C.EXIT_NOTHING
    ax.set_xlabel(C.TIME)
    ax.set_ylabel("shock front x (λ₁)" if args.lab else "shock front x − x_p (λ₁)")
    ax.set_xlim(0, args.tmax if args.tmax else None)
    ax.set_ylim(bottom=0)
    if marked:
        ax.plot([], [], marker="v", color="0.4", ms=5, ls="none", label="pull-back minimum (analysis.h5)")
    ax.legend(loc="lower right")
    shared = [k for k, get in (("up", lambda r: r.up), ("ustar", lambda r: r.ustar), ("eps", lambda r: r.eps))
              if len({repr(get(r)) for r in runs}) == 1]
    fig.suptitle("shock front" + (", " + runs[0].describe(tuple(shared)) if shared else ""), fontsize=9)
    C.save(fig, args.out, LABEL)
    for r in runs:
        r.close()
    return C.EXIT_OK


if __name__ == "__main__":
    sys.exit(main())

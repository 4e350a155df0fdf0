"""1D shock structure (density and temperature in the piston frame) of several runs after an
equal piston displacement x_p: the paper's eq_ratio, diffratio_compare and deffeps_compare.

The profile is the ensemble field piston_frame/{density,temperature} of fields.h5 at the sample
nearest t = x_p / u_p, with its stderr as a band. Temperature is shown as T/T1 or as T/E_A,
E_A = u*^2/2, i.e. (T/T1) T1 / E_A = (T/T1) / u*^2 (T1 = 1/2).
"""
from __future__ import annotations

import numpy as np
import matplotlib.pyplot as plt

from . import common as C


def add_args(p, displacement: float, temperature: str):
    p.add_argument("--displacement", type=float, default=displacement, metavar="XP",
                   help=f"piston displacement x_p (lambda1) of the profiles (default {displacement}; "
                        "the last sample when a run is shorter)")
    p.add_argument("--temperature", choices=("T1", "EA"), default=temperature,
                   help=f"temperature scale: T/T1 or T/E_A, E_A = u*^2/2 (default {temperature})")
    p.add_argument("--xmax", type=float, help="x range from the piston face (lambda1); default: "
                                              "the farthest shock front + 30%%")
    p.add_argument("--logT", action="store_true", help="logarithmic temperature axis")


def draw(args, label: str, title_hint: str = ""):
    C.apply_style()
    runs = C.load_runs(args.runs)
    labels = C.labels_for(runs, args.labels if len(runs) == len(args.runs) else None)
    fig, (ax_r, ax_t) = plt.subplots(1, 2, figsize=(7.2, 2.9), constrained_layout=True)
    cols = C.colors(len(runs), "tab10") if len(runs) <= 10 else C.colors(len(runs))
    drawn = 0
    xmax_auto = 0.0
    # equal piston displacement: the requested one, or the largest that every run reaches
    reach = []  # the largest displacement each run reaches, to within one sampling interval
    for r in runs:
        try:
            tt = r.dataset("fields.h5", "piston_frame/time")
            dt = float(tt[1] - tt[0]) if tt.size > 1 else 0.0
            reach.append(r.up * (r.end_time() + dt))
        except C.MissingData:
            pass
    xp = args.displacement
    if reach and (xp is None or xp > min(reach) * (1 + 1e-9)):
        new = min(reach)
        C.note(f"x_p = {xp} is not reached by every run: comparing at x_p = {new:.4g}, the largest common one")
        xp = new
    for r, lab, col in zip(runs, labels, cols):
        try:
            t, xp_text = r.time_for_displacement(xp)
            x, rho, rho_se, t_act = r.profile("density", t)
            _, T, T_se, _ = r.profile("temperature", t)
        except C.MissingData as e:
            C.note(f"{e}: run skipped")
            continue
        count = r.optional("fields.h5", "piston_frame/count")
        if count is not None:
            k, _ = r.time_index(t_act)
            empty = count[k] <= 0
            rho = np.where(empty, np.nan, rho)
            T = np.where(empty, np.nan, T)
        if args.temperature == "EA":
            if not (np.isfinite(r.ustar) and r.ustar > 0):
                C.note(f"{r.dir}: no collision.threshold: T/E_A undefined, run skipped in (b)")
                T = np.full_like(T, np.nan)
                T_se = None
            else:
                T = T / r.ustar ** 2
                T_se = T_se / r.ustar ** 2 if T_se is not None else None
        C.band(ax_r, x, rho, rho_se, col, label=f"{lab}")
        C.band(ax_t, x, T, T_se, col, label=f"{lab}")
        f = r.front_at(t_act)
        if np.isfinite(f):
            xmax_auto = max(xmax_auto, 1.3 * f + 2)
        drawn += 1
        C.note(f"{r.dir}: profile at t = {t_act:.4g} τ₁ (sample nearest {xp_text}; there x_p = {r.up * t_act:.4g})")
    if drawn == 0:
        plt.close(fig)
        return C.EXIT_NOTHING
    xmax = args.xmax or (xmax_auto if xmax_auto > 0 else None)
    for ax in (ax_r, ax_t):
        if xmax:
            ax.set_xlim(0, xmax)
        else:
            ax.set_xlim(left=0)
        ax.set_xlabel(C.X_PISTON)
    ax_r.set_ylabel(C.RHO)
    ax_r.set_ylim(bottom=0)
    if args.temperature == "EA":
        ax_t.set_ylabel(C.TEMP_EA + "  (E_A = u*²/2)")
        ax_t.axhline(0.08, color="0.5", lw=0.7, ls=":")
        ax_t.text(0.99, 0.08, "0.08 E_A", transform=ax_t.get_yaxis_transform(), ha="right", va="bottom",
                  fontsize=7, color="0.4")
    else:
        ax_t.set_ylabel(C.TEMP)
    if args.logT:
        ax_t.set_yscale("log")
    else:
        ax_t.set_ylim(bottom=0)
    ax_r.legend(loc="best")
    xp = f"x_p = {xp:.4g} λ₁"
    C.panel_title(ax_r, 0, "density")
    C.panel_title(ax_t, 1, "temperature" if args.temperature == "T1" else "kinetic energy")
    fig.suptitle(f"{title_hint}after a piston displacement {xp}", fontsize=9)
    C.save(fig, args.out, label)
    for r in runs:
        r.close()
    return C.EXIT_OK

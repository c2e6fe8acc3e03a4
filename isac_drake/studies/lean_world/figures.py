"""The lean world's figures: every arm's held rate on the same draws
(lean_arms.png), where the grasp holds as the lean is swept without the
reflex (lean_sweeps.png), and the estimate against the true first-reach
roll aiming upright with our reflex (lean_estimate.png)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from isac_drake.studies.figure_style import save, styled
from isac_drake.studies.lean_world.arms import ARMS, OUR_UPRIGHT_REFLEX

AXIS_STYLES = {"roll": {"color": "C3", "marker": "s"}, "pitch": {"color": "C1", "marker": "^"}}


def arms_figure(r: dict):
    """Held rate [%] per arm with its 95 % Wilson interval; the default's bar
    dark; the 95 % target dashed."""
    names = list(r["arms"])
    rate = np.array([100 * (r["arms"][n]["held"]["rate"] or 0.0) for n in names])
    ci = 100 * np.array([r["arms"][n]["held"]["ci95"] for n in names]).reshape(-1, 2)
    d, others = r["arms"][r["default"]]["n"], min(r["arms"][n]["n"] for n in names)
    with styled():
        fig, ax = plt.subplots(figsize=(10, 0.55 * len(names) + 1.8), layout="constrained")
        fig.get_layout_engine().set(w_pad=0.15, h_pad=0.1)
        y = np.arange(len(names))[::-1]
        colours = ["C0" if n == r["default"] else "0.65" for n in names]
        ax.barh(y, rate, color=colours, height=0.6)
        ax.errorbar(rate, y, xerr=[rate - ci[:, 0], ci[:, 1] - rate], fmt="none", ecolor="k",
                    capsize=3, lw=1)
        ax.axvline(95, color="C3", ls="--", lw=1, label="target for the default: 95 %")
        for yk, n in zip(y, names):
            a = r["arms"][n]
            ax.text(1, yk, f"{a['held']['successes']}/{a['n']}", va="center", ha="left",
                    color="white" if n == r["default"] else "black", fontsize=9)
        ax.set_yticks(y, [ARMS[n].label + (" (default)" if n == r["default"] else "")
                          for n in names])
        ax.set_xlim(0, 105)
        ax.set_xlabel("grasp held [%] (95 % Wilson interval)")
        ax.set_title(f"The leaning {r.get('object', 'pole').split(',')[0]}: what aiming, the "
                     "camera and the learned reflex buy\n"
                     f"(the default on {d} draws, the others on the first {others} of them)",
                     loc="left")
        ax.legend(loc="lower right", frameon=True, fontsize=9)
        ax.grid(axis="x", alpha=0.3)
        fig.draw_without_rendering()
    return fig


def sweeps_figure(r: dict):
    """Held [%] against the lean's roll and pitch (aim upright, no reflex),
    with Wilson intervals and each sweep's window (>= 90 % held) shaded in
    its colour; points joined only when the sweep has 3 or more per value."""
    with styled():
        fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
        for k, (axis, s) in enumerate(r["sweeps"].items()):
            rows = sorted((float(v), e) for v, e in s["by_value"].items())
            x = np.array([v for v, _ in rows]) + (k - 0.5) * 0.5
            y = 100 * np.array([e["success_rate"] for _, e in rows])
            ci = 100 * np.array([e["success_ci95"] for _, e in rows]).reshape(-1, 2)
            n = rows[0][1]["trials"]
            style = AXIS_STYLES.get(axis, {})
            ax.errorbar(x, y, yerr=[y - ci[:, 0], ci[:, 1] - y], capsize=2, lw=1,
                        ls="-" if n >= 3 else "none", label=f"lean {axis} ({n} per value)",
                        **style)
            w = s["window"]
            if w.get("lo_deg") is not None:
                lo, hi = w["lo_deg"], w["hi_deg"]
                if lo == hi:  # narrower than a step: a line where it was measured
                    ax.axvline(lo, color=style.get("color"), alpha=0.4, lw=3,
                               label=f"{axis} window: {lo:+g} deg only")
                else:
                    ax.axvspan(lo, hi, color=style.get("color"), alpha=0.1,
                               label=f"{axis} window {lo:+g} to {hi:+g} deg")
        ax.set_xlabel("the pole's lean [deg] (what an upright hand meets)")
        ax.set_ylabel("grasp held [%]")
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
        ax.set_title("Aiming upright without the reflex: where the grasp holds "
                     "(a window: >= 90 % held)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
        fig.draw_without_rendering()
    return fig


def estimate_figure(r: dict):
    """The first reach's roll estimate (90 % interval) against the truth,
    aiming upright with our reflex; the model's roll window shaded (the one
    the verdict judges against); equal axes, intervals clipped at the frame."""
    points = np.asarray(r["arms"][OUR_UPRIGHT_REFLEX]["estimate"].get("points") or [],
                        dtype=float).reshape(-1, 4)
    first = points[points[:, 3] == 0]
    lim = 35.0
    with styled():
        fig, ax = plt.subplots(figsize=(6.2, 6.2), layout="constrained")
        if len(first):
            lo = np.clip(first[:, 1] - first[:, 2], -lim, lim)
            hi = np.clip(first[:, 1] + first[:, 2], -lim, lim)
            ax.vlines(first[:, 0], lo, hi, color="C0", lw=0.6, alpha=0.5,
                      label="90 % interval (clipped at the frame)")
            ax.plot(first[:, 0], first[:, 1], "o", ms=4, color="C0", mfc="white",
                    label=f"estimate, first reach (n {len(first)})")
        ax.plot([-lim, lim], [-lim, lim], "k--", lw=1, label="estimate = truth")
        w = (r["model"].get("windows") or {}).get("roll")
        if w:
            ax.axvspan(max(w[0], -lim), min(w[1], lim), color="C3", alpha=0.08,
                       label=f"the model's roll window {w[0]:+.1f} to {w[1]:+.1f} deg")
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_xlabel("the first reach's true roll misalignment [deg]")
        ax.set_ylabel("the reflex's roll estimate [deg]")
        ax.set_title("Aiming upright with our reflex: the first reach's estimate")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", frameon=True, fontsize=9)
        fig.draw_without_rendering()
    return fig


def plot_lean_world(r: dict, out: Path) -> list[str]:
    """Saves the lean world's figures into `out`; their file names."""
    out = Path(out)
    figures = {"lean_arms.png": arms_figure(r), "lean_estimate.png": estimate_figure(r)}
    if r.get("sweeps"):
        figures["lean_sweeps.png"] = sweeps_figure(r)
    for name, fig in figures.items():
        save(fig, out / name)
    return list(figures)

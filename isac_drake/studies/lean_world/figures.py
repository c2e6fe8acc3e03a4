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
    """Held rate [%] per arm with its 95 % Wilson interval; the default's bar dark."""
    names = list(r["arms"])
    rate = np.array([100 * (r["arms"][n]["held"]["rate"] or 0.0) for n in names])
    ci = 100 * np.array([r["arms"][n]["held"]["ci95"] for n in names]).reshape(-1, 2)
    with styled():
        fig, ax = plt.subplots(figsize=(9, 0.55 * len(names) + 1.6), layout="constrained")
        y = np.arange(len(names))[::-1]
        colours = ["C0" if n == r["default"] else "0.65" for n in names]
        ax.barh(y, rate, color=colours, height=0.6)
        ax.errorbar(rate, y, xerr=[rate - ci[:, 0], ci[:, 1] - rate], fmt="none", ecolor="k",
                    capsize=3, lw=1)
        for yk, n in zip(y, names):
            a = r["arms"][n]
            ax.text(1, yk, f"{a['held']['successes']}/{a['n']}", va="center", ha="left",
                    color="white" if n == r["default"] else "black", fontsize=9)
        ax.set_yticks(y, [ARMS[n].label + (" (default)" if n == r["default"] else "")
                          for n in names])
        ax.set_xlim(0, 105)
        ax.set_xlabel("grasp held [%] (95 % Wilson interval), the same draws")
        ax.set_title("The leaning pole: what aiming, the camera and the learned reflex buy")
        ax.grid(axis="x", alpha=0.3)
        fig.draw_without_rendering()
    return fig


def sweeps_figure(r: dict):
    """Held [%] against the lean's roll and pitch (aim upright, no reflex),
    with Wilson intervals and each sweep's window shaded."""
    with styled():
        fig, ax = plt.subplots(figsize=(8, 4.4), layout="constrained")
        for k, (axis, s) in enumerate(r["sweeps"].items()):
            rows = sorted((float(v), e) for v, e in s["by_value"].items())
            x = np.array([v for v, _ in rows]) + (k - 0.5) * 0.5
            y = 100 * np.array([e["success_rate"] for _, e in rows])
            ci = 100 * np.array([e["success_ci95"] for _, e in rows]).reshape(-1, 2)
            ax.errorbar(x, y, yerr=[y - ci[:, 0], ci[:, 1] - y], capsize=2, lw=1,
                        label=f"lean {axis} (n {rows[0][1]['trials']} per value)",
                        **AXIS_STYLES.get(axis, {}))
            w = s["window"]
            if w.get("lo_deg") is not None:
                ax.axvspan(w["lo_deg"], w["hi_deg"], color=AXIS_STYLES[axis]["color"],
                           alpha=0.08)
        ax.set_xlabel("the pole's lean [deg] (what an upright hand meets)")
        ax.set_ylabel("grasp held [%]")
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
        ax.set_title("Aiming upright without the reflex: where the grasp holds "
                     "(shaded: >= 90 % held)")
        ax.legend(loc="lower center", frameon=False)
        fig.draw_without_rendering()
    return fig


def estimate_figure(r: dict):
    """The first reach's roll estimate (90 % interval) against the truth,
    aiming upright with our reflex; the sweep's roll window shaded."""
    points = np.asarray(r["arms"][OUR_UPRIGHT_REFLEX]["estimate"].get("points") or [],
                        dtype=float).reshape(-1, 4)
    first = points[points[:, 3] == 0]
    with styled():
        fig, ax = plt.subplots(figsize=(6, 5.2), layout="constrained")
        if len(first):
            ax.errorbar(first[:, 0], first[:, 1], yerr=first[:, 2], fmt="o", ms=4, lw=0.6,
                        color="C0", mfc="white", alpha=0.8, label="estimate, 90 % interval")
        lim = 30
        ax.plot([-lim, lim], [-lim, lim], "k--", lw=1, label="estimate = truth")
        w = (r.get("sweeps") or {}).get("roll", {}).get("window") or {}
        if w.get("lo_deg") is not None:
            ax.axvspan(w["lo_deg"], w["hi_deg"], color="C3", alpha=0.08,
                       label="the sweep's roll window")
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-45, 45)
        ax.set_xlabel("the first reach's true roll misalignment [deg]")
        ax.set_ylabel("the reflex's roll estimate [deg]")
        ax.set_title("Aiming upright with our reflex: the first reach's estimate")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", frameon=False)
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

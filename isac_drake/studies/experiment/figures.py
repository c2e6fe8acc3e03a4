"""The figures of the autonomous runs at the fixed pole (matplotlib, Agg):
success per initial roll, the supervisor's first roll estimate.

Each `*_figure` function builds a Figure (the tests read its artists), each
`plot_*` function builds one and saves it as a PNG (figure_style).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from isac_drake.studies.figure_style import save, styled


def success_by_roll_figure(runs: dict, rolls, *, unseen):
    """Grouped bars: grasp success per initial roll, one bar per run
    ({label: autonomous summary}, its trials per roll in the legend); unseen
    rolls shaded. A 0 % bar is a marker on the axis labelled "0 %", a roll
    with no trials "no trials"."""
    width = 0.8 / max(len(runs), 1)
    x = np.arange(len(rolls))
    with styled():
        fig, ax = plt.subplots(figsize=(9, 4.8), layout="constrained")
        for k, (label, summary) in enumerate(runs.items()):
            entries = [summary["by_roll"].get(str(r)) or {} for r in rolls]
            rates = np.array([100 * e.get("success_rate", np.nan) for e in entries], dtype=float)
            counts = sorted({e["trials"] for e in entries if e.get("trials")})
            n = ("" if not counts else f" ({counts[0]} per roll)" if len(counts) == 1
                 else f" ({counts[0]}-{counts[-1]} per roll)")
            xs = x + (k - (len(runs) - 1) / 2) * width
            bars = ax.bar(xs, rates, width, label=label + n)
            colour = bars.patches[0].get_facecolor()
            for xi, rate in zip(xs, rates):
                if rate == 0:
                    ax.plot([xi - width / 2, xi + width / 2], [0, 0], color=colour, lw=5,
                            solid_capstyle="butt", clip_on=False, zorder=3)
                    ax.text(xi, 1.5, "0 %", ha="center", va="bottom")
                elif np.isnan(rate):
                    ax.text(xi, 1.5, "no trials", ha="center", va="bottom", rotation=90,
                            color="0.4")
        for i, r in enumerate(rolls):
            if r in unseen:
                ax.axvspan(i - 0.45, i + 0.45, color="0.9", zorder=-1)
        ax.set_xticks(x, [f"{r:+d}°" for r in rolls])
        ax.set_xlabel("initial wrist roll (shaded: never seen in teleoperation)")
        ax.set_ylabel("grasp held [%]")
        ax.set_ylim(0, 105)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=min(len(runs), 2),
                  frameon=False)
        fig.draw_without_rendering()
    return fig


def plot_success_by_roll(runs: dict, rolls, *, unseen, path: Path):
    save(success_by_roll_figure(runs, rolls, unseen=unseen), path)


def roll_estimates_figure(pairs, categories):
    """The supervisor's first roll estimate against the actual roll of the
    trial's first reach (pairs [actual, estimate])."""
    pts = np.array(pairs, dtype=float).reshape(-1, 2)
    lim = max(20.0, np.abs(pts).max() + 2) if len(pts) else 20.0
    with styled():
        fig, ax = plt.subplots(figsize=(5.2, 4.8), layout="constrained")
        ax.scatter(pts[:, 0], pts[:, 1], s=16, alpha=0.7, label="trial")
        ax.plot([-lim, lim], [-lim, lim], color="0.5", lw=1, label="estimate = roll")
        for k, c in enumerate(categories):
            ax.axhline(c, color="C2", lw=1, ls="--", alpha=0.7, zorder=-1,
                       label="a learned category" if k == 0 else None)
        ax.set_xlabel("actual roll of the first reach [deg]")
        ax.set_ylabel("estimated roll [deg]")
        fig.suptitle("The supervisor's first roll estimate")
        ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, frameon=False,
                  handlelength=1.5, columnspacing=1.0)
        ax.grid(alpha=0.3)
        fig.draw_without_rendering()
    return fig


def plot_roll_estimates(pairs, categories, path: Path):
    save(roll_estimates_figure(pairs, categories), path)

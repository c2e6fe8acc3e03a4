"""The reach-error study's figure: how misalignment decides the grasp
(success_vs_roll.png)."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from isac_drake.studies.figure_style import save, styled

RUN_STYLES = {"no_reflex": dict(color="C3", marker="s", ls="--", label="without the reflex"),
              "reflex": dict(color="C0", marker="o", ls="-", mfc="white",
                             label="with the reflex")}
AXIS_STYLES = {"roll": dict(color="C3", marker="s"), "pitch": dict(color="C1", marker="^"),
               "yaw": dict(color="C2", marker="v", mfc="white")}
DODGE_DEG = 0.8  # series on one axis are drawn this far apart, so none hides another


def _dodge(k: int, n: int) -> float:
    """The x offset of series k of n (centred on the true value)."""
    return (k - (n - 1) / 2) * DODGE_DEG


def _curve(rows: dict, key: str = "success_rate"):
    """(values, y, lower, upper) of a summary's per-value rows, sorted; the
    interval only for success (Wilson, in %)."""
    items = sorted((float(v), e) for v, e in rows.items())
    x = np.array([v for v, _ in items])
    if key != "success_rate":
        return x, np.array([e[key] for _, e in items]), None, None
    y = 100 * np.array([e["success_rate"] for _, e in items])
    ci = 100 * np.array([e["success_ci95"] for _, e in items]).reshape(-1, 2)
    return x, y, y - ci[:, 0], ci[:, 1] - y


def _success_axes(ax, xlabel: str):
    ax.set_xlabel(xlabel)
    ax.set_ylabel("grasp held [%]")
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    # below the axes: inside, a legend covers points or 0 % bars
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)


def success_vs_roll_figure(reach: dict):
    """Four panels: success against the roll with and without the reflex;
    against pitch and yaw without it; the slip against each; success per bin
    of the actual roll over the drawn reach errors. Error bars: 95 % Wilson.
    Series that share a value are drawn DODGE_DEG apart (and hollow against
    filled markers), so that equal results do not hide each other."""
    sweeps, drawn = reach["sweeps"], reach["drawn"]
    with styled():
        fig, axes = plt.subplots(2, 2, figsize=(11, 8.8), layout="constrained")
        ax = axes[0, 0]
        runs = sweeps.get("roll", {})
        for k, (name, summary) in enumerate(runs.items()):
            x, y, lo, hi = _curve(summary["by_roll"])
            ax.errorbar(x + _dodge(k, len(runs)), y, yerr=[lo, hi], capsize=2,
                        **RUN_STYLES[name])
        ax.set_title("(a) roll swept (pitch, yaw: the operator's spread)")
        _success_axes(ax, "roll error about the approach axis [deg]")
        ax = axes[0, 1]
        shown = [a for a in ("pitch", "yaw") if "no_reflex" in sweeps.get(a, {})]
        for k, axis in enumerate(shown):
            x, y, lo, hi = _curve(sweeps[axis]["no_reflex"][f"by_{axis}"])
            ax.errorbar(x + _dodge(k, len(shown)), y, yerr=[lo, hi], capsize=2, ls="--",
                        label=f"{axis}, no reflex", **AXIS_STYLES[axis])
        ax.set_title("(b) pitch or yaw swept (roll 0), without the reflex")
        _success_axes(ax, "pitch or yaw error [deg]")
        ax = axes[1, 0]
        for axis, runs in sweeps.items():
            if "no_reflex" in runs:
                x, slip, _, _ = _curve(runs["no_reflex"][f"by_{axis}"], "mean_slip_mm")
                ax.plot(x, slip, ls="--", label=f"{axis}, no reflex", **AXIS_STYLES[axis])
        if "reflex" in sweeps.get("roll", {}):
            x, slip, _, _ = _curve(sweeps["roll"]["reflex"]["by_roll"], "mean_slip_mm")
            ax.plot(x, slip, color="C0", marker="o", label="roll, reflex")
        ax.set_title("(c) slip in the pull test (mean)")
        ax.set_xlabel("swept error [deg]")
        ax.set_ylabel("slip [mm]")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)
        ax = axes[1, 1]
        width = 1.6
        for k, (name, summary) in enumerate(drawn.items()):
            x, y, lo, hi = _curve(summary["by_roll_bin"])
            n = [summary["by_roll_bin"][v]["trials"] for v in
                 sorted(summary["by_roll_bin"], key=float)]
            style = RUN_STYLES[name]
            xs = x + (k - 0.5) * width
            # an edge, so that a 0 % bar still shows as a line on the axis
            ax.bar(xs, y, width, color=style["color"], alpha=0.75, edgecolor=style["color"],
                   linewidth=1.5, label=style["label"])
            ax.errorbar(xs, y, yerr=[lo, hi], fmt="none", ecolor="0.2", capsize=2)
            for xi, yi in zip(xs, y):
                if yi == 0:
                    ax.text(xi, 1.5, "0", ha="center", va="bottom", color=style["color"])
            if k == 0:
                for xi, ni in zip(x, n):
                    ax.text(xi, 104, f"n={ni}", ha="center", va="bottom")
        lo_r, hi_r = reach["roll_range_deg"]
        ax.set_title(f"(d) drawn errors (roll uniform in [{lo_r:g}, {hi_r:g}] deg; n: trials "
                     "per bin)")
        _success_axes(ax, "actual roll of the first reach, 5 deg bins [deg]")
        ax.set_ylim(-3, 114)  # room for the counts inside the frame
        fig.draw_without_rendering()
    return fig


def plot_success_vs_roll(reach: dict, path: Path):
    save(success_vs_roll_figure(reach), path)


def calibration_figure(calibration: dict, *, window=None):
    """The roll estimate against the truth, each with its 90 % interval:
    (a) first reaches, (b) re-approaches (truth: what the corrections left);
    the coverage in each title, the acceptance window shaded."""
    points = np.array(calibration.get("points") or np.zeros((0, 4)), dtype=float).reshape(-1, 4)
    with styled():
        fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.8), layout="constrained", sharey=True)
        for ax, (title, key, first) in zip(axes, (("(a) first reach", "first", True),
                                                  ("(b) re-approaches", "reapproach", False))):
            sel = points[(points[:, 3] == 0) == first]
            stats = (calibration.get(key) or {}).get("roll")
            if len(sel):
                covered = np.abs(sel[:, 1] - sel[:, 0]) <= sel[:, 2]
                for ok, colour, label in ((True, "C0", "interval covers the truth"),
                                          (False, "C3", "interval misses it")):
                    s = sel[covered == ok]
                    ax.errorbar(s[:, 0], s[:, 1], yerr=s[:, 2], fmt="o", ms=3, lw=0.6,
                                color=colour, alpha=0.7, label=f"{label} ({len(s)})")
            lim = max(25.0, float(np.max(np.abs(sel[:, :2]))) + 2 if len(sel) else 25.0)
            ax.plot([-lim, lim], [-lim, lim], color="0.4", lw=0.8, ls=":", label="estimate = truth")
            if window is not None and None not in window:
                ax.axvspan(window[0], window[1], color="C2", alpha=0.12,
                           label="acceptance window")
            cover = "" if not stats else (f": median |error| {stats['median_abs']:.1f} deg, "
                                          f"covered {100 * stats['coverage90']:.0f} %")
            ax.set_title(title + cover)
            ax.set_xlabel("actual roll left to correct [deg]")
            ax.set_xlim(-lim, lim)
            ax.grid(alpha=0.3)
            ax.legend(loc="upper left", frameon=False, fontsize=8)
        axes[0].set_ylabel("the supervisor's roll estimate, 90 % interval [deg]")
    return fig


def plot_calibration(calibration: dict, path: Path, *, window=None):
    save(calibration_figure(calibration, window=window), path)

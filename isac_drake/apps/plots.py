"""Plots of recorded trials (`isac-smc plot`): every channel grouped by
sensor, motor-state episodes shaded, events marked; for a dataset, the mean
and spread per category over duration-normalized episodes.

Pure numpy + matplotlib (Agg, studies.figure_style): no pydrake.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from isac_drake.data.trial import Trial
from isac_drake.smc.signals.episodes import (
    check_sequences, default_lengths, episodes, resample_episode)
from isac_drake.studies.figure_style import save, stagger, styled

# S4/S5 and S6/S7 are one family each (two proximity, two touch sensors).
_FAMILY = {"S4": "S4-S5 proximity", "S5": "S4-S5 proximity", "S6": "S6-S7 touch",
           "S7": "S6-S7 touch", "S1": "S1 hand pose", "S2": "S2 fingers", "S3": "S3 wrist F/T"}
_STATE_COLORS = plt.get_cmap("Pastel1").colors
# the channels of one sensor group, told apart (colour is the category)
_LINE_STYLES = (("-", "solid"), ("--", "dashed"), (":", "dotted"), ("-.", "dash-dot"))


def channel_groups(trial: Trial) -> list[tuple[str, list[int]]]:
    """(title, channel indices) per sensor family and unit, in bus order."""
    groups: dict[tuple[str, str], list[int]] = {}
    for j, c in enumerate(trial.channels):
        groups.setdefault((_FAMILY.get(c.sensor, c.sensor), c.unit), []).append(j)
    return [(f"{family} [{unit}]", idx) for (family, unit), idx in groups.items()]


def _shade(ax, spans, color_of):
    for state, t0, t1 in spans:
        ax.axvspan(t0, t1, color=color_of[state], alpha=0.5, lw=0, zorder=-2)


def _label_episodes(fig, ax, spans, *, below: bool = False) -> None:
    """Each episode's name centred on its span, above the axes (or below),
    names that would overlap moved a row further out."""
    labels = [ax.annotate(state, ((t0 + t1) / 2, 0.0 if below else 1.0),
                          xycoords=("data", "axes fraction"), xytext=(0, -4 if below else 3),
                          textcoords="offset points", ha="center",
                          va="top" if below else "bottom")
              for state, t0, t1 in spans]
    stagger(fig, labels)


def trial_figure(trial: Trial):
    """The trial's figure and what it drew: {"episodes": [(state, start,
    end)], "events": [(time, state)], "groups": [title, ...]}."""
    groups = channel_groups(trial)
    end = float(trial.times[-1]) if len(trial.times) else 0.0
    events = list(trial.motor_events)
    spans = [(e.state, e.time, events[i + 1].time if i + 1 < len(events) else end)
             for i, e in enumerate(events)]
    states = list(dict.fromkeys(e.state for e in events))
    color_of = {s: _STATE_COLORS[i % len(_STATE_COLORS)] for i, s in enumerate(states)}
    servo = trial.servo if trial.servo is not None and trial.servo.frames else None
    rows = len(groups) + (servo is not None)
    with styled():
        fig, axes = plt.subplots(rows, 1, figsize=(11, 1.7 * rows + 1.2),
                                 sharex=True, squeeze=False, layout="constrained")
        if servo is not None:
            _servo_panel(axes[-1, 0], servo, spans, color_of)
        for ax, (title, idx) in zip(axes[:, 0], groups):
            _shade(ax, spans, color_of)
            for j in idx:
                ax.plot(trial.times, trial.signals[:, j], lw=1, label=trial.channels[j].name)
            for e in events:
                ax.axvline(e.time, color="0.3", lw=0.7, ls="--")
            if title.startswith("S1") and "[m]" in title and trial.pole is not None:
                _draw_pole(ax, trial.pole)
            ax.set_ylabel(title.replace(" [", "\n["))
            # beside the panel, where it covers no curve
            ax.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), frameon=False)
            ax.grid(alpha=0.3)
        outcome = "held" if trial.outcome.success else "not held"
        decisions = "".join(f"; verdict {d.category:+d} at {d.time:.2f} s"
                            for d in trial.decisions)
        fig.suptitle(f"{trial.trial_id}: roll {trial.category:+d} deg, grasp {outcome} "
                     f"(slip {1e3 * trial.outcome.slip_m:.1f} mm){decisions}\n"
                     + pole_caption(trial.pole) + servo_caption(trial.servo))
        axes[-1, 0].set_xlabel("time [s]")
        _label_episodes(fig, axes[0, 0], spans)
        fig.draw_without_rendering()
    return fig, {"episodes": spans, "events": [(e.time, e.state) for e in events],
                 "groups": [g for g, _ in groups] + (["visual servo"] if servo else []),
                 "pole": pole_caption(trial.pole), "servo": servo_caption(trial.servo)}


def servo_caption(servo) -> str:
    """How the reach was servoed and where the palm ended, in words ('' without)."""
    if servo is None:
        return ""
    mode = servo.mode.replace("_", "-")
    if servo.lost:
        return f"; {mode} servo lost the hand"
    err = servo.placement_error_m
    if not np.all(np.isfinite(err)):
        return f"; {mode} servo"
    return f"; {mode} servo placed the palm {1e3 * np.linalg.norm(err):.1f} mm from its taught spot"


def _servo_panel(ax, servo, spans, color_of) -> None:
    """The visual servo's frames: the offset error each showed (the
    residual) and the correction it had made, frames without the marker
    marked on the time axis."""
    _shade(ax, spans, color_of)
    t = np.array([f.time for f in servo.frames])
    found = np.array([f.found for f in servo.frames])
    residual = 1e3 * np.array([f.residual_m for f in servo.frames])
    correction = 1e3 * np.hypot(*np.array([f.correction_xy for f in servo.frames]).T)
    ax.plot(t[found], residual[found], "o-", ms=3, lw=1, label="residual (offset error)")
    ax.plot(t, correction, "s--", ms=2.5, lw=1, label="|correction|")
    if (~found).any():
        ax.plot(t[~found], np.zeros((~found).sum()), "x", color="C3", ms=6,
                label="marker not found")
    ax.set_ylabel("visual servo\n[mm]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.005, 1.0), frameon=False)
    ax.grid(alpha=0.3)


def pole_caption(pole) -> str:
    """Where the pole stood and what fixation made of it, in words."""
    if pole is None:
        return "pole: not recorded"
    where = f"pole at ({pole.true_xy[0]:.3f}, {pole.true_xy[1]:.3f}) m"
    if not pole.found:
        return f"{where}: not found by the {pole.source}"
    return (f"{where}; the {pole.source}'s estimate ({pole.estimate_xy[0]:.3f}, "
            f"{pole.estimate_xy[1]:.3f}) m is {1e3 * pole.error_m:.1f} mm off")


def _draw_pole(ax, pole) -> None:
    """The pole's true axis x and y (black, dotted) and fixation's estimate
    (blue, dashed) on the hand-position panel: the hand ends short of the
    axis by the palm's and the pole's size."""
    for k, axis in enumerate("xy"):
        ax.axhline(pole.true_xy[k], color="k", lw=0.9, ls=":",
                   label=f"pole {axis} (true)")
        if pole.found:
            ax.axhline(pole.estimate_xy[k], color="C0", lw=0.9, ls="--",
                       label=f"pole {axis} (estimate)")


def plot_trial(trial: Trial, path) -> dict:
    """Writes the trial's figure to `path` (PNG); returns what it drew (trial_figure)."""
    fig, drawn = trial_figure(trial)
    save(fig, path)
    return drawn


def _normalized_clock(trials):
    """(states, lengths, X): every trial's episodes resampled to the median
    length, X (n_trials, sum K_p, n_channels) on one normalized clock."""
    states = check_sequences(trials)
    lengths = default_lengths(trials)
    cut = [episodes(t) for t in trials]
    X = np.stack([np.concatenate([resample_episode(ep.signals, k)
                                  for ep, k in zip(eps, lengths)]) for eps in cut])
    return states, lengths, X


def dataset_figure(trials: Sequence[Trial]):
    """The dataset's figure and what it drew: {"categories": {c: n},
    "states", "lengths", "legend": [label per category], "titles": [panel
    title per sensor group, naming its channels and their line styles],
    "coincident": {channel: [categories whose mean lies on an earlier
    category's, drawn dashed over it]}}.
    Raises ValueError if there are no trials or their motor-state sequences
    differ."""
    trials = list(trials)
    if not trials:
        raise ValueError("no trials to plot")
    states, lengths, X = _normalized_clock(trials)
    bounds = np.concatenate([[0], np.cumsum(lengths)])
    groups = channel_groups(trials[0])
    categories = sorted({t.category for t in trials})
    y = np.array([t.category for t in trials])
    counts = {int(c): int(np.sum(y == c)) for c in categories}
    u = np.arange(X.shape[1])
    colors = plt.get_cmap("tab10").colors
    titles = []
    with styled():
        fig, axes = plt.subplots(len(groups), 1, figsize=(11, 1.9 * len(groups) + 1.4),
                                 sharex=True, squeeze=False, layout="constrained")
        coincide = {}
        for ax, (title, idx) in zip(axes[:, 0], groups):
            for n, j in enumerate(idx):
                means = [X[y == c, :, j].mean(axis=0) for c in categories]
                tol = 0.01 * (np.ptp(X[:, :, j]) or 1.0)
                for k, (c, m) in enumerate(zip(categories, means)):
                    s = X[y == c, :, j].std(axis=0)
                    # a category whose mean lies on one already drawn (the
                    # commands of every category alike) is drawn dashed over
                    # it, thicker, so both colours show
                    same = sum(np.allclose(m, d, atol=tol) for d in means[:k])
                    if same:
                        coincide.setdefault(trials[0].channels[j].name, []).append(int(c))
                        ax.plot(u, m, color=colors[k % 10], lw=2.0,
                                ls=(3 * same, (3, 3)))
                    else:
                        ax.plot(u, m, _LINE_STYLES[n % 4][0], color=colors[k % 10], lw=1)
                    ax.fill_between(u, m - s, m + s, color=colors[k % 10], alpha=0.15, lw=0)
            for b in bounds[1:-1]:
                ax.axvline(b, color="0.3", lw=0.7, ls="--")
            titles.append(f"{title}: " + ", ".join(
                f"{trials[0].channels[j].name} ({_LINE_STYLES[n % 4][1]})"
                for n, j in enumerate(idx)))
            ax.set_title(titles[-1], loc="left")
            ax.grid(axis="y", alpha=0.3)
            ax.set_xticks(bounds)  # ticks at the motor events, the episodes named below
            ax.tick_params(labelbottom=False)
        legend = [f"{c:+d}° ({n} trials)" for c, n in counts.items()]
        # beside the top panel: a figure legend "outside right upper" sits
        # level with the title and runs into it
        axes[0, 0].legend([Line2D([], [], color=colors[k % 10], lw=2)
                           for k in range(len(categories))], legend, loc="upper left",
                          bbox_to_anchor=(1.005, 1.0), title="initial wrist roll", frameon=False)
        fig.suptitle("Mean and spread (one standard deviation) per category, "
                     "each episode resampled to its median length")
        fig.supxlabel("normalized time: the episodes in order (dashed: motor events)")
        _label_episodes(fig, axes[-1, 0], list(zip(states, bounds[:-1], bounds[1:])),
                        below=True)
        fig.draw_without_rendering()
    return fig, {"categories": counts, "states": list(states), "lengths": list(lengths),
                 "legend": legend, "titles": titles, "coincident": coincide}


def plot_dataset(trials: Sequence[Trial], path) -> dict:
    """Writes the per-category mean and spread over duration-normalized
    episodes to `path`; returns what it drew (dataset_figure)."""
    fig, drawn = dataset_figure(trials)
    save(fig, path)
    return drawn


def default_png(source: Path) -> Path:
    source = Path(source)
    return source.with_suffix(".png") if source.is_file() else source / "dataset.png"

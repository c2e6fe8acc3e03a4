"""Plots of recorded trials (`isac-smc plot`): every channel grouped by
sensor, motor-state episodes shaded, events marked; for a dataset, the mean
and spread per category over duration-normalized episodes.

Pure numpy + matplotlib (Agg): no pydrake.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from isac_drake.smc.episodes import (  # noqa: E402
    check_sequences, default_lengths, episodes, resample_episode)
from isac_drake.data.trial import Trial  # noqa: E402

# S4/S5 and S6/S7 are one family each (two proximity, two touch sensors).
_FAMILY = {"S4": "S4-S5 proximity", "S5": "S4-S5 proximity", "S6": "S6-S7 touch",
           "S7": "S6-S7 touch", "S1": "S1 hand pose", "S2": "S2 fingers", "S3": "S3 wrist F/T"}
_STATE_COLORS = plt.get_cmap("Pastel1").colors


def channel_groups(trial: Trial) -> list[tuple[str, list[int]]]:
    """(title, channel indices) per sensor family and unit, in bus order."""
    groups: dict[tuple[str, str], list[int]] = {}
    for j, c in enumerate(trial.channels):
        groups.setdefault((_FAMILY.get(c.sensor, c.sensor), c.unit), []).append(j)
    return [(f"{family} [{unit}]", idx) for (family, unit), idx in groups.items()]


def _shade(ax, spans, color_of):
    for state, t0, t1 in spans:
        ax.axvspan(t0, t1, color=color_of[state], alpha=0.5, lw=0, zorder=-2)


def plot_trial(trial: Trial, path) -> dict:
    """Writes the trial's figure to `path` (PNG); returns what it drew:
    {"episodes": [(state, start, end)], "events": [(time, state)],
    "groups": [title, ...]}."""
    groups = channel_groups(trial)
    end = float(trial.times[-1]) if len(trial.times) else 0.0
    events = list(trial.motor_events)
    spans = [(e.state, e.time, events[i + 1].time if i + 1 < len(events) else end)
             for i, e in enumerate(events)]
    states = list(dict.fromkeys(e.state for e in events))
    color_of = {s: _STATE_COLORS[i % len(_STATE_COLORS)] for i, s in enumerate(states)}
    fig, axes = plt.subplots(len(groups), 1, figsize=(11, 1.7 * len(groups) + 1), sharex=True,
                             squeeze=False)
    for ax, (title, idx) in zip(axes[:, 0], groups):
        _shade(ax, spans, color_of)
        for j in idx:
            ax.plot(trial.times, trial.signals[:, j], lw=1, label=trial.channels[j].name)
        for e in events:
            ax.axvline(e.time, color="0.3", lw=0.7, ls="--")
        ax.set_ylabel(title, fontsize=8)
        ax.legend(fontsize=7, loc="upper left", ncol=min(len(idx), 6))
        ax.grid(alpha=0.3)
    top = axes[0, 0]
    for state, t0, t1 in spans:
        top.annotate(state, ((t0 + t1) / 2, 1.02), xycoords=("data", "axes fraction"),
                     ha="center", fontsize=7)
    outcome = "held" if trial.outcome.success else "not held"
    decisions = "".join(f"; verdict {d.category:+d} at {d.time:.2f} s" for d in trial.decisions)
    fig.suptitle(f"{trial.trial_id}: roll {trial.category:+d} deg, grasp {outcome} "
                 f"(slip {1e3 * trial.outcome.slip_m:.1f} mm){decisions}", fontsize=10)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return {"episodes": spans, "events": [(e.time, e.state) for e in events],
            "groups": [g for g, _ in groups]}


def plot_dataset(trials: Sequence[Trial], path) -> dict:
    """Writes the per-category mean and spread (one standard deviation) over
    duration-normalized episodes (each resampled to its median length) to
    `path`; returns {"categories": {c: n}, "states": [...], "lengths": [...]}.
    Raises ValueError if the trials' motor-state sequences differ."""
    trials = list(trials)
    if not trials:
        raise ValueError("no trials to plot")
    states = check_sequences(trials)
    lengths = default_lengths(trials)
    cut = [episodes(t) for t in trials]
    # (n_trials, sum K_p, n_channels): every trial on one normalized clock.
    X = np.stack([np.concatenate([resample_episode(ep.signals, k)
                                  for ep, k in zip(eps, lengths)]) for eps in cut])
    bounds = np.concatenate([[0], np.cumsum(lengths)])
    groups = channel_groups(trials[0])
    categories = sorted({t.category for t in trials})
    y = np.array([t.category for t in trials])
    u = np.arange(X.shape[1])
    fig, axes = plt.subplots(len(groups), 1, figsize=(11, 1.9 * len(groups) + 1), sharex=True,
                             squeeze=False)
    colors = plt.get_cmap("tab10").colors
    for ax, (title, idx) in zip(axes[:, 0], groups):
        for k, c in enumerate(categories):
            for n, j in enumerate(idx):
                m, s = X[y == c, :, j].mean(axis=0), X[y == c, :, j].std(axis=0)
                style = ("-", "--", ":", "-.")[n % 4]
                ax.plot(u, m, style, color=colors[k % 10], lw=1,
                        label=f"{trials[0].channels[j].name}, {c:+d}°" if k == 0 or n == 0 else None)
                ax.fill_between(u, m - s, m + s, color=colors[k % 10], alpha=0.15, lw=0)
        for b in bounds[1:-1]:
            ax.axvline(b, color="0.3", lw=0.7, ls="--")
        ax.set_ylabel(title, fontsize=8)
        ax.legend(fontsize=6, loc="upper left", ncol=4)
        ax.grid(alpha=0.3)
    for state, a, b in zip(states, bounds[:-1], bounds[1:]):
        axes[0, 0].annotate(state, ((a + b) / 2, 1.02), xycoords=("data", "axes fraction"),
                            ha="center", fontsize=7)
    counts = {int(c): int(np.sum(y == c)) for c in categories}
    fig.suptitle("mean and spread per category (colour), episodes duration-normalized: "
                 + ", ".join(f"{c:+d}°: {n} trials" for c, n in counts.items()), fontsize=10)
    axes[-1, 0].set_xlabel("normalized time (samples; dashed: motor events)")
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return {"categories": counts, "states": list(states), "lengths": list(lengths)}


def default_png(source: Path) -> Path:
    source = Path(source)
    return source.with_suffix(".png") if source.is_file() else source / "dataset.png"

"""Salience (the paper's step 4): which sensors give "similar signals in each
trial" of a category (salient) and which "vary randomly" (uninformative).

Pure numpy: no pydrake.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from isac_drake.data.trial import Trial
from isac_drake.smc.signals.characteristic import categories_in_order
from isac_drake.smc.signals.episodes import check_sequences
from isac_drake.smc.signals.features import channel_columns, episode_index, prepare
from isac_drake.smc.signals.normalization import energy_normalize

__all__ = ["salience_scores", "select_salient", "salience_report"]


def salience_scores(X: np.ndarray, y: Sequence[int]) -> np.ndarray:
    """How consistent each channel is from trial to trial (the paper's step 4:
    salient sensors give "similar signals in each trial"; uninformative ones
    "vary randomly"), as an (n_channels,) score in [-1, 1].

    Score of channel j: for each category, the mean over all pairs of its
    trials of the Pearson correlation of channel j's two time series; then
    the (unweighted) mean over the categories that have at least 2 trials.
    Pairs are taken within a category, not across all trials, so that a
    channel whose shape differs between categories (the informative kind)
    is not penalized for that; the categories weigh equally as the paper's
    design has each outcome represented equally.

    A time series that is constant (zero variance) correlates 0 with
    anything, so a constant channel scores 0, never NaN.
    X: (n_cases, n_channels, n_timepoints); y: (n_cases,).
    """
    X = np.asarray(X, dtype=float)
    y = np.asarray(y)
    if X.ndim != 3 or X.shape[0] != y.shape[0]:
        raise ValueError(f"expected X (n_cases, n_channels, n_timepoints) and y (n_cases,), "
                         f"not {X.shape} and {y.shape}")
    Z = energy_normalize(X, axis=-1, center=True)  # dot products = Pearson r
    per_cat = []
    for c in categories_in_order(y):
        Zc = Z[y == c]
        R = Zc.shape[0]
        if R < 2:
            continue
        s = Zc.sum(axis=0)                               # (C, T)
        total = np.sum(s * s, axis=-1)                   # sum over all ordered pairs incl. r=s
        self_ = np.sum(Zc * Zc, axis=(0, 2))             # the r=s terms (1 or 0 each)
        per_cat.append((total - self_) / (R * (R - 1)))  # mean over pairs r != s
    if not per_cat:
        raise ValueError("salience needs at least one category with 2 or more trials")
    return np.clip(np.mean(per_cat, axis=0), -1.0, 1.0)


def select_salient(scores: Sequence[float], channel_names: Sequence[str],
                   threshold: float = 0.5) -> tuple[str, ...]:
    """The channels whose salience score is at least `threshold`, in channel
    order (the order of `channel_names`, not by score)."""
    scores = np.asarray(scores, dtype=float)
    if scores.shape != (len(channel_names),):
        raise ValueError(f"{scores.shape[0] if scores.ndim else 0} scores for "
                         f"{len(channel_names)} channels")
    return tuple(n for n, s in zip(channel_names, scores) if s >= threshold)


def salience_report(trials: Sequence[Trial], only: Iterable[str | int] | None = None,
                    K_p: Mapping[str | int, int] | int | None = None,
                    *, channels: Iterable[str] | None = None, threshold: float = 0.5,
                    smooth: bool = True) -> dict[str, dict]:
    """The salience of every channel in every episode (or only those in `only`:
    state names or indices).

    Returns {episode: {"scores": {channel: score}, "selected": [channels with
    score >= threshold], "K_p": K_p}}, keyed by state name (by "state[index]"
    if a state occurs more than once in the sequence), in sequence order.
    K_p: one value for all, or per episode (state name or index -> K_p);
    default `default_lengths`. An episode that cannot be prepared (some trial
    has fewer than 2 samples in it) is reported with empty scores, K_p None
    and its reason under "skipped", rather than failing the whole report.
    """
    trials = list(trials)
    seq = check_sequences(trials)
    wanted = range(len(seq)) if only is None else [episode_index(seq, e) for e in only]
    names, _ = channel_columns(trials, channels)
    out: dict[str, dict] = {}
    for p in wanted:
        key = seq[p] if seq.count(seq[p]) == 1 else f"{seq[p]}[{p}]"
        if isinstance(K_p, Mapping):
            kp = K_p.get(p, K_p.get(seq[p]))
        else:
            kp = K_p
        try:
            data = prepare(trials, p, K_p=kp, channels=names, smooth=smooth)
        except ValueError as err:
            out[key] = {"scores": {}, "selected": [], "K_p": None, "skipped": str(err)}
            continue
        s = salience_scores(data.X, data.y)
        out[key] = {"scores": {n: float(v) for n, v in zip(names, s)},
                    "selected": list(select_salient(s, names, threshold)),
                    "K_p": data.K_p}
    return out

"""One episode of a dataset, ready to learn from: `prepare` cuts every trial
(`isac_drake.smc.signals.episodes`), keeps one episode, normalizes its duration and
smooths it, and stacks the result as X (n_cases, n_channels, n_timepoints),
the sklearn time-series convention, with the categories y (`EpisodeData`).
`episode_features` is the per-episode step that `prepare` (offline) and the
model's online observation share.

Once stacked the time axis is the last one. Pure numpy/scipy: no pydrake.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from isac_drake.data.trial import Trial
from isac_drake.errors import IsacError, UnknownNameError
from isac_drake.smc.signals.episodes import (
    SMOOTH_WINDOW, check_sequences, episodes, rational_factors, resample_episode)
from isac_drake.smc.signals.episodes import smooth as _smooth  # the functions below have a `smooth` flag
from isac_drake.smc.signals.frames import relative_to_target


class EpisodeDataError(IsacError, ValueError):
    """Trials whose episodes cannot be duration normalized (too short)."""


__all__ = ["EpisodeData", "episode_index", "channel_columns", "episode_features", "prepare"]


@dataclass(frozen=True)
class EpisodeData:
    """One episode of a set of trials, duration-normalized (and smoothed).

    X: (n_cases, n_channels, n_timepoints = K_p), float64.
    y: (n_cases,) the trials' categories (commanded wrist roll, deg).
    channel_names: the n_channels channels of X, in order.
    trial_ids: the n_cases trials, in order.
    state, index: the episode (motor state, position in the sequence).
    K_p: samples per episode after resampling.
    lengths: (n_cases,) each trial's sample count k in this episode.
    up, down: (n_cases,) each trial's factors (U, D), U/D = K_p/k.
    smoothed: whether `smooth` was applied.
    """

    X: np.ndarray
    y: np.ndarray
    channel_names: tuple[str, ...]
    trial_ids: tuple[str, ...]
    state: str
    index: int
    K_p: int
    lengths: np.ndarray
    up: np.ndarray
    down: np.ndarray
    smoothed: bool

    @property
    def factors(self) -> tuple[tuple[int, int], ...]:
        """(U, D) per trial."""
        return tuple(zip(self.up.tolist(), self.down.tolist()))


def episode_index(seq: tuple[str, ...], episode: str | int) -> int:
    """The position of `episode` in the episode sequence `seq`: `episode` is a
    state name that occurs once in seq, or an index (negative from the end)."""
    if isinstance(episode, (int, np.integer)) and not isinstance(episode, bool):
        p = int(episode)
        if not -len(seq) <= p < len(seq):
            raise IndexError(f"episode index {p} out of range for the sequence {' -> '.join(seq)}")
        return p % len(seq)
    if isinstance(episode, str):
        hits = [p for p, s in enumerate(seq) if s == episode]
        if not hits:
            raise UnknownNameError(f"no episode {episode!r}; the episodes are {' -> '.join(seq)}")
        if len(hits) > 1:
            raise ValueError(
                f"state {episode!r} occurs {len(hits)} times in {' -> '.join(seq)} "
                f"(at indices {hits}); pass the episode's index instead")
        return hits[0]
    raise TypeError(f"episode must be a state name or an index, not {episode!r}")


def channel_columns(trials: Sequence[Trial], channels: Iterable[str] | None
                    ) -> tuple[tuple[str, ...], list[int]]:
    """The channels to keep (default: all of the bus) and their columns in the
    trials' signals; the trials must share their channels."""
    names = trials[0].channel_names
    for t in trials[1:]:
        if t.channel_names != names:
            raise ValueError(
                f"trial {t.trial_id} has channels {', '.join(t.channel_names)}, but trial "
                f"{trials[0].trial_id} has {', '.join(names)}")
    if channels is None:
        return tuple(names), list(range(len(names)))
    if isinstance(channels, str):
        channels = (channels,)
    wanted = tuple(channels)
    missing = [c for c in wanted if c not in names]
    if missing:
        raise UnknownNameError(
            f"no channel(s) {', '.join(map(repr, missing))} on the bus; it has {', '.join(names)}")
    if len(set(wanted)) != len(wanted):
        raise ValueError(f"channels repeated in {wanted}")
    return wanted, [names.index(c) for c in wanted]


def episode_features(signals: np.ndarray, K_p: int, smooth: bool = True,
                     *, window: int = SMOOTH_WINDOW) -> np.ndarray:
    """One episode's samples (k, N) -> (N, K_p): resampled to K_p samples and
    smoothed over time. `prepare` (offline) and the online supervisor both go
    through this one function."""
    x = resample_episode(signals, K_p).T
    return _smooth(x, axis=-1, window=window) if smooth else x


def prepare(trials: Sequence[Trial], episode: str | int, K_p: int | None = None,
            *, channels: Iterable[str] | None = None, smooth: bool = True,
            window: int = SMOOTH_WINDOW) -> EpisodeData:
    """Steps 1-3 for one episode: cuts every trial (`episodes`), keeps the
    samples of `episode` only (a state name such as 'approach', or an index
    into the episode sequence), resamples each trial's episode to K_p samples
    (`resample_episode`; default: `default_lengths(trials)` of that episode),
    smooths them over time (`smooth`, unless smooth=False), and stacks them as
    X (n_cases, n_channels, K_p).

    Only that episode's samples are used, so X of 'approach' or 'stop' holds
    only what the robot sensed before the grasp began. S1's position is
    relative to each trial's fixation target (`smc.frames`).

    X is in physical units (not amplitude normalized): Eq. 3 averages the
    duration-normalized signals, and `characteristic_signals` normalizes the
    averages (Eq. 4); the model normalizes what its classifiers see with
    `isac_drake.smc.signals.normalization.standardize`.

    channels: the channels to keep, in that order (default: all of the bus);
    an unknown one raises KeyError. The trials must share their episode
    sequence (else `EpisodeSequenceError`) and their channels (ValueError).
    A trial whose episode has fewer than 2 samples raises ValueError naming it.
    """
    trials = list(trials)
    seq = check_sequences(trials)
    p = episode_index(seq, episode)
    names, cols = channel_columns(trials, channels)
    cut = [episodes(t)[p] for t in trials]
    lengths = np.array([e.n_samples for e in cut], dtype=int)
    if K_p is None:
        K_p = max(2, int(round(float(np.median(lengths)))))
    K_p = int(K_p)
    if K_p < 2:
        raise ValueError(f"K_p must be at least 2 samples, not {K_p}")
    short = [(t.trial_id, int(k)) for t, k in zip(trials, lengths) if k < 2]
    if short:
        raise EpisodeDataError(
            f"episode {p} ({seq[p]}) has fewer than 2 samples in trial(s) "
            + ", ".join(f"{tid} ({k})" for tid, k in short) + "; it cannot be resampled")
    X = np.empty((len(trials), len(names), K_p))
    up = np.empty(len(trials), dtype=int)
    down = np.empty(len(trials), dtype=int)
    for r, e in enumerate(cut):
        up[r], down[r] = rational_factors(e.n_samples, K_p)
        relative = relative_to_target(e.signals, trials[r].channel_names,
                                      trials[r].fixation_target)
        X[r] = episode_features(relative[:, cols], K_p, smooth, window=window)
    return EpisodeData(
        X=X, y=np.array([t.category for t in trials], dtype=int), channel_names=names,
        trial_ids=tuple(t.trial_id for t in trials), state=seq[p], index=p, K_p=K_p,
        lengths=lengths, up=up, down=down, smoothed=bool(smooth))

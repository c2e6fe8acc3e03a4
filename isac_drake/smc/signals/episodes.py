"""An episode of a trial (the samples of one motor state) and the steps that
make the episodes of different trials comparable sample by sample, in the
order the paper applies them ("the signals were resampled, filtered, and
normalized"; the normalization is `isac_drake.smc.signals.normalization`):

1. `episodes` cuts a trial at its motor events; `check_sequences` makes sure
   every trial of a dataset has the same episode sequence.
2. `resample_episode` normalizes an episode's duration to K_p samples by
   interpolating by U and decimating by D (`rational_factors`);
   `default_lengths` gives the default K_p of each episode (the median length).
3. `smooth` is the paper's "3rd order difference filter" (a cubic
   Savitzky-Golay smoother, see its docstring for why).

Inside an episode the time axis is axis 0 (an episode's signals are (k, N),
like `Trial.signals`). Pure numpy/scipy: no pydrake.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.signal import resample_poly, savgol_filter

from isac_drake.data.motor import MotorState
from isac_drake.data.trial import Trial
from isac_drake.errors import IsacError

__all__ = [
    "MOTOR_STATES", "EVENT_TOLERANCE_S", "Episode", "EpisodeSequenceError",
    "episodes", "episode_states", "check_sequences",
    "rational_factors", "resample_episode", "default_lengths",
    "SMOOTH_WINDOW", "SMOOTH_ORDER", "smooth",
]

MOTOR_STATES = tuple(s.label for s in MotorState)
"""The motor states of a reach-and-grasp trial, in their order (the names the
recorder writes; `MotorState` owns the table)."""

EVENT_TOLERANCE_S = 1e-9
"""A bus sample within this much before a motor event already belongs to the
episode that event starts (guards against float round-off of event times that
fall on a sample time)."""


# -- 1. cutting a trial at its motor events ----------------------------------

@dataclass(frozen=True)
class Episode:
    """The bus samples of one trial recorded during one motor state.

    state: the motor state (`MotorEvent.state`) the episode belongs to.
    index: its position in the trial's episode sequence (0 = first event).
    times: (k,) the sample times [s], those in [event_p.time, event_{p+1}.time).
    signals: (k, N) the samples, columns as the trial's channels.
    """

    state: str
    index: int
    times: np.ndarray
    signals: np.ndarray

    @property
    def n_samples(self) -> int:
        return int(self.times.shape[0])


class EpisodeSequenceError(IsacError, ValueError):
    """Trials of a dataset whose episode (motor-state) sequences differ."""


def episodes(trial: Trial) -> list[Episode]:
    """Cuts `trial` at its motor events: one `Episode` per event.

    Episode p holds the samples with times in [event_p.time, event_{p+1}.time)
    (the last one runs to the end of the trial); a sample up to
    `EVENT_TOLERANCE_S` before an event already counts as after it. Samples
    before the first event belong to no episode. Two events at the same time
    (or closer than a sample period) give an episode with 0 samples; it is
    kept so that the episodes and the events correspond one to one.

    Raises ValueError if the trial has no motor events or if they are not in
    non-decreasing time order.
    """
    events = tuple(trial.motor_events)
    if not events:
        raise ValueError(f"trial {trial.trial_id} has no motor events to cut it into episodes")
    starts = np.array([e.time for e in events], dtype=float)
    if np.any(np.diff(starts) < 0):
        raise ValueError(
            f"trial {trial.trial_id}: motor events are not in time order: "
            + ", ".join(f"{e.state}@{e.time:g}" for e in events))
    times = np.asarray(trial.times, dtype=float)
    signals = np.asarray(trial.signals, dtype=float)
    if signals.ndim != 2 or signals.shape[0] != times.shape[0]:
        raise ValueError(
            f"trial {trial.trial_id}: signals {signals.shape} do not match times {times.shape}")
    # First sample index of each episode; the next episode's first is its end.
    bounds = np.searchsorted(times, starts - EVENT_TOLERANCE_S, side="left")
    ends = np.append(bounds[1:], times.shape[0])
    return [
        Episode(state=e.state, index=p, times=times[b:c], signals=signals[b:c])
        for p, (e, b, c) in enumerate(zip(events, bounds, ends))
    ]


def episode_states(trial: Trial) -> tuple[str, ...]:
    """The trial's episode sequence: the states of its motor events, in order."""
    return tuple(e.state for e in trial.motor_events)


def check_sequences(trials: Sequence[Trial]) -> tuple[str, ...]:
    """Returns the episode sequence shared by all `trials`.

    The paper's warping needs "the same number of episodes" in every trial;
    more than that, episode p must be the same motor state in every trial.
    If some trials differ, raises `EpisodeSequenceError` naming each
    offending trial id with its sequence, and the dataset's sequence (the
    majority one; on a tie, the one seen first).
    """
    trials = list(trials)
    if not trials:
        raise ValueError("no trials")
    seqs = [episode_states(t) for t in trials]
    majority, _ = Counter(seqs).most_common(1)[0]
    odd: dict[tuple[str, ...], list[str]] = {}
    for t, s in zip(trials, seqs):
        if s != majority:
            odd.setdefault(s, []).append(t.trial_id)
    if odd:
        n_odd = sum(len(v) for v in odd.values())
        lines = [
            f"  trial{'s' if len(ids) > 1 else ''} {', '.join(ids)}: {' -> '.join(s) or '(none)'}"
            for s, ids in odd.items()]
        raise EpisodeSequenceError(
            f"{n_odd} of {len(trials)} trials do not have the dataset's episode sequence "
            f"{' -> '.join(majority)} (the majority's):\n" + "\n".join(lines))
    return majority


# -- 2. duration normalization ----------------------------------------------

def rational_factors(k: int, K_p: int) -> tuple[int, int]:
    """The interpolation and decimation factors (U, D) that take an episode of
    k samples to K_p samples: U/D = K_p/k reduced by their gcd."""
    k, K_p = int(k), int(K_p)
    if k < 2:
        raise ValueError(f"an episode with {k} sample(s) cannot be resampled; it needs at least 2")
    if K_p < 2:
        raise ValueError(f"K_p must be at least 2 samples, not {K_p}")
    g = math.gcd(k, K_p)
    return K_p // g, k // g


def resample_episode(x: np.ndarray, K_p: int) -> np.ndarray:
    """Resamples an episode's samples x (k, N) (or (k,)) to K_p samples along
    axis 0: interpolate by U, low-pass, decimate by D (the paper's "interpolating
    the signal by a factor of U followed by decimating ... by a factor of D"),
    with (U, D) = `rational_factors(k, K_p)`, so exactly K_p samples come out.

    Uses `scipy.signal.resample_poly` (polyphase FIR, Kaiser window). Edges
    and constants: the line through each channel's first and last samples is
    subtracted before filtering and evaluated at the output positions after,
    and the remainder (zero at both ends) is padded with padtype="line". So a
    constant or a ramp comes out exactly (plain resample_poly would taper it
    at the edges by its zero padding and ripple it by up to ~1e-3 because the
    polyphase branches of a short FIR do not all have unit DC gain), and an
    offset such as the F/T sensor's reading of the hand's weight is not
    smeared into the episode's first and last samples. Output sample i sits
    at input position i*k/K_p (in samples): the episode start maps to the
    start, and the samples keep the input's spacing convention.

    k < 2 raises ValueError (there is nothing to interpolate between).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim not in (1, 2):
        raise ValueError(f"expected episode samples of shape (k,) or (k, N), not {x.shape}")
    k = x.shape[0]
    U, D = rational_factors(k, K_p)
    if U == D == 1:
        return x.copy()
    shape = (-1,) + (1,) * (x.ndim - 1)
    first, slope = x[0], (x[-1] - x[0]) / (k - 1)
    line_in = first + slope * np.arange(k).reshape(shape)
    line_out = first + slope * (np.arange(K_p) * (k / K_p)).reshape(shape)
    rest = resample_poly(x - line_in, U, D, axis=0, padtype="line")
    # ceil(k*U/D) == K_p exactly because U/D == K_p/k; guard anyway.
    return rest[:K_p] + line_out


def default_lengths(trials: Sequence[Trial]) -> tuple[int, ...]:
    """The default K_p of every episode (in episode-sequence order): the median
    of that episode's sample count over `trials` (rounded, at least 2).
    The trials must share their episode sequence (`check_sequences`)."""
    trials = list(trials)
    seq = check_sequences(trials)
    counts = np.array([[e.n_samples for e in episodes(t)] for t in trials])
    return tuple(max(2, int(round(float(np.median(counts[:, p]))))) for p in range(len(seq)))


# -- 3. smoothing ------------------------------------------------------------

SMOOTH_WINDOW = 9
"""Default window of `smooth` [samples] (of the resampled episode)."""
SMOOTH_ORDER = 3
"""The "3rd order" of the paper's difference filter: a cubic fit."""


def smooth(x: np.ndarray, axis: int = -1, window: int = SMOOTH_WINDOW,
           *, order: int = SMOOTH_ORDER) -> np.ndarray:
    """The paper's "3rd order difference filter", read as a cubic
    Savitzky-Golay smoother: each sample is replaced by the value at its
    centre of the least-squares cubic fitted to the `window` samples around it
    (`scipy.signal.savgol_filter`, mode="interp": near the ends the cubic fitted
    to the first/last `window` samples is evaluated, so the length is kept).

    Why this reading. The paper gives no more than the phrase. A
    Savitzky-Golay filter is a finite-difference FIR smoother whose
    coefficients come from a polynomial of a given order, so "3rd order
    difference filter" fits it naturally, and it suits this use better than a
    third-order IIR low-pass (the other reading): it is zero-phase (no
    time shift, which matters because the next steps compare the signals of
    different trials sample by sample), it keeps any cubic exactly (peaks and
    edges of the contact transients are not flattened the way a moving
    average flattens them), and it has no start-up transient at the episode
    edges. With the default 9-sample window the variance of white noise is
    reduced to about 0.26 of its value in the interior (std x 0.5).

    A window longer than the signal is shortened to the longest odd length
    that fits; if that is not longer than `order`, x is returned unchanged
    (a cubic through so few points is the points themselves).
    """
    x = np.asarray(x, dtype=float)
    if window < 1 or order < 0:
        raise ValueError(f"need window >= 1 and order >= 0, not window={window}, order={order}")
    n = x.shape[axis]
    w = min(int(window), n)
    if w % 2 == 0:
        w -= 1
    if w <= order:
        return x.copy()
    return savgol_filter(x, w, order, axis=axis, mode="interp")

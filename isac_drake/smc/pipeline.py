"""SMC parameter acquisition (the paper's sections 3 and 4), one step a function.

Pure numpy/scipy: this module (like all of `isac_drake.smc`) never imports
pydrake, and it uses only the plain types of `isac_drake.data.trial`.

The steps, in the order the paper applies them ("the signals were resampled,
filtered, and normalized"):

1. `episodes` cuts a trial at its motor events; `check_sequences` makes sure
   every trial of a dataset has the same episode sequence.
2. `resample_episode` normalizes an episode's duration to K_p samples by
   interpolating by U and decimating by D (`rational_factors`);
   `default_lengths` gives the default K_p of each episode (the median length).
3. `smooth` is the paper's "3rd order difference filter" (a cubic
   Savitzky-Golay smoother, see its docstring for why).
4. `energy_normalize` is Eq. 4 (unit L2 norm per channel over time).
5. `prepare` runs 1-3 for one episode of a list of trials and stacks the
   result as X (n_cases, n_channels, n_timepoints), the sklearn time-series
   convention, with the categories y.
6. `salience_scores` / `select_salient` / `salience_report`: the paper's step 4
   (which sensors' signals are similar from trial to trial).
7. `characteristic_signals`: Eqs. 3-5 (time-wise mean per category, then
   energy normalization).
8. `SIGNAL_SETS` / `signal_set`: the channel subsets of Table 2.

Conventions. Inside an episode the time axis is axis 0 (an episode's signals
are (k, N), like `Trial.signals`); once stacked by `prepare` it is the last
axis, (n_cases, n_channels, n_timepoints). Functions that take an `axis`
argument default to the last axis.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.signal import resample_poly, savgol_filter

from isac_drake.data.trial import Trial

__all__ = [
    "MOTOR_STATES", "EVENT_TOLERANCE_S", "Episode", "EpisodeSequenceError",
    "episodes", "episode_states", "check_sequences",
    "rational_factors", "resample_episode", "default_lengths",
    "SMOOTH_WINDOW", "SMOOTH_ORDER", "smooth",
    "energy_normalize",
    "EpisodeData", "episode_features", "prepare",
    "salience_scores", "select_salient", "salience_report",
    "characteristic_signals",
    "FT6", "SIGNAL_SETS", "signal_set",
]

MOTOR_STATES = ("fixation", "servo", "approach", "stop", "grasp", "hold", "release")
"""The motor states of a reach-and-grasp trial, in their order (the names the
recorder writes; kept here so this module needs nothing but `isac_drake.data.trial`)."""

EVENT_TOLERANCE_S = 1e-9
"""A bus sample within this much before a motor event already belongs to the
episode that event starts (guards against float round-off of event times that
fall on a sample time)."""


# --------------------------------------------------------------------------
# 1. Episodes
# --------------------------------------------------------------------------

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


class EpisodeSequenceError(ValueError):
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


# --------------------------------------------------------------------------
# 2. Duration normalization
# --------------------------------------------------------------------------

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


# --------------------------------------------------------------------------
# 3. Smoothing
# --------------------------------------------------------------------------

SMOOTH_WINDOW = 9
"""Default window of `smooth` [samples] (of the resampled episode)."""
SMOOTH_ORDER = 3
"""The "3rd order" of the paper's difference filter: a cubic fit."""


def smooth(x: np.ndarray, axis: int = -1, window: int = SMOOTH_WINDOW,
           order: int = SMOOTH_ORDER) -> np.ndarray:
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


_smooth = smooth  # `prepare` has an argument called smooth


# --------------------------------------------------------------------------
# 4. Amplitude normalization
# --------------------------------------------------------------------------

def energy_normalize(x: np.ndarray, axis: int = -1, center: bool = True,
                     rtol: float = 1e-10) -> np.ndarray:
    """Eq. 4: divides every channel by its energy (L2) norm over `axis` (time),
    so each becomes a unit vector of R^K_p.

    center: subtract each channel's mean over time first (default True). The
    paper does not say; we centre because otherwise a constant offset
    dominates the energy: the F/T sensor is untared (at rest it reads the
    hand's weight), and the arm position is an absolute world coordinate
    (~0.5 m) that moves by centimetres. Uncentred, such a channel normalizes
    to almost the same constant vector in every category, and the lag-0
    correlation of Eq. 9 between any two of them is ~1, whatever the
    category. Centred, the correlation of two normalized channels is their
    Pearson correlation (shape only). What is lost is an offset that differs
    between categories, but energy normalization discards amplitude anyway,
    so uncentred it would survive only as a slight change of shape.

    A channel with no energy (all zero; or, centred, constant up to round-off:
    its deviation from the mean is at most `rtol` times its largest value)
    comes out all zero, never NaN (a NaN in the input stays NaN).
    """
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return x.copy()
    ref = np.max(np.abs(x), axis=axis, keepdims=True)
    if center:
        x = x - np.mean(x, axis=axis, keepdims=True)
    # Scale by the largest magnitude before squaring: no overflow/underflow.
    scale = np.max(np.abs(x), axis=axis, keepdims=True)
    zero = scale <= rtol * ref  # (NaN in, NaN out: never silently zeroed)
    safe = np.where(zero, 1.0, scale)
    y = x / safe
    norm = np.sqrt(np.sum(y * y, axis=axis, keepdims=True))
    norm = np.where(zero, 1.0, norm)
    return np.where(zero, 0.0, y / norm)


# --------------------------------------------------------------------------
# 5. One episode of a dataset, ready to learn from
# --------------------------------------------------------------------------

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


def _episode_index(seq: tuple[str, ...], episode: str | int) -> int:
    if isinstance(episode, (int, np.integer)) and not isinstance(episode, bool):
        p = int(episode)
        if not -len(seq) <= p < len(seq):
            raise IndexError(f"episode index {p} out of range for the sequence {' -> '.join(seq)}")
        return p % len(seq)
    if isinstance(episode, str):
        hits = [p for p, s in enumerate(seq) if s == episode]
        if not hits:
            raise KeyError(f"no episode {episode!r}; the episodes are {' -> '.join(seq)}")
        if len(hits) > 1:
            raise ValueError(
                f"state {episode!r} occurs {len(hits)} times in {' -> '.join(seq)} "
                f"(at indices {hits}); pass the episode's index instead")
        return hits[0]
    raise TypeError(f"episode must be a state name or an index, not {episode!r}")


def _channel_columns(trials: Sequence[Trial], channels: Iterable[str] | None
                     ) -> tuple[tuple[str, ...], list[int]]:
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
        raise KeyError(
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
            channels: Iterable[str] | None = None, smooth: bool = True,
            *, window: int = SMOOTH_WINDOW) -> EpisodeData:
    """Steps 1-3 for one episode: cuts every trial (`episodes`), keeps the
    samples of `episode` only (a state name such as 'approach', or an index
    into the episode sequence), resamples each trial's episode to K_p samples
    (`resample_episode`; default: `default_lengths(trials)` of that episode),
    smooths them over time (`smooth`, unless smooth=False), and stacks them as
    X (n_cases, n_channels, K_p).

    Only that episode's samples are used, so X of 'approach' or 'stop' holds
    only what the robot sensed before the grasp began.

    X is in physical units (not amplitude normalized): Eq. 3 averages the
    duration-normalized signals, and `characteristic_signals` normalizes the
    averages (Eq. 4); a classifier normalizes an observed signal with
    `energy_normalize(X, axis=-1)`.

    channels: the channels to keep, in that order (default: all of the bus);
    an unknown one raises KeyError. The trials must share their episode
    sequence (else `EpisodeSequenceError`) and their channels (ValueError).
    A trial whose episode has fewer than 2 samples raises ValueError naming it.
    """
    trials = list(trials)
    seq = check_sequences(trials)
    p = _episode_index(seq, episode)
    names, cols = _channel_columns(trials, channels)
    cut = [episodes(t)[p] for t in trials]
    lengths = np.array([e.n_samples for e in cut], dtype=int)
    if K_p is None:
        K_p = max(2, int(round(float(np.median(lengths)))))
    K_p = int(K_p)
    if K_p < 2:
        raise ValueError(f"K_p must be at least 2 samples, not {K_p}")
    short = [(t.trial_id, int(k)) for t, k in zip(trials, lengths) if k < 2]
    if short:
        raise ValueError(
            f"episode {p} ({seq[p]}) has fewer than 2 samples in trial(s) "
            + ", ".join(f"{tid} ({k})" for tid, k in short) + "; it cannot be resampled")
    X = np.empty((len(trials), len(names), K_p))
    up = np.empty(len(trials), dtype=int)
    down = np.empty(len(trials), dtype=int)
    for r, e in enumerate(cut):
        up[r], down[r] = rational_factors(e.n_samples, K_p)
        X[r] = episode_features(e.signals[:, cols], K_p, smooth, window=window)
    return EpisodeData(
        X=X, y=np.array([t.category for t in trials], dtype=int), channel_names=names,
        trial_ids=tuple(t.trial_id for t in trials), state=seq[p], index=p, K_p=K_p,
        lengths=lengths, up=up, down=down, smoothed=bool(smooth))


# --------------------------------------------------------------------------
# 6. Salience
# --------------------------------------------------------------------------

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
    for c in _categories(y):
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


def _categories(y: np.ndarray) -> list:
    """The distinct categories of y, in order of first appearance."""
    seen: dict = {}
    for c in y.tolist():
        seen.setdefault(c, None)
    return list(seen)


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
                    channels: Iterable[str] | None = None, threshold: float = 0.5,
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
    wanted = range(len(seq)) if only is None else [_episode_index(seq, e) for e in only]
    names, _ = _channel_columns(trials, channels)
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


# --------------------------------------------------------------------------
# 7. Characteristic signals
# --------------------------------------------------------------------------

def characteristic_signals(X: np.ndarray, y: Sequence[int], center: bool = True
                           ) -> dict[int, np.ndarray]:
    """Eqs. 3-5: for each category theta, the time-wise mean of X over the
    trials of theta (Eq. 3), each channel then divided by its energy norm
    (Eq. 4, `energy_normalize`; centred by default, see there); the
    channels side by side are the characteristic vector signal (Eq. 5).

    X: (n_cases, n_channels, n_timepoints), duration normalized (`prepare`).
    Returns {category: (n_channels, n_timepoints)}, categories in order of
    first appearance in y. Transpose a value to get the paper's K_p x N
    matrix chi^theta(p) of Eq. 7.
    """
    X = np.asarray(X, dtype=float)
    y = np.asarray(y)
    if X.ndim != 3 or X.shape[0] != y.shape[0]:
        raise ValueError(f"expected X (n_cases, n_channels, n_timepoints) and y (n_cases,), "
                         f"not {X.shape} and {y.shape}")
    return {c: energy_normalize(X[y == c].mean(axis=0), axis=-1, center=center)
            for c in _categories(y)}


# --------------------------------------------------------------------------
# 8. Signal sets
# --------------------------------------------------------------------------

FT6 = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")

SIGNAL_SETS: dict[str, tuple[str, ...] | None] = {
    "ft6": FT6,
    "ft6+z": FT6 + ("arm_z",),
    "ft6+yz": FT6 + ("arm_y", "arm_z"),
    "ft6+xyz": FT6 + ("arm_x", "arm_y", "arm_z"),
    "salient": None,
    "all": None,
}
"""The channel sets of the paper's Table 2, by name.

ft6: the 6-axis force-torque signals ("6 Dimension").
ft6+z: plus the arm's Z position ("7 Dimension").
ft6+xyz: plus the arm's X, Y and Z positions ("9 Dimension"). The text says
    the 9-dimensional set adds "both the Y- and Z-positions", but 6 + 2 = 8;
    9 dimensions need three more signals, so this set takes the whole arm
    position X, Y, Z.
ft6+yz: the text's literal reading (8 dimensions), for comparison.
salient: the channels found salient for the episode (`select_salient`);
    `signal_set` needs them passed in.
all: every channel of the bus.
"""


def signal_set(name: str, channel_names: Sequence[str],
               salient: Sequence[str] | None = None) -> list[str]:
    """The channels of the signal set `name` (see `SIGNAL_SETS`), checked
    against `channel_names` (the channels available).

    Raises KeyError for an unknown set name or for a channel of the set that
    is not among `channel_names`, and ValueError for "salient" without the
    `salient` list. "all" is `channel_names`; "salient" keeps channel order.
    """
    channel_names = list(channel_names)
    if name not in SIGNAL_SETS:
        raise KeyError(f"unknown signal set {name!r}; the sets are {', '.join(SIGNAL_SETS)}")
    if name == "all":
        return channel_names
    if name == "salient":
        if salient is None:
            raise ValueError("signal set 'salient' needs the salient channels (salient=...)")
        wanted = list(salient)
        wanted.sort(key=lambda c: channel_names.index(c) if c in channel_names else -1)
    else:
        wanted = list(SIGNAL_SETS[name])
    missing = [c for c in wanted if c not in channel_names]
    if missing:
        raise KeyError(f"signal set {name!r} needs channel(s) {', '.join(map(repr, missing))}, "
                       f"which are not among {', '.join(channel_names)}")
    return wanted

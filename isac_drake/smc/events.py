"""Learned sensory events: which signal announces each motor event.

In the teleoperated trials every motor-state change was the operator's
reaction to something (the paper's example: the total force jumps when the
hand touches the object) or just the passing of time. For each episode this
module learns, from the trials alone, the feature that reliably changes
before the episode ends, the threshold that detects it and the delay from
detection to the motor event; where no feature does better than a clock,
the event is timed (the mean episode duration).

The detection rule, shared by learning and by the autonomous controller:
the baseline of a feature's channels is their mean over the episode's first
`baseline_samples` samples; the feature's level at a later sample is the
norm of the change ``||x - baseline||`` (for one channel, ``|x - b|``); the
event is detected at the first sample after the baseline whose level exceeds
`threshold`, and the motor event follows `delay_s` later.

Learning, per episode and candidate feature (every channel, and every group
of channels with one name prefix and one unit, e.g. force_x/y/z):
    background = max over trials of the level in the episode's first half
        (after the baseline), where the cause has not happened yet;
    at_event   = min over trials of the level at the episode's last sample;
    separation = at_event / background.
The feature with the largest separation is taken if the separation is at
least `min_separation` and its detection predicts the event better than the
clock (spread of the detection-to-event delay below the spread of the
episode duration); the threshold is the geometric mean of background and
at_event (equal margins, as ratios, to both).

Where no feature separates so in every trial, the same is asked of most
of them (`ROBUST_QUANTILE`): background and at_event the 90th and 10th
percentiles over trials, detected in at least 90 % of them. An operator
stops a reach before the contact now and then (in the default fixed-pole
dataset, one of 26 held grasps ended its approach at 0.26 N, and another's
background reached 0.56 N), and a timed approach in their place pushes a
misaligned hand on the post tops for the rest of the mean duration: -33 N
against the operator's -6 N at the fixed pole, an episode the misalignment
estimate never saw. Events that separate in every trial are learned as
before.

Pure numpy: no pydrake.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from isac_drake.smc.signals.episodes import check_sequences, episodes

BASELINE_SAMPLES = 5
MIN_SEPARATION = 3.0
ROBUST_QUANTILE = 0.1  # the fallback's share of trials allowed to disagree


@dataclass(frozen=True)
class SensoryEvent:
    """How the episode of motor state `state` ends (the next state begins).

    channels: the feature's channels; () for a timed event.
    threshold: detection level of the change ||x - baseline|| (in `unit`;
        0 for a timed event).
    delay_s: median time from detection to the motor event in the trials.
    duration_s: mean episode duration (a timed event fires after it).
    separation: at-event level / background level (inf: no background).
    unit: the channels' unit (one for every channel of a feature; "" for a
        timed event).
    """

    state: str
    next_state: str
    channels: tuple[str, ...]
    threshold: float
    delay_s: float
    duration_s: float
    duration_std_s: float
    delay_std_s: float
    separation: float
    baseline_samples: int = BASELINE_SAMPLES
    unit: str = ""

    @property
    def sensory(self) -> bool:
        return bool(self.channels)

    @property
    def name(self) -> str:
        return feature_name(self.channels) if self.channels else "clock"

    def describe(self) -> str:
        if not self.sensory:
            return (f"{self.state} -> {self.next_state}: timed, after "
                    f"{self.duration_s:.2f} s (+/- {self.duration_std_s:.2f} s)")
        unit = f" {self.unit}" if self.unit else ""
        return (f"{self.state} -> {self.next_state}: {self.name} > {self.threshold:.3g}{unit} "
                f"(separation {self.separation:.1f}x), then {self.delay_s:.2f} s "
                f"(+/- {self.delay_std_s:.2f} s)")


def feature_name(channels: Sequence[str]) -> str:
    if len(channels) == 1:
        return f"|d {channels[0]}|"
    prefix = channels[0].rsplit("_", 1)[0]
    return f"||d {prefix}||"


def level(x: np.ndarray, baseline: np.ndarray) -> np.ndarray:
    """The change of a feature from its baseline: ||x - baseline|| over the
    last axis (x: (..., n_feature_channels))."""
    d = np.asarray(x, dtype=float) - baseline
    return np.sqrt(np.sum(d * d, axis=-1))


def detect(samples: np.ndarray, threshold: float, baseline_samples: int = BASELINE_SAMPLES):
    """Index of the first sample (after the baseline) whose level exceeds
    `threshold`, or None. samples: (k, n_feature_channels)."""
    samples = np.asarray(samples, dtype=float)
    if samples.shape[0] <= baseline_samples:
        return None
    lv = level(samples[baseline_samples:], samples[:baseline_samples].mean(axis=0))
    above = np.flatnonzero(lv > threshold)
    return int(above[0]) + baseline_samples if above.size else None


def candidate_features(channel_names: Sequence[str], channel_units: Sequence[str]):
    """Every channel alone, then every group of >= 2 channels that share a
    name prefix (before the last '_') and a unit."""
    singles = [(n,) for n in channel_names]
    groups: dict[tuple[str, str], list[str]] = {}
    for n, u in zip(channel_names, channel_units):
        if "_" in n:
            groups.setdefault((n.rsplit("_", 1)[0], u), []).append(n)
    return singles + [tuple(g) for g in groups.values() if len(g) >= 2]


def learn_events(trials, min_separation: float = MIN_SEPARATION,
                 baseline_samples: int = BASELINE_SAMPLES) -> dict[str, SensoryEvent]:
    """The event that ends each episode but the last (state -> SensoryEvent),
    learned from `trials` (all with the same motor-state sequence)."""
    trials = list(trials)
    if not trials:
        raise ValueError("no trials to learn the sensory events from")
    states = check_sequences(trials)
    names, units = trials[0].channel_names, trials[0].channel_units
    features = candidate_features(names, units)
    cut = [episodes(t) for t in trials]
    events = {}
    for p, (state, next_state) in enumerate(zip(states, states[1:])):
        eps = [c[p] for c in cut]
        ends = np.array([trials[i].motor_events[p + 1].time for i in range(len(trials))])
        starts = np.array([trials[i].motor_events[p].time for i in range(len(trials))])
        durations = ends - starts
        timed = SensoryEvent(state, next_state, (), 0.0, 0.0,
                             float(durations.mean()), float(durations.std()), 0.0, 0.0,
                             baseline_samples)
        best = None
        for quantile in (0.0, ROBUST_QUANTILE):  # every trial, else most of them
            best = _best_feature(eps, ends, features, names=names,
                                 min_separation=min_separation,
                                 baseline_samples=baseline_samples, quantile=quantile)
            if best is not None and best[3].std() < durations.std():
                break
            best = None
        if best is None:
            events[state] = timed
            continue
        channels, threshold, separation, delays = best
        events[state] = SensoryEvent(
            state, next_state, channels, float(threshold), float(np.median(delays)),
            float(durations.mean()), float(durations.std()), float(delays.std()),
            float(separation), baseline_samples, unit=units[names.index(channels[0])])
    return events


def _best_feature(eps, ends, features, *, names, min_separation, baseline_samples,
                  quantile: float = 0.0):
    """(channels, threshold, separation, delays) of the best-separated
    feature, or None if none separates by min_separation. quantile 0: the
    background's maximum and the at-event level's minimum over trials (and
    so detected in every trial); q > 0: their (1 - q) and q quantiles, the
    feature detected in at least (1 - q) of the trials (the delays are
    those of the trials it detects)."""
    if any(ep.n_samples < 2 * baseline_samples + 2 for ep in eps):
        return None
    best = None
    for channels in features:
        cols = [names.index(c) for c in channels]
        backgrounds, at_events = [], []
        for ep in eps:
            x = ep.signals[:, cols]
            lv = level(x, x[:baseline_samples].mean(axis=0))
            half = max(baseline_samples + 1, ep.n_samples // 2)
            backgrounds.append(float(lv[baseline_samples:half].max()))
            at_events.append(float(lv[-1]))
        background = float(np.quantile(backgrounds, 1.0 - quantile))
        at_event = float(np.quantile(at_events, quantile))
        if not at_event > 0:
            continue
        separation = at_event / background if background > 0 else np.inf
        if separation < min_separation or (best is not None and separation <= best[2]):
            continue
        # Equal margins as ratios; with no background at all, the threshold
        # is a tenth of the smallest level at the event.
        floor = background if background > 0 else at_event / 100.0
        threshold = float(np.sqrt(floor * at_event))
        delays = []
        for ep, end in zip(eps, ends):
            i = detect(ep.signals[:, cols], threshold, baseline_samples)
            if i is not None:
                delays.append(end - ep.times[i])
        if len(delays) < (1.0 - quantile) * len(eps):
            continue
        best = (tuple(channels), threshold, separation, np.array(delays))
    return best

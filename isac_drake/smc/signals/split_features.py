"""What the classifiers of one train/test split see, with every fitted
choice learned from that split's training trials only (docs/design.md:
"everything fitted is fitted inside the training split").

Two choices of the SMC are fitted from trials: the episode length K_p (the
median episode length, as `learn` and `prepare` choose it) and the salient
channels (`salience`). Fitted on all trials before splitting, a test trial
would shape its own features. Here each split fixes K_p and the salient set
from its training trials, then prepares every trial with that K_p: the
resampling, smoothing and `standardize` act on one trial at a time, so a
test trial's features depend only on itself and the training K_p.

Pure numpy: no pydrake.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from isac_drake.errors import IsacError
from isac_drake.smc.signals.features import prepare
from isac_drake.smc.signals.normalization import standardize
from isac_drake.smc.signals.salience import salience_scores, select_salient
from isac_drake.smc.signals.signal_sets import signal_set

__all__ = ["EmptySignalSetError", "SplitFeatures", "fit_splits", "median_length"]


class EmptySignalSetError(IsacError, ValueError):
    """A split whose training trials make a signal set empty (no salient channel)."""


@dataclass(frozen=True)
class SplitFeatures:
    """One split's view of the dataset.

    X: (n_cases, n_channels, K_p) every trial, prepared at the split's K_p and
    standardized (centred, unit energy per channel); the split's train/test
    indices select from it. signal_sets: set name -> channels, the salient
    set from the split's training trials. raw: the same before
    standardization (what the misalignment estimate sees).
    """

    X: np.ndarray
    channel_names: tuple[str, ...]
    K_p: int
    salient: tuple[str, ...]
    signal_sets: dict[str, list[str]] = field(default_factory=dict)
    raw: np.ndarray | None = None  # X before `standardize`: in the channels' units

    def columns(self, set_name: str) -> list[int]:
        return [self.channel_names.index(c) for c in self.signal_sets[set_name]]


def median_length(lengths) -> int:
    """K_p from episode lengths: their median, at least 2 (`prepare`'s rule)."""
    return max(2, round(float(np.median(lengths))))


def fit_splits(trials: Sequence, episode: str, splits, *, set_names: Sequence[str],
               smooth: bool = True, salience_threshold: float = 0.5) -> list[SplitFeatures]:
    """A `SplitFeatures` per split (`evaluation.random_splits` indices into
    `trials`). Raises EmptySignalSetError if a split has no salient channel
    and `set_names` asks for the salient set."""
    trials = list(trials)
    first = prepare(trials, episode, smooth=smooth)
    names, y = first.channel_names, first.y
    cache = {first.K_p: first}  # K_p takes few values over the splits: prepare each once
    standardized = {}  # K_p -> standardize(cache[K_p].X), shared by the splits
    out = []
    for i, split in enumerate(splits):
        K_p = median_length(first.lengths[split.train])
        if K_p not in cache:
            cache[K_p] = prepare(trials, episode, K_p=K_p, smooth=smooth)
        raw = cache[K_p].X
        if K_p not in standardized:
            standardized[K_p] = standardize(raw)
        salient = select_salient(salience_scores(raw[split.train], y[split.train]), names,
                                 salience_threshold)
        if not salient and "salient" in set_names:
            raise EmptySignalSetError(
                f"split {i}: no channel is salient (score >= {salience_threshold}) in its "
                f"{len(split.train)} training trials; record more trials per category, or "
                "leave the 'salient' signal set out")
        sets = {s: signal_set(s, names, salient=salient) for s in set_names}
        out.append(SplitFeatures(standardized[K_p], tuple(names), K_p, salient, sets, raw))
    return out

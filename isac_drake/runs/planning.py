"""Planning a batch: trial ids and seeds that depend only on the batch.

Every trial has an id (``roll+10_0003``) and a seed that depend only on the
batch seed, its category and its index, never on the number of workers or on
which trials already exist. So a batch that was interrupted, or one run again
with more trials per category, records exactly the trials a single
uninterrupted run would have recorded.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from isac_drake.data.trial import CATEGORIES

@dataclass(frozen=True)
class TrialSpec:
    """One planned trial: its id, commanded wrist roll [deg], index, seed."""

    trial_id: str
    category: int
    index: int
    seed: int


def trial_seed(batch_seed: int, category: int, index: int) -> int:
    """The seed of trial `index` of `category` in the batch `batch_seed`.

    A 32-bit integer from `numpy.random.SeedSequence`, so seeds of different
    trials are statistically independent; it depends on nothing else (not on
    the number of workers, nor on which trials already exist).
    """
    if int(batch_seed) < 0 or int(index) < 0:
        raise ValueError(
            f"batch seed and trial index must be >= 0, got {batch_seed} and {index}"
        )
    ss = np.random.SeedSequence([int(batch_seed), int(category) % 360, int(index)])
    return int(ss.generate_state(1)[0])


def trial_id(category: int, index: int) -> str:
    """The id of trial `index` of `category`: ``roll+00_0003``, ``roll-10_0003``."""
    return f"roll{int(category):+03d}_{int(index):04d}"


def plan_batch(
    trials_per_category: int,
    batch_seed: int,
    categories: Sequence[int] = CATEGORIES,
) -> list[TrialSpec]:
    """`trials_per_category` trials of every category, interleaved by index.

    The order is index 0 of every category, then index 1, ...: a batch cut
    short is still balanced across categories.
    """
    if isinstance(trials_per_category, bool) or int(trials_per_category) < 1:
        raise ValueError(f"trials per category must be >= 1, got {trials_per_category}")
    cats = [int(c) for c in categories]
    if not cats:
        raise ValueError("no categories to plan trials for")
    if len(set(c % 360 for c in cats)) != len(cats):
        raise ValueError(f"categories {cats} repeat a wrist roll")
    return [
        TrialSpec(trial_id(c, i), c, i, trial_seed(batch_seed, c, i))
        for i in range(int(trials_per_category))
        for c in cats
    ]


def plan_autonomous(n_trials: int, rolls: Sequence[int], seed: int) -> list[TrialSpec]:
    """n_trials specs, each with a roll drawn (seeded) from `rolls`."""
    rolls = [int(r) for r in rolls]
    if not rolls:
        raise ValueError("no rolls to draw from")
    if n_trials < 1:
        raise ValueError(f"trials must be >= 1, got {n_trials}")
    rng = np.random.default_rng([int(seed), 0xA070])
    drawn = rng.choice(rolls, size=int(n_trials))
    return [TrialSpec(f"auto{i:04d}_roll{int(r):+03d}", int(r), i, trial_seed(seed, int(r), i))
            for i, r in enumerate(drawn)]


def plan_per_roll(n_per_roll: int, rolls: Sequence[int], seed: int) -> list[TrialSpec]:
    """n_per_roll specs of every roll, interleaved (for the experiment's table)."""
    return [TrialSpec(f"auto{i * len(rolls) + k:04d}_roll{int(r):+03d}", int(r),
                      i * len(rolls) + k, trial_seed(seed, int(r), i * len(rolls) + k))
            for i in range(int(n_per_roll)) for k, r in enumerate(rolls)]

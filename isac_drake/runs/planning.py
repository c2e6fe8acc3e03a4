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

from isac_drake.data.reach import ReachSpec
from isac_drake.data.trial import CATEGORIES, TEACHING_ROLLS


@dataclass(frozen=True)
class TrialSpec:
    """One planned trial: its id, commanded wrist roll [deg], index, seed,
    where the pole stands (None: the scenario's pole.position) and, for an
    autonomous trial, its reach error (None: the roll `category`)."""

    trial_id: str
    category: int
    index: int
    seed: int
    pole_xy: tuple[float, float] | None = None
    reach: ReachSpec | None = None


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
    *,
    positions: Sequence[tuple[float, float]] | None = None,
) -> list[TrialSpec]:
    """`trials_per_category` trials of every category (at every teaching
    position of `positions`; None: at the scenario's pole), interleaved by
    index.

    The order is index 0 of every category (at every position), then index
    1, ...: a batch cut short is still balanced across categories and
    positions. With positions, ids are ``p3_roll+10_0002`` (position 3).
    """
    if isinstance(trials_per_category, bool) or int(trials_per_category) < 1:
        raise ValueError(f"trials per category must be >= 1, got {trials_per_category}")
    cats = [int(c) for c in categories]
    if not cats:
        raise ValueError("no categories to plan trials for")
    if len(set(c % 360 for c in cats)) != len(cats):
        raise ValueError(f"categories {cats} repeat a wrist roll")
    if positions is None:
        return [
            TrialSpec(trial_id(c, i), c, i, trial_seed(batch_seed, c, i))
            for i in range(int(trials_per_category))
            for c in cats
        ]
    if not positions:
        raise ValueError("no teaching position to plan trials at")
    return [
        TrialSpec(f"p{k}_{trial_id(c, i)}", c, i, _position_seed(batch_seed, c, i, k),
                  (float(xy[0]), float(xy[1])))
        for i in range(int(trials_per_category))
        for k, xy in enumerate(positions)
        for c in cats
    ]


def _position_seed(batch_seed: int, category: int, index: int, position: int) -> int:
    """trial_seed's, for trial `index` of `category` at teaching position `position`."""
    ss = np.random.SeedSequence([int(batch_seed), int(category) % 360, int(index),
                                 1 + int(position)])
    return int(ss.generate_state(1)[0])


def draw_positions(n: int, region, seed: int) -> list[tuple[float, float]]:
    """n pole positions [x, y] drawn uniformly (seeded) from `region`
    (a scenario RegionConfig)."""
    (x_lo, x_hi), (y_lo, y_hi) = region.bounds()
    rng = np.random.default_rng([int(seed), 0xB01E])
    return [(float(x), float(y)) for x, y in zip(rng.uniform(x_lo, x_hi, int(n)),
                                                 rng.uniform(y_lo, y_hi, int(n)))]


def plan_autonomous(n_trials: int, rolls: Sequence[int], seed: int, *,
                    region=None) -> list[TrialSpec]:
    """n_trials specs, each with a roll drawn (seeded) from `rolls` and, with
    a `region`, a pole position drawn uniformly from it."""
    rolls = [int(r) for r in rolls]
    if not rolls:
        raise ValueError("no rolls to draw from")
    if n_trials < 1:
        raise ValueError(f"trials must be >= 1, got {n_trials}")
    rng = np.random.default_rng([int(seed), 0xA070])
    drawn = rng.choice(rolls, size=int(n_trials))
    poles = _poles(len(drawn), region, seed)
    return [TrialSpec(f"auto{i:04d}_roll{int(r):+03d}", int(r), i, trial_seed(seed, int(r), i),
                      poles[i])
            for i, r in enumerate(drawn)]


def _poles(n: int, region, seed: int) -> list:
    return [None] * n if region is None else draw_positions(n, region, seed)


def plan_per_roll(n_per_roll: int, rolls: Sequence[int], seed: int, *,
                  region=None) -> list[TrialSpec]:
    """n_per_roll specs of every roll, interleaved (for the experiment's
    table); with a `region`, n_per_roll pole positions drawn uniformly from
    it, each with every roll (the same positions whatever the rolls)."""
    poles = _poles(int(n_per_roll), region, seed)
    return [TrialSpec(f"auto{i * len(rolls) + k:04d}_roll{int(r):+03d}", int(r),
                      i * len(rolls) + k, trial_seed(seed, int(r), i * len(rolls) + k), poles[i])
            for i in range(int(n_per_roll)) for k, r in enumerate(rolls)]


def plan_drawn(n_trials: int, seed: int, *, region=None) -> list[TrialSpec]:
    """n_trials autonomous specs whose reach errors are all drawn from the
    scenario's distribution (autonomy.reach_error), each trial from its own
    seed; with a `region`, pole positions drawn uniformly from it."""
    if n_trials < 1:
        raise ValueError(f"trials must be >= 1, got {n_trials}")
    poles = _poles(int(n_trials), region, seed)
    return [TrialSpec(f"drawn{i:04d}", 0, i, trial_seed(seed, 0xD7A, i), poles[i], ReachSpec())
            for i in range(int(n_trials))]


SWEEP_AXES = ("roll", "pitch", "yaw")
SWEEP_VALUES = tuple(float(v) for v in np.arange(-25.0, 25.01, 2.5))  # [deg]


def plan_sweep(axis: str, values: Sequence[float], n_per_value: int, seed: int, *,
               region=None) -> list[TrialSpec]:
    """n_per_value autonomous specs at every value [deg] of one reach-error
    axis (roll, pitch or yaw), interleaved. The other axes: roll 0 when it is
    not the swept one (plus the execution error), pitch and yaw drawn from the
    operator's spread. With a `region`, n_per_value pole positions drawn
    uniformly from it, each with every value."""
    if axis not in SWEEP_AXES:
        raise ValueError(f"sweep axis must be one of {', '.join(SWEEP_AXES)}, not {axis!r}")
    values = [float(v) for v in values]
    if not values or int(n_per_value) < 1:
        raise ValueError("a sweep needs values and at least one trial per value")
    poles = _poles(int(n_per_value), region, seed)
    specs = []
    for i in range(int(n_per_value)):
        for k, v in enumerate(values):
            reach = ReachSpec(**{"roll_deg": 0.0, f"{axis}_deg": v})
            index = i * len(values) + k
            specs.append(TrialSpec(f"{axis}{v:+05.1f}_{i:04d}", int(round(v)) if axis == "roll"
                                   else 0, index, trial_seed(seed, SWEEP_AXES.index(axis), index),
                                   poles[i], reach))
    return specs


def plan_teaching(scenario, *, trials_per_roll: int | None = None,
                  rolls: Sequence[int] | None = None, seed: int = 0):
    """The teaching batch of `scenario` (a sim Scenario): (specs, rolls).

    At the fixed pole (teaching.layout "fixed") the paper's rolls 0, +10,
    -10 deg, 5 trials each; on the grid the rolls TEACHING_ROLLS at every
    teaching position, 2 trials each. `trials_per_roll` and `rolls`
    override those defaults."""
    from isac_drake.sim.scenario import teaching_positions

    fixed = scenario.teaching.layout == "fixed"
    rolls = tuple(rolls) if rolls else (CATEGORIES if fixed else TEACHING_ROLLS)
    n = trials_per_roll if trials_per_roll is not None else (5 if fixed else 2)
    positions = None if fixed else teaching_positions(scenario)
    return plan_batch(n, seed, rolls, positions=positions), rolls


def plan_reaches(n_trials: int, seed: int, *, rolls: Sequence[int] | None = None,
                 sweep: str | None = None, region=None) -> list[TrialSpec]:
    """The autonomous batch: n_trials reaches whose errors are drawn from the
    scenario's autonomy.reach_error (neither rolls nor sweep), whose roll is
    drawn from `rolls`, or n_trials at every SWEEP_VALUES value of the
    `sweep` axis. With a `region`, each pole is drawn from it."""
    if rolls is not None and sweep is not None:
        raise ValueError("give rolls or a sweep axis, not both")
    if sweep is not None:
        return plan_sweep(sweep, SWEEP_VALUES, n_trials, seed, region=region)
    if rolls is not None:
        return plan_autonomous(n_trials, rolls, seed, region=region)
    return plan_drawn(n_trials, seed, region=region)

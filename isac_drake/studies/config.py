"""What the study runs (`isac-smc experiment`): its configuration, its
autonomous runs, and the targets its results are held against."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from isac_drake.data.trial import TEACHING_ROLLS
from isac_drake.sim.configs import DecideByClassifier, DecideByEstimate, DecideByS1Rule
from isac_drake.studies.paper_tables.report import EvaluationConfig

FORMAT = "isac_drake.experiment"
ALIGNED_TARGET = 0.95
CI_LOWER_TARGET = 0.92  # the success's Wilson interval should reach this
MAX_INSIDE_CORRECTIONS = 0.3  # mean corrections of reaches inside the acceptance window
MAX_TIME_RATIO = 1.5  # time to a held grasp against aligned reaches without the reflex
FIRST_ESTIMATE_TARGET_DEG = {"median": 1.5, "p95": 4.0}  # over the taught range
COVERAGE_TARGET = (0.85, 0.95)
LATENCY_TARGET_MS = 5.0  # the supervisor's decision, 99th percentile of its CPU time


@dataclass(frozen=True)
class AutonomousRun:
    name: str
    reflex: bool
    label: str
    # the supervisor's (autonomy.method): a configs.DecideByEstimate, DecideByS1Rule
    # or DecideByClassifier
    method: object = field(default_factory=DecideByEstimate)


RUNS = (
    AutonomousRun("no_reflex", False, "without the reflex"),
    AutonomousRun("reflex", True, "reflex, the estimate's verdict"),
    AutonomousRun("reflex_category", True, "reflex, lag0's verdict corrected by its category",
                  method=DecideByClassifier(name="lag0", correction="category")),
    # the simplest rule on what the robot knows (S1 reports the roll it commanded)
    AutonomousRun("s1_rule", True, "the S1 rule: minus S1's own orientation",
                  method=DecideByS1Rule()),
)


@dataclass(frozen=True)
class OpenWorldConfig:
    """trials_per_position: teleoperated trials per teaching roll at each
    teaching position (9 positions x 7 rolls x 2 = 126: within the 150 a
    person teaches in half an hour at the console); held_out_positions:
    random positions in the region, each run at every seen roll, with and
    without the reflex."""

    trials_per_position: int = 2
    held_out_positions: int = 15
    rolls: tuple[int, ...] = TEACHING_ROLLS


@dataclass(frozen=True)
class ReachErrorStudyConfig:
    """The reach errors as they come (on the open world's model, poles drawn
    from the region): drawn_trials from the scenario's reach-error
    distribution with the reflex and the first drawn_no_reflex_trials of
    them without; and per_value trials at every value from -sweep_limit_deg
    to +sweep_limit_deg in sweep_step_deg steps of each axis in `axes`
    without the reflex (their outcomes teach the acceptance windows), and of
    `reflex_axes` with it (a diagnostic: `sweeps()`).

    Sized by what each must show: the headline (>= 95 % held with the
    reflex, its Wilson interval reaching 92 %) needs about 200 trials (at
    97 % of 200 the interval's lower end is 93.6 %; at 100, 91.6 %); the
    comparison without the reflex, paired on the same poles and errors,
    is read to +/- 10 points with 100; the windows are learned from every
    sweep outcome and the teaching (not from per-value rates), so 3 per
    value on the 2.5-degree grid place them."""

    drawn_trials: int = 200
    drawn_no_reflex_trials: int = 100
    per_value: int = 3
    sweep_step_deg: float = 2.5
    sweep_limit_deg: float = 25.0
    axes: tuple[str, ...] = ("roll", "pitch", "yaw")
    reflex_axes: tuple[str, ...] = ()

    def __post_init__(self):
        if not 0 <= self.drawn_no_reflex_trials <= self.drawn_trials:
            raise ValueError("drawn_no_reflex_trials must be between 0 and drawn_trials")

    @property
    def values(self) -> tuple[float, ...]:
        n = int(round(self.sweep_limit_deg / self.sweep_step_deg))
        return tuple(float(k * self.sweep_step_deg) for k in range(-n, n + 1))


@dataclass(frozen=True)
class LeanWorldConfig:
    """per_roll: teaching trials per taught lean at each teaching position;
    rolls: the jig's taught leans [deg]; select: selection draws per
    candidate; n_default: the default arm's evaluation draws; n_arm: the
    other arms', the first of the same draws; bound_arms: also the arms
    that only confirm a bound (lean_world.arms.BOUND_ARMS); layers: the
    scenario files of diagrams/ loaded, in order, over the teaching and the
    autonomous scenarios (TUBE_WORLD: the leaning tube at drawn turns);
    ablation: the estimate learned from each channel group alone (108 GP
    fits: 40 CPU s on the quick run's 27 trials, which leaves it out)."""

    per_roll: int = 2
    rolls: tuple[int, ...] = TEACHING_ROLLS
    select: int = 20
    n_default: int = 200
    n_arm: int = 60
    sweep_per_value: int = 3
    sweep_step_deg: float = 2.5
    sweep_limits_deg: tuple[float, float] = (20.0, 15.0)  # roll, pitch
    seed: int = 0
    bound_arms: bool = False
    layers: tuple[str, ...] = ("lean_world.yaml",)
    ablation: bool = True

    @property
    def object_name(self) -> str:
        """The object that leans ("pole", "tube"): the WORLD_LAYERS entry of
        `layers`, else the last layer's name without "_world.yaml"."""
        for name, layers in WORLD_LAYERS.items():
            if layers == tuple(self.layers):
                return name
        return self.layers[-1].removesuffix(".yaml").removesuffix("_world")

    @property
    def world(self) -> str:
        """The world's word in its stages' names and labels: "lean" for the
        pole ("lean_teleop", "lean world: ...": the names every earlier study
        and resume used), else the object's ("tube_teleop", "tube world: ...")."""
        return "lean" if self.object_name == "pole" else self.object_name

    @property
    def stage_prefix(self) -> str:
        """What its stage names in a study's plan begin with: "lean_", "tube_"."""
        return f"{self.world}_"

    def sweeps(self) -> dict[str, tuple[float, ...]]:
        """The swept leans [deg] of each axis: roll over the draws' range,
        pitch to 5 of its 3-deg spread."""
        out = {}
        for axis, limit in zip(("roll", "pitch"), self.sweep_limits_deg):
            n = int(round(limit / self.sweep_step_deg))
            out[axis] = tuple(float(k * self.sweep_step_deg) for k in range(-n, n + 1))
        return out


TUBE_WORLD = ("lean_world.yaml", "tube_world.yaml")
WORLD_LAYERS = {"pole": ("lean_world.yaml",), "tube": TUBE_WORLD}  # isac-smc lean-world --object


def quick_lean_config(seed: int = 0) -> LeanWorldConfig:
    return LeanWorldConfig(per_roll=1, rolls=(-12, 0, 12), select=2, n_default=4, n_arm=3,
                           sweep_per_value=1, sweep_step_deg=10.0,
                           sweep_limits_deg=(20.0, 10.0), seed=seed, ablation=False)


def quick_tube_config(seed: int = 0) -> LeanWorldConfig:
    """The quick study's tube world: every stage on few trials (43), a smoke
    test of the tube through the main job. The teaching keeps the quick
    pole's 27 trials (9 positions x 3 leans: the smallest set the quick
    study learns from); each sweep 3 values, one draw per candidate and per
    arm, two for the default (its extra draws are a code path of their own)."""
    return dataclasses.replace(quick_lean_config(seed), select=1, n_default=2, n_arm=1,
                               sweep_limits_deg=(10.0, 10.0), layers=TUBE_WORLD)


def recorded_config(config: LeanWorldConfig, jobs: int) -> dict:
    """The lean world's config as results.json records it: its fields and,
    after the seed, the worker processes it ran on (StudyContext.jobs)."""
    out = {}
    for name, value in dataclasses.asdict(config).items():
        out[name] = value
        if name == "seed":
            out["jobs"] = jobs
    return out


SWEEPS = dict(per_value=10, reflex_axes=("roll",))
"""`isac-smc experiment --sweeps`: the sweeps as a diagnostic of their own
(10 per value, each curve read to about +/- 25 points per value, and the
roll swept with the reflex too): 651 trials more than the default."""


@dataclass
class StudyConfig:
    trials_per_category: int = 30
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)
    # at the paper's fixed pole: 10 per roll (30 over the seen rolls, the
    # reflex target's; 40 over the unseen) and 5 for the category's run, a
    # comparison (the reach errors' drawn runs carry the headline)
    autonomous_per_roll: int = 10
    category_per_roll: int = 5
    seen_rolls: tuple[int, ...] = (-10, 0, 10)
    unseen_rolls: tuple[int, ...] = (-15, -5, 5, 15)
    seed: int = 0
    lean_world: LeanWorldConfig = field(default_factory=LeanWorldConfig)
    # The square tube's lean world, after the pole's (None: left out).
    tube_world: LeanWorldConfig | None = field(
        default_factory=lambda: LeanWorldConfig(layers=TUBE_WORLD))
    # The open world and the reach errors at an upright pole, the errors the
    # robot commands itself: a diagnostic (--commanded-errors), off by default.
    commanded_errors: bool = False
    open_world: OpenWorldConfig = field(default_factory=OpenWorldConfig)
    reach_errors: ReachErrorStudyConfig = field(default_factory=ReachErrorStudyConfig)

    def per_roll(self, run: AutonomousRun) -> int:
        """Trials per roll of one of the fixed-pole RUNS."""
        return (self.category_per_roll if run.name in ("reflex_category", "s1_rule")
                else self.autonomous_per_roll)

    @property
    def rolls(self) -> tuple[int, ...]:
        return tuple(sorted(self.seen_rolls + self.unseen_rolls))


def quick_config(seed: int = 0) -> StudyConfig:
    """A small study for smoke tests: every stage, few trials."""
    return StudyConfig(
        trials_per_category=8, autonomous_per_roll=1, category_per_roll=1, seed=seed,
        unseen_rolls=(-15, 15), lean_world=quick_lean_config(seed),
        tube_world=quick_tube_config(seed),
        # 3 of the 7 teaching rolls: the open world's teaching is most of a
        # quick study's time (63 of its 90 teleoperated trials with all 7)
        open_world=OpenWorldConfig(trials_per_position=1, held_out_positions=1,
                                   rolls=(-12, 0, 12)),
        reach_errors=ReachErrorStudyConfig(drawn_trials=2, drawn_no_reflex_trials=2, per_value=1,
                                           sweep_step_deg=25.0),
        # Without the peers: compiling aeon's kernels is 45 s of a fresh
        # venv's quick study; tests/test_peers.py runs them on their own.
        evaluation=EvaluationConfig(n_train=6, n_test=2, n_splits=4, curve_splits=2,
                                    noise_fractions=(0.0, 0.5, 1.0), peer_splits=0))


class StudyError(RuntimeError):
    """A stage of the study could not complete; the message says which."""


RUNS_BY_NAME = {r.name: r for r in RUNS}


def _held(summary: dict, rolls) -> list[int]:
    """[held, trials] over the trials of `rolls` in an autonomous summary."""
    entries = [summary["by_roll"].get(str(r)) for r in rolls]
    entries = [e for e in entries if e]
    return [int(round(sum(e["success_rate"] * e["trials"] for e in entries))),
            int(sum(e["trials"] for e in entries))]


def _rate(summary: dict, rolls) -> float | None:
    """Success rate over the trials of `rolls` in an autonomous summary."""
    k, n = _held(summary, rolls)
    return k / n if n else None


LOCALIZATION_TARGET_MM = {"median": 3.0, "p95": 8.0}


def _world_targets(r: dict, prefix: str) -> dict:
    """A lean world's headline in the study's targets, its keys `prefix`ed
    ("lean_": the pole's, "tube_": the tube's; its report holds every
    target: lean_world/targets.py)."""
    d = r["arms"][r["default"]]
    return {f"{prefix}default": r["default"], f"{prefix}default_held": d["held"]["rate"],
            f"{prefix}default_ci95": d["held"]["ci95"], f"{prefix}default_n": d["n"],
            f"{prefix}default_target_met": (d["n"] >= 200 and d["held"]["rate"] >= ALIGNED_TARGET
                                            and d["held"]["ci95"][0] >= CI_LOWER_TARGET),
            f"{prefix}upright_reflex_held": r["arms"]["upright_reflex"]["held"]["rate"],
            f"{prefix}upright_no_reflex_held": r["arms"]["upright_no_reflex"]["held"]["rate"]}


def targets(autonomous: dict, config: StudyConfig, *, lean_world: dict | None = None,
            tube_world: dict | None = None, open_world: dict | None = None,
            reach_errors: dict | None = None) -> dict:
    reflex = _rate(autonomous["reflex"], config.seen_rolls)
    # The target is held to the decision's CPU time; the wall time, measured
    # while the simulations share the cores, is information (machine load decides it).
    latency = [s["latency_ms"]["p99"] for s in autonomous.values() if s["latency_ms"]]
    cpu = [s["cpu_ms"]["p99"] for s in autonomous.values() if s.get("cpu_ms")]
    extra = {}
    if lean_world is not None:
        extra.update(_world_targets(lean_world, "lean_"))
    if tube_world is not None:
        extra.update(_world_targets(tube_world, "tube_"))
    if open_world is not None:
        held = open_world["autonomous"]["reflex"]["success"]
        err = open_world["localization"]["error_mm"]
        extra |= {
            "open_world_reflex_success": held["rate"],
            "open_world_reflex_ci95": held["ci95"],
            "open_world_target_met": held["rate"] is not None and held["rate"] >= ALIGNED_TARGET,
            "localization_median_mm": err["median"] if err else None,
            "localization_p95_mm": err["p95"] if err else None,
            "localization_target_met": bool(err) and all(
                err[k] <= v for k, v in LOCALIZATION_TARGET_MM.items()),
        }
    if reach_errors is not None:
        drawn = reach_errors["drawn"]["reflex"]
        inside = reach_errors.get("inside_window") or {}
        cal = drawn.get("estimate_calibration") or {}
        first = ((cal.get("first_taught") or cal.get("first") or {}).get("roll")) or {}
        cover = ((cal.get("first") or {}).get("roll") or {}).get("coverage90")
        corr = (inside.get("reflex") or {}).get("mean_corrections")
        extra.update({
            "reach_error_reflex_success": drawn["success_rate"],
            "reach_error_reflex_ci95": drawn["success_ci95"],
            "reach_error_no_reflex_success": reach_errors["drawn"]["no_reflex"]["success_rate"],
            "reach_error_target_met": (drawn["success_rate"] is not None
                                       and drawn["success_rate"] >= ALIGNED_TARGET
                                       and drawn["success_ci95"][0] >= CI_LOWER_TARGET),
            "inside_window_mean_corrections": corr,
            "inside_window_target_met": corr is not None and corr <= MAX_INSIDE_CORRECTIONS,
            "time_ratio": inside.get("time_ratio"),
            "time_ratio_target_met": (inside.get("time_ratio") is not None
                                      and inside["time_ratio"] <= MAX_TIME_RATIO),
            "first_estimate_median_deg": first.get("median_abs"),
            "first_estimate_p95_deg": first.get("p95_abs"),
            "first_estimate_target_met": bool(first) and all(
                first[f"{k}_abs"] <= v for k, v in FIRST_ESTIMATE_TARGET_DEG.items()),
            "interval_coverage": cover,
            "coverage_target_met": (cover is not None
                                    and COVERAGE_TARGET[0] <= cover <= COVERAGE_TARGET[1]),
        })
    return {
        "reflex_success_seen_rolls": reflex,
        "reflex_held_seen_rolls": _held(autonomous["reflex"], config.seen_rolls),
        "no_reflex_success_seen_rolls": _rate(autonomous["no_reflex"], config.seen_rolls),
        "reflex_target_met": reflex is not None and reflex >= ALIGNED_TARGET,
        "p99_latency_ms": max(latency) if latency else None,
        "p99_cpu_ms": max(cpu) if cpu else None,
        "latency_target_met": bool(cpu) and max(cpu) < LATENCY_TARGET_MS,
        **extra,
    }

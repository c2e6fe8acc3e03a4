"""What a study will cost before it runs: its stages with their simulated
trials (`study_plan`), and a time estimate from the measured cost of one
trial (`calibrate`, `estimate_s`); what a stage is and what its trials cost:
`stage_costs`.
"""

from __future__ import annotations

import time

from isac_drake.sim.scenario import load_scenario, teaching_positions
from isac_drake.studies.config import RUNS, StudyConfig
from isac_drake.studies.lean_world.run import lean_world_stages
from isac_drake.studies.stage_costs import COST_PER_TRIAL, Stage
from isac_drake.studies.wording import minutes, plural

EVALUATE_SPLIT_TRIALS = 0.35
"""The learning and the evaluation per split and signal set, in
teleoperated trials (62 s for 50 x 5 at 0.70 s per trial with 2 workers:
89 trials' worth)."""
REPORT_TRIALS = 5.0
"""The report's figures and text, in teleoperated trials (a few seconds)."""
OPEN_LEARN_TRIALS = 15.0
"""The open world's learning (its model with the misalignment estimate, then
per left-out position one that only classifies), in teleoperated trials
(the 9 left-out models: 62 CPU s with the estimate, 2.9 s without, on the
quick study's 27 trials)."""


def study_plan(config: StudyConfig) -> list[Stage]:
    """The stages of `config`'s study, in the order they run."""
    n_tele = 3 * config.trials_per_category
    ev = config.evaluation
    per_category = plural(config.trials_per_category, "trial")
    stages = [Stage("teleop", f"teleoperation, {per_category} per category",
                    n_tele, n_tele * COST_PER_TRIAL["teleop"]),
              Stage("evaluate", f"learning and the paper's evaluation ({ev.n_splits} splits)",
                    0, EVALUATE_SPLIT_TRIALS * ev.n_splits * 5)]
    for run in RUNS:
        per_roll = config.per_roll(run)
        n = per_roll * len(config.rolls)
        stages.append(Stage(f"auto_{run.name}", f"autonomous, {run.label}: {per_roll} per roll x "
                                      f"{len(config.rolls)} rolls", n,
                            n * COST_PER_TRIAL[run.name]))
    stages += lean_world_stages(config.lean_world)
    if config.tube_world is not None:
        stages += lean_world_stages(config.tube_world)
    if config.commanded_errors:
        stages += _commanded_stages(config)
    stages.append(Stage("report", "the report and its figures", 0, REPORT_TRIALS))
    return stages


def _commanded_stages(config: StudyConfig) -> list[Stage]:
    """The open world and the reach errors (errors the robot commands itself
    at an upright pole; --commanded-errors)."""
    stages = []
    ow = config.open_world
    n_positions = len(teaching_positions(load_scenario()))
    n_open = len(ow.rolls) * n_positions * ow.trials_per_position
    stages.append(Stage("open_teleop", f"open world: teleoperation, {ow.trials_per_position} per "
                                       f"roll x {len(ow.rolls)} rolls at {n_positions} teaching "
                                       "positions", n_open,
                        n_open * COST_PER_TRIAL["open_teleop"]))
    stages.append(Stage("open_learn", "open world: learning, each teaching position left out",
                        0, OPEN_LEARN_TRIALS))
    n_held = ow.held_out_positions * len(config.seen_rolls)
    for name, label in (("open_reflex", "with"), ("open_no_reflex", "without")):
        stages.append(Stage(name, f"open world: autonomous {label} the reflex, "
                                  f"{plural(ow.held_out_positions, 'held-out position')} x "
                                  f"{len(config.seen_rolls)} rolls", n_held,
                            n_held * COST_PER_TRIAL[name]))
    re = config.reach_errors
    n = re.per_value * len(re.values)
    runs = [(f"reach_sweep_{axis}_no_reflex", "reach_no_reflex", f"{axis} sweep, without", n)
            for axis in re.axes]
    runs += [("reach_drawn_reflex", "reach_reflex", "with", re.drawn_trials),
             ("reach_drawn_no_reflex", "reach_no_reflex", "without", re.drawn_no_reflex_trials)]
    runs += [(f"reach_sweep_{axis}_reflex", "reach_reflex", f"{axis} sweep, with", n)
             for axis in re.axes if axis in re.reflex_axes]
    for name, kind, label, n in runs:
        drawn = "drawn errors, " if "sweep" not in label else ""
        stages.append(Stage(name, f"reach errors: {drawn}{label} the reflex", n,
                            n * COST_PER_TRIAL[kind]))
    return stages


def estimate_s(plan: list[Stage], *, seconds_per_trial: float, workers: int) -> float:
    """Wall seconds of the whole plan, at `seconds_per_trial` per
    teleoperated trial on one worker, with `workers` in parallel."""
    return sum(s.cost for s in plan) * seconds_per_trial / max(1, workers)


def describe(plan: list[Stage], *, seconds_per_trial: float | None = None,
             workers: int = 1) -> list[str]:
    """The plan as lines of text, with the estimate if a cost is given."""
    width = max(len(s.label) for s in plan)
    lines = [f"  {k + 1}. {s.label:<{width}}  "
             + (f"{s.trials:5d} trials" if s.trials else "  (no simulation)")
             for k, s in enumerate(plan)]
    lines.append(f"  {'':<{width + 3}}  {sum(s.trials for s in plan):5d} simulated trials in all")
    if seconds_per_trial is not None:
        eta = estimate_s(plan, seconds_per_trial=seconds_per_trial, workers=workers)
        lines.append(f"estimate: about {minutes(eta)} with {workers} worker(s), at "
                     f"{seconds_per_trial:.1f} s per teleoperated trial")
    return lines


def calibrate(trial_fn, scenario_text: str, spec) -> float:
    """Wall seconds of one teleoperated trial, simulated here and now (the
    first trial also pays for its imports: that is part of the cost)."""
    t0 = time.perf_counter()
    trial_fn(scenario_text, spec, "none")
    return time.perf_counter() - t0

"""The open-world study (part of `isac-smc experiment`): the pole anywhere in
the region, found by the head camera.

    open_world/teleop/               taught at every teaching position (grid)
    open_world/smc_model.h5          the model learned from them
    open_world/autonomous/<run>/     held-out positions, with and without the reflex

It measures, from the trials themselves: the camera's
localization error (every trial records its estimate and the truth), the
pre-grasp verdict's accuracy at each teaching position when that position is
left out of training (everything fitted on the other positions), at the
held-out positions, and autonomous success there with Wilson intervals.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from isac_drake.data.dataset import load_dataset
from isac_drake.runs.autonomous import run_autonomous
from isac_drake.runs.planning import plan_batch, plan_per_roll
from isac_drake.runs.runner import run_batch
from isac_drake.runs.summary import verdict_correct
from isac_drake.runs.trial_functions import simulate_trial
from isac_drake.sim.scenario import (
    AUTONOMOUS_SCENARIO, load_scenario, scenario_to_yaml, teaching_positions)
from isac_drake.smc.classifiers.methods import METHODS
from isac_drake.smc.intervals import wilson
from isac_drake.smc.model import learn
from isac_drake.smc.signals.episodes import episodes
from isac_drake.studies.config import OpenWorldConfig
from isac_drake.studies.context import StudyContext
from isac_drake.studies.learning_cache import learn_for_autonomy
from isac_drake.studies.wording import plural

OPEN_RUNS = (("reflex", True), ("no_reflex", False))


def rate(successes: int, n: int) -> dict:
    return {"n": int(n), "successes": int(successes),
            "rate": successes / n if n else None, "ci95": wilson(successes, n)}


def run_open_world(out: Path, ctx: StudyContext, *, config: OpenWorldConfig, seed: int,
                   rolls) -> dict:
    """Every stage of the open world into out/open_world; its results. ctx:
    the study's context (its stages NoProgress: announced by `say` only)."""
    stages, say = ctx.stages, ctx.say
    root = Path(out) / "open_world"
    seconds, clock = {}, time.perf_counter()

    def lap(name):
        nonlocal clock
        now = time.perf_counter()
        seconds[name], clock = round(now - clock, 1), now

    scenario = load_scenario()
    positions = teaching_positions(scenario)
    n = config.trials_per_position
    stages.begin("open_teleop")
    say(f"      teleoperation at {len(positions)} teaching positions, "
        f"{plural(n, 'trial')} at each of the rolls "
        f"{', '.join(f'{r:+d}' for r in config.rolls)} deg, into "
        f"{root / 'teleop'}")
    result = run_batch(plan_batch(n, seed, config.rolls, positions=positions),
                       scenario_to_yaml(scenario),
                       root / "teleop", jobs=ctx.jobs, progress=ctx.progress,
                       trial_fn=simulate_trial, executor=ctx.executor)
    ctx.ran("open-world teleop", result)
    lap("teleop")
    teleop = list(load_dataset(root / "teleop", on_error="skip"))
    taught = [t for t in teleop if t.pole_found]
    stages.begin("open_learn")
    model, model_path = learn_for_autonomy(taught, root, what="open-world")
    lopo = leave_one_position_out(taught, positions)
    lap("learn")

    autonomous, trials_by_run = {}, {}
    auto_scenario = load_scenario(default=AUTONOMOUS_SCENARIO)
    specs = plan_per_roll(config.held_out_positions, rolls, seed + 3,
                          region=auto_scenario.object.region)
    for name, reflex in OPEN_RUNS:
        stages.begin(f"open_{name}")
        say(f"      autonomous {'with' if reflex else 'without'} the reflex at "
            f"{plural(config.held_out_positions, 'held-out position')} x rolls "
            f"{', '.join(f'{r:+d}' for r in rolls)}")
        summary, trials, res = run_autonomous(
            specs, scenario_to_yaml(auto_scenario), model_path=model_path,
            categories=model.categories, reflex=reflex, out=root / "autonomous" / name,
            jobs=ctx.jobs, progress=ctx.progress, executor=ctx.executor)
        ctx.ran(f"open-world {name}", res)
        autonomous[name] = summary
        trials_by_run[name] = trials
        lap(name)
    return {
        "teaching_positions": [list(p) for p in positions],
        "region": {"center": list(scenario.object.region.center),
                   "size": list(scenario.object.region.size)},
        "teleop": {"trials": len(teleop), "successes": sum(t.outcome.success for t in teleop),
                   "pole_not_found": len(teleop) - len(taught)},
        "localization": localization(teleop + [t for ts in trials_by_run.values() for t in ts]),
        "leave_one_position_out": lopo,
        "autonomous": {name: _held_out(trials_by_run[name], model.categories, summary)
                       for name, summary in autonomous.items()},
        "model_path": str(model_path.relative_to(Path(out))),
        "model_categories": list(model.categories),
        "seconds": seconds,
    }


def localization(trials) -> dict:
    """The camera's error over the trials' pole records [mm]."""
    records = [t.pole for t in trials if t.pole is not None]
    found = [p for p in records if p.found]
    err = np.array([1e3 * p.error_m for p in found])
    radius = np.array([1e3 * p.radius_m for p in found])
    return {
        "poses": len(records), "not_found": len(records) - len(found),
        "source": sorted({p.source for p in records}),
        "error_mm": ({"median": float(np.median(err)), "p95": float(np.percentile(err, 95)),
                      "max": float(np.max(err))} if len(err) else None),
        "radius_mm": ({"median": float(np.median(radius)),
                       "p5": float(np.percentile(radius, 5)),
                       "p95": float(np.percentile(radius, 95))} if len(radius) else None),
    }


def _position_index(trial, positions) -> int:
    d = [np.hypot(trial.pole.true_xy[0] - x, trial.pole.true_xy[1] - y) for x, y in positions]
    return int(np.argmin(d))


def _episode_signals(trial, state: str) -> np.ndarray:
    return next(e.signals for e in episodes(trial) if e.state == state)


def leave_one_position_out(trials, positions) -> dict:
    """For each teaching position: the lag0 verdicts on its trials by a model
    learned (salience, K_p, templates: everything) from the other positions,
    with the templates of the nearest of those blended at the trial's
    fixation target ("blended", what the supervisor does) and with one
    template per category pooled over them ("pooled")."""
    by_position = {k: [] for k in range(len(positions))}
    for t in trials:
        by_position[_position_index(t, positions)].append(t)
    per_position, totals = [], {"blended": [0, 0], "pooled": [0, 0]}
    for k, test in by_position.items():
        train = [t for j, ts in by_position.items() if j != k for t in ts]
        if not test or not train:
            continue
        model = learn(train, methods={"lag0": METHODS["lag0"]}, reflex=False)
        hits = {"blended": 0, "pooled": 0}
        for t in test:
            observation = model.observation(_episode_signals(t, model.classifier_episode),
                                            t.fixation_target)
            hits["blended"] += model.classify_observation(
                observation, "lag0", target=t.fixation_target)[0] == t.category
            hits["pooled"] += model.classify_observation(observation, "lag0")[0] == t.category
        per_position.append({"position": list(positions[k]), **rate(hits["blended"], len(test)),
                             "pooled": rate(hits["pooled"], len(test))})
        for key in totals:
            totals[key][0] += hits[key]
            totals[key][1] += len(test)
    return {"per_position": per_position, "all": rate(*totals["blended"]),
            "pooled": rate(*totals["pooled"]), "method": "lag0"}


def _held_out(trials, categories, summary: dict) -> dict:
    """Success and first-verdict accuracy at the held-out positions: overall,
    per roll, per position."""
    def verdicts(ts):
        first = [(t.category, t.decisions[0].category) for t in ts if t.decisions]
        return rate(sum(verdict_correct(r, c, categories) for r, c in first), len(first))

    by_position: dict[tuple, list] = {}
    for t in trials:
        by_position.setdefault(tuple(round(v, 6) for v in t.pole.true_xy), []).append(t)
    return {
        "success": rate(sum(t.outcome.success for t in trials), len(trials)),
        "first_verdict": verdicts(trials),
        "by_roll": {r: {"success": rate(sum(t.outcome.success for t in ts), len(ts)),
                        "first_verdict": verdicts(ts)}
                    for r in sorted({t.category for t in trials})
                    for ts in [[t for t in trials if t.category == r]]},
        "per_position": [{"position": list(xy), "rolls": [t.category for t in ts],
                          "success": [bool(t.outcome.success) for t in ts],
                          "pole_found": [t.pole_found for t in ts]}
                         for xy, ts in by_position.items()],
        "pole_not_found": sum(not t.pole_found for t in trials),
        "latency_ms": summary.get("latency_ms"),
    }

"""Reach errors as they come (part of `isac-smc experiment`): the open
world's model, poles drawn from the region, and reach errors of any size.

    reach_errors/sweep_<axis>/<run>/   fixed values of one axis (roll, pitch,
                                       yaw), the others at their spread; the
                                       runs without the reflex go first
    reach_errors/smc_model.h5          the open world's model, its acceptance
                                       windows learned from the teaching and
                                       those sweeps' outcomes
    reach_errors/drawn/<run>/          errors drawn from the scenario's
                                       autonomy.reach_error distribution

It measures where the grasp's acceptance window is (success and slip against
each axis, from the contact physics) and what the reflex makes of the
distribution: success with its Wilson interval, per bin of the actual roll,
corrections per trial and the time to a held grasp.
"""

from __future__ import annotations

from pathlib import Path

from isac_drake.runs.autonomous import run_autonomous
from isac_drake.runs.planning import plan_drawn, plan_sweep
from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO, load_scenario, scenario_to_yaml
from isac_drake.smc.model_file import load_model
from isac_drake.studies.config import ReachErrorStudyConfig
from isac_drake.studies.context import StudyContext
from isac_drake.studies.sweep_windows import (
    acceptance_window, estimator_summary, inside_window, with_sweep_windows)

DRAWN_RUNS = (("reflex", True), ("no_reflex", False))


def run_reach_errors(out: Path, ctx: StudyContext, *, model_path, categories,
                     config: ReachErrorStudyConfig, seed: int) -> dict:
    """Every run into out/reach_errors; their summaries. ctx: the study's
    context (its stages NoProgress: announced by `say` only)."""
    stages, say = ctx.stages, ctx.say
    root = Path(out) / "reach_errors"
    scenario = load_scenario(default=AUTONOMOUS_SCENARIO)
    text, region = scenario_to_yaml(scenario), scenario.object.region

    def run(name: str, specs, reflex: bool, folder: Path, axis: str = "roll"):
        """(summary, the trials whose pole was found)."""
        summary, trials, res = run_autonomous(
            specs, text, model_path=model_path, categories=categories, reflex=reflex,
            out=folder, jobs=ctx.jobs, progress=ctx.progress, executor=ctx.executor, axis=axis)
        ctx.ran(name, res)
        return summary, [t for t in trials if t.pole_found]

    lo, hi = scenario.autonomy.reach_error.roll_deg
    # The sweeps without the reflex first: their outcomes teach the
    # acceptance windows along every axis (the teaching trials' spread in
    # pitch and yaw is a person's few degrees), then the reflex runs with them.
    sweeps, swept = {}, []
    for k, axis in enumerate(config.axes):
        specs = plan_sweep(axis, config.values, config.per_value, seed + 6 + k, region=region)
        stages.begin(f"reach_sweep_{axis}_no_reflex")
        say(f"      {axis} sweep, {config.per_value} per value from "
            f"{config.values[0]:g} to {config.values[-1]:+g} deg, without the reflex")
        summary, trials = run(f"sweep {axis} no_reflex", specs, False,
                              root / f"sweep_{axis}" / "no_reflex", axis)
        sweeps[axis] = {"no_reflex": summary}
        swept += trials
    model_path = with_sweep_windows(model_path, swept, root, say)
    drawn, drawn_trials = {}, {}
    specs = plan_drawn(config.drawn_trials, seed + 5, region=region)
    for name, reflex in DRAWN_RUNS:
        # without the reflex: the first of the same poles and errors (paired)
        n = config.drawn_trials if reflex else config.drawn_no_reflex_trials
        stages.begin(f"reach_drawn_{name}")
        say(f"      {n} trials, roll uniform in [{lo:g}, {hi:g}] deg, "
            f"{'with' if reflex else 'without'} the reflex")
        drawn[name], drawn_trials[name] = run(f"drawn {name}", specs[:n], reflex,
                                              root / "drawn" / name)
    for k, axis in enumerate(config.axes):
        if axis not in config.reflex_axes:
            continue
        specs = plan_sweep(axis, config.values, config.per_value, seed + 6 + k, region=region)
        stages.begin(f"reach_sweep_{axis}_reflex")
        say(f"      {axis} sweep, {config.per_value} per value, with the reflex")
        sweeps[axis]["reflex"], _ = run(f"sweep {axis} reflex", specs, True,
                                        root / f"sweep_{axis}" / "reflex", axis)
    model = load_model(model_path)
    estimator = estimator_summary(model)
    window = (estimator.get("axes", {}).get("roll", {}).get("window_deg") or [None, None])
    return {"inside_window": inside_window(drawn_trials, window),
            "roll_range_deg": [lo, hi], "pitch_yaw_scale": scenario.autonomy.reach_error
            .pitch_yaw_scale, "method": scenario.autonomy.method.name,
            "max_retries": scenario.autonomy.max_retries,
            "execution_error_std_deg": scenario.autonomy.roll_error_std_deg,
            "values_deg": list(config.values), "drawn": drawn, "sweeps": sweeps,
            "model_path": str(Path(model_path).relative_to(Path(out))),
            "estimator": estimator,
            "windows": {axis: acceptance_window(runs["no_reflex"], axis)
                        for axis, runs in sweeps.items() if "no_reflex" in runs}}

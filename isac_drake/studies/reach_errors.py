"""Reach errors as they come (part of `isac-smc experiment`): the open
world's model, poles drawn from the region, and reach errors of any size.

    reach_errors/drawn/<run>/          errors drawn from the scenario's
                                       autonomy.reach_error distribution
    reach_errors/sweep_<axis>/<run>/   fixed values of one axis (roll, pitch,
                                       yaw), the others at their spread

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
from isac_drake.studies.study_config import ReachErrorStudyConfig

DRAWN_RUNS = (("reflex", True), ("no_reflex", False))
WINDOW_SUCCESS = 0.9  # the acceptance window: the values where this many grasps held


def run_reach_errors(out: Path, *, model_path, categories, config: ReachErrorStudyConfig,
                     seed: int, jobs: int, progress: bool, say, executor,
                     failures: list) -> dict:
    """Every run into out/reach_errors; their summaries."""
    root = Path(out) / "reach_errors"
    scenario = load_scenario(default=AUTONOMOUS_SCENARIO)
    text, region = scenario_to_yaml(scenario), scenario.pole.region

    def run(name: str, specs, reflex: bool, folder: Path, axis: str = "roll") -> dict:
        summary, _, res = run_autonomous(
            specs, text, model_path=model_path, categories=categories, reflex=reflex,
            out=folder, jobs=jobs, progress=progress, executor=executor, axis=axis)
        failures.extend(f"{name} {f.trial_id}: {f.error}" for f in res.failures)
        return summary

    lo, hi = scenario.autonomy.reach_error.roll_deg
    drawn = {}
    specs = plan_drawn(config.drawn_trials, seed + 5, region=region)
    for name, reflex in DRAWN_RUNS:
        say(f"[reach errors] {config.drawn_trials} trials, roll uniform in [{lo:g}, {hi:g}] deg, "
            f"{'with' if reflex else 'without'} the reflex")
        drawn[name] = run(f"drawn {name}", specs, reflex, root / "drawn" / name)
    sweeps = {}
    for k, axis in enumerate(config.axes):
        specs = plan_sweep(axis, config.values, config.per_value, seed + 6 + k, region=region)
        sweeps[axis] = {}
        for name, reflex in DRAWN_RUNS:
            if reflex and axis not in config.reflex_axes:
                continue
            say(f"[reach errors] {axis} sweep, {config.per_value} per value from "
                f"{config.values[0]:g} to {config.values[-1]:+g} deg, "
                f"{'with' if reflex else 'without'} the reflex")
            sweeps[axis][name] = run(f"sweep {axis} {name}", specs, reflex,
                                     root / f"sweep_{axis}" / name, axis)
    return {"roll_range_deg": [lo, hi], "pitch_yaw_scale": scenario.autonomy.reach_error
            .pitch_yaw_scale, "correction": scenario.autonomy.correction,
            "max_retries": scenario.autonomy.max_retries,
            "execution_error_std_deg": scenario.autonomy.roll_error_std_deg,
            "values_deg": list(config.values), "drawn": drawn, "sweeps": sweeps,
            "windows": {axis: acceptance_window(runs["no_reflex"], axis)
                        for axis, runs in sweeps.items() if "no_reflex" in runs}}


def acceptance_window(summary: dict, axis: str) -> dict:
    """The widest run of consecutive values around 0 where at least
    WINDOW_SUCCESS of the grasps held (None: not even at 0)."""
    rows = sorted((float(v), e["success_rate"]) for v, e in summary[f"by_{axis}"].items())
    ok = [v for v, r in rows if r >= WINDOW_SUCCESS]
    values = [v for v, _ in rows]
    if 0.0 not in ok:
        return {"success_at_least": WINDOW_SUCCESS, "lo_deg": None, "hi_deg": None}
    i = j = values.index(0.0)
    while i > 0 and values[i - 1] in ok:
        i -= 1
    while j < len(values) - 1 and values[j + 1] in ok:
        j += 1
    return {"success_at_least": WINDOW_SUCCESS, "lo_deg": values[i], "hi_deg": values[j]}

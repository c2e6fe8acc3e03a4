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

import numpy as np

from isac_drake.runs.autonomous import run_autonomous
from isac_drake.runs.planning import plan_drawn, plan_sweep
from isac_drake.runs.summary import actual_roll, corrections, time_to_hold
from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO, load_scenario, scenario_to_yaml
from isac_drake.smc.model import with_outcomes
from isac_drake.smc.model_file import load_model, save_model
from isac_drake.smc.reflex.estimator import AXES
from isac_drake.smc.reflex.verdict import aligned_fit
from isac_drake.studies.config import ReachErrorStudyConfig
from isac_drake.studies.progress import NoProgress

DRAWN_RUNS = (("reflex", True), ("no_reflex", False))
WINDOW_SUCCESS = 0.9  # the acceptance window: the values where this many grasps held


def run_reach_errors(out: Path, *, model_path, categories, config: ReachErrorStudyConfig,
                     seed: int, jobs: int, progress: bool, say, executor,
                     failures: list, stages=None) -> dict:
    """Every run into out/reach_errors; their summaries. stages: the study's
    StudyProgress (None: announced by `say` only)."""
    stages = stages if stages is not None else NoProgress()
    root = Path(out) / "reach_errors"
    scenario = load_scenario(default=AUTONOMOUS_SCENARIO)
    text, region = scenario_to_yaml(scenario), scenario.pole.region

    def run(name: str, specs, reflex: bool, folder: Path, axis: str = "roll"):
        """(summary, the trials whose pole was found)."""
        summary, trials, res = run_autonomous(
            specs, text, model_path=model_path, categories=categories, reflex=reflex,
            out=folder, jobs=jobs, progress=progress, executor=executor, axis=axis)
        failures.extend(f"{name} {f.trial_id}: {f.error}" for f in res.failures)
        stages.simulated(res.n_simulated)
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
    model_path = _with_sweep_windows(model_path, swept, root, say)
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
            .pitch_yaw_scale, "method": scenario.autonomy.method,
            "correction": scenario.autonomy.correction,
            "max_retries": scenario.autonomy.max_retries,
            "execution_error_std_deg": scenario.autonomy.roll_error_std_deg,
            "values_deg": list(config.values), "drawn": drawn, "sweeps": sweeps,
            "model_path": str(Path(model_path).relative_to(Path(out))),
            "estimator": estimator,
            "windows": {axis: acceptance_window(runs["no_reflex"], axis)
                        for axis, runs in sweeps.items() if "no_reflex" in runs}}


def inside_window(trials_by_run: dict, window) -> dict:
    """The reaches whose first actual roll lay inside the learned roll window
    [lo, hi] (None: open): per run, their count, mean corrections and mean
    time to a held grasp; and over all trials of the reflex run, the mean
    time to a held grasp against that of those aligned reaches without it."""
    lo = -np.inf if window[0] is None else window[0]
    hi = np.inf if window[1] is None else window[1]
    out = {"window_deg": list(window)}
    for name, trials in trials_by_run.items():
        group = [t for t in trials if lo <= actual_roll(t) <= hi]
        held = [h for h in (time_to_hold(t) for t in group if t.outcome.success) if h is not None]
        out[name] = {"trials": len(group),
                     "mean_corrections": (float(np.mean([corrections(t) for t in group]))
                                          if group else None),
                     "mean_time_to_hold_s": float(np.mean(held)) if held else None}
    every = [h for h in (time_to_hold(t) for t in trials_by_run.get("reflex", [])
                         if t.outcome.success) if h is not None]
    aligned = (out.get("no_reflex") or {}).get("mean_time_to_hold_s")
    out["time_ratio"] = (float(np.mean(every)) / aligned if every and aligned else None)
    return out


def _with_sweep_windows(model_path, trials, root: Path, say) -> Path:
    """The model with its windows learned from the sweeps' outcomes too,
    saved beside them (the teaching model when there is no sweep)."""
    if not trials:
        return Path(model_path)
    model = with_outcomes(load_model(model_path), trials)
    path = save_model(model, root / "smc_model.h5")
    say(f"      acceptance windows from the teaching and {len(trials)} sweep "
        f"outcomes: {describe_windows(model)}")
    return path


def describe_windows(model) -> str:
    """E.g. "roll -4.2 to +3.9 deg (corrected), pitch none (not corrected), ..."."""
    w, judged = model.windows, model.observable_axes()
    parts = []
    for j, axis in enumerate(AXES):
        span = (f"{w.lo_deg[j]:+.1f} to {w.hi_deg[j]:+.1f} deg"
                if w is not None and w.has_window(j) else "none")
        parts.append(f"{axis} {span} ({'corrected' if judged[j] else 'not corrected'})")
    return ", ".join(parts)


def estimator_summary(model) -> dict:
    """results.json's account of the misalignment estimate and the windows."""
    est, w = model.misalignment, model.windows
    if est is None:
        return {"problem": model.reflex_problem}
    half = est.training_half_widths()
    judged = model.observable_axes()
    fit = aligned_fit(est, w) if w is not None else np.full(3, np.nan)
    return {"n_trials": est.n_trials, "outcome_trials": model.outcome_trials,
            "axes": {axis: {"range_deg": [float(x) for x in est.range_deg[j]],
                            "rms_deg": float(est.loo_rms_deg[j]),
                            "uncorrected_rms_deg": float(est.y_rms_deg[j]),
                            "r2": float(est.r2[j]),
                            "median_abs_deg": float(np.median(np.abs(est.loo_residuals_deg[:, j]))),
                            "p95_abs_deg": float(np.percentile(np.abs(est.loo_residuals_deg[:, j]),
                                                               95)),
                            "coverage90": float(np.mean(np.abs(est.loo_residuals_deg[:, j])
                                                        <= half[:, j])),
                            "median_half_width_deg": float(np.median(half[:, j])),
                            "window_deg": ([_finite(w.lo_deg[j]), _finite(w.hi_deg[j])]
                                           if w is not None and w.has_window(j) else None),
                            "aligned_interval_fits": (None if np.isnan(fit[j])
                                                      else float(fit[j])),
                            "corrected": bool(judged[j])}
                     for j, axis in enumerate(AXES)}}


def _finite(x: float):
    return float(x) if np.isfinite(x) else None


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

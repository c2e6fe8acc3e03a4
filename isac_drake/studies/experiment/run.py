"""The whole study on built-in defaults (`isac-smc experiment`): teleoperated
dataset, learning, the paper's evaluation, autonomous runs with and without
the learned reflex (rolls seen and unseen in teleoperation), one report.

Output folder:
    teleop/                 the teleoperated dataset (resumable)
    smc_model.h5            the SMC model learned from it
    evaluation/             Tables 2-6, Figures 6-7 (isac-smc evaluate)
    autonomous/<run>/       the autonomous trials of each run
    lean_world/             the leaning pole (studies/lean_world/run.py)
    tube_world/             the leaning square tube, the same study (StudyConfig.tube_world)
    open_world/             with --commanded-errors: the open world at an upright pole
                            (studies/open_world/run.py)
    reach_errors/           with --commanded-errors: reach errors the robot commands
                            itself, of every size (studies/reach_errors/run.py)
    report.md, results.json, *.png   the study's report (written last)
"""

from __future__ import annotations

import copy
import dataclasses
import time
from pathlib import Path

from isac_drake.data.atomic import write_json_atomic, write_text_atomic
from isac_drake.data.dataset import load_dataset
from isac_drake.data.motor import MotorState
from isac_drake.data.trial import CATEGORIES
from isac_drake.runs.autonomous import run_autonomous
from isac_drake.runs.planning import plan_batch, plan_per_roll
from isac_drake.runs.runner import run_batch
from isac_drake.runs.summary import summarize
from isac_drake.runs.trial_functions import simulate_trial
from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO, load_scenario, scenario_to_yaml
from isac_drake.studies.config import (
    FORMAT, RUNS, RUNS_BY_NAME, AutonomousRun, StudyConfig, recorded_config, targets)
from isac_drake.studies.context import StudyContext
from isac_drake.studies.experiment.figures import plot_roll_estimates, plot_success_by_roll
from isac_drake.studies.experiment.report import finished_sections, study_markdown
from isac_drake.studies.lean_world.run import run_lean_world
from isac_drake.studies.learning_cache import (
    inputs_fingerprint, learn_for_autonomy, remember, reused)
from isac_drake.studies.open_world.figures import plot_open_world_map
from isac_drake.studies.open_world.run import run_open_world
from isac_drake.studies.paper_tables.report import evaluate
from isac_drake.studies.plan import study_plan
from isac_drake.studies.progress import StudyProgress, progress_report
from isac_drake.studies.reach_errors.figures import plot_calibration, plot_success_vs_roll
from isac_drake.studies.reach_errors.run import run_reach_errors
from isac_drake.studies.sweep_windows import describe_windows
from isac_drake.studies.wording import plural


def run_study(out, config: StudyConfig, ctx: StudyContext | None = None) -> dict:
    """Runs every stage into `out` and writes report.md and results.json last
    (until then report.md lists the stages, which have run, and the
    sections of those that have). ctx: where the trials run (its executor,
    else pools of its jobs processes) and how the study reports (None: the
    defaults of StudyContext); its stages are this study's plan."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = StudyContext() if ctx is None else ctx
    plan = study_plan(config)
    ctx.say(f"the study: {len(plan)} stages, {sum(s.trials for s in plan)} simulated trials "
            f"(isac-smc experiment --dry-run lists them)")
    so_far: dict = {}  # the results measured so far, for the unfinished report

    def unfinished(p, *, interrupted=False):
        write_text_atomic(out / "report.md", progress_report(
            p, interrupted=interrupted, sections=finished_sections(so_far, config)))

    ctx = ctx.with_stages(StudyProgress(plan, say=ctx.say, on_change=unfinished))
    try:
        return _run_stages(out, config, ctx, so_far=so_far)
    except KeyboardInterrupt:
        unfinished(ctx.stages, interrupted=True)
        raise


def _run_stages(out: Path, config: StudyConfig, ctx: StudyContext, *, so_far: dict) -> dict:
    """The stages in order; each adds its results to `so_far` before the
    next begins (and report.md is rewritten)."""
    started = time.perf_counter()
    stages, failures = ctx.stages, ctx.failures
    stages.begin("teleop")
    trials, teleop = _teleoperate(out, config, ctx)
    so_far.update(teleop=teleop, failures=failures)
    stages.begin("evaluate")
    ev = dataclasses.replace(config.evaluation, n_jobs=ctx.jobs, seed=config.seed)
    model, model_path, evaluation = _learn_and_evaluate(trials, out, ev, ctx=ctx)
    so_far.update(model=_model_summary(model),
                  evaluation={"tables": evaluation["tables"], "paper": evaluation["paper"],
                              "report": "evaluation/report.md"})
    autonomous = so_far["autonomous"] = {}
    for run in RUNS:
        stages.begin(f"auto_{run.name}")
        autonomous[run.name] = _autonomous(run, model_path, model, out=out, config=config,
                                           ctx=ctx)
    so_far["targets"] = targets(autonomous, config)
    _autonomy_figures(so_far, config, out)
    lean = dataclasses.replace(config.lean_world, seed=config.seed)
    so_far["lean_world"] = run_lean_world(out / "lean_world", lean, ctx)
    tube = (None if config.tube_world is None
            else dataclasses.replace(config.tube_world, seed=config.seed))
    if tube is not None:
        so_far["tube_world"] = run_lean_world(out / "tube_world", tube, ctx)
    commanded = {}
    if config.commanded_errors:
        open_world = so_far["open_world"] = run_open_world(
            out, ctx, config=config.open_world, seed=config.seed, rolls=config.seen_rolls)
        plot_open_world_map(open_world, out / "open_world_map.png")
        reach_errors = run_reach_errors(
            out, ctx, model_path=out / open_world["model_path"],
            categories=tuple(open_world["model_categories"]), config=config.reach_errors,
            seed=config.seed)
        commanded = {"open_world": open_world, "reach_errors": reach_errors}

    stages.begin("report")
    results = _results(config, ev, so_far, lean=lean, tube=tube, teleop=teleop,
                       autonomous=autonomous, commanded=commanded, ctx=ctx)
    figures = _figures(results, config, out)
    # the plan's stages as they ran (the report's own, still running, is not in it)
    results["seconds"] = {**stages.seconds, "total": round(time.perf_counter() - started, 1)}
    results["stages"] = [{"name": s.name, "label": s.label, "trials": s.trials,
                          "seconds": stages.seconds.get(s.name),
                          "resumed": s.name in stages.resumed} for s in stages.plan]
    results["resumed"] = bool(stages.resumed)
    results["figures"] = figures
    text = study_markdown(results, config)
    stages.finish()  # (its progress page, replaced at once by the full report)
    write_text_atomic(out / "report.md", text)
    write_json_atomic(out / "results.json", results)
    return results


def _learn_and_evaluate(trials, out: Path, ev, *, ctx: StudyContext):
    """Stage 2: the model and the paper's evaluation, reused when the
    dataset, the scenario and the settings are those they were made from;
    (model, its path, the evaluation's results)."""
    fingerprint = inputs_fingerprint(out / "teleop", evaluation=dataclasses.asdict(ev))
    cached = reused(out, fingerprint)
    if cached is not None:
        ctx.stages.reused()
        ctx.say("      the dataset, the scenario and the settings are those the model and the "
            "evaluation were made from: both reused (learned.json)")
        return cached
    model, model_path = _learn(trials, out)
    evaluation = evaluate(trials, out / "evaluation", ev, model=model,
                          progress=lambda m: ctx.say(f"      {m}"))
    remember(out, fingerprint, evaluation)
    return model, model_path, evaluation


def _results(config: StudyConfig, ev, so_far: dict, *, lean, tube, teleop, autonomous,
             commanded: dict, ctx: StudyContext) -> dict:
    """results.json but its figures, times and stages; "tube_world" (and its
    config) only when the tube's lean world ran (tube: its config, or None)."""
    worlds = {k: so_far[k] for k in ("lean_world", "tube_world") if k in so_far}
    return {
        "format": FORMAT, "format_version": 1,
        "config": {"trials_per_category": config.trials_per_category,
                   "autonomous_per_roll": config.autonomous_per_roll,
                   "category_per_roll": config.category_per_roll,
                   "seen_rolls": list(config.seen_rolls),
                   "unseen_rolls": list(config.unseen_rolls), "seed": config.seed,
                   "jobs": ctx.jobs, "evaluation": dataclasses.asdict(ev),
                   "lean_world": recorded_config(lean, ctx.jobs),
                   **({"tube_world": recorded_config(tube, ctx.jobs)} if tube is not None
                      else {}),
                   "commanded_errors": config.commanded_errors,
                   **({"open_world": dataclasses.asdict(config.open_world),
                       "reach_errors": dataclasses.asdict(config.reach_errors)}
                      if config.commanded_errors else {})},
        "teleop": teleop,
        "model": so_far["model"],
        "evaluation": so_far["evaluation"],
        "autonomous": autonomous,
        **worlds,
        **commanded,
        "targets": targets(autonomous, config, **worlds, **commanded),
        "failures": ctx.failures,
    }


def _model_summary(model) -> dict:
    return {"categories": list(model.categories),
            "classifier_episode": model.classifier_episode,
            "classifier_channels": list(model.classifier_channels),
            # in the order of the motor states (the model file keeps them by name)
            "events": {s: model.events[s].describe()
                       for s in sorted(model.events, key=lambda s: MotorState[s.upper()])},
            "approach_speed_mps": model.program.approach_speed_mps,
            "durations_s": model.program.durations,
            "windows": describe_windows(model), "judged": list(model.observable_axes()),
            "reflex_problem": model.reflex_problem}


def _teleoperate(out: Path, config: StudyConfig, ctx: StudyContext):
    """Stage 1: the teleoperated dataset (resumable); (trials, summary)."""
    n = config.trials_per_category
    ctx.say(f"      into {out / 'teleop'}")
    teleop_text = scenario_to_yaml(load_scenario())
    result = run_batch(plan_batch(n, config.seed), teleop_text, out / "teleop", jobs=ctx.jobs,
                       progress=ctx.progress, trial_fn=simulate_trial, executor=ctx.executor)
    ctx.ran("teleop", result)
    trials = list(load_dataset(out / "teleop", on_error="skip"))
    return trials, summarize(trials, categories=CATEGORIES)


def _learn(trials, out: Path):
    """Stage 2a: the SMC model, saved; (model, path)."""
    return learn_for_autonomy(trials, out, what="teleoperated")


def _autonomous(run: AutonomousRun, model_path, model, *, out: Path, config: StudyConfig,
                ctx: StudyContext) -> dict:
    """Stage 3: one autonomous run over every roll; its summary."""
    per_roll = config.per_roll(run)
    ctx.say(f"      {plural(per_roll, 'trial')} per roll "
            f"{', '.join(f'{r:+d}' for r in config.rolls)}")
    scenario = load_scenario(default=AUTONOMOUS_SCENARIO)
    scenario.autonomy.method = copy.deepcopy(run.method)
    specs = plan_per_roll(per_roll, config.rolls, config.seed + 1)
    summary, runs, res = run_autonomous(
        specs, scenario_to_yaml(scenario), model_path=model_path, categories=model.categories,
        reflex=run.reflex, out=out / "autonomous" / run.name, jobs=ctx.jobs,
        progress=ctx.progress, executor=ctx.executor)
    ctx.ran(run.name, res)
    return summary


def _autonomy_figures(results: dict, config: StudyConfig, out: Path) -> None:
    auto = results["autonomous"]
    plot_success_by_roll(
        {RUNS_BY_NAME[k].label: v for k, v in auto.items()}, config.rolls,
        unseen=config.unseen_rolls, path=out / "success_by_roll.png")
    plot_roll_estimates(auto["no_reflex"]["roll_estimates"], results["model"]["categories"],
                        out / "roll_estimate.png")


def _figures(results: dict, config: StudyConfig, out: Path) -> list[str]:
    """The reach errors' figures (the autonomous runs', the lean worlds' and
    the open world's were drawn when those stages ended); the names of all."""
    names = ["success_by_roll.png", "roll_estimate.png"]
    for world in ("lean_world", "tube_world"):
        names += [f"{world}/{n}" for n in results.get(world, {}).get("figures", [])]
    if "reach_errors" in results:
        reach = results["reach_errors"]
        plot_success_vs_roll(reach, out / "success_vs_roll.png")
        window = reach["inside_window"]["window_deg"]
        plot_calibration(reach["drawn"]["reflex"]["estimate_calibration"],
                         out / "estimate_calibration.png", window=window)
        names += ["open_world_map.png", "success_vs_roll.png", "estimate_calibration.png"]
    return names

"""The leaning pole, measured (`isac-smc lean-world`).

    lean_world/teleop/                 teaching on the jig (grid x taught leans)
    lean_world/smc_model.h5            the model learned from it
    lean_world/sweep_<axis>/           the lean's roll and pitch swept at known values,
                                       aiming upright without the reflex
    lean_world/practice/smc_model.h5   the model the arms run: its estimate and acceptance
                                       windows from the teaching and the sweeps (practice)
    lean_world/selection/<arm>/        the draws that choose the default arm
    lean_world/autonomous/<arm>/       every arm on the same evaluation draws
    lean_world/report.md, results.json

Every pole leans (diagrams/lean_world.yaml): drawn roll and pitch, hidden
from the robot. The arms differ only in how the hand is aimed and whether
the reflex acts; they meet the same draws (the same pole positions, leans
and seeds), so their margins are paired. The default arm is chosen before
the evaluation draws run, on selection draws of their own (another seed
stream): the candidate holding most (ties: fewer corrections, then the
order of DEFAULT_CANDIDATES).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from isac_drake.data.atomic import write_json_atomic, write_text_atomic
from isac_drake.data.dataset import load_dataset
from isac_drake.runs.autonomous import run_autonomous
from isac_drake.runs.planning import plan_batch, plan_drawn, plan_sweep
from isac_drake.runs.runner import run_batch
from isac_drake.runs.trial_functions import simulate_trial
from isac_drake.sim.scenario import (
    AUTONOMOUS_SCENARIO, default_scenario_path, load_scenario, scenario_from_yaml,
    scenario_to_yaml, teaching_positions)
from isac_drake.smc.model_file import save_model
from isac_drake.smc.practice import with_practice
from isac_drake.smc.reflex.labels import measured_misalignment, symmetry_of
from isac_drake.smc.reflex.pre_contact import jig_misalignment, pre_contact_r2
from isac_drake.studies.lean_world.arms import (
    ARMS, DEFAULT_CANDIDATES, OUR_UPRIGHT_REFLEX, REFLEX_AGAINST, ablation, arm_names,
    arm_summary,
    first_misalignment, paired, practice_gain)
from isac_drake.studies.lean_world.figures import plot_lean_world
from isac_drake.studies.lean_world.report import lean_world_markdown
from isac_drake.studies.config import LeanWorldConfig, recorded_config
from isac_drake.studies.context import StudyContext
from isac_drake.studies.learning_cache import learn_for_autonomy
from isac_drake.studies.progress import NoProgress, StudyProgress
from isac_drake.studies.stage_costs import (
    COST_PER_TRIAL, LEAN_LEARN_TRIALS, PRACTICE_LEARN_TRIALS, Stage)
from isac_drake.studies.sweep_windows import acceptance_window, describe_windows, inside_window
from isac_drake.studies.wording import plural

LEAN_WORLD = "lean_world.yaml"


def lean_scenario(*, teaching: bool, layers=(LEAN_WORLD,)):
    """The lean world's scenario over the teleop (teaching) or autonomous
    one: the files `layers` of diagrams/, in order (LeanWorldConfig.layers)."""
    scenario = load_scenario() if teaching else load_scenario(default=AUTONOMOUS_SCENARIO)
    for name in layers:
        path = default_scenario_path(name)
        scenario = scenario_from_yaml(path.read_text(), origin=str(path), defaults=scenario)
    return scenario


def lean_world_stages(config: LeanWorldConfig) -> list[Stage]:
    """The lean world's stages, in the order they run: names prefixed
    config.stage_prefix ("lean_" for the pole, "tube_" for the tube), labels
    "lean world: ..." ("tube world: ..."). The costs are the pole's per trial."""
    p, world = config.stage_prefix, f"{config.world} world"
    teach = lean_scenario(teaching=True, layers=config.layers)
    n_pos = len(teaching_positions(teach))
    n_teach = n_pos * len(config.rolls) * config.per_roll
    stages = [Stage(f"{p}teleop", f"{world}: teaching on the jig, {n_pos} positions x "
                                  f"{len(config.rolls)} leans x {config.per_roll}",
                    n_teach, n_teach * COST_PER_TRIAL["open_teleop"]),
              Stage(f"{p}learn", f"{world}: learning from the jig's trials", 0,
                    LEAN_LEARN_TRIALS)]
    sweeps = list(config.sweeps().items())
    for k, (axis, values) in enumerate(sweeps):
        n = len(values) * config.sweep_per_value
        # the practice's learning runs at the last sweep's end
        learn = PRACTICE_LEARN_TRIALS if k == len(sweeps) - 1 else 0.0
        stages.append(Stage(f"{p}sweep_{axis}", f"{world}: the lean's {axis} swept "
                                                f"+/-{values[-1]:g} deg, aim upright, no "
                                                f"reflex, {config.sweep_per_value} per value",
                            n, n * COST_PER_TRIAL["lean_no_reflex"] + learn))
    n = config.select * len(DEFAULT_CANDIDATES)
    cost = sum(config.select * COST_PER_TRIAL["lean_reflex" if ARMS[c].reflex else
                                              "lean_no_reflex"] for c in DEFAULT_CANDIDATES)
    stages.append(Stage(f"{p}selection", f"{world}: choosing the default arm, "
                                         f"{config.select} draws x "
                                         f"{len(DEFAULT_CANDIDATES)} candidates", n, cost))
    # The default is chosen at run time; the cost counts every arm at the
    # other arms' size and the default's extra draws at the reflex's cost.
    names = arm_names(bound_arms=config.bound_arms)
    n = config.n_default + config.n_arm * (len(names) - 1)
    cost = sum(config.n_arm * COST_PER_TRIAL["lean_reflex" if ARMS[a].reflex else
                                             "lean_no_reflex"] for a in names)
    stages.append(Stage(f"{p}arms", f"{world}: every arm on the same draws, the default "
                                    f"on {config.n_default}, the {len(names) - 1} others on the "
                                    f"first {config.n_arm}", n,
                        cost + (config.n_default - config.n_arm) * COST_PER_TRIAL["lean_reflex"]))
    return stages


@dataclass(frozen=True)
class _LeanRun:
    """What every stage of one lean world shares: where it writes, its
    config, the study's context (where its trials run, how it reports, the
    failures so far) and the autonomous scenario every arm starts from."""

    out: Path
    config: LeanWorldConfig
    ctx: StudyContext
    auto: object

    def run_arm(self, name, specs, folder, model_path, categories, axis="roll"):
        """One arm's batch of autonomous trials: (summary, trials)."""
        scenario, reflex = ARMS[name].scenario(self.auto)
        summary, trials, res = run_autonomous(
            specs, scenario_to_yaml(scenario), model_path=model_path, categories=categories,
            reflex=reflex, out=folder, jobs=self.ctx.jobs, progress=self.ctx.progress,
            executor=self.ctx.executor, axis=axis)
        self.ctx.ran(f"{self.config.world} {name}", res)
        return summary, trials


def run_lean_world(out, config: LeanWorldConfig, ctx: StudyContext | None = None) -> dict:
    """Every stage into out/; writes report.md and results.json; returns the
    results. ctx: the study's context, its stages a StudyProgress over (a
    plan that holds) `lean_world_stages` and its failures the study's list,
    extended; None, or a context whose stages are NoProgress (the lean world
    run on its own): a counter over `lean_world_stages` of its own."""
    ctx = StudyContext() if ctx is None else ctx
    if isinstance(ctx.stages, NoProgress):
        ctx = ctx.with_stages(StudyProgress(lean_world_stages(config), say=ctx.say))
    run = _LeanRun(Path(out), config, ctx, lean_scenario(teaching=False, layers=config.layers))
    teleop, taught, model, model_path = _teach(run)
    teaching_windows = _windows(model)
    sweeps, swept, practised, practice_path = _practise(run, model, model_path, taught)
    selection, default = _choose_default(run, practised, practice_path)
    trials = _every_arm(run, default, practised, practice_path)
    results = _lean_results(run, teleop=teleop, taught=taught, taught_only=model,
                            model=practised, teaching_windows=teaching_windows, sweeps=sweeps,
                            swept=swept, selection=selection, default=default, trials=trials)
    results["figures"] = plot_lean_world(results, run.out)
    write_json_atomic(run.out / "results.json", results)
    write_text_atomic(run.out / "report.md", lean_world_markdown(results))
    return results


def _teach(run: _LeanRun):
    """Stages 7-8: teaching on the jig, and the model learned from it;
    (every teaching trial, those taught (pole found), model, its path)."""
    config = run.config
    teach = lean_scenario(teaching=True, layers=config.layers)
    ctx = run.ctx
    ctx.stages.begin(f"{config.stage_prefix}teleop")
    result = run_batch(plan_batch(config.per_roll, config.seed, config.rolls,
                                  positions=teaching_positions(teach)),
                       scenario_to_yaml(teach), run.out / "teleop", jobs=ctx.jobs,
                       progress=ctx.progress, trial_fn=simulate_trial, executor=ctx.executor)
    ctx.ran(f"{config.world} teleop", result)
    teleop = list(load_dataset(run.out / "teleop", on_error="skip"))
    taught = [t for t in teleop if t.pole_found]
    ctx.stages.begin(f"{config.stage_prefix}learn")
    ctx.say(f"      from {plural(len(taught), 'trial')} taught on the jig")
    model, model_path = learn_for_autonomy(taught, run.out, what="jig's")
    return teleop, taught, model, model_path


def _practise(run: _LeanRun, model, model_path, taught):
    """Stages 9-10: the leans swept at known values (a jig's settings),
    aiming upright without the reflex: where the grasp holds, from the
    contact physics. They are the robot's practice: their episodes (the
    autonomy's own approach and stop) join the estimate's training set,
    their outcomes the acceptance windows' (smc/practice.py). Returns
    (sweeps, the swept trials that found the pole, the practised model, its path)."""
    config = run.config
    sweeps, swept = {}, []
    for k, (axis, values) in enumerate(config.sweeps().items()):
        run.ctx.stages.begin(f"{config.stage_prefix}sweep_{axis}")
        specs = plan_sweep(axis, values, config.sweep_per_value, config.seed + 303 + k,
                           region=run.auto.object.region)
        summary, trials = run.run_arm("upright_no_reflex", specs, run.out / f"sweep_{axis}",
                                      model_path, model.categories, axis)
        sweeps[axis] = {"summary": summary, "window": acceptance_window(summary, axis)}
        swept += [t for t in trials if t.pole_found]
    if swept:
        model = with_practice(model, taught, swept)
        model_path = save_model(model, run.out / "practice" / "smc_model.h5")
        run.ctx.say(f"      the estimate and the windows from the teaching and "
                    f"{plural(len(swept), 'practice trial')}: {describe_windows(model)}")
    return sweeps, swept, model, model_path


def _choose_default(run: _LeanRun, model, model_path):
    """Stage 11: every candidate on draws of its own; (their summaries, the
    default: most held, then fewest corrections, then the order listed)."""
    specs = plan_drawn(run.config.select, run.config.seed + 101, region=run.auto.object.region)
    run.ctx.stages.begin(f"{run.config.stage_prefix}selection")
    run.ctx.say(f"      candidates: {', '.join(DEFAULT_CANDIDATES)}")
    selection = {name: arm_summary(run.run_arm(name, specs, run.out / "selection" / name,
                                               model_path, model.categories)[1], model)
                 for name in DEFAULT_CANDIDATES}
    default = max(DEFAULT_CANDIDATES, key=lambda n: (
        selection[n]["held"]["successes"], -selection[n]["corrections_per_trial"],
        -DEFAULT_CANDIDATES.index(n)))
    run.ctx.say(f"      the default: {ARMS[default].label}")
    return selection, default


def _every_arm(run: _LeanRun, default: str, model, model_path) -> dict:
    """Stage 12: every arm on the same draws, the default on n_default of
    them, the others on the first n_arm; {arm: trials}."""
    config = run.config
    specs = plan_drawn(config.n_default, config.seed + 202, region=run.auto.object.region)
    trials = {}
    run.ctx.stages.begin(f"{config.stage_prefix}arms")
    for name in arm_names(bound_arms=config.bound_arms):
        n = config.n_default if name == default else config.n_arm
        run.ctx.say(f"      {ARMS[name].label}: {plural(n, 'draw')}")
        trials[name] = run.run_arm(name, specs[:n], run.out / "autonomous" / name, model_path,
                                   model.categories)[1]
    run.ctx.stages.finish()  # the simulations' times, as the study's table gives them
    return trials


def _lean_results(run: _LeanRun, *, teleop, taught, taught_only, model, teaching_windows,
                  sweeps, swept, selection, default, trials) -> dict:
    """results.json of the lean world (but its figures)."""
    config, auto = run.config, run.auto
    labels = [measured_misalignment(t) for t in taught]
    arms = {name: arm_summary(ts, model) for name, ts in trials.items()}
    physics = {axis: sw["window"] for axis, sw in sweeps.items()}
    roll_window = physics.get("roll") or {}
    window = [roll_window.get("lo_deg"), roll_window.get("hi_deg")]
    return {
        "config": recorded_config(config, run.ctx.jobs),
        "scenario": " over ".join(reversed(config.layers)),
        "object": model.taught_on or "pole, 20 mm radius",
        "region": {"center": list(auto.object.region.center), "size": list(auto.object.region.size)},
        "teleop": {"trials": len(teleop), "held": sum(t.outcome.success for t in teleop),
                   "pole_not_found": len(teleop) - len(taught)},
        "model": {"categories": list(model.categories), "observable": list(
            model.observable_axes()), "windows": _windows(model),
                  "teaching_windows": teaching_windows,
                  "teaching_only_out_of_fold": _out_of_fold(taught_only),
                  "reflex_problem": model.reflex_problem,
                  "pregrasp_relative_deg": _program_pose(model),
                  "teaching_out_of_fold": _out_of_fold(model)},
        "sweeps": {axis: {"values_deg": [float(v) for v in config.sweeps()[axis]],
                          "by_value": sw["summary"][f"by_{axis}"], "window": sw["window"]}
                   for axis, sw in sweeps.items()},
        "inside_physics_window": inside_window(
            {"reflex": [t for t in trials[OUR_UPRIGHT_REFLEX] if t.pole_found],
             "no_reflex": [t for t in trials["upright_no_reflex"] if t.pole_found]}, window),
        "outside_physics_window": outside_share(trials["upright_no_reflex"], physics),
        "ablation": {"episode": model.classifier_episode, "n": len(taught),
                     "groups": ablation(taught, labels, model.classifier_episode)}
        if config.ablation else None,
        "pre_contact": {"teaching": pre_contact_r2(taught, labels, seed=config.seed,
                                                   symmetry_deg=symmetry_of(taught)),
                        **{name: arm["pre_contact"] for name, arm in arms.items()}},
        "pre_contact_aim": {"teaching": pre_contact_r2(
            taught, [jig_misalignment(t) for t in taught], seed=config.seed,
            symmetry_deg=symmetry_of(taught)),
            **{name: arm["pre_contact_aim"] for name, arm in arms.items()}},
        "practice": {"trials": len(swept), "first_reach_estimate": {
            name: practice_gain(trials[name], taught_only, model)
            for name in (OUR_UPRIGHT_REFLEX, "camera_reflex")}},
        "selection": selection, "default": default, "arms": arms,
        "margins": {name: paired(trials[default], trials[name])
                    for name in trials if name != default},
        "reflex_margins": {name: paired(trials[OUR_UPRIGHT_REFLEX], trials[name])
                           for name in REFLEX_AGAINST},
        "failures": run.ctx.failures,
        "seconds": {k.removeprefix(config.stage_prefix): v
                    for k, v in getattr(run.ctx.stages, "seconds", {}).items()
                    if k.startswith(config.stage_prefix)},
    }


def outside_share(trials, windows: dict) -> dict:
    """Of the draws (first reaches, the truth), the share outside the window
    each sweep measured (None: no window measured on that axis), and n."""
    reached = [t for t in trials if t.pole_found]
    first = np.array([first_misalignment(t) for t in reached]).reshape(-1, 3)
    out = {"n": len(reached)}
    for k, axis in enumerate(("roll", "pitch")):
        w = windows.get(axis) or {}
        if w.get("lo_deg") is None or not len(first):
            out[axis] = None
            continue
        v = first[:, k]
        out[axis] = float(np.mean((v < w["lo_deg"]) | (v > w["hi_deg"])))
    return out


def _out_of_fold(model) -> dict:
    """The misalignment estimate's out-of-fold RMS [deg] and R^2 per axis."""
    est = model.misalignment
    return {"rms_deg": [float(v) for v in est.cv_rms_deg], "r2": [float(v) for v in est.r2]}


def _windows(model) -> dict | None:
    """The acceptance window of each axis [lo, hi] deg (None: none learned)."""
    w = model.windows
    if w is None:
        return None
    return {axis: [float(w.lo_deg[k]), float(w.hi_deg[k])] if w.has_window(k) else None
            for k, axis in enumerate(("roll", "pitch", "yaw"))}


def _program_pose(model) -> list[float] | None:
    """The motor program's pre-grasp roll, pitch, yaw relative to the
    perceived (upright) pole [deg]: a program that learned a wrist offset
    would hide one here."""
    if model.program is None:
        return None
    return [float(v) for v in np.degrees(model.program.pregrasp[3:])]

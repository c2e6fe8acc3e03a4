"""The leaning pole, measured (`isac-smc lean-world`; issue 27).

    lean_world/teleop/                 teaching on the jig (grid x taught leans)
    lean_world/smc_model.h5            the model learned from it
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

import dataclasses
import time
from pathlib import Path

import numpy as np

from isac_drake.data.atomic import write_json_atomic, write_text_atomic
from isac_drake.data.dataset import load_dataset
from isac_drake.data.trial import TEACHING_ROLLS
from isac_drake.runs.autonomous import run_autonomous
from isac_drake.runs.planning import plan_batch, plan_drawn
from isac_drake.runs.runner import run_batch
from isac_drake.runs.trial_functions import simulate_trial
from isac_drake.sim.scenario import (
    AUTONOMOUS_SCENARIO, default_scenario_path, load_scenario, scenario_from_yaml,
    scenario_to_yaml, teaching_positions)
from isac_drake.smc.reflex.labels import measured_misalignment
from isac_drake.smc.reflex.pre_contact import pre_contact_r2
from isac_drake.studies.lean_world.arms import (
    ARMS, DEFAULT_CANDIDATES, OUR_UPRIGHT_REFLEX, REFLEX_AGAINST, ablation, arm_summary, paired)
from isac_drake.studies.lean_world.report import lean_world_markdown
from isac_drake.studies.learning_cache import learn_for_autonomy
from isac_drake.studies.wording import plural

LEAN_WORLD = "lean_world.yaml"


@dataclasses.dataclass(frozen=True)
class LeanWorldConfig:
    """per_roll: teaching trials per taught lean at each teaching position;
    rolls: the jig's taught leans [deg]; select: selection draws per
    candidate; n_default: the default arm's evaluation draws; n_arm: the
    other arms', the first of the same draws."""

    per_roll: int = 2
    rolls: tuple[int, ...] = TEACHING_ROLLS
    select: int = 20
    n_default: int = 200
    n_arm: int = 60
    seed: int = 0
    jobs: int = 2

    def trials(self) -> int:
        """Every trial the study simulates."""
        positions = len(teaching_positions(lean_scenario(teaching=True)))
        return (positions * len(self.rolls) * self.per_roll
                + self.select * len(DEFAULT_CANDIDATES)
                + self.n_default + self.n_arm * (len(ARMS) - 1))


def quick_lean_config(jobs: int = 2, seed: int = 0) -> LeanWorldConfig:
    return LeanWorldConfig(per_roll=1, rolls=(-12, 0, 12), select=3, n_default=6, n_arm=4,
                           seed=seed, jobs=jobs)


def lean_scenario(*, teaching: bool):
    """The lean world's scenario over the teleop (teaching) or autonomous one."""
    base = load_scenario() if teaching else load_scenario(default=AUTONOMOUS_SCENARIO)
    path = default_scenario_path(LEAN_WORLD)
    return scenario_from_yaml(path.read_text(), origin=str(path), defaults=base)


def run_lean_world(out, config: LeanWorldConfig, *, progress: bool = True, say=print,
                   executor=None) -> dict:
    """Every stage into out/; writes report.md and results.json; returns the results."""
    out = Path(out)
    clock, seconds, failures = time.perf_counter(), {}, []

    def lap(name):
        nonlocal clock
        now = time.perf_counter()
        seconds[name], clock = round(now - clock, 1), now

    teach = lean_scenario(teaching=True)
    positions = teaching_positions(teach)
    say(f"[1/4] teaching on the jig: {len(positions)} positions x leans "
        f"{', '.join(f'{r:+d}' for r in config.rolls)} deg x {config.per_roll}")
    result = run_batch(plan_batch(config.per_roll, config.seed, config.rolls, positions=positions),
                       scenario_to_yaml(teach), out / "teleop", jobs=config.jobs,
                       progress=progress, trial_fn=simulate_trial, executor=executor)
    failures += [f"teleop {f.trial_id}: {f.error}" for f in result.failures]
    lap("teleop")
    teleop = list(load_dataset(out / "teleop", on_error="skip"))
    taught = [t for t in teleop if t.pole_found]
    say(f"[2/4] learning from {plural(len(taught), 'trial')} taught on the jig")
    model, model_path = learn_for_autonomy(taught, out, what="jig's")
    labels = [measured_misalignment(t) for t in taught]
    lap("learn")

    auto = lean_scenario(teaching=False)

    def run_arm(name, specs, folder):
        scenario, reflex = ARMS[name].scenario(auto)
        summary, trials, res = run_autonomous(
            specs, scenario_to_yaml(scenario), model_path=model_path,
            categories=model.categories, reflex=reflex, out=folder, jobs=config.jobs,
            progress=progress, executor=executor)
        failures.extend(f"{name} {f.trial_id}: {f.error}" for f in res.failures)
        return trials

    select_specs = plan_drawn(config.select, config.seed + 101, region=auto.pole.region)
    say(f"[3/4] choosing the default arm on {plural(config.select, 'draw')} of its own: "
        f"{', '.join(DEFAULT_CANDIDATES)}")
    selection = {name: arm_summary(run_arm(name, select_specs, out / "selection" / name), model)
                 for name in DEFAULT_CANDIDATES}
    default = max(DEFAULT_CANDIDATES, key=lambda n: (
        selection[n]["held"]["successes"], -selection[n]["corrections_per_trial"],
        -DEFAULT_CANDIDATES.index(n)))
    lap("selection")

    specs = plan_drawn(config.n_default, config.seed + 202, region=auto.pole.region)
    say(f"[4/4] the arms on the same draws: {default} (the default) on "
        f"{plural(config.n_default, 'draw')}, the others on the first {config.n_arm}")
    trials = {}
    for name in ARMS:
        n = config.n_default if name == default else config.n_arm
        trials[name] = run_arm(name, specs[:n], out / "autonomous" / name)
    lap("arms")

    arms = {name: arm_summary(ts, model) for name, ts in trials.items()}
    margins = {name: paired(trials[default], trials[name]) for name in ARMS if name != default}
    reflex_margins = {name: paired(trials[OUR_UPRIGHT_REFLEX], trials[name])
                      for name in REFLEX_AGAINST}
    results = {
        "config": dataclasses.asdict(config),
        "scenario": str(default_scenario_path(LEAN_WORLD).name),
        "region": {"center": list(auto.pole.region.center), "size": list(auto.pole.region.size)},
        "teleop": {"trials": len(teleop), "held": sum(t.outcome.success for t in teleop),
                   "pole_not_found": len(teleop) - len(taught)},
        "model": {"categories": list(model.categories), "observable": list(
            model.observable_axes()), "windows": _windows(model),
                  "reflex_problem": model.reflex_problem,
                  "pregrasp_relative_deg": _program_pose(model),
                  "teaching_out_of_fold": {
                      "rms_deg": [float(v) for v in model.misalignment.loo_rms_deg],
                      "r2": [float(v) for v in model.misalignment.r2]}},
        "ablation": {"episode": model.classifier_episode, "n": len(taught),
                     "groups": ablation(taught, labels, model.classifier_episode)},
        "pre_contact": {"teaching": pre_contact_r2(taught, labels, seed=config.seed),
                        **{name: arm["pre_contact"] for name, arm in arms.items()}},
        "selection": selection, "default": default, "arms": arms, "margins": margins,
        "reflex_margins": reflex_margins,
        "failures": failures, "seconds": seconds,
    }
    write_json_atomic(out / "results.json", results)
    write_text_atomic(out / "report.md", lean_world_markdown(results))
    return results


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

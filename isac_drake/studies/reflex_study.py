"""The whole study on built-in defaults (`isac-smc experiment`): teleoperated
dataset, learning, the paper's evaluation, autonomous runs with and without
the learned reflex (rolls seen and unseen in teleoperation), one report.

Output folder:
    teleop/                 the teleoperated dataset (resumable)
    smc_model.h5            the SMC model learned from it
    evaluation/             Tables 2-6, Figures 6-7 (isac-smc evaluate)
    autonomous/<run>/       the autonomous trials of each run
    report.md, results.json, *.png   the study's report (written last)
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path


from isac_drake.studies.evaluation_report import EvaluationConfig, evaluate

FORMAT = "isac_drake.experiment"
ALIGNED_TARGET = 0.95


@dataclass(frozen=True)
class AutonomousRun:
    name: str
    reflex: bool
    correction: str  # "category" or "estimate"
    label: str


RUNS = (
    AutonomousRun("no_reflex", False, "category", "without the reflex"),
    AutonomousRun("reflex", True, "category", "reflex, correct by the category"),
    AutonomousRun("reflex_estimate", True, "estimate", "reflex, correct by the estimated roll"),
)


@dataclass
class StudyConfig:
    trials_per_category: int = 30
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)
    autonomous_per_roll: int = 30
    estimate_per_roll: int = 15  # the extra run, correcting by the estimated roll
    seen_rolls: tuple[int, ...] = (-10, 0, 10)
    unseen_rolls: tuple[int, ...] = (-15, -5, 5, 15)
    seed: int = 0
    jobs: int = 2

    @property
    def rolls(self) -> tuple[int, ...]:
        return tuple(sorted(self.seen_rolls + self.unseen_rolls))


def quick_config(jobs: int = 2, seed: int = 0) -> StudyConfig:
    """A small study for smoke tests: every stage, few trials."""
    return StudyConfig(
        trials_per_category=4, autonomous_per_roll=1, estimate_per_roll=1, seed=seed, jobs=jobs,
        evaluation=EvaluationConfig(n_train=3, n_test=1, n_splits=4, curve_splits=2,
                                    noise_fractions=(0.0, 0.5, 1.0), n_jobs=jobs))


class StudyError(RuntimeError):
    """A stage of the study could not complete; the message says which."""


def run_study(out, config: StudyConfig, progress: bool = True, say=print) -> dict:
    from isac_drake.runs.autonomous import plan_per_roll
    from isac_drake.runs.batch import plan_batch, run_batch, summarize
    from isac_drake.apps.cli import run_autonomous, write_json_atomic
    from isac_drake.data.dataset import load_dataset
    from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO, load_scenario, scenario_to_yaml
    from isac_drake.smc.model import learn, require_autonomy, save_model
    from isac_drake.data.trial import CATEGORIES

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    seconds: dict[str, float] = {}
    started = time.perf_counter()

    def stage(name):
        seconds[name] = round(time.perf_counter() - t0, 1)

    # 1. Teleoperation.
    t0 = time.perf_counter()
    n = config.trials_per_category
    say(f"[1/4] teleoperation: {n} trials per category into {out / 'teleop'}")
    teleop_text = scenario_to_yaml(load_scenario())
    result = run_batch(plan_batch(n, config.seed), teleop_text, out / "teleop", jobs=config.jobs,
                       progress=progress)
    failures = [f"teleop {f.trial_id}: {f.error}" for f in result.failures]
    trials = list(load_dataset(out / "teleop", on_error="skip"))
    teleop = summarize(trials, categories=CATEGORIES)
    stage("teleop")

    # 2. Learning and the paper's evaluation.
    t0 = time.perf_counter()
    say("[2/4] learning the SMC model and evaluating the category estimators")
    try:
        model = learn(trials)
        require_autonomy(model)
    except ValueError as e:
        raise StudyError(f"cannot learn from the teleoperated trials in {out / 'teleop'}: {e}")
    model_path = save_model(model, out / "smc_model.h5")
    stage("learn")
    t0 = time.perf_counter()
    ev = dataclasses.replace(config.evaluation, n_jobs=config.jobs, seed=config.seed)
    evaluation = evaluate(trials, out / "evaluation", ev, model=model,
                          progress=lambda m: say(f"      {m}"))
    stage("evaluate")

    # 3. Autonomous runs.
    autonomous = {}
    for k, run in enumerate(RUNS):
        t0 = time.perf_counter()
        per_roll = (config.estimate_per_roll if run.correction == "estimate"
                    else config.autonomous_per_roll)
        say(f"[3/4] autonomous, {run.label}: {per_roll} trials per roll "
            f"{', '.join(f'{r:+d}' for r in config.rolls)}")
        scenario = load_scenario(default=AUTONOMOUS_SCENARIO)
        scenario.autonomy.correction = run.correction
        specs = plan_per_roll(per_roll, config.rolls, config.seed + 1)
        summary, runs, res = run_autonomous(
            model_path, model, specs, scenario_to_yaml(scenario), run.reflex,
            out / "autonomous" / run.name, config.jobs, progress)
        failures += [f"{run.name} {f.trial_id}: {f.error}" for f in res.failures]
        summary["roll_estimates"] = [[t.category, t.decisions[0].roll_estimate_deg]
                                     for t in runs if t.decisions]
        autonomous[run.name] = summary
        stage(f"autonomous_{run.name}")

    # 4. The report.
    say("[4/4] report")
    results = {
        "format": FORMAT, "format_version": 1,
        "config": {"trials_per_category": n, "autonomous_per_roll": config.autonomous_per_roll,
                   "estimate_per_roll": config.estimate_per_roll,
                   "seen_rolls": list(config.seen_rolls),
                   "unseen_rolls": list(config.unseen_rolls), "seed": config.seed,
                   "jobs": config.jobs, "evaluation": dataclasses.asdict(ev)},
        "teleop": teleop,
        "model": {"categories": list(model.categories),
                  "classifier_episode": model.classifier_episode,
                  "classifier_channels": list(model.classifier_channels),
                  "events": {s: e.describe() for s, e in model.events.items()},
                  "approach_speed_mps": model.program.approach_speed_mps,
                  "durations_s": model.program.durations},
        "evaluation": {"tables": evaluation["tables"], "paper": evaluation["paper"],
                       "report": "evaluation/report.md"},
        "autonomous": autonomous,
        "targets": _targets(autonomous, config),
        "failures": failures,
    }
    figures = _figures(results, config, out)
    seconds["total"] = round(time.perf_counter() - started, 1)
    results["seconds"] = seconds
    results["figures"] = figures
    (out / ".report.md.tmp").write_text(_markdown(results, config))
    (out / ".report.md.tmp").replace(out / "report.md")
    write_json_atomic(out / "results.json", results)
    return results


def _rate(summary: dict, rolls) -> float | None:
    """Success rate over the trials of `rolls` in an autonomous summary."""
    entries = [summary["by_roll"].get(str(r)) for r in rolls]
    entries = [e for e in entries if e]
    n = sum(e["trials"] for e in entries)
    return sum(e["success_rate"] * e["trials"] for e in entries) / n if n else None


def _targets(autonomous: dict, config: StudyConfig) -> dict:
    reflex = _rate(autonomous["reflex"], config.seen_rolls)
    latency = [s["latency_ms"]["p99"] for s in autonomous.values() if s["latency_ms"]]
    return {
        "reflex_success_seen_rolls": reflex,
        "no_reflex_success_seen_rolls": _rate(autonomous["no_reflex"], config.seen_rolls),
        "reflex_target_met": reflex is not None and reflex >= ALIGNED_TARGET,
        "p99_latency_ms": max(latency) if latency else None,
        "latency_target_met": bool(latency) and max(latency) < 5.0,
    }


def _figures(results: dict, config: StudyConfig, out: Path) -> list[str]:
    from isac_drake.studies import figures as report

    auto = results["autonomous"]
    report.plot_success_by_roll(
        {RUNS_BY_NAME[k].label: v for k, v in auto.items()}, config.rolls, config.unseen_rolls,
        out / "success_by_roll.png")
    report.plot_roll_estimates(auto["no_reflex"]["roll_estimates"], results["model"]["categories"],
                               out / "roll_estimate.png")
    return ["success_by_roll.png", "roll_estimate.png"]


RUNS_BY_NAME = {r.name: r for r in RUNS}


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def _markdown(results: dict, config: StudyConfig) -> str:
    auto, tg = results["autonomous"], results["targets"]
    teleop = results["teleop"]
    lines = [
        "# The learned reflex: ISAC acquires its SMC by teleoperation, then corrects its reach",
        "",
        f"Everything below was produced by one `isac-smc experiment` run "
        f"({results['seconds'].get('total', 0):.0f} s on {config.jobs} processes), on the "
        "built-in scenarios; grasp outcomes come from the simulated contact physics only.", "",
        "## 1. Teleoperation", "",
        f"{teleop['total']['trials']} teleoperated trials, {config.trials_per_category} per "
        "commanded wrist roll; the grasp held (physics) in:", "",
        "| wrist roll | trials | held |", "|---|---|---|",
    ]
    for cat, e in teleop["categories"].items():
        lines.append(f"| {int(cat):+d} deg | {e['trials']} | {_pct(e['success_rate'])} |")
    lines += ["", "## 2. What was learned", "",
              f"Classifier episode '{results['model']['classifier_episode']}' on "
              f"{', '.join(results['model']['classifier_channels'])}. The motor events, as the "
              "robot learned to detect them from its own signals:", ""]
    lines += [f"- {d}" for d in results["model"]["events"].values()]
    lines += ["", f"Motor program: the commands of the successful trials averaged per episode; "
              f"approach speed {1e3 * results['model']['approach_speed_mps']:.1f} mm/s.", "",
              "## 3. Category estimation (the paper's Tables 2-6, Figures 6-7)", "",
              "Mean accuracy over random splits; full tables, figures and the protocol in "
              "[evaluation/report.md](evaluation/report.md).", "",
              "| method | " + " | ".join(next(iter(results["evaluation"]["tables"].values()))) + " |",
              "|---|" + "---|" * len(next(iter(results["evaluation"]["tables"].values())))]
    for method, row in results["evaluation"]["tables"].items():
        lines.append(f"| {method} | " + " | ".join(f"{100 * c['mean']:.1f} %" for c in row.values())
                     + " |")
    lines += ["", "## 4. Autonomous operation, with and without the reflex", "",
              f"{config.autonomous_per_roll} trials per initial wrist roll and run "
              f"({config.estimate_per_roll} for the run correcting by the estimated roll). Rolls "
              f"{', '.join(f'{r:+d}' for r in config.unseen_rolls)} deg were never seen in "
              "teleoperation. 'verdict ok' is the supervisor's first verdict: the roll itself, "
              "or for an unseen roll a nearest learned category.", "",
              "| roll | " + " | ".join(f"success, {RUNS_BY_NAME[k].label}" for k in auto)
              + " | verdict ok | low confidence | first roll estimate |",
              "|---|" + "---|" * (len(auto) + 3)]
    for roll in config.rolls:
        cells = []
        for k in auto:
            e = auto[k]["by_roll"].get(str(roll))
            cells.append(_pct(e and e["success_rate"]))
        e = auto["no_reflex"]["by_roll"].get(str(roll)) or {}
        est = e.get("roll_estimate_mean_deg")
        seen = "" if roll in config.seen_rolls else " (unseen)"
        lines.append(f"| {roll:+d} deg{seen} | " + " | ".join(cells)
                     + f" | {_pct(e.get('classified_correctly'))} | {_pct(e.get('low_confidence'))}"
                     + f" | {'-' if est is None else f'{est:+.1f} deg'} |")
    lines += ["",
              f"Over the seen rolls {', '.join(f'{r:+d}' for r in config.seen_rolls)}: "
              f"**{_pct(tg['reflex_success_seen_rolls'])} with the reflex** (target >= "
              f"{100 * ALIGNED_TARGET:.0f} %: {'met' if tg['reflex_target_met'] else 'NOT met'}), "
              f"{_pct(tg['no_reflex_success_seen_rolls'])} without.", "",
              "![success by roll](success_by_roll.png)", "",
              "![roll estimate](roll_estimate.png)", "",
              "The roll estimate interpolates between the characteristic signals of the three "
              "learned categories (linear between them, extrapolated half a step beyond): it "
              "is only as good as the signals are linear in the roll, which the figure shows.",
              "", "## 5. Supervisor latency", ""]
    for k, s in auto.items():
        if s["latency_ms"]:
            lat = s["latency_ms"]
            lines.append(f"- {RUNS_BY_NAME[k].label}: {s['decisions']} decisions, median "
                         f"{lat['median']:.2f} ms, 99th percentile {lat['p99']:.2f} ms, max "
                         f"{lat['max']:.2f} ms; {lat['over_5ms']} over 5 ms")
    lines += ["", "Wall-clock time of resampling, smoothing, normalizing, classifying and "
              "estimating the roll of one episode (target < 5 ms), measured inside the "
              "simulations while they share the machine's cores (the rare long ones are the "
              "process being preempted). In simulated time the verdict is ready one "
              "supervisor period (10 ms) after the episode ends, whatever the wall clock.", ""]
    if results["failures"]:
        lines += ["## Failed trials", ""] + [f"- {f}" for f in results["failures"]] + [""]
    lines += ["## Time per stage [s]", "",
              ", ".join(f"{k} {v}" for k, v in results["seconds"].items()), ""]
    return "\n".join(lines)

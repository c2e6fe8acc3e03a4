"""The study's report.md (`isac-smc experiment`): teleoperation, what was
learned, the paper's tables, autonomy with and without the reflex, latency."""

from __future__ import annotations

from isac_drake.smc.evaluation import PAPER
from isac_drake.smc.intervals import wilson
from isac_drake.smc.model import DEFAULT_SIGNAL_SET
from isac_drake.studies.config import (
    ALIGNED_TARGET, CI_LOWER_TARGET, COVERAGE_TARGET, FIRST_ESTIMATE_TARGET_DEG,
    LATENCY_TARGET_MS, LOCALIZATION_TARGET_MM, MAX_INSIDE_CORRECTIONS, MAX_TIME_RATIO, RUNS_BY_NAME,
    StudyConfig)
from isac_drake.studies.lean_world.report import lean_world_section, object_word
from isac_drake.studies.lean_world.targets import lean_targets
from isac_drake.studies.open_world.report import open_world_markdown
from isac_drake.studies.paper_tables.figures import method_title
from isac_drake.studies.paper_tables.report import BEST_OF_PAPER
from isac_drake.studies.reach_errors.report import reach_error_markdown


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def _verdict(met: bool) -> str:
    return "**met**" if met else "**not met**"


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "es" if noun.endswith("s") else "s")


def study_markdown(results: dict, config: StudyConfig) -> str:
    """The report of one study run, section by section."""
    lines = (_intro(results, config) + _targets_section(results)
             + _teleop_section(results, config) + _learned_section(results)
             + _autonomy_section(results, config) + _latency_section(results))
    lines += _lean_section(results) + _tube_section(results)
    if "open_world" in results:
        lines += open_world_markdown(results["open_world"],
                                     fixed_accuracy=_fixed_accuracy(results))
    if "reach_errors" in results:
        lines += reach_error_markdown(results["reach_errors"])
    if results["failures"]:
        lines += ["## Failed trials", ""] + [f"- {f}" for f in results["failures"]] + [""]
    return "\n".join(lines + _stages_section(results))


def _stages_section(results: dict) -> list[str]:
    """Which stages ran, how many trials each simulated, how long each took."""
    if "stages" not in results:  # a results.json without the plan's record
        return ["## Time per stage [s]", "",
                ", ".join(f"{k} {v}" for k, v in results["seconds"].items()), ""]
    lines = ["## The stages", "", "| | stage | trials | wall time |", "|---|---|---|---|"]
    for k, s in enumerate(results["stages"]):
        took = "(this report)" if s["seconds"] is None else f"{s['seconds']:.0f} s"
        if s.get("resumed"):
            took += " (resumed: found done by an earlier run)"
        lines.append(f"| {k + 1} | {s['label']} | {s['trials'] or '-'} | {took} |")
    total = sum(s["trials"] for s in results["stages"])
    return lines + ["", f"{total} simulated trials in all, {results['seconds']['total']:.0f} s. "
                        "Trials found in their folders on a resume are counted, not simulated "
                        "again.", ""]


NOT_RUN = "Not run yet: this section is written when its stages have finished."


def finished_sections(results: dict, config: StudyConfig) -> list[str]:
    """The report's sections for a study that has not finished: each whose
    stages have run, in full; the others say they have not run yet.
    `results` holds what has been measured so far (the keys of the full
    results: teleop, model, evaluation, autonomous, targets, lean_world,
    tube_world, open_world)."""
    def pending(title):
        return ["", f"## {title}", "", NOT_RUN]

    lines = (_teleop_section(results, config) if "teleop" in results
             else pending("1. Teleoperation"))
    lines += (_learned_section(results) if "evaluation" in results
              else pending("2. What was learned, 3. Category estimation"))
    if "targets" in results:  # every autonomous run has finished
        lines += _autonomy_section(results, config) + _latency_section(results)
    else:
        lines += pending("4. Autonomous operation, with and without the reflex")
        lines += pending("5. Supervisor latency")
    lines += (_lean_section(results) if "lean_world" in results
              else pending("6. The leaning pole"))
    if "tube_world" in results:
        lines += _tube_section(results)
    elif config.tube_world is not None:
        lines += pending("7. The leaning tube")
    if "open_world" in results:
        lines += open_world_markdown(results["open_world"],
                                     fixed_accuracy=_fixed_accuracy(results))
    elif config.commanded_errors:
        lines += pending("Open world")
    if config.commanded_errors:
        lines += pending("Reach errors as they come")
    return lines + [""]


def _lean_section(results: dict) -> list[str]:
    return _world_section(results, "lean_world", number="6.", world="lean world")


def _tube_section(results: dict) -> list[str]:
    """The square tube's lean world, after the pole's (absent from a
    results.json of a study without it)."""
    return _world_section(results, "tube_world", number="7.", world="tube world")


def _world_section(results: dict, folder: str, *, number: str, world: str) -> list[str]:
    """A lean world's report as the study's section `number`, its links into
    `folder`, its key in results.json (nothing when the study did not run it)."""
    if folder not in results:  # (a results.json without that world)
        return []
    return lean_world_section(results[folder], number=number, folder=folder) + [
        "", f"The {world}'s own files (trials, models, results.json, this section as a page): "
        f"[{folder}/]({folder}/report.md).", ""]


def _fixed_accuracy(results: dict) -> float | None:
    """Table 2 (lag0) on the model's default signal set (the one the open
    world's verdicts use) of the fixed-position evaluation."""
    cell = results["evaluation"]["tables"].get("lag0", {}).get(DEFAULT_SIGNAL_SET)
    return None if cell is None else float(cell["mean"])


def _intro(results: dict, config: StudyConfig) -> list[str]:
    return [
        "# The learned reflex: ISAC acquires its SMC by teleoperation, then corrects its reach",
        "",
        "Everything below was produced by `isac-smc experiment"
        + (" --quick`: **a few trials per stage, a smoke test: its rates are not the study's**"
           if config.trials_per_category < StudyConfig().trials_per_category else "`")
        + f" ({results['seconds'].get('total', 0):.0f} s on "
          f"{_count(results['config']['jobs'], 'process')}"
        + ("; resumed: the time is this run's, and the trials, model and evaluation it found "
           "done cost it nothing" if results.get("resumed") else "")
        + "), on the built-in scenarios; grasp outcomes come from the simulated contact "
          "physics only."]


def _teleop_section(results: dict, config: StudyConfig) -> list[str]:
    teleop = results["teleop"]
    lines = [
        "", "## 1. Teleoperation", "",
        f"{teleop['total']['trials']} teleoperated trials, {config.trials_per_category} per "
        "commanded wrist roll; the grasp held (physics) in:", "",
        "| wrist roll | trials | held |", "|---|---|---|",
    ]
    for cat, e in teleop["categories"].items():
        lines.append(f"| {int(cat):+d} deg | {e['trials']} | {_pct(e['success_rate'])} |")
    return lines


def _targets_section(results: dict) -> list[str]:
    """The study's targets at a glance, each met or not met in words."""
    tg = results["targets"]
    p99 = {RUNS_BY_NAME[k].label: s["cpu_ms"]["p99"]
           for k, s in results["autonomous"].items() if s.get("cpu_ms")}
    worst = max(p99, key=p99.get) if p99 else None
    latency = (f"worst 99th percentile {p99[worst]:.2f} ms ({worst})" if worst
               else "no decisions measured")
    return ["", "## Targets at a glance", "",
            f"- Grasp held with the reflex over the seen rolls: "
            f"{_pct(tg['reflex_success_seen_rolls'])}{_held_text(tg)} (target >= "
            f"{100 * ALIGNED_TARGET:.0f} %): {_verdict(tg['reflex_target_met'])}.",
            *_lean_targets(results),
            *_open_world_targets(tg),
            *_reach_error_target(tg),
            f"- Supervisor decision, CPU time, 99th percentile of every run under "
            f"{LATENCY_TARGET_MS:.0f} ms: {latency}: {_verdict(tg['latency_target_met'])} "
            f"(the wall time, information only: section 5)."]


def _held_text(tg: dict) -> str:
    """", k/n, 95 % CI lo-hi %" of the reflex over the seen rolls ("" in
    results that did not count them)."""
    k, n = tg.get("reflex_held_seen_rolls") or (0, 0)
    ci = wilson(k, n) if n else None
    return "" if ci is None else f", {k}/{n}, 95 % CI {100 * ci[0]:.0f}-{100 * ci[1]:.0f} %"


def _lean_targets(results: dict) -> list[str]:
    """The lean worlds' targets, each world's under its object's name."""
    lines = []
    for key, number in (("lean_world", 6), ("tube_world", 7)):
        if key in results:
            lines += [f"- **The leaning {object_word(results[key])}** (section {number}; the "
                      "misalignment the robot cannot see):",
                      *("  " + line for line in lean_targets(results[key]))]
    return lines


def _open_world_targets(tg: dict) -> list[str]:
    if "open_world_reflex_success" not in tg:
        return []
    lo, hi = tg["open_world_reflex_ci95"]
    med, p95 = tg["localization_median_mm"], tg["localization_p95_mm"]
    found = ("no pole found" if med is None else f"median {med:.2f} mm, 95th percentile "
             f"{p95:.2f} mm")
    return [f"- Grasp held with the reflex at the open world's held-out positions (seen rolls): "
            f"{_pct(tg['open_world_reflex_success'])} (95 % CI {100 * lo:.0f}-{100 * hi:.0f} %; "
            f"target >= {100 * ALIGNED_TARGET:.0f} %): {_verdict(tg['open_world_target_met'])}.",
            f"- The head camera's pole position error: {found} (targets "
            f"{LOCALIZATION_TARGET_MM['median']:g} and {LOCALIZATION_TARGET_MM['p95']:g} mm): "
            f"{_verdict(tg['localization_target_met'])}."]


def _reach_error_target(tg: dict) -> list[str]:
    if "reach_error_reflex_success" not in tg:
        return []
    lo, hi = tg["reach_error_reflex_ci95"]
    lines = [f"- Grasp held with the reflex, reach errors as they come (roll, pitch and yaw "
             f"drawn, each pole drawn from the region; not the open world's held-out "
             f"positions at the seen rolls): "
             f"{_pct(tg['reach_error_reflex_success'])} (95 % CI {100 * lo:.0f}-"
             f"{100 * hi:.0f} %; target >= {100 * ALIGNED_TARGET:.0f} %, its interval reaching "
             f"{100 * CI_LOWER_TARGET:.0f} %): {_verdict(tg['reach_error_target_met'])}; without "
             f"the reflex {_pct(tg['reach_error_no_reflex_success'])}."]
    if "inside_window_mean_corrections" not in tg:  # targets without the estimate's verdict
        return lines

    def num(x, spec=".2f"):
        return "-" if x is None else format(x, spec)

    lo_c, hi_c = COVERAGE_TARGET
    return lines + [
        f"- Reaches inside the acceptance window: {num(tg['inside_window_mean_corrections'])} "
        f"corrections each (target <= {MAX_INSIDE_CORRECTIONS:g}): "
        f"{_verdict(tg['inside_window_target_met'])}; time to a held grasp "
        f"{num(tg['time_ratio'])} x that of aligned reaches without the reflex (target <= "
        f"{MAX_TIME_RATIO:g}): {_verdict(tg['time_ratio_target_met'])}.",
        f"- First roll estimate over the taught range: median |error| "
        f"{num(tg['first_estimate_median_deg'], '.1f')} deg, 95th percentile "
        f"{num(tg['first_estimate_p95_deg'], '.1f')} deg (targets "
        f"{FIRST_ESTIMATE_TARGET_DEG['median']:g} and {FIRST_ESTIMATE_TARGET_DEG['p95']:g}): "
        f"{_verdict(tg['first_estimate_target_met'])}; its 90 % interval covers "
        f"{_pct(tg['interval_coverage'])} (target {100 * lo_c:.0f}-{100 * hi_c:.0f} %): "
        f"{_verdict(tg['coverage_target_met'])}."]


def _learned_section(results: dict) -> list[str]:
    tables = results["evaluation"]["tables"]
    sets = list(next(iter(tables.values())))
    lines = ["", "## 2. What was learned", "",
              f"Classifier episode '{results['model']['classifier_episode']}' on "
              f"{', '.join(results['model']['classifier_channels'])}. The motor events, as the "
              "robot learned to detect them from its own signals:", ""]
    lines += [f"- {d}" for d in results["model"]["events"].values()]
    lines += ["", f"Motor program: the commands of the successful trials averaged per episode; "
              f"approach speed {1e3 * results['model']['approach_speed_mps']:.1f} mm/s.", "",
              "## 3. Category estimation (the paper's Tables 2-6, Figures 6-7)", "",
              "Mean accuracy over random splits; full tables, figures and the protocol in "
              "[evaluation/report.md](evaluation/report.md), which also has the paper's own "
              "numbers. The last column says where our mean is below the paper's. The set "
              "'all' includes S1's hand roll, which follows the commanded wrist roll: a method "
              "that reads it (the estimate's verdict) knows the category.", "",
              "| the paper's table: method | " + " | ".join(sets)
              + " | against the paper's numbers |",
              "|---|" + "---|" * (len(sets) + 1)]
    for method, row in tables.items():
        paper = results["evaluation"].get("paper", PAPER).get(method, BEST_OF_PAPER)
        below = [s for s, p in paper.items() if s in row and row[s]["mean"] < p]
        verdict = ("**not met** on " + ", ".join(below)) if below else "met"
        lines.append(f"| {method_title(method)} | "
                     + " | ".join(f"{100 * c['mean']:.1f} %" for c in row.values())
                     + f" | {verdict} |")
    return lines


def _autonomy_section(results: dict, config: StudyConfig) -> list[str]:
    auto, tg = results["autonomous"], results["targets"]
    lines = ["", "## 4. Autonomous operation, with and without the reflex", "",
              "**Here the robot commands its own offset**: each trial's initial wrist roll "
              "is turned into the autonomy's own wrist at the paper's upright pole, so its own "
              "kinematics (S1) reports the roll and the wrist F/T sees the hand's weight turn "
              "before any contact (the evaluation's 'before any contact' section measures how "
              "much). A rule that undoes S1's roll before the approach would align every "
              "reach here (the run 'the S1 rule' below does just that); the misalignment the "
              "robot cannot see is the leaning pole (section 6).", "",
              f"{_count(config.autonomous_per_roll, 'trial')} per initial wrist roll and run "
              f"({config.category_per_roll} for lag0's run and the S1 rule), at the "
              "paper's fixed pole. Rolls "
              f"{', '.join(f'{r:+d}' for r in config.unseen_rolls)} deg were never seen in "
              "teleoperation. The last three columns are of the run without the reflex (what "
              "the supervisor said, nothing acting on it): whether its first verdict's category "
              "was the roll itself (for an unseen roll, a nearest learned category), how often "
              "that verdict was 'uncertain' (the estimate's; a classifier's: low confidence), "
              "and the mean first roll estimate.", "",
              "| roll | " + " | ".join(f"held, {RUNS_BY_NAME[k].label}" for k in auto)
              + " | first verdict's category right | uncertain | first roll estimate |",
              "|---|" + "---|" * (len(auto) + 3)]
    for roll in config.rolls:
        cells = []
        for k in auto:
            e = auto[k]["by_roll"].get(str(roll))
            cells.append(f"{round(e['success_rate'] * e['trials'])}/{e['trials']}" if e else "-")
        e = auto["no_reflex"]["by_roll"].get(str(roll)) or {}
        est = e.get("roll_estimate_mean_deg")
        seen = "" if roll in config.seen_rolls else " (unseen)"
        lines.append(f"| {roll:+d} deg{seen} | " + " | ".join(cells)
                     + f" | {_pct(e.get('classified_correctly'))} | {_pct(e.get('low_confidence'))}"
                     + f" | {'-' if est is None else f'{est:+.1f} deg'} |")
    lines += ["", _judged_text(results["model"]), "", _s1_rule_text(auto)]
    lines += ["",
              f"Over the seen rolls {', '.join(f'{r:+d}' for r in config.seen_rolls)}: "
              f"**{_pct(tg['reflex_success_seen_rolls'])} with the reflex** (target >= "
              f"{100 * ALIGNED_TARGET:.0f} %: {_verdict(tg['reflex_target_met'])}), "
              f"{_pct(tg['no_reflex_success_seen_rolls'])} without.", "",
              "![success by roll](success_by_roll.png)", "",
              "![roll estimate](roll_estimate.png)", "",
              "The roll estimate is the model's misalignment estimate: a Gaussian process "
              "per axis on the pre-grasp episode's wrist force and torque, hand position and "
              "proximity (their mean and end, in their units), learned from the teleoperated "
              "trials' labels (S1's hand at the pre-grasp pose, `smc/reflex/labels.py`); the "
              "figure shows it against the actual roll of each trial's first reach."]
    return lines


def _held(summary: dict) -> tuple[int, int]:
    """(held, trials) over every roll of an autonomous run's summary."""
    rows = summary["by_roll"].values()
    return (sum(round(e["success_rate"] * e["trials"]) for e in rows),
            sum(e["trials"] for e in rows))


def _s1_rule_text(auto: dict) -> str:
    """The S1 rule beside the learned reflex, over every roll (seen and unseen)."""
    if "s1_rule" not in auto or "reflex" not in auto:
        return ""
    parts = []
    for name in ("s1_rule", "reflex", "no_reflex"):
        k, n = _held(auto[name])
        lo, hi = wilson(k, n)
        parts.append(f"{RUNS_BY_NAME[name].label} {k}/{n} ({100 * lo:.0f}-{100 * hi:.0f} %)")
    return ("Over every roll, seen and unseen, held (95 % Wilson interval): " + "; ".join(parts)
            + ". At this pole a rule on what the robot already knows (S1, no learning) is the "
              "bar; what the learned reflex adds must be measured where S1 cannot know the "
              "misalignment: section 6.")


def _judged_text(model: dict) -> str:
    """What the estimate's verdict may correct in these runs, in words: an
    axis without a learned acceptance window is never corrected."""
    if "judged" not in model:  # a model summary without the judged axes
        return ""
    judged = [a for a, j in zip(("roll", "pitch", "yaw"), model["judged"]) if j]
    text = (f"The model's acceptance windows: {model['windows']}"
            + (f" ({model['reflex_problem']})" if model.get("reflex_problem") else "") + ".")
    if not model["judged"][0]:
        text += (" **No roll window was learned from these teaching trials, so the estimate's "
                 "verdict corrects no roll** (the runs 'reflex, the estimate's verdict' hold as "
                 "those without it; lag0's run and the S1 rule correct the roll by other means). "
                 "A window needs the outcomes to show that the grasp depends on the roll (a "
                 "likelihood-ratio test at 5 %, `smc/reflex/window.py`): a small teaching set, "
                 "as --quick's, may not show it.")
    elif judged:
        text += f" The estimate's verdict judges {', '.join(judged)}."
    return text


def _latency_section(results: dict) -> list[str]:
    target = f"{LATENCY_TARGET_MS:.0f} ms"
    lines = ["", "## 5. Supervisor latency", "",
             f"Target: the 99th percentile of every run's decision CPU time under {target}: "
             f"{_verdict(results['targets']['latency_target_met'])}.", "",
             f"| run | decisions | CPU median | CPU 99th percentile | CPU max "
             f"| target (CPU 99th percentile < {target}) | wall median | wall 99th percentile "
             f"| wall max |", "|---|---|---|---|---|---|---|---|---|"]
    for k, s in results["autonomous"].items():
        lat, cpu = s["latency_ms"], s.get("cpu_ms")
        if not lat:
            lines.append(f"| {RUNS_BY_NAME[k].label} | 0 | - | - | - | no decisions | - | - "
                         f"| - |")
            continue
        cells = (f"{cpu['median']:.2f} ms | {cpu['p99']:.2f} ms | {cpu['max']:.2f} ms | "
                 f"{_verdict(cpu['p99'] < LATENCY_TARGET_MS)}" if cpu
                 else "- | - | - | not measured")
        lines.append(f"| {RUNS_BY_NAME[k].label} | {s['decisions']} | {cells} "
                     f"| {lat['median']:.2f} ms | {lat['p99']:.2f} ms | {lat['max']:.2f} ms |")
    lines += ["", "Resampling, smoothing, normalizing, classifying and estimating one episode: "
              "the CPU time its thread spent (what the target is held to) and the wall time, "
              "measured inside the simulations while they share the machine's cores (a loaded "
              "machine lengthens it: a process preempted mid-verdict; information, not a "
              "target). In simulated time the verdict is ready one supervisor period (10 ms) "
              "after the episode ends, whatever the clocks.", ""]
    return lines

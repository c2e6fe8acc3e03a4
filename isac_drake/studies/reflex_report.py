"""The study's report.md (`isac-smc experiment`): teleoperation, what was
learned, the paper's tables, autonomy with and without the reflex, latency."""

from __future__ import annotations

from isac_drake.studies.study_config import ALIGNED_TARGET, RUNS_BY_NAME, StudyConfig


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def study_markdown(results: dict, config: StudyConfig) -> str:
    """The report of one study run, section by section."""
    lines = (_teleop_section(results, config) + _learned_section(results)
             + _autonomy_section(results, config) + _latency_section(results))
    if results["failures"]:
        lines += ["## Failed trials", ""] + [f"- {f}" for f in results["failures"]] + [""]
    lines += ["## Time per stage [s]", "",
              ", ".join(f"{k} {v}" for k, v in results["seconds"].items()), ""]
    return "\n".join(lines)


def _teleop_section(results: dict, config: StudyConfig) -> list[str]:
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
    return lines


def _learned_section(results: dict) -> list[str]:
    lines = ["", "## 2. What was learned", "",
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
    return lines


def _autonomy_section(results: dict, config: StudyConfig) -> list[str]:
    auto, tg = results["autonomous"], results["targets"]
    lines = ["", "## 4. Autonomous operation, with and without the reflex", "",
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
              "is only as good as the signals are linear in the roll, which the figure shows."]
    return lines


def _latency_section(results: dict) -> list[str]:
    lines = ["", "## 5. Supervisor latency", ""]
    for k, s in results["autonomous"].items():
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
    return lines

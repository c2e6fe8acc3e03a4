"""Batches of autonomous trials: plan (a random roll per trial from a set),
run on a process pool (through `batch.run_batch`), summarize per roll."""

from __future__ import annotations

import functools
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from isac_drake.runs.batch import TrialSpec, trial_seed
from isac_drake.data.trial import Trial

SUMMARY_FORMAT = "isac_drake.autonomous_summary"


def plan_autonomous(n_trials: int, rolls: Sequence[int], seed: int) -> list[TrialSpec]:
    """n_trials specs, each with a roll drawn (seeded) from `rolls`."""
    rolls = [int(r) for r in rolls]
    if not rolls:
        raise ValueError("no rolls to draw from")
    if n_trials < 1:
        raise ValueError(f"trials must be >= 1, got {n_trials}")
    rng = np.random.default_rng([int(seed), 0xA070])
    drawn = rng.choice(rolls, size=int(n_trials))
    return [TrialSpec(f"auto{i:04d}_roll{int(r):+03d}", int(r), i, trial_seed(seed, int(r), i))
            for i, r in enumerate(drawn)]


def plan_per_roll(n_per_roll: int, rolls: Sequence[int], seed: int) -> list[TrialSpec]:
    """n_per_roll specs of every roll, interleaved (for the experiment's table)."""
    return [TrialSpec(f"auto{i * len(rolls) + k:04d}_roll{int(r):+03d}", int(r),
                      i * len(rolls) + k, trial_seed(seed, int(r), i * len(rolls) + k))
            for i in range(int(n_per_roll)) for k, r in enumerate(rolls)]


@functools.lru_cache(maxsize=4)
def _model(path: str, mtime_ns: int):
    from isac_drake.smc.model import load_model

    return load_model(path)


def simulate_autonomous(model_path: str, reflex: bool, scenario_text: str, spec: TrialSpec,
                        visualize: str = "none") -> Trial:
    """One autonomous trial (a `run_batch` trial_fn once the first two
    arguments are bound with functools.partial)."""
    from isac_drake.sim.autonomous_trial import run_autonomous_trial
    from isac_drake.runs.batch import _load_scenario_text

    model = _model(str(model_path), Path(model_path).stat().st_mtime_ns)
    return run_autonomous_trial(_load_scenario_text(scenario_text), model, spec.category,
                                spec.seed, spec.trial_id, visualize=visualize, reflex=reflex)


def trial_fn(model_path, reflex: bool):
    return functools.partial(simulate_autonomous, str(model_path), bool(reflex))


def verdict_correct(roll: int, category: int, categories: Sequence[int]) -> bool:
    """A verdict is correct if it is the roll itself, or for a roll the model
    never saw, one of the learned categories nearest to it."""
    if roll in categories:
        return category == roll
    d = {c: abs(c - roll) for c in categories}
    return d.get(category, np.inf) == min(d.values())


def summarize_autonomous(trials: Iterable[Trial], categories: Sequence[int],
                         reflex: bool) -> dict:
    """The JSON summary: success and first-verdict accuracy per roll."""
    trials = list(trials)
    by_roll: dict[str, dict] = {}
    for roll in sorted({t.category for t in trials}):
        group = [t for t in trials if t.category == roll]
        first = [t.decisions[0] for t in group if t.decisions]
        entry = {
            "trials": len(group),
            "success_rate": float(np.mean([t.outcome.success for t in group])),
            "classified_correctly": (float(np.mean([verdict_correct(roll, d.category, categories)
                                                    for d in first])) if first else None),
            "low_confidence": float(np.mean([d.low_confidence for d in first])) if first else None,
            "roll_estimate_mean_deg": (float(np.mean([d.roll_estimate_deg for d in first]))
                                       if first else None),
            "corrected": float(np.mean([any(d.correction_deg != 0 for d in t.decisions)
                                        for t in group])),
            "mean_slip_mm": float(1e3 * np.mean([t.outcome.slip_m for t in group])),
        }
        by_roll[f"{roll:d}"] = entry
    latencies = [d.latency_ms for t in trials for d in t.decisions]
    return {
        "format": SUMMARY_FORMAT,
        "reflex": bool(reflex),
        "trials": len(trials),
        "success_rate": float(np.mean([t.outcome.success for t in trials])) if trials else None,
        "by_roll": by_roll,
        "decisions": len(latencies),
        "latency_ms": ({"median": float(np.median(latencies)),
                        "p99": float(np.percentile(latencies, 99)),
                        "max": float(np.max(latencies)),
                        "over_5ms": int(np.sum(np.asarray(latencies) > 5.0))}
                       if latencies else None),
    }


def format_autonomous_table(summary: dict) -> str:
    head = (f"{'roll':>8}  {'trials':>6}  {'success':>8}  {'verdict ok':>10}  "
            f"{'low conf.':>9}  {'corrected':>9}  {'roll est.':>9}")
    lines = [f"reflex {'on' if summary['reflex'] else 'off'}", head, "-" * len(head)]

    def pct(x):
        return "-" if x is None else f"{100 * x:.0f}%"

    for roll, e in summary["by_roll"].items():
        est = e["roll_estimate_mean_deg"]
        lines.append(f"{int(roll):+7d}°  {e['trials']:6d}  {pct(e['success_rate']):>8}  "
                     f"{pct(e['classified_correctly']):>10}  {pct(e['low_confidence']):>9}  "
                     f"{pct(e['corrected']):>9}  "
                     f"{'-' if est is None else f'{est:+.1f}°':>9}")
    lines.append("-" * len(head))
    lines.append(f"{'total':>8}  {summary['trials']:6d}  {pct(summary['success_rate']):>8}")
    lat = summary["latency_ms"]
    if lat:
        lines.append(f"supervisor latency per decision: median {lat['median']:.2f} ms, 99th "
                     f"percentile {lat['p99']:.2f} ms, max {lat['max']:.2f} ms "
                     f"({lat['over_5ms']} of {summary['decisions']} over 5 ms)")
    return "\n".join(lines)

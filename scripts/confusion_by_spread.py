"""What confuses which method: lag0, MiniRocket (the best peer) and the
estimate-based verdict on the paper's fixed set-up, re-measured with one of
the realistic operator's and sensor's spread components at a time.

Each condition teaches the fixed pole with the paper's three categories
(15 trials each, same seeds in every condition) with every spread off but
the one named ("none": the old, exact operator; "all": today's), then scores
the methods on the same random splits of ft6+xyz (Tables 2-6's protocol,
10 training and 5 test trials per category), with the corrected resampled t
interval. A method that falls in one condition cannot see through that
error. The table goes to stdout and, with --write, to BENCHMARKS.md.

    python scripts/confusion_by_spread.py [--trials 15] [--splits 20] [--jobs 2] [--write]
"""

from __future__ import annotations

import argparse
import datetime
import sys
import tempfile
from pathlib import Path

import numpy as np

from isac_drake.data.dataset import load_dataset
from isac_drake.data.trial import CATEGORIES
from isac_drake.runs.planning import plan_batch
from isac_drake.runs.runner import run_batch
from isac_drake.runs.trial_functions import simulate_trial
from isac_drake.sim.scenario import load_scenario, scenario_to_yaml
from isac_drake.smc import evaluation
from isac_drake.smc.classifiers import peers
from isac_drake.smc.reflex.labels import measured_misalignment
from isac_drake.smc.signals.split_features import fit_splits

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_sim import machine  # noqa: E402

SET = "ft6+xyz"


def _quiet(s) -> None:
    """Every spread component off: the old, exact operator and a perfect F/T."""
    o = s.operator
    o.roll_error_std_deg = o.pitch_error_std_deg = o.yaw_error_std_deg = 0.0
    o.position_error_std_m = 0.0
    o.reaction_delay_s = [0.2, 0.2]
    s.sensors.force_torque.bias_scale = 0.0
    s.sensors.force_torque.drift_scale = 0.0


def _roll(s, d):
    s.operator.roll_error_std_deg = d.operator.roll_error_std_deg


def _pitch_yaw(s, d):
    s.operator.pitch_error_std_deg = d.operator.pitch_error_std_deg
    s.operator.yaw_error_std_deg = d.operator.yaw_error_std_deg


def _position(s, d):
    s.operator.position_error_std_m = d.operator.position_error_std_m


def _delay(s, d):
    s.operator.reaction_delay_s = list(d.operator.reaction_delay_s)


def _ft(s, d):
    s.sensors.force_torque.bias_scale = d.sensors.force_torque.bias_scale
    s.sensors.force_torque.drift_scale = d.sensors.force_torque.drift_scale


COMPONENTS = {"none": (), "roll spread": (_roll,), "pitch and yaw": (_pitch_yaw,),
              "position": (_position,), "reaction delay": (_delay,), "F/T bias and drift": (_ft,),
              "all": (_roll, _pitch_yaw, _position, _delay, _ft)}


def scenario_for(name: str):
    default = load_scenario()
    s = load_scenario()  # a fresh instance
    s.teaching.layout = "fixed"
    _quiet(s)
    for apply in COMPONENTS[name]:
        apply(s, default)
    return s


def score(trials, *, splits_n: int, seed: int, jobs: int) -> dict:
    y = np.array([t.category for t in trials])
    splits = evaluation.random_splits(y, 10, 5, n_splits=splits_n, seed=seed)
    features = fit_splits(trials, "stop", splits, set_names=[SET])
    out = {"lag0": evaluation.accuracy_table(
        features, y, splits=splits, signal_sets=[SET],
        methods={"lag0": evaluation.METHODS["lag0"]}, n_jobs=jobs)["lag0"][SET]}
    out["estimate"] = evaluation.estimate_table(
        features, y, [measured_misalignment(t)[0] for t in trials], splits=splits,
        signal_sets=[SET],
        n_jobs=jobs)[SET]
    if peers.unavailable_reason() is None:
        cell = peers.peer_table(features, y, splits=splits, signal_sets=[SET],
                                peers=("minirocket",))["minirocket"][SET]
        out["minirocket"] = cell
    return out


def _cell(c) -> str:
    mean, ci = (c.mean, c.ci95) if hasattr(c, "mean") else (c["mean"], c["ci95"])
    return f"{100 * mean:.0f} % ({100 * ci[0]:.0f}-{100 * ci[1]:.0f})"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--trials", type=int, default=15, help="per category (default 15)")
    p.add_argument("--splits", type=int, default=20)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--write", action="store_true", help="append the table to BENCHMARKS.md")
    args = p.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory(prefix="isac_confusion_") as tmp:
        for name in COMPONENTS:
            folder = Path(tmp) / name.replace(" ", "_").replace("/", "")
            print(f"[{name}] {3 * args.trials} teleoperated trials", file=sys.stderr, flush=True)
            run_batch(plan_batch(args.trials, args.seed, CATEGORIES),
                      scenario_to_yaml(scenario_for(name)), folder, jobs=args.jobs,
                      progress=False, trial_fn=simulate_trial)
            trials = [t for t in load_dataset(folder) if t.pole_found]
            held = {c: sum(t.outcome.success for t in trials if t.category == c)
                    for c in CATEGORIES}
            cells = score(trials, splits_n=args.splits, seed=args.seed, jobs=args.jobs)
            rows.append((name, held, cells))
            print(f"  {name}: " + ", ".join(f"{k} {_cell(v)}" for k, v in cells.items()),
                  file=sys.stderr, flush=True)
    methods = [m for m in ("lag0", "minirocket", "estimate") if m in rows[0][2]]
    lines = [f"| spread on | held at 0 / +10 / -10 | " + " | ".join(methods) + " |",
             "|---|---|" + "---|" * len(methods)]
    for name, held, cells in rows:
        lines.append(f"| {name} | {held[0]}/{held[10]}/{held[-10]} of {args.trials} | "
                     + " | ".join(_cell(cells[m]) for m in methods) + " |")
    table = "\n".join(lines)
    print(table)
    if args.write:
        cmd = "python scripts/confusion_by_spread.py " + " ".join(argv or sys.argv[1:])
        with open(Path(__file__).resolve().parents[1] / "BENCHMARKS.md", "a") as f:
            f.write(f"\n## What confuses which method (`{cmd.strip()}`)\n\n"
                    f"{machine()}, {datetime.date.today().isoformat()}. The paper's fixed "
                    f"set-up, {args.trials} trials per category, {args.splits} splits of "
                    f"{SET} (10 training, 5 test per category), mean correct and the "
                    "corrected resampled t interval; every spread off but the one named.\n\n"
                    f"{table}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

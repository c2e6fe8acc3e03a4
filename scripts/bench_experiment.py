"""How long the whole study takes: `isac-smc experiment` (or --quick) on
built-in defaults, stage by stage.

    python scripts/bench_experiment.py [--quick] [--jobs 2] [--write BENCHMARKS.md]
    python scripts/bench_experiment.py --from isac_experiment --write BENCHMARKS.md

With --from DIR it reports the stage times an earlier run recorded in
DIR/results.json instead of running the study again.
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_sim import emit, machine  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--from", dest="source", type=Path,
                        help="report the times recorded in DIR/results.json")
    parser.add_argument("--write", type=Path, help="append the results to this Markdown file")
    args = parser.parse_args(argv)
    wall = None
    with tempfile.TemporaryDirectory(prefix="isac_bench_experiment_") as tmp:
        out = args.source or Path(tmp) / "study"
        command = f"isac-smc experiment --out DIR --jobs {args.jobs}" + (" --quick" if args.quick else "")
        if args.source is None:
            t0 = time.perf_counter()
            cmd = [sys.executable, "-m", "isac_drake.apps.cli", "experiment", "--out", str(out),
                   "--jobs", str(args.jobs), "--no-progress"] + (["--quick"] if args.quick else [])
            subprocess.run(cmd, check=True)
            wall = time.perf_counter() - t0
        results = json.loads((out / "results.json").read_text())
    seconds = results["seconds"]
    cfg = results["config"]
    lines = [
        f"## bench_experiment: the whole study{' (--quick)' if cfg['trials_per_category'] < 10 else ''}"
        f" ({datetime.date.today().isoformat()})",
        "",
        f"Command: `python scripts/bench_experiment.py {' '.join(sys.argv[1:] if argv is None else argv)}`"
        f" (runs `{command}`)  ",
        f"Machine: {machine()}  ",
        f"Study: {cfg['trials_per_category']} teleoperated trials per category; autonomous "
        f"{cfg['autonomous_per_roll']} per roll without and with the reflex, "
        f"{cfg['category_per_roll']} per roll correcting by the category; rolls "
        f"{sorted(cfg['seen_rolls'] + cfg['unseen_rolls'])}"
        + ("; the lean world" if cfg.get("lean_world") else "")
        + ("; the tube's lean world" if cfg.get("tube_world") else "")
        + (f"; the open world and the reach errors ({cfg['reach_errors']['drawn_trials']} drawn, "
           f"sweeps of {cfg['reach_errors']['per_value']} per value)"
           if cfg.get("commanded_errors") and "reach_errors" in cfg else "")
        + f"; {cfg['jobs']} processes.",
        "",
        "| stage | seconds |", "|---|---|",
        *[f"| {k} | {v} |" for k, v in seconds.items()],
        "",
    ]
    if wall is not None:
        lines += [f"Wall time of the command, start to exit: {wall:.0f} s.", ""]
    emit(lines, args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())

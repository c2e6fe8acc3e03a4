"""Batch throughput: an N-trial teleoperated batch on the process pool and on
a Dask LocalCluster (`isac-smc teleop --dask local`) of as many workers, on
this machine, alternated; the cluster's overhead per trial (target: <= 5 %).

    python scripts/bench_batch.py [--trials 90] [--jobs J] [--repeats 2] [--write BENCHMARKS.md]

Every run records the same N trials (real simulations, the built-in
scenario) into a fresh temporary folder. A pool run is timed from the call
to `run_batch` to its return (its workers start inside); a Dask run from
starting the LocalCluster to having closed it (what `--dask local` costs),
and its batch alone as well. Runs alternate pool, Dask, Dask, pool, ... so
both see the same machine load; every run's files are checked to be
identical, byte for byte, to the first run's.
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from bench_sim import machine
from isac_drake.runs.executors import dask_executor
from isac_drake.runs.planning import plan_batch
from isac_drake.runs.runner import run_batch

# pydrake is imported in functions only: the workers of both executors import
# this script first (spawn), and should find it as light as `isac-smc`.

TARGET_OVERHEAD = 0.05


def digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.glob("*.h5")}


def pool_run(specs, text, jobs: int) -> tuple[dict, dict[str, str]]:
    from isac_drake.runs.trial_functions import simulate_trial

    with tempfile.TemporaryDirectory(prefix="bench_batch_") as tmp:
        t0 = time.perf_counter()
        result = run_batch(specs, text, tmp, jobs=jobs, progress=False, trial_fn=simulate_trial)
        wall = time.perf_counter() - t0
        _check(result)
        return {"wall": wall}, digests(Path(tmp))


def dask_run(specs, text, jobs: int) -> tuple[dict, dict[str, str]]:
    from isac_drake.runs.trial_functions import simulate_trial

    with tempfile.TemporaryDirectory(prefix="bench_batch_") as tmp:
        t0 = time.perf_counter()
        with dask_executor("local", workers=jobs) as executor:
            t1 = time.perf_counter()
            result = run_batch(specs, text, tmp, progress=False, trial_fn=simulate_trial,
                               executor=executor)
            t2 = time.perf_counter()
        t3 = time.perf_counter()
        _check(result)
        return ({"wall": t3 - t0, "start": t1 - t0, "batch": t2 - t1, "close": t3 - t2},
                digests(Path(tmp)))


def _check(result) -> None:
    if not result.ok:
        sys.exit(f"bench_batch: the batch failed: {[f.error for f in result.failures][:3]}")




def measure(n_trials: int, jobs: int, repeats: int) -> dict[str, list]:
    from isac_drake.sim.scenario import load_scenario, scenario_to_yaml

    specs = plan_batch(math.ceil(n_trials / 3), batch_seed=0)[:n_trials]
    text = scenario_to_yaml(load_scenario())
    runs: dict[str, list] = {"pool": [], "dask": []}
    reference = None
    order = [k for r in range(repeats) for k in (("pool", "dask") if r % 2 == 0
                                                   else ("dask", "pool"))]
    for i, kind in enumerate(order, 1):
        timing, files = (pool_run if kind == "pool" else dask_run)(specs, text, jobs)
        reference = reference or files
        if files != reference:
            sys.exit(f"bench_batch: run {i} ({kind}) recorded other trial files than run 1")
        runs[kind].append(timing)
        print(f"run {i}/{len(order)}: {kind} {timing['wall']:.1f} s", file=sys.stderr, flush=True)
    return runs


def section(runs, *, n_trials: int, jobs: int, argv) -> list[str]:
    pool = statistics.median(r["wall"] for r in runs["pool"])
    dask = statistics.median(r["wall"] for r in runs["dask"])
    batch, start, close = (statistics.median(r[k] for r in runs["dask"])
                           for k in ("batch", "start", "close"))
    # pairs run back to back (pool, dask), (dask, pool), ...: one ratio each
    ratios = [d["wall"] / p["wall"] for p, d in zip(runs["pool"], runs["dask"])]
    overhead = statistics.median(ratios) - 1.0

    def row(name, wall):
        return f"| {name} | {wall:.1f} | {60.0 * n_trials / wall:.1f} | {wall / n_trials:.2f} |"

    met = "met" if overhead <= TARGET_OVERHEAD else "not met"
    return [
        f"## bench_batch: a teleoperated batch on the process pool and on Dask "
        f"({datetime.date.today().isoformat()})",
        "",
        f"Command: `python scripts/bench_batch.py {' '.join(argv)}`  ",
        f"Machine: {machine()}  ",
        f"Batch: {n_trials} teleoperated trials, built-in scenario, {jobs} workers either way, "
        f"{len(runs['pool'])} runs of each, alternated; identical trial files from every run.",
        "",
        "| executor | wall s (median) | trials per minute | wall s per trial |",
        "|---|---|---|---|",
        row(f"process pool ({jobs} processes)", pool),
        row(f"Dask LocalCluster ({jobs} workers), start-up and close included", dask),
        row("Dask LocalCluster, the batch alone", batch),
        "",
        f"Dask's overhead: {100 * overhead:+.1f} % of the pool's wall time (median ratio of "
        f"the back-to-back pairs; pairs {', '.join(f'{r:.3f}' for r in ratios)}), "
        f"{1000 * (dask - pool) / n_trials:+.0f} ms per trial. Target <= "
        f"{100 * TARGET_OVERHEAD:.0f} %: {met}. The cluster takes {start:.1f} s to start "
        f"and {close:.1f} s to close (medians); its workers, like the pool's, import the "
        f"simulation with their first trial.",
        "",
    ]


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=90, help="trials per batch (default: 90)")
    parser.add_argument("--jobs", type=int, default=len(os.sched_getaffinity(0)),
                        help="workers of the pool and of the cluster (default: the CPUs)")
    parser.add_argument("--repeats", type=int, default=2,
                        help="runs of each executor (default: 2)")
    parser.add_argument("--write", type=Path, help="append the section to this Markdown file")
    args = parser.parse_args(argv)
    if args.trials < 1 or args.jobs < 1 or args.repeats < 1:
        parser.error("--trials, --jobs and --repeats must be at least 1")
    runs = measure(args.trials, args.jobs, args.repeats)
    text = "\n".join(section(runs, n_trials=args.trials, jobs=args.jobs, argv=argv))
    print(text)
    if args.write:
        with args.write.open("a") as out:
            out.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

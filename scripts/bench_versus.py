"""This checkout's teleoperated trial against another checkout's (say, the
commit before a speed change), alternated, one worker process each.

    git worktree add /tmp/isac_before <commit>
    python scripts/bench_versus.py /tmp/isac_before [--rounds 9] [--write BENCHMARKS.md]
        [--old-yaml TEXT] [--new-yaml TEXT]

Both workers live for the whole run (imports and the first, cold trial are
not timed) and run the same default trial (category 0, seed 7) in turn, the
order swapped every round, so the machine's speed of the moment cancels in
each round's ratio. Reports wall and CPU seconds per simulated second and
the median of the rounds' ratios old/new; says whether the two trials'
signals are identical bit for bit. Then each worker runs the trials of
SAME_TRIALS once (teleoperated trials of every category, a leaning pole,
the jig, the open-loop servo, the scene's perception, another position) and
the script names each whose signals or outcome differ. --old-yaml and
--new-yaml overlay a checkout's every scenario (say, a noise model the
other checkout has as its only one).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from bench_sim import emit, machine

HERE = Path(__file__).resolve().parents[1]

# (scenario text over the default, category, seed); `pole:` is read by
# checkouts from before and after the object directive alike.
SAME_TRIALS = [
    ("", 0, 7), ("", 1, 3), ("", 2, 11),
    ("pole: {lean_deg: [5.0, -3.0]}", 0, 5),
    ("teaching: {misalignment: lean}", 1, 5),
    ("servo: open_loop", 2, 2),
    ("perception: scene\nservo: open_loop", 0, 4),
    ("pole: {position: [0.45, -0.2, 1.0]}", 1, 8),
]

WORKER = r'''
import hashlib, json, sys, time
try:
    from isac_drake.sim.scenario import load_scenario, scenario_from_yaml
    from isac_drake.sim.trial_diagrams import run_trial
except ImportError:  # a checkout of the flat layout (no sim/ package)
    from isac_drake.scenario import load_scenario, scenario_from_yaml
    from isac_drake.simulate import run_trial

SAME_TRIALS, OVERLAY = json.loads(sys.argv[1]), sys.argv[2]

def scenario_of(text):
    s = load_scenario()
    for layer in (text, OVERLAY):
        s = scenario_from_yaml(layer, defaults=s) if layer else s
    return s

# The outcome's fields of every checkout (a field added since, such as the
# first contact's time, is a record, not the physics).
OUTCOME = ("success", "slip_m", "grip_force_n", "pad_forces_n", "pull_force_n")

def digest(t):
    outcome = tuple(getattr(t.outcome, f, None) for f in OUTCOME)
    return hashlib.sha1(t.signals.tobytes() + repr(outcome).encode()).hexdigest()

def trial(scenario, category=0, seed=7):
    try:
        return run_trial(scenario, category, seed, trial_id="versus")
    except TypeError:
        return run_trial(scenario, category, seed, "versus")

scenario = scenario_of("")
trial(scenario)
print(json.dumps({"ready": True}), flush=True)
for line in sys.stdin:
    if line.strip() == "same":
        got = [digest(trial(scenario_of(text), category, seed))
               for text, category, seed in SAME_TRIALS]
        print(json.dumps({"same": got}), flush=True)
        continue
    w, c = time.perf_counter(), time.process_time()
    t = trial(scenario)
    w, c = time.perf_counter() - w, time.process_time() - c
    print(json.dumps({"wall": w / t.times[-1], "cpu": c / t.times[-1],
                      "signals": hashlib.sha1(t.signals.tobytes()).hexdigest()}), flush=True)
'''


def start(tree: Path, overlay: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    proc = subprocess.Popen([sys.executable, "-c", WORKER, json.dumps(SAME_TRIALS), overlay],
                            cwd=tree, env=env, text=True,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    if json.loads(proc.stdout.readline()).get("ready") is not True:
        raise RuntimeError(f"the worker of {tree} did not start")
    return proc


def run(proc: subprocess.Popen, what: str = "run") -> dict:
    proc.stdin.write(what + "\n")
    proc.stdin.flush()
    return json.loads(proc.stdout.readline())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path, help="the other checkout (e.g. a git worktree)")
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--write", help="append the results to this Markdown file")
    parser.add_argument("--old-yaml", default="", help="scenario text over the old checkout's")
    parser.add_argument("--new-yaml", default="", help="scenario text over this checkout's")
    args = parser.parse_args(argv)
    old, new = start(args.old.resolve(), args.old_yaml), start(HERE, args.new_yaml)
    rows = []
    try:
        for k in range(args.rounds):
            pair = (old, new) if k % 2 == 0 else (new, old)
            got = {id(p): run(p) for p in pair}
            o, n = got[id(old)], got[id(new)]
            rows.append((o, n))
            print(f"round {k + 1}: old {o['wall']:.3f}, new {n['wall']:.3f} wall s/s, "
                  f"old/new {o['wall'] / n['wall']:.2f}", flush=True)
        pair = [run(p, "same")["same"] for p in (old, new)]
    finally:
        for p in (old, new):
            p.stdin.close()
            p.wait()
    med = lambda xs: statistics.median(xs)  # noqa: E731
    wall = med([o["wall"] / n["wall"] for o, n in rows])
    cpu = med([o["cpu"] / n["cpu"] for o, n in rows])
    same = all(o["signals"] == n["signals"] for o, n in rows)
    differ = [f"`{text or 'default'}` category {c} seed {s}"
              for (text, c, s), a, b in zip(SAME_TRIALS, *pair) if a != b]
    rev = subprocess.run(["git", "-C", str(args.old), "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True).stdout.strip() or str(args.old)
    emit([
        f"## bench_versus: this checkout against {rev} ({datetime.date.today()})",
        "",
        f"Command: `python scripts/bench_versus.py {' '.join(sys.argv[1:] if argv is None else argv)}`  ",
        f"Machine: {machine()}  ",
        f"Trial: the default teleoperated trial (category 0, seed 7), {args.rounds} rounds, "
        "one worker process per checkout, alternated.",
        "",
        "| checkout | wall s per simulated s (median) | CPU s per simulated s (median) |",
        "|---|---|---|",
        f"| {rev} (old) | {med([o['wall'] for o, _ in rows]):.3f} | {med([o['cpu'] for o, _ in rows]):.3f} |",
        f"| this one (new) | {med([n['wall'] for _, n in rows]):.3f} | {med([n['cpu'] for _, n in rows]):.3f} |",
        "",
        f"**new is {wall:.2f}x as fast** in wall time ({cpu:.2f}x in CPU time): medians of the "
        f"rounds' ratios. Signals of the two trials {'identical bit for bit' if same else 'differ'}.",
        "",
        f"Overlays: old `{args.old_yaml or 'none'}`, new `{args.new_yaml or 'none'}`. "
        f"Of the {len(SAME_TRIALS)} trials of SAME_TRIALS, signals and outcome: "
        + ("all identical bit for bit." if not differ else "differ in " + "; ".join(differ) + "."),
        "",
    ], args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())

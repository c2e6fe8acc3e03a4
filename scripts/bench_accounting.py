"""Where a trial's wall time goes: every share named.

    python scripts/bench_accounting.py [--trials 4] [--model SMC_MODEL] [--rate 200]
                                       [--write BENCHMARKS.md]

Samples the default teleoperated trial (category 0, seed 7) and the default
autonomous trial (roll 0, reflex on, seed 7), each simulated --trials times
after one warm-up, with py-spy's native sampler (`py-spy record --native`:
Python timers cannot see inside Drake's C++), and sorts every sample into
one share: the physics (SAP's contact solve, the contact geometry, the
plant's kinematics and dynamics), each LeafSystem of ours (its callbacks
and whatever they call), each kind of C++ system around the plant, the
framework's event dispatch and caching, the build, the recording, and
what is left. Drake's own counters give the events per simulated second.

py-spy is in the [bench] extra (`pip install '.[bench]'`); it needs to be
allowed to read the child's memory (root, or ptrace permitted).
"""

from __future__ import annotations

import argparse
import collections
import datetime
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_sim import emit, machine

SEED, CATEGORY, ROLL = 7, 0, 0
MARK = "_profiled_trials"  # the child's function the counted samples lie under

# A sample inside one of these (anywhere in its stack) is the physics, whoever asked for it.
PHYSICS = (
    ("contact_solvers", "plant step: SAP contact solve"),
    ("SapDriver", "plant step: SAP problem assembly"),
    ("Hydroelastic", "plant step: contact geometry (hydroelastic, point)"),
    ("ContactSurface", "plant step: contact geometry (hydroelastic, point)"),
    ("ComputeContactSurfaces", "plant step: contact geometry (hydroelastic, point)"),
    ("Penetration", "plant step: contact geometry (hydroelastic, point)"),
    ("ProximityEngine", "plant step: contact geometry (hydroelastic, point)"),
)
# Otherwise, in order: what the C++ part of a sample is doing.
NATIVE = (
    ("CompliantContactManager", "plant step: contact manager (results, forces)"),
    ("DiscreteUpdateManager", "plant step: contact manager (results, forces)"),
    ("MultibodyTree", "plant: kinematics, dynamics, outputs"),
    ("MultibodyPlant", "plant: kinematics, dynamics, outputs"),
    ("Render", "rendering (VTK)"),
    ("vtk", "rendering (VTK)"),
    ("SceneGraph", "SceneGraph: pose updates, queries"),
    ("GeometryState", "SceneGraph: pose updates, queries"),
    ("InverseDynamics", "C++ systems: gravity compensation (InverseDynamics)"),
    ("VectorLogSink", "C++ systems: loggers (VectorLogSink)"),
    ("RandomSource", "C++ systems: noise sources, selectors, muxes, integrator"),
    ("LinearSystem", "C++ systems: noise sources, selectors, muxes, integrator"),
    ("AffineSystem", "C++ systems: noise sources, selectors, muxes, integrator"),
    ("MatrixGain", "C++ systems: noise sources, selectors, muxes, integrator"),
    ("Multiplexer", "C++ systems: noise sources, selectors, muxes, integrator"),
    ("DiscreteTimeIntegrator", "C++ systems: noise sources, selectors, muxes, integrator"),
    ("RedetermineActiveWitness", "framework: the witness-function walk (every system, "
                                 "after every update)"),
    ("Witness", "framework: the witness-function walk (every system, after every update)"),
    ("ApplyUnrestrictedUpdate", "framework: applying updates (state copies, invalidation)"),
    ("ApplyDiscreteVariableUpdate", "framework: applying updates (state copies, invalidation)"),
    ("Dispatch", "framework: calling the systems' update callbacks (pybind included)"),
    ("CalcNextUpdateTime", "framework: the next event's time"),
    ("EventCollection", "framework: the next event's time"),
    ("Simulator<double>", "framework: the simulator's loop (time, integrator bookkeeping)"),
    ("DependencyTracker", "framework: caching, dependency tracking, port evaluation"),
    ("Cache", "framework: caching, dependency tracking, port evaluation"),
    ("ValueProducer", "framework: caching, dependency tracking, port evaluation"),
    ("EvalSubsystemOutputPort", "framework: caching, dependency tracking, port evaluation"),
    ("Context", "framework: context and state copies"),
    ("DiscreteValues", "framework: context and state copies"),
    ("AbstractValue", "framework: context and state copies"),
    ("pybind11", "pybind11 glue"),
)


def _frames(line: str):
    stack, count = line.rstrip().rsplit(" ", 1)
    return stack.split(";"), int(count)


def _name(frame: str) -> str:
    return frame.split(" (")[0]


def _file(frame: str) -> str:
    return frame.rsplit("(", 1)[-1].split(":")[0]


def classify(frames: list[str]) -> str:
    """The share of one sample (its frames outermost first)."""
    names = [_name(f) for f in frames]
    advance = [k for k, n in enumerate(names) if "AdvanceTo" in n]
    if not advance:  # building, initializing, recording
        ours = [f for f in frames if "isac_drake" in _file(f)]
        if any("Build" in n or "assemble_" in n or "build_" in n for n in names):
            return "outside the simulation: building the diagram"
        if any("Initialize" in n for n in names):
            return "outside the simulation: initialization"
        if any(n in ("trial", "truth_log", "servo_record") or "recorder" in _file(f)
               for n, f in zip(names, frames)):
            return "outside the simulation: the recording (the Trial from the logs)"
        return "outside the simulation: " + (_name(ours[-1]) if ours else "other")
    inner = frames[advance[-1]:]
    text = " ".join(_name(f) for f in inner)
    for pattern, share in PHYSICS:
        if pattern in text:
            return share
    for f in inner:  # the first of our Python frames: a LeafSystem's callback
        if "isac_drake" in _file(f) and ".py" in _file(f):
            cls = _name(f).split(".")[0]
            return f"ours (Python): {cls}"
    for pattern, share in NATIVE:
        if pattern in text:
            return share
    return "the rest (unresolved native frames under the simulator)"


def account(raw: Path) -> tuple[collections.Counter, int]:
    shares, total = collections.Counter(), 0
    for line in raw.read_text().splitlines():
        if not line.strip():
            continue
        frames, n = _frames(line)
        if not any(MARK in _name(f) for f in frames):
            continue
        total += n
        shares[classify(frames)] += n
    return shares, total


def _profiled_trials(run, n: int) -> list[dict]:
    rows = []
    for k in range(n):
        t0 = time.perf_counter()
        trial, counts = run(k)
        rows.append({"wall_s": time.perf_counter() - t0, "simulated_s": float(trial.times[-1]),
                     **counts})
    return rows


def child(kind: str, n: int, model_path: str | None, out: str | None = None) -> list[dict]:
    """Simulates n trials of `kind` (after a warm-up) under MARK; their wall
    and simulated times and the simulator's event counts (written to `out`
    if given)."""
    from isac_drake.sim import trial_diagrams as td
    from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO, load_scenario

    simulators = []
    real = td.Simulator

    def counted(diagram):
        simulator = real(diagram)
        simulators.append(simulator)
        return simulator

    td.Simulator = counted  # the simulator's own counters of each trial

    def counts():
        s = simulators[-1]
        return {"steps": s.get_num_steps_taken(), "discrete_updates": s.get_num_discrete_updates(),
                "unrestricted_updates": s.get_num_unrestricted_updates(),
                "publishes": s.get_num_publishes()}

    if kind == "teleop":
        scenario = load_scenario()

        def run(k):
            trial = td.run_trial(scenario, CATEGORY, SEED, trial_id=f"t{k}")
            return trial, counts()
    else:
        from isac_drake.smc.model_file import load_model
        scenario, model = load_scenario(default=AUTONOMOUS_SCENARIO), load_model(model_path)

        def run(k):
            trial = td.run_autonomous_trial(scenario, model, ROLL, seed=SEED, trial_id=f"a{k}")
            return trial, counts()
    try:
        run(-1)  # warm-up: imports, parsed models, the render scene
        rows = _profiled_trials(run, n)
    finally:
        td.Simulator = real
    if out:
        Path(out).write_text(json.dumps(rows))
    return rows


def per_system_cost(rounds: int, extra: int = 16) -> tuple[float, float, float]:
    """(wall s of the default teleoperated trial, wall s more per extra
    LeafSystem of ours that does nothing, simulated s): the trial with `extra` empty
    Python LeafSystems added against the trial as it is, alternated, medians
    of `rounds`. What Drake's loop pays per Python system and step, whatever
    the system computes."""
    from pydrake.systems.framework import LeafSystem

    from isac_drake.sim import trial_diagrams as td
    from isac_drake.sim.scenario import load_scenario

    scenario = load_scenario()

    simulated = []

    def trial(n: int) -> float:
        a = td.assemble_teleop_trial(scenario, CATEGORY, SEED)
        for k in range(n):
            a.builder.AddNamedSystem(f"idle_{k}", LeafSystem())
        diagram, _ = td._finish(a.builder, a.station, a.source, scenario=scenario,
                                handles=a.handles, name="teleop_trial")
        t0 = time.perf_counter()
        context = td.simulate_until_done(diagram, scenario, SEED, trial_id="idle")
        simulated.append(context.get_time())
        return time.perf_counter() - t0

    trial(0)
    base, more = [], []
    for k in range(rounds):
        pair = [(base, 0), (more, extra)]
        for out, n in (pair if k % 2 == 0 else pair[::-1]):
            out.append(trial(n))
    b = statistics.median(base)
    return b, (statistics.median(more) - b) / extra, simulated[0]


def learn_model(folder) -> str:
    from bench_limit import learn_model as learn
    return learn(folder)


def profile(kind: str, *, trials: int, model: str | None, rate: int, tmp: Path,
            keep: str | None = None):
    raw, rows = tmp / f"{kind}.txt", tmp / f"{kind}.json"
    # beside this interpreter (a venv not activated) or on the PATH
    spy = shutil.which("py-spy", path=f"{Path(sys.executable).parent}{os.pathsep}"
                                       f"{os.environ.get('PATH', '')}")
    if spy is None:
        sys.exit("bench_accounting: py-spy not found (pip install '.[bench]')")
    cmd = [spy, "record", "--native", "--rate", str(rate), "--format", "raw", "-o", str(raw),
           "--", sys.executable, __file__, "--child", kind, "--trials", str(trials),
           "--rows", str(rows)] + (["--model", model] if model else [])
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    shares, total = account(raw)
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(raw, Path(keep) / raw.name)
    return shares, total, json.loads(rows.read_text())


def table(kind: str, shares, total: int, rows: list[dict], wall: float) -> list[str]:
    """The shares of one kind of trial; `wall`: its wall seconds unsampled
    (py-spy pauses the process at every native sample: the sampled run's
    own clock means nothing)."""
    sim = rows[0]["simulated_s"]
    lines = [f"**{kind}** ({sim:.2f} s simulated, {wall:.2f} s wall per trial unsampled; "
             f"{total} samples over {len(rows)} sampled trials)", "",
             "| share | % of the trial | s per trial |", "|---|---|---|"]
    for share, n in sorted(shares.items(), key=lambda kv: -kv[1]):
        lines.append(f"| {share} | {100 * n / total:.1f} | {wall * n / total:.3f} |")
    per = {k: rows[0][k] / sim for k in ("steps", "discrete_updates", "unrestricted_updates",
                                          "publishes")}
    lines += ["", "Per simulated second (the simulator's counters): "
              + ", ".join(f"{v:.0f} {k.replace('_', ' ')}" for k, v in per.items()) + ".", ""]
    return lines


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=4)
    parser.add_argument("--model", help="SMC model for the autonomous trial (default: learn one)")
    parser.add_argument("--rate", type=int, default=100, help="py-spy samples per second")
    parser.add_argument("--rounds", type=int, default=6,
                        help="rounds of the per-system cost's trials (unsampled)")
    parser.add_argument("--write", help="append the results to this Markdown file")
    parser.add_argument("--keep", metavar="DIR", help="keep py-spy's raw profiles in DIR")
    parser.add_argument("--child", choices=("teleop", "autonomous"), help=argparse.SUPPRESS)
    parser.add_argument("--rows", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        child(args.child, args.trials, args.model, args.rows)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        model = args.model or learn_model(tmp)
        lines = [f"## bench_accounting: where a trial's wall time goes ({datetime.date.today()})",
                 "", f"Command: `python scripts/bench_accounting.py "
                 f"{' '.join(sys.argv[1:] if argv is None else argv)}`  ",
                 f"Machine: {machine()}  ",
                 f"Trials: the default teleoperated (category {CATEGORY}) and autonomous (roll "
                 f"{ROLL}, reflex on) trial, seed {SEED}, {args.trials} each after a warm-up, "
                 f"sampled by `py-spy record --native --rate {args.rate}`. A sample is the "
                 "physics wherever SAP or the contact geometry is on its stack; else the "
                 "LeafSystem of ours whose callback it is in; else the C++ part it is in.", ""]
        for kind in ("teleop", "autonomous"):
            shares, total, rows = profile(kind, trials=args.trials, model=model,
                                          rate=args.rate, tmp=tmp, keep=args.keep)
            unsampled = child(kind, args.trials, model)  # in this process, no sampler
            wall = statistics.median(r["wall_s"] for r in unsampled)
            lines += table(kind, shares, total, rows, wall)
        base, each, sim = per_system_cost(args.rounds)
        from isac_drake.sim.scenario import load_scenario
        plant_step = load_scenario().plant_config.time_step
        lines += [f"**A LeafSystem of ours costs by being there**: the default teleoperated trial "
                  f"with 16 empty Python LeafSystems added, against it as it is ({args.rounds} "
                  f"rounds each, alternated, unsampled): {1e3 * each:.1f} ms more per system "
                  f"and trial, {100 * each / base:.2f} % of its {base:.2f} s; "
                  f"{1e6 * each / (sim / plant_step):.1f} us per system and plant step.", ""]
        emit(lines, args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())

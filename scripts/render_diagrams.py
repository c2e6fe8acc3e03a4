"""Renders the block diagrams we run into diagrams/ (Graphviz .dot and .svg).

    python scripts/render_diagrams.py [--check] [--model MODEL]

For each diagram: <name>.dot (normalized, so it is stable across runs) and,
when Graphviz's `dot` is installed, <name>.svg. `--check` exits non-zero if
a committed .dot is out of date (tests/test_diagrams.py runs it).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"


def normalize(dot: str) -> str:
    """Renames Graphviz node ids (system ids, which count up per process)
    in order of appearance and sorts the edges, so the text depends only on
    the diagram."""
    names: dict[str, str] = {}

    def rename(m):
        prefix, number = m.group(1), m.group(2)
        return prefix + names.setdefault(number, str(len(names)))

    lines = re.sub(r"\b(s|_|cluster)(\d+)", rename, dot).splitlines(keepends=True)
    # Edges come out in an order that varies from run to run: sort them.
    edges = [i for i, line in enumerate(lines) if " -> " in line]
    for i, line in zip(edges, sorted(lines[i] for i in edges)):
        lines[i] = line
    return "".join(lines)


def small_model():
    """An SMC model learned from 2 teleoperated trials per category (the
    autonomous diagram needs one; its structure does not depend on which)."""
    from isac_drake.sim.scenario import Scenario
    from isac_drake.sim.trial_diagrams import run_trial
    from isac_drake.smc.model import learn

    trials = [run_trial(Scenario(), c, seed, trial_id=f"t{c}_{seed}") for c in (0, 10, -10)
              for seed in (1, 2)]
    return learn(trials)


def rendered(model=None) -> dict[str, str]:
    from isac_drake.sim.scenario import load_scenario
    from isac_drake.sim.trial_diagrams import build_autonomous_trial, build_teleop_trial

    trial = build_teleop_trial(load_scenario(DIAGRAMS / "teleop_trial.yaml"), 0, 0).diagram
    autonomous = build_autonomous_trial(load_scenario(DIAGRAMS / "autonomous_reflex.yaml"),
                                        model or small_model(), 10, seed=0).diagram
    # The autonomous trial's station: the teleop one plus the visual servo.
    station = autonomous.GetSubsystemByName("station")
    return {
        "teleop_trial": normalize(trial.GetGraphvizString(max_depth=1)),
        "isac_station": normalize(station.GetGraphvizString(max_depth=1)),
        "autonomous_reflex": normalize(autonomous.GetGraphvizString(max_depth=1)),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check the .dot files are current")
    parser.add_argument("--model", help="SMC model file for the autonomous diagram (default: "
                                        "learn one from 6 short teleoperated trials)")
    args = parser.parse_args(argv)
    model = None
    if args.model:
        from isac_drake.smc.model_file import load_model
        model = load_model(args.model)
    stale = []
    for name, dot in rendered(model).items():
        path = DIAGRAMS / f"{name}.dot"
        if args.check:
            if not path.exists() or path.read_text() != dot:
                stale.append(path.name)
            continue
        path.write_text(dot)
        print(f"wrote {path}")
        if shutil.which("dot"):
            subprocess.run(["dot", "-Tsvg", str(path), "-o", str(path.with_suffix(".svg"))], check=True)
            print(f"wrote {path.with_suffix('.svg')}")
        else:
            print("Graphviz `dot` not found: no .svg (apt-get install graphviz)", file=sys.stderr)
    if stale:
        print(f"out of date: {', '.join(stale)}; run python scripts/render_diagrams.py",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

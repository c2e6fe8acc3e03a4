"""What the robot knows before contact, on a lean world's run folder: the
out-of-fold R^2 (smc/reflex/pre_contact.py) of the misalignment relative to
the aim (the target) beside the hand's (its own error included), for the
jig's teaching and every arm's trials, recomputed from the trial files.

    python scripts/pre_contact_aim.py RUN_DIR [--json OUT]

RUN_DIR: an `isac-smc lean-world` output folder (teleop/, autonomous/<arm>/).
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

from isac_drake.data.dataset import load_dataset
from isac_drake.smc.reflex.labels import measured_misalignment, symmetry_of
from isac_drake.smc.reflex.pre_contact import aim_misalignment, jig_misalignment, pre_contact_r2
from isac_drake.studies.lean_world.arms import first_misalignment


def r2_tables(run: Path) -> dict:
    """{set: {"aim": R^2 groups, "hand": R^2 groups}} of the jig and each arm."""
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        taught = [t for t in load_dataset(run / "teleop", on_error="skip") if t.pole_found]
    sym = symmetry_of(taught)
    out["teaching"] = {
        "aim": pre_contact_r2(taught, [jig_misalignment(t) for t in taught], symmetry_deg=sym),
        "hand": pre_contact_r2(taught, [measured_misalignment(t) for t in taught],
                               symmetry_deg=sym)}
    for folder in sorted((run / "autonomous").iterdir()):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            trials = [t for t in load_dataset(folder, on_error="skip")
                      if t.draws.get("reached", True) and t.pole_found]
        out[folder.name] = {
            "aim": pre_contact_r2(trials, [aim_misalignment(t) for t in trials],
                                  symmetry_deg=sym),
            "hand": pre_contact_r2(trials, [first_misalignment(t) for t in trials],
                                   symmetry_deg=sym)}
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", type=Path)
    p.add_argument("--json", type=Path)
    args = p.parse_args()
    tables = r2_tables(args.run)
    print("| set | n | which | S1 | F/T | both | proximity |\n|---|---|---|---|---|---|---|")
    for name, both in tables.items():
        for which, groups in both.items():
            cells = [" / ".join("n/a" if v is None else f"{v:.2f}" for v in groups[g].values())
                     for g in ("S1", "S3", "S1+S3", "S4-S5")]
            print(f"| {name} | {groups['n']} | {which} | " + " | ".join(cells) + " |")
    if args.json:
        args.json.write_text(json.dumps(tables, indent=1))


if __name__ == "__main__":
    main()

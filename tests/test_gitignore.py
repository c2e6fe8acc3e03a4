"""The README's outputs never show up as changes to commit."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def readme_outputs() -> set[str]:
    """Every path the commands of the README and the docs write with
    --out/--report/-o (the history of the benchmarks aside: its paths are
    records)."""
    pages = [ROOT / "README.md", *(p for p in sorted((ROOT / "docs").glob("*.md"))
                                   if p.name != "benchmarks-history.md")]
    text = "\n".join(p.read_text() for p in pages)
    found = set(re.findall(r"--(?:out|report)\s+([A-Za-z0-9_.\-/]+)", text))
    return {f for f in found if not f.isupper() and f not in ("DIR", "FILE", "PNG", "MODEL")}


@pytest.mark.skipif(not (ROOT / ".git").exists(), reason="not a git checkout")
def test_readme_outputs_are_ignored():
    outputs = readme_outputs()
    assert {"isac_experiment", "data", "smc.h5", "report"} <= outputs, outputs
    result = subprocess.run(["git", "check-ignore", "--no-index", *outputs], cwd=ROOT,
                            capture_output=True, text=True)
    ignored = set(result.stdout.split())
    assert ignored == outputs, f"not in .gitignore: {sorted(outputs - ignored)}"


@pytest.mark.skipif(not (ROOT / ".git").exists(), reason="not a git checkout")
def test_every_commands_default_output_is_ignored():
    """What a command writes when --out is not given never shows up as a
    change to commit (lean-world's isac_lean_world among them)."""
    import argparse

    from isac_drake.apps import cli

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    defaults = {a.default for p in sub.choices.values() for a in p._actions
                if "--out" in a.option_strings and isinstance(a.default, str)}
    assert {"isac_dataset", "isac_experiment", "isac_lean_world"} <= defaults
    result = subprocess.run(["git", "check-ignore", "--no-index", *sorted(defaults)], cwd=ROOT,
                            capture_output=True, text=True)
    assert set(result.stdout.split()) == defaults

"""The lean world end to end, small (studies/lean_world): teaching on the
jig, learning, the default chosen on draws of its own, every arm on the same
draws, the report; the arms' scenarios."""

from __future__ import annotations

import json

import pytest

from isac_drake.data.trial_file import load_trial
from isac_drake.studies.lean_world.arms import ARMS, DEFAULT_CANDIDATES
from isac_drake.studies.lean_world.run import LeanWorldConfig, lean_scenario, run_lean_world


def test_the_lean_worlds_scenarios_lean_the_pole_and_aim_as_each_arm_says():
    teach, auto = lean_scenario(teaching=True), lean_scenario(teaching=False)
    assert teach.teaching.misalignment == "lean" and auto.autonomy.misalignment == "lean"
    assert auto.pole.region.size == teach.pole.region.size  # the whole pole region
    aims = {name: arm.scenario(auto)[0].autonomy.aim for name, arm in ARMS.items()}
    assert aims["oracle"] == "oracle" and aims["camera_reflex"] == "camera_lean"
    assert aims["upright_reflex"] == "upright" and "oracle" not in DEFAULT_CANDIDATES
    assert auto.autonomy.aim == "upright"  # the arms change a copy
    assert ARMS["upright_paper_reflex"].scenario(auto)[0].autonomy.method == "lag0"


@pytest.mark.e2e
def test_a_small_lean_world_end_to_end(tmp_path):
    config = LeanWorldConfig(per_roll=1, rolls=(0, 12), select=1, n_default=2, n_arm=1)
    assert config.trials() == 9 * 2 + 3 + 2 + (len(ARMS) - 1)
    results = run_lean_world(tmp_path, config, progress=False, say=lambda m: None)
    assert results["default"] in DEFAULT_CANDIDATES
    assert set(results["arms"]) == set(ARMS)
    assert results["arms"][results["default"]]["n"] == 2
    assert all(a["n"] == 1 for n, a in results["arms"].items() if n != results["default"])
    for name, m in results["margins"].items():
        assert m["n"] == 1  # paired on the first draw they share
    # the same draws: the same poles and leans in every arm
    seen = set()
    for name in ARMS:
        first = load_trial(sorted((tmp_path / "autonomous" / name).glob("*.h5"))[0])
        seen.add((first.pole.true_xy, first.pole.lean_deg))
    assert len(seen) == 1, seen
    written = json.loads((tmp_path / "results.json").read_text())
    assert written["teleop"]["trials"] == 18 and written["default"] == results["default"]
    report = (tmp_path / "report.md").read_text()
    assert "## The arms, on the same draws" in report and "## Targets" in report
    assert "the oracle" in report and "McNemar" in report

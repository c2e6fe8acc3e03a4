"""Planning and summarizing autonomous batches (no simulation)."""

from __future__ import annotations

import numpy as np
import pytest

from isac_drake.data.trial import Decision, Outcome, Trial
from isac_drake.runs.planning import plan_autonomous, plan_per_roll
from isac_drake.runs.summary import format_autonomous_table, summarize_autonomous, verdict_correct


def test_plans_are_seeded_and_draw_from_the_rolls():
    a = plan_autonomous(40, (-10, 0, 10), seed=3)
    assert a == plan_autonomous(40, (-10, 0, 10), seed=3)
    assert a != plan_autonomous(40, (-10, 0, 10), seed=4)
    assert {s.category for s in a} == {-10, 0, 10}
    assert len({s.trial_id for s in a}) == 40 and len({s.seed for s in a}) == 40
    per = plan_per_roll(2, (-5, 5), seed=0)
    assert [s.category for s in per] == [-5, 5, -5, 5]
    with pytest.raises(ValueError, match="no rolls"):
        plan_autonomous(3, (), 0)


@pytest.mark.parametrize("roll, category, ok", [
    (10, 10, True), (10, 0, False), (0, 0, True),
    (5, 0, True), (5, 10, True), (5, -10, False),  # unseen: either nearest category
    (15, 10, True), (15, 0, False), (-15, -10, True),
])
def test_verdict_correct(roll, category, ok):
    assert verdict_correct(roll, category, (-10, 0, 10)) is ok


def _trial(i, roll, success, verdict, low=False, correction=0.0):
    d = Decision(time=1.0, episode_end=0.99, category=verdict, categories=(-10, 0, 10),
                 scores=(0.1, 0.2, 0.9), roll_estimate_deg=float(verdict), low_confidence=low,
                 correction_deg=correction, latency_ms=1.0 + i)
    return Trial(trial_id=f"t{i}", times=np.zeros(1), signals=np.zeros((1, 1)), channels=(),
                 motor_events=(), category=roll,
                 outcome=Outcome(success=success, slip_m=0.001, grip_force_n=10.0),
                 joint_times=np.zeros(1), joint_positions=np.zeros((1, 1)), joint_names=("j",),
                 seed=i, scenario_text="", decisions=(d,))


def test_summary_per_roll():
    corrected = _trial(0, 10, True, 10, correction=-10.0)
    recheck = _trial(0, 0, True, 0).decisions[0]  # the re-approach's verdict: aligned
    corrected = corrected.replace(decisions=(*corrected.decisions,
                                             Decision(**{**vars(recheck), "latency_ms": 2.5})))
    trials = [corrected, _trial(1, 10, False, 0), _trial(2, 0, True, 0),
              _trial(3, 5, True, 0, low=True)]
    s = summarize_autonomous(trials, (-10, 0, 10), reflex=True)
    assert s["reflex"] is True and s["trials"] == 4 and s["success_rate"] == 0.75
    # Wilson, 1 of 2: centre 1/2, half-width z sqrt(1/8 + z^2/16) / (1 + z^2/2)
    z = 1.959963984540054
    half = z * np.sqrt(1 / 8 + z * z / 16) / (1 + z * z / 2)
    roll10 = dict(s["by_roll"]["10"])
    assert roll10.pop("success_ci95") == pytest.approx([0.5 - half, 0.5 + half])
    assert roll10 == pytest.approx({
        "trials": 2, "successes": 1, "success_rate": 0.5, "classified_correctly": 0.5,
        "low_confidence": 0.0, "roll_estimate_mean_deg": 5.0, "corrected": 0.5,
        "mean_corrections": 0.5, "mean_time_to_hold_s": None, "mean_slip_mm": 1.0,
        "pole_not_found": 0, "servo_lost": 0})
    assert s["placement"] is None and s["servo_lost"] == 0  # trials without servo records
    lo, hi = s["success_ci95"]  # 3 of 4 overall
    assert lo < 0.75 < hi < 1.0
    # 1/1 (roll 0) is not the degenerate [1, 1]
    assert s["by_roll"]["0"]["success_ci95"][0] < 0.5 and s["by_roll"]["0"]["success_ci95"][1] == pytest.approx(1.0)
    assert s["by_roll"]["5"]["low_confidence"] == 1.0
    assert s["latency_ms"] == pytest.approx({"median": 2.5, "p99": 3.96, "max": 4.0,
                                             "over_5ms": 0})
    table = format_autonomous_table(s)
    assert "reflex on" in table and "+10.0°" in table and "50%" in table
    assert f"{100 * (0.5 - half):.0f}-{100 * (0.5 + half):.0f}%" in table  # roll +10's CI
    assert "Wilson" in table

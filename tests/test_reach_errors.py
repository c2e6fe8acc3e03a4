"""Reach errors of every size: their distribution, the sweeps' plans, the
summaries by value and by bin, the learned roll regression (no simulation:
the closed loop is in test_autonomy.py and the study's end-to-end test)."""

from __future__ import annotations

import numpy as np
import pytest

from isac_drake.data.motor import MotorState
from isac_drake.data.reach import ReachSpec, as_reach
from isac_drake.data.trial import Decision, MotorEvent, Outcome, Trial
from isac_drake.runs.planning import SWEEP_VALUES, plan_drawn, plan_sweep
from isac_drake.runs.summary import (
    corrections, reflex_status, summarize_autonomous, time_to_hold)
from isac_drake.sim.scenario import (
    AutonomyConfig, OperatorConfig, RegionConfig, ScenarioError, scenario_from_yaml)
from isac_drake.sim.sources.draws import sample_autonomy
from isac_drake.studies.config import ReachErrorStudyConfig
from isac_drake.studies.sweep_windows import acceptance_window


def _draws(reach, n=4000, **config):
    cfg, op = AutonomyConfig(**config), OperatorConfig()
    return [sample_autonomy(cfg, reach, np.random.default_rng(i), operator=op)
            for i in range(n)], cfg, op


def test_a_drawn_reach_error_follows_the_configured_distribution():
    params, cfg, op = _draws(ReachSpec())
    roll = np.array([p.actual_roll_deg for p in params])
    pitch = np.array([p.actual_pitch_deg for p in params])
    yaw = np.array([p.actual_yaw_deg for p in params])
    lo, hi = cfg.reach_error.roll_deg
    assert (lo, hi) == (-20.0, 20.0)
    assert roll.min() >= lo and roll.max() <= hi
    # uniform: mean 0, std (hi - lo) / sqrt(12) = 11.55 deg, every 5 deg bin filled
    assert abs(roll.mean()) < 0.6 and np.std(roll) == pytest.approx(40 / np.sqrt(12), rel=0.05)
    assert np.all(np.histogram(roll, bins=8, range=(lo, hi))[0] > 350)
    assert np.std(pitch) == pytest.approx(op.pitch_error_std_deg, rel=0.06)
    assert np.std(yaw) == pytest.approx(op.yaw_error_std_deg, rel=0.06)
    assert all(p.drawn == 1.0 and p.roll_deg == p.actual_roll_deg for p in params[:10])


def test_a_fixed_roll_gets_the_execution_error_and_the_other_draws_stay_the_same():
    fixed, cfg, _ = _draws(10.0, n=2000)
    drawn, _, _ = _draws(ReachSpec(), n=2000)
    err = np.array([p.actual_roll_deg - 10.0 for p in fixed])
    assert np.std(err) == pytest.approx(cfg.roll_error_std_deg, rel=0.08)
    assert all(p.roll_deg == 10.0 and p.drawn == 0.0 for p in fixed)
    # the pitch and yaw of a trial do not depend on whether its roll was fixed
    assert [p.actual_pitch_deg for p in fixed] == [p.actual_pitch_deg for p in drawn]
    assert as_reach(10) == ReachSpec(roll_deg=10.0)


def test_pitch_and_yaw_scale_with_the_configured_spread():
    from isac_drake.sim.scenario import ReachErrorConfig

    params, _, _ = _draws(ReachSpec(), n=50, reach_error=ReachErrorConfig(pitch_yaw_scale=0.0))
    assert all(p.actual_pitch_deg == 0.0 and p.actual_yaw_deg == 0.0 for p in params)


def test_sweep_plans_every_value_at_the_same_positions():
    region = RegionConfig()
    specs = plan_sweep("pitch", SWEEP_VALUES, 2, seed=4, region=region)
    assert len(SWEEP_VALUES) == 21 and SWEEP_VALUES[0] == -25.0 and SWEEP_VALUES[-1] == 25.0
    assert len(specs) == 42 and len({s.trial_id for s in specs}) == 42
    assert len({s.seed for s in specs}) == 42
    assert {s.reach.pitch_deg for s in specs} == set(SWEEP_VALUES)
    assert all(s.reach.roll_deg == 0.0 and s.reach.yaw_deg is None for s in specs)
    assert len({s.pole_xy for s in specs[:21]}) == 1 and specs[0].pole_xy != specs[21].pole_xy
    assert specs == plan_sweep("pitch", SWEEP_VALUES, 2, seed=4, region=region)
    roll = plan_sweep("roll", (-2.5, 2.5), 1, seed=0)
    assert [s.trial_id for s in roll] == ["roll-02.5_0000", "roll+02.5_0000"]
    with pytest.raises(ValueError, match="sweep axis"):
        plan_sweep("twist", (0.0,), 1, 0)


def test_drawn_plans_leave_every_error_to_the_trial():
    specs = plan_drawn(5, seed=1, region=RegionConfig())
    assert all(s.reach == ReachSpec() for s in specs)
    assert specs == plan_drawn(5, seed=1, region=RegionConfig())
    with pytest.raises(ValueError, match="trials must be >= 1"):
        plan_drawn(0, 1)


@pytest.mark.parametrize("text, key", [
    ("autonomy: {reach_error: {roll_deg: [20, -20]}}", "autonomy.reach_error.roll_deg"),
    ("autonomy: {reach_error: {roll_deg: [-60, 0]}}", "autonomy.reach_error.roll_deg"),
    ("autonomy: {reach_error: {pitch_yaw_scale: -1}}", "pitch_yaw_scale"),
])
def test_a_bad_reach_error_distribution_is_refused(text, key):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        scenario_from_yaml(text)


def _trial(i, roll, *, success, decisions=(), drawn=False, pitch=0.0, hold_at=None):
    events = [MotorEvent(0.0, "fixation")] + ([MotorEvent(hold_at, "hold")] if hold_at else [])
    return Trial(trial_id=f"t{i}", times=np.zeros(1), signals=np.zeros((1, 1)), channels=(),
                 motor_events=tuple(events), category=int(round(roll)),
                 outcome=Outcome(success=success, slip_m=0.002, grip_force_n=10.0),
                 joint_times=np.zeros(1), joint_positions=np.zeros((1, 1)), joint_names=("j",),
                 seed=i, scenario_text="", decisions=tuple(decisions),
                 draws={"roll_deg": roll, "actual_roll_deg": roll + 0.3, "drawn": drawn,
                        "pitch_deg": pitch})


def _decision(category, correction=0.0, *, low=False, estimate=0.0):
    return Decision(time=1.0, episode_end=0.99, category=category, categories=(-10, 0, 10),
                    scores=(0.1, 0.2, 0.9), roll_estimate_deg=estimate, low_confidence=low,
                    correction_deg=correction, latency_ms=1.0)


def _estimated(estimate, half, correction=0.0, fused=None, verdict="misaligned"):
    d = _decision(0, correction, estimate=estimate[0])
    import dataclasses

    return dataclasses.replace(d, verdict=verdict, estimate_deg=tuple(estimate),
                               half_width_deg=tuple(half),
                               fused_deg=tuple(fused if fused is not None else estimate),
                               fused_half_width_deg=tuple(half))


def test_the_estimates_are_checked_against_what_the_corrections_left():
    from isac_drake.runs.estimate_check import approaches, estimate_calibration

    # first reach +13.5 (actual), estimated +12 and corrected by -12; the
    # re-approach sees +1.5 and estimates +2.5 (fused +2.0)
    t = _trial(0, 13.2, success=True, drawn=True, hold_at=6.0, decisions=[
        _estimated((12.0, 0.5, 0.0), (3.0, 1.0, 2.0), -12.0),
        _estimated((2.5, 0.0, 0.0), (0.5, 1.0, 2.0), fused=(2.0, 0.2, 0.0), verdict="aligned")])
    rows = approaches(t)
    np.testing.assert_allclose(rows[0]["truth"], [13.5, 0.0, 0.0])
    np.testing.assert_allclose(rows[1]["truth"], [1.5, 0.0, 0.0])
    cal = estimate_calibration([t], taught_deg=10.0)
    assert cal["first"]["n"] == 1 and cal["first"]["roll"]["median_abs"] == pytest.approx(1.5)
    assert cal["first"]["roll"]["coverage90"] == 1.0  # |12 - 13.5| <= 3
    assert cal["reapproach"]["roll"]["coverage90"] == 0.0  # |2.5 - 1.5| > 0.5
    assert cal["reapproach_fused"]["roll"]["median_abs"] == pytest.approx(0.5)
    assert cal["first_taught"] is None  # 13.5 deg is beyond the taught +/-10
    assert cal["points"] == [[13.5, 12.0, 3.0, 0], [1.5, 2.5, 0.5, 1]]
    # without the reflex nothing was corrected: the truth stays the first error
    off = t.replace(draws={**t.draws, "reflex": False})
    np.testing.assert_allclose(approaches(off)[1]["truth"], [13.5, 0.0, 0.0])


def test_a_turns_estimate_is_checked_modulo_the_objects_symmetry():
    """A square tube turned +44 estimated at -44: 2 deg off, not 88."""
    from isac_drake.data.trial import PoleRecord
    from isac_drake.runs.estimate_check import estimate_calibration

    def standing(kind, symmetry):
        return PoleRecord(true_xy=(0.5, -0.2), found=True, estimate_xy=(0.5, -0.2),
                          radius_m=0.015, grasp_height=1.0, source="camera", kind=kind,
                          symmetry_deg=symmetry)

    t = _trial(0, 0.0, success=True, drawn=True, hold_at=6.0, decisions=[
        _estimated((0.0, 0.0, -44.0), (1.0, 1.0, 5.0), 0.0, verdict="aligned")])
    t = t.replace(draws={**t.draws, "actual_yaw_deg": 44.0}, pole=standing("tube", 90.0))
    yaw = estimate_calibration([t])["first"]["yaw"]
    assert yaw["median_abs"] == pytest.approx(2.0) and yaw["coverage90"] == 1.0
    pole = t.replace(pole=standing("pole", 0.0))
    assert estimate_calibration([pole])["first"]["yaw"]["median_abs"] == pytest.approx(88.0)


def test_the_summary_keys_fractional_rolls_and_bins_drawn_ones():
    fixed = [_trial(0, 2.5, success=True, decisions=[_decision(0)], hold_at=4.0),
             _trial(1, -2.5, success=False, decisions=[_decision(-10, 6.0, estimate=-6.0),
                                                       _decision(10, low=True)])]
    drawn = [_trial(2, 13.2, success=True, drawn=True, hold_at=6.0,
                     decisions=[_decision(10, -12.0, estimate=12.0), _decision(0)])]
    s = summarize_autonomous(fixed + drawn, (-10, 0, 10), reflex=True)
    assert set(s["by_roll"]) == {"2.5", "-2.5"}  # the drawn trial has no fixed value
    assert set(s["by_roll_bin"]) == {"5", "0", "15"}  # actual rolls 2.8, -2.2, 13.5
    assert s["by_roll_bin"]["15"]["mean_corrections"] == 1.0
    assert s["mean_corrections"] == pytest.approx(2 / 3)
    assert s["mean_time_to_hold_s"] == pytest.approx(5.0)
    assert s["status"] == {"aligned": 2, "misaligned": 0, "uncertain": 0, "low confidence": 1,
                           "no verdict": 0}
    assert s["roll_estimates"][2] == pytest.approx([13.5, 12.0])
    assert s["first_estimate_error_deg"]["median_abs"] == pytest.approx(2.8)
    by_pitch = summarize_autonomous(fixed, (-10, 0, 10), reflex=True, axis="pitch")
    assert set(by_pitch["by_pitch"]) == {"0"}
    assert [corrections(t) for t in fixed + drawn] == [0, 1, 1]
    assert reflex_status(_trial(3, 0, success=True)) == "no verdict"
    off = fixed[1].replace(draws={**fixed[1].draws, "reflex": False})
    assert corrections(off) == 0  # commanded, but nothing acted on it
    assert time_to_hold(fixed[1]) is None


def test_the_acceptance_window_is_the_run_of_held_values_around_zero():
    rows = {f"{v:g}": {"success_rate": r} for v, r in
            [(-10, 1.0), (-5, 0.5), (-2.5, 0.9), (0, 1.0), (2.5, 1.0), (5, 0.95), (7.5, 0.2)]}
    assert acceptance_window({"by_roll": rows}, "roll") == {
        "success_at_least": 0.9, "lo_deg": -2.5, "hi_deg": 5.0}
    rows["0"]["success_rate"] = 0.5
    assert acceptance_window({"by_roll": rows}, "roll")["lo_deg"] is None


def test_the_study_sweeps_from_minus_to_plus_the_limit():
    assert ReachErrorStudyConfig().values == SWEEP_VALUES
    assert ReachErrorStudyConfig(sweep_step_deg=12.5).values == (-25.0, -12.5, 0.0, 12.5, 25.0)


def test_motor_state_of_hold_is_what_time_to_hold_reads():
    assert MotorState.HOLD.label == "hold"


def test_a_reach_error_turns_the_hand_about_its_palm():
    from isac_drake.sim.robot import PALM_X
    from isac_drake.sim.motion import approach_axis, turned_about_palm

    pose = np.array([0.3, -0.2, 1.0, 0.05, 0.02, -0.1])
    turned = turned_about_palm(pose, [0.1, np.radians(5), np.radians(-4)])
    palm = lambda p: p[:3] + PALM_X * approach_axis(p[3:])  # noqa: E731
    np.testing.assert_allclose(palm(turned), palm(pose), atol=1e-15)
    np.testing.assert_allclose(turned[3:], pose[3:] + [0.1, np.radians(5), np.radians(-4)])
    assert np.linalg.norm(turned[:3] - pose[:3]) > 0.002  # the wrist moved
    rolled = turned_about_palm(pose, [0.2, 0.0, 0.0])  # a roll keeps the approach axis
    assert np.array_equal(rolled[:3], pose[:3])

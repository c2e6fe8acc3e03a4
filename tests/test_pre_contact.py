"""What the robot's own state says before contact (smc/reflex/pre_contact.py)."""

from __future__ import annotations

import numpy as np

from isac_drake.smc.reflex.pre_contact import (
    BASELINE_SAMPLES, FORCE_CHANGE_N, GROUPS, S1, S3, aim_misalignment, first_force_change,
    jig_misalignment, pre_contact_features, pre_contact_r2, pre_contact_windows)


def test_the_windows_end_before_the_first_force_change(rolled_plus_trial):
    servo, approach = pre_contact_windows(rolled_plus_trial)
    names = rolled_plus_trial.channel_names
    force = approach[:, [names.index(c) for c in S3[:3]]]
    base = np.median(force[:BASELINE_SAMPLES], axis=0)
    moved = np.linalg.norm(force - base, axis=1) > FORCE_CHANGE_N
    assert not np.any(moved[:-2] & moved[1:-1] & moved[2:])  # no contact in the window
    assert len(servo) >= 3 and len(approach) >= 2


def test_the_first_contact_is_the_simulators_and_the_window_ends_before_it(rolled_plus_trial):
    """The probe's truth: the hand touched the pole during the approach,
    before the grasp, once the approach had run a while; the approach's
    window holds the samples before it, and without it (an older file) the
    window ends at the first force change."""
    import dataclasses

    trial = rolled_plus_trial
    starts = {e.state: e.time for e in reversed(trial.motor_events)}
    contact = trial.outcome.first_contact_s
    assert starts["approach"] + 0.2 < contact <= starts["grasp"]
    _, approach = pre_contact_windows(trial)
    in_approach = trial.times[(trial.times >= starts["approach"] - 1e-9)
                              & (trial.times < starts["stop"] - 1e-9)]
    assert len(approach) == np.searchsorted(in_approach, contact)
    older = dataclasses.replace(trial, outcome=dataclasses.replace(
        trial.outcome, first_contact_s=None))
    names = trial.channel_names
    force = pre_contact_windows(older)[1][:, [names.index(c) for c in S3[:3]]]
    assert len(force) == first_force_change(
        np.asarray(trial.signals)[(trial.times >= starts["approach"] - 1e-9)
                                  & (trial.times < starts["stop"] - 1e-9)][
            :, [names.index(c) for c in S3[:3]]])


def test_a_contact_is_a_sustained_force_change_and_the_hands_own_start_is_not():
    force = np.random.default_rng(0).normal(0.0, 0.05, (60, 3))
    force[1:3, 0] += 1.3  # the approach accelerating the hand: a sample or two
    assert first_force_change(force) == 60
    force[40:, 1] += 2.0  # the hand meets the object
    assert first_force_change(force) == 40


def test_the_misalignment_relative_to_the_aim_leaves_out_the_hands_own_error(
        rolled_plus_trial, aligned_trial):
    """On the jig the aim is upright and unturned: what it meets is the jig's
    setting, whatever the operator did. An autonomous-like reach: the hand
    as it was sent (its last command), not as S1 measured it."""
    import dataclasses

    on_jig = dataclasses.replace(aligned_trial, pole=dataclasses.replace(
        aligned_trial.pole, lean_deg=(8.0, -3.0)))
    jig = jig_misalignment(on_jig)
    np.testing.assert_allclose(jig[:2], [8.0, -3.0], atol=0.05)
    assert abs(jig[2]) < 0.5  # the lean's two tilts composed: a little yaw
    sent = aim_misalignment(rolled_plus_trial)
    commanded_roll = rolled_plus_trial.draws["roll_deg"]
    assert abs(sent[0] - commanded_roll) < 0.05  # the command, exactly
    assert np.all(np.isfinite(sent))


def test_the_features_leave_out_where_the_hand_touched(aligned_trial):
    # the servo's window: every channel's mean and end; the approach's: S1's position left out
    x = pre_contact_features(aligned_trial, S1 + S3)
    assert x.shape == (2 * 12 + 2 * 9,) and np.all(np.isfinite(x))
    assert pre_contact_features(aligned_trial, ("proximity_1", "proximity_2")).shape == (8,)


def test_too_few_trials_give_no_r2_and_proximity_is_its_own_group(teaching_trials):
    out = pre_contact_r2(teaching_trials, [[t.category, 0.0, 0.0] for t in teaching_trials])
    assert set(out) == {"n", *GROUPS} and "S4-S5" in GROUPS
    assert out["n"] == len(teaching_trials) < 10
    assert all(v is None for g in GROUPS for v in out[g].values())

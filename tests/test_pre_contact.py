"""What the robot's own state says before contact (smc/reflex/pre_contact.py)."""

from __future__ import annotations

import numpy as np

from isac_drake.smc.reflex.pre_contact import (
    FORCE_CHANGE_N, GROUPS, S1, S3, pre_contact_features, pre_contact_r2, pre_contact_windows)


def test_the_windows_end_before_the_first_force_change(rolled_plus_trial):
    servo, approach = pre_contact_windows(rolled_plus_trial)
    names = rolled_plus_trial.channel_names
    force = approach[:, [names.index(c) for c in S3[:3]]]
    assert np.all(np.linalg.norm(force - force[0], axis=1) <= FORCE_CHANGE_N)
    assert len(servo) >= 3 and len(approach) >= 2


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

"""Did the grasp hold? Decided from contact physics, never from the label.

The holding test is the operator's small pull during HOLD. What counts is
what the plant computed: how far the hand slid away from the pole during the
pull (from the true joint angles), and the normal force the pads still press
with at its end (from the contact results). Pure numpy: the simulation logs
the ground truth (sim.pad_force_probe, sim.recorder), this judges it.
"""

from __future__ import annotations

import numpy as np

from isac_drake.data.trial import MotorEvent, Outcome

__all__ = ["PADS", "TRUTH_FIELDS", "judge_grasp", "truth_log"]

TRUTH_FIELDS = ("hand_x", "hand_y", "hand_z", "axis_x", "axis_y", "axis_z",
                "wrist_fx", "wrist_fy", "wrist_fz", "pad_finger_1", "pad_finger_2", "pad_thumb")
"""Columns of the table judge_grasp reads: hand origin and approach axis in
the world, the force the hand applies to the wrist in the world [N], the
normal force on each pad [N]."""
PADS = ("finger_1", "finger_2", "thumb")


def truth_log(times, arm_q, pad_forces, *, ft_times, ft_forces, kinematics) -> np.ndarray:
    """The ground-truth table (TRUTH_FIELDS) at `times`: the hand's pose from
    the true joint angles `arm_q` (K, 6) by forward kinematics
    (`kinematics.X_WH(q)`, a RigidTransform-like pose with rotation() and
    translation()), the wrist force from the F/T samples `ft_forces` taken at
    `ft_times` (sensor frame, rotated into the world; held from the last
    sample) and the probed pad forces (K, 3)."""
    truth = np.zeros((len(times), len(TRUTH_FIELDS)))
    sample = np.clip(np.searchsorted(ft_times, times, side="right") - 1, 0, len(ft_times) - 1)
    for k, q in enumerate(arm_q):
        X_WH = kinematics.X_WH(q)
        R = X_WH.rotation().matrix()
        truth[k, 0:3] = X_WH.translation()
        truth[k, 3:6] = R[:, 0]
        truth[k, 6:9] = R @ ft_forces[sample[k]]
    truth[:, 9:12] = pad_forces
    return truth


def judge_grasp(times: np.ndarray, truth: np.ndarray, events: tuple[MotorEvent, ...], *,
                config) -> Outcome:
    """The outcome of a trial from its ground-truth log and motor events.

    config: the thresholds, anything with max_slip_m [m] and
    min_grip_force_n [N] (sim.scenario.OutcomeConfig).
    """
    start = _event_time(events, "hold")
    end = _event_time(events, "release")
    if start is None or end is None:
        raise ValueError("the trial has no holding test (no hold and release events)")
    i0 = int(np.searchsorted(times, start))
    i1 = max(i0, int(np.searchsorted(times, end)) - 1)
    col = {n: i for i, n in enumerate(TRUTH_FIELDS)}
    p = truth[:, [col["hand_x"], col["hand_y"], col["hand_z"]]]
    axis = truth[i0, [col["axis_x"], col["axis_y"], col["axis_z"]]]
    slip = max(0.0, float(-(p[i1] - p[i0]) @ axis))
    # Forces averaged over the last 50 ms of the hold, so one contact
    # chatter does not decide.
    w0 = max(i0, min(i1, int(np.searchsorted(times, times[i1] - 0.05))))
    window = slice(w0, i1 + 1)
    pad_cols = [col["pad_finger_1"], col["pad_finger_2"], col["pad_thumb"]]
    pads = truth[window][:, pad_cols].mean(axis=0)
    wrist = truth[:, [col["wrist_fx"], col["wrist_fy"], col["wrist_fz"]]]
    pull = float((wrist[window].mean(axis=0) - wrist[i0]) @ axis)
    grip = float(pads.sum())
    return Outcome(
        success=bool(slip < config.max_slip_m and grip >= config.min_grip_force_n),
        slip_m=slip, grip_force_n=grip, pad_forces_n=tuple(float(f) for f in pads),
        pad_names=PADS, pull_force_n=pull)


def _event_time(events, state):
    for ev in events:
        if ev.state == state:
            return ev.time
    return None

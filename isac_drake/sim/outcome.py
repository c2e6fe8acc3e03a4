"""Did the grasp hold? Decided from contact physics, never from the label.

The holding test is the operator's small pull during HOLD. What counts is
what the plant computed: how far the hand slid away from the pole during the
pull (from the true joint angles), and the normal force the pads still press
with at its end (from the contact results).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.geometry import QueryObject
from pydrake.multibody.plant import ContactResults

from isac_drake.data.motor import MotorState
from isac_drake.sim.scenario import OutcomeConfig
from isac_drake.sim.sensors.touch import pad_normal_forces
from isac_drake.data.trial import MotorEvent, Outcome

TRUTH_FIELDS = ("hand_x", "hand_y", "hand_z", "axis_x", "axis_y", "axis_z",
                "wrist_fx", "wrist_fy", "wrist_fz", "pad_finger_1", "pad_finger_2", "pad_thumb")
"""Columns of the table judge_grasp reads: hand origin and approach axis in
the world, the force the hand applies to the wrist in the world [N], the
normal force on each pad [N]."""
PADS = ("finger_1", "finger_2", "thumb")


class PadForceProbe(LeafSystem):
    """The true normal force on each pad (finger_1, finger_2, thumb), for
    judging the holding test: not a sensor (no noise, not on the bus).
    Computed only while the motor state is HOLD (zeros otherwise), since
    that is all the verdict needs and contact results are costly to read.

    Input ports: motor_state, contact_results (the plant's), query_object
        (SceneGraph's). Output ports: pad_forces (3) [N].
    """

    def __init__(self, pad_geometries: dict):
        super().__init__()
        self._pads = [set(pad_geometries[f]) for f in PADS]
        self._motor = self.DeclareVectorInputPort("motor_state", 1)
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._query = self.DeclareAbstractInputPort("query_object", AbstractValue.Make(QueryObject()))
        self.DeclareVectorOutputPort("pad_forces", len(PADS), self._calc)

    def _calc(self, context, output):
        if self._motor.Eval(context)[0] != MotorState.HOLD:
            output.SetZero()
            return
        output.set_value(pad_normal_forces(
            self._contacts.Eval(context), self._pads, self._query.Eval(context)))


def truth_log(times, arm_q, pad_forces, ft_times, ft_forces, kinematics) -> np.ndarray:
    """The ground-truth table (TRUTH_FIELDS) at `times`: the hand's pose from
    the true joint angles `arm_q` (K, 6) by forward kinematics, the wrist
    force from the F/T samples (sensor frame, rotated into the world; held
    from the last sample) and the probed pad forces (K, 3)."""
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


def judge_grasp(times: np.ndarray, truth: np.ndarray, events: tuple[MotorEvent, ...],
                config: OutcomeConfig) -> Outcome:
    """The outcome of a trial from its ground-truth log and motor events."""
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
    pads = truth[window][:, [col["pad_finger_1"], col["pad_finger_2"], col["pad_thumb"]]].mean(axis=0)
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

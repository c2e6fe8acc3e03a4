"""Did the grasp hold? Decided from contact physics, never from the label.

The holding test is the operator's small pull during HOLD. What counts is
what the plant computed: how far the hand slid away from the pole during the
pull, and the normal force the pads still press with at its end.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import LeafSystem
from pydrake.geometry import QueryObject
from pydrake.multibody.plant import ContactResults

from isac_drake.scenario import OutcomeConfig
from isac_drake.sensors.touch import pad_normal_forces
from isac_drake.trial import MotorEvent, Outcome

TRUTH_FIELDS = ("hand_x", "hand_y", "hand_z", "axis_x", "axis_y", "axis_z",
                "wrist_fx", "wrist_fy", "wrist_fz", "pad_finger_1", "pad_finger_2", "pad_thumb")


class GroundTruthProbe(LeafSystem):
    """What the physics says, for judging the outcome (not a sensor: no
    noise, not on the bus). Evaluated only when its logger samples it.

    Input ports: isac_state (the ISAC instance's [q; v]), reaction_forces,
        contact_results (the plant's), query_object (SceneGraph's).
    Output ports: truth: TRUTH_FIELDS (hand origin and approach axis in the
        world, the force the hand applies to the wrist in the world [N],
        normal force on each pad [N]).
    """

    def __init__(self, kinematics, arm_q_indices, num_states, ft_joint_index,
                 pad_geometries: dict):
        super().__init__()
        self._kinematics = kinematics
        self._idx = np.asarray(arm_q_indices, dtype=int)
        self._joint = int(ft_joint_index)
        self._pads = [set(pad_geometries[f]) for f in ("finger_1", "finger_2", "thumb")]
        self._state = self.DeclareVectorInputPort("isac_state", num_states)
        self._reaction = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self._query = self.DeclareAbstractInputPort("query_object", AbstractValue.Make(QueryObject()))
        self.DeclareVectorOutputPort("truth", len(TRUTH_FIELDS), self._calc)

    def _calc(self, context, output):
        X_WH = self._kinematics.X_WH(self._state.Eval(context)[self._idx])
        R_WH = X_WH.rotation().matrix()
        F_H = self._reaction.Eval(context)[self._joint].translational()
        contacts = self._contacts.Eval(context)
        pads = np.zeros(3)
        if contacts.num_point_pair_contacts() + contacts.num_hydroelastic_contacts() > 0:
            pads = pad_normal_forces(contacts, self._pads, self._query.Eval(context))
        output.set_value(np.concatenate([X_WH.translation(), R_WH[:, 0], -(R_WH @ F_H), pads]))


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
    pull = float(-(wrist[window].mean(axis=0) - wrist[i0]) @ axis)
    grip = float(pads.sum())
    return Outcome(
        success=bool(slip < config.max_slip_m and grip >= config.min_grip_force_n),
        slip_m=slip, grip_force_n=grip, pad_forces_n=tuple(float(f) for f in pads),
        pad_names=("finger_1", "finger_2", "thumb"), pull_force_n=pull)


def _event_time(events, state):
    for ev in events:
        if ev.state == state:
            return ev.time
    return None

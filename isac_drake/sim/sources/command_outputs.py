"""The outputs every command source has, declared once.

    commanded_pose: [x y z roll pitch yaw], the hand pose commanded now;
        computed once per instant and cached: the two outputs below and
        the source's own update read it (each used to compute it again).
    hand_pose_command: X_WH desired for the hand (RigidTransform).
    finger_command: [1] close, [0] open.
    motor_state: [MotorState] now in force.
    motor_command: [x y z roll pitch yaw fingers] (for the record).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from isac_drake.sim.sources.motion import set_pose


class CommandOutputs(LeafSystem):
    """A LeafSystem with the command outputs above. A subclass keeps its
    state groups in `self._state` (motor and finger among them) and gives
    `pose_at(state_groups, t)`; it calls `_declare_command_outputs` with
    what the pose depends on."""

    def _declare_command_outputs(self, pose_prerequisites: set) -> None:
        self._pose = self.DeclareVectorOutputPort(
            "commanded_pose", 6, self._calc_commanded_pose,
            prerequisites_of_calc={self.time_ticket(), *pose_prerequisites})
        self.DeclareAbstractOutputPort(
            "hand_pose_command", lambda: AbstractValue.Make(RigidTransform()),
            self._calc_pose, prerequisites_of_calc={self._pose.cache_entry().ticket()})
        self.DeclareStateOutputPort("finger_command", self._state.index("finger"))
        self.DeclareStateOutputPort("motor_state", self._state.index("motor"))
        self.DeclareVectorOutputPort("motor_command", 7, self._calc_command,
                                     prerequisites_of_calc={
                                         self.time_ticket(), self.all_state_ticket()})

    def _calc_commanded_pose(self, context, output):
        output.SetFromVector(self.pose_at(self._state.read(context), context.get_time()))

    def _calc_pose(self, context, output):
        set_pose(output.get_mutable_value(), self._pose.Eval(context))

    def _calc_command(self, context, output):
        finger = context.get_discrete_state(self._state.index("finger")).GetAtIndex(0)
        output.SetFromVector(np.append(self._pose.Eval(context), finger))

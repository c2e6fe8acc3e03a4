"""S3: the 6-axis wrist force-torque sensor."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce

from isac_drake.sensors.base import SampledSensor
from isac_drake.trial import Channel

FT_CHANNELS = tuple(Channel(n, u, "S3") for n, u in [
    ("force_x", "N"), ("force_y", "N"), ("force_z", "N"),
    ("torque_x", "N m"), ("torque_y", "N m"), ("torque_z", "N m")])


class ForceTorqueSensor(SampledSensor):
    """S3: the wrench the hand (and whatever it touches) applies to the
    wrist, at the sensor origin, expressed in the sensor frame (the hand
    weld's frame: x approach, z grasp axis). At rest it equals the hand's
    weight, as an untared real sensor reads.

    It comes from the weld joint's reaction force, which the plant reports
    as the force on the child (the hand) at the joint frame, in that frame;
    the sensor reads its opposite.

    Noise: 0.05 N and 1 mN m, an ATI Mini45 class transducer (resolution
    1/16 N, 1/752 N m) with its usual electrical noise.

    Input ports: reaction_forces (the plant's), noise. Output: measurement (6).
    """

    NOISE_STD = np.array([0.05] * 3 + [1e-3] * 3)

    def __init__(self, joint_index, period, noise_scale=1.0):
        super().__init__(FT_CHANNELS, self.NOISE_STD, period, noise_scale)
        self._joint = int(joint_index)
        self._reaction = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()]))

    def measure(self, context):
        F = self._reaction.Eval(context)[self._joint]
        return -np.concatenate([F.translational(), F.rotational()])

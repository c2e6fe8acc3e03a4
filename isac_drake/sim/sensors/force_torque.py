"""S3: the 6-axis wrist force-torque sensor."""

from __future__ import annotations

import numpy as np

from isac_drake.sim.sensors.base import SensorModel
from isac_drake.data.trial import Channel

FT_CHANNELS = tuple(Channel(n, u, "S3") for n, u in [
    ("force_x", "N"), ("force_y", "N"), ("force_z", "N"),
    ("torque_x", "N m"), ("torque_y", "N m"), ("torque_z", "N m")])


class ForceTorqueSensor(SensorModel):
    """S3: the wrench the hand (and whatever it touches) applies to the
    wrist, at the sensor origin, expressed in the sensor frame (the hand
    weld's frame: x approach, z grasp axis). At rest it equals the hand's
    weight, as an untared real sensor reads.

    It comes from the weld joint's reaction force, which the plant reports
    as the force on the child (the hand) at the joint frame, in that frame;
    the sensor reads its opposite.

    Noise: 0.05 N and 1 mN m, an ATI Mini45 class transducer (resolution
    1/16 N, 1/752 N m) with its usual electrical noise.

    Reads: reaction_forces.
    """

    NOISE_STD = np.array([0.05] * 3 + [1e-3] * 3)
    inputs = ("reaction_forces",)

    def __init__(self, joint_index, rate_hz, noise_scale=1.0):
        super().__init__("force_torque", FT_CHANNELS, self.NOISE_STD, rate_hz=rate_hz,
                         noise_scale=noise_scale)
        self._joint = int(joint_index)

    def measure(self, read):
        F = read("reaction_forces")[self._joint]
        return -np.concatenate([F.translational(), F.rotational()])

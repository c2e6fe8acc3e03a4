"""S4, S5: the palm's proximity sensors."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import QueryObject
from pydrake.common.value import AbstractValue

from isac_drake.sensors.base import SampledSensor
from isac_drake.sensors.raycast import check_supported, ray_distance
from isac_drake.trial import Channel


class ProximitySensor(SampledSensor):
    """A time-of-flight range finder on the palm, looking along the approach
    axis: the distance to the nearest object (anything but the robot) along
    its beam, saturating at `max_range`.

    The range is an exact ray cast against the target geometries' shapes
    (raycast.py), posed by the QueryObject; the sensor's own pose comes from
    the arm's forward kinematics (X_HS: the sensor in the hand frame).

    Noise: 1.5 mm, a short-range ToF sensor (VL6180X class, 0-100+ mm,
    a few mm ranging accuracy).

    Input ports: query_object (SceneGraph's), state (the ISAC instance's
    [q; v]), noise. Output: measurement (1).
    """

    NOISE_STD = np.array([1.5e-3])

    def __init__(self, channel: Channel, kinematics, arm_q_indices, num_states, X_HS,
                 targets: dict, period, noise_scale=1.0, max_range=0.15):
        """targets: geometry id -> (shape, name, X_WG) of what the beam can
        see; X_WG is the pose of a geometry fixed in the world, None for one
        that moves (posed from the QueryObject at each sample)."""
        super().__init__((channel,), self.NOISE_STD, period, noise_scale)
        for shape, name, _ in targets.values():
            check_supported(shape, name)
        self._kinematics = kinematics
        self._idx = np.asarray(arm_q_indices, dtype=int)
        self._X_HS = X_HS
        self._fixed = [(shape, X) for shape, _, X in targets.values() if X is not None]
        self._moving = [(g, shape) for g, (shape, _, X) in targets.items() if X is None]
        self.max_range = float(max_range)
        self._query = self.DeclareAbstractInputPort("query_object", AbstractValue.Make(QueryObject()))
        self._state = self.DeclareVectorInputPort("state", num_states)

    def measure(self, context):
        X_WS = self._kinematics.X_WH(self._state.Eval(context)[self._idx]) @ self._X_HS
        origin, beam = X_WS.translation(), X_WS.rotation().matrix()[:, 0]
        posed = self._fixed
        if self._moving:  # only then is the geometry query worth evaluating
            query = self._query.Eval(context)
            posed = posed + [(shape, query.GetPoseInWorld(g)) for g, shape in self._moving]
        t = min((ray_distance(shape, X, origin, beam) for shape, X in posed), default=np.inf)
        return np.array([min(t, self.max_range)])

    def corrupt(self, clean, z):
        return np.clip(clean + self.noise_std * z, 0.0, self.max_range)

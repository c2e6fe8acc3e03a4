"""S4, S5: the palm's proximity sensors."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import QueryObject
from pydrake.common.value import AbstractValue

from isac_drake.sensors.base import SampledSensor
from isac_drake.sensors.raycast import check_supported, ray_distance


class ProximitySensors(SampledSensor):
    """Time-of-flight range finders on the palm (S4, S5: one channel per
    sensor), looking along the approach axis: the distance to the nearest
    object (anything but the robot) along each beam, saturating at
    `max_range`.

    The range is an exact ray cast against the target geometries' shapes
    (raycast.py); the sensors' poses come from the arm's forward kinematics
    (X_HS: each sensor in the hand frame).

    Noise: 1.5 mm, a short-range ToF sensor (VL6180X class, 0-100+ mm,
    a few mm ranging accuracy).

    Input ports: query_object (SceneGraph's), state (the ISAC instance's
    [q; v]), noise. Output: measurement.
    """

    NOISE_STD = 1.5e-3

    def __init__(self, channels, kinematics, arm_q_indices, num_states, X_HS,
                 targets: dict, period, noise_scale=1.0, max_range=0.15):
        """X_HS: per channel, the sensor's pose in the hand frame.
        targets: geometry id -> (shape, name, X_WG) of what the beams can
        see; X_WG is the pose of a geometry fixed in the world, None for one
        that moves (posed from the QueryObject at each sample)."""
        super().__init__(channels, np.full(len(channels), self.NOISE_STD), period, noise_scale)
        for shape, name, _ in targets.values():
            check_supported(shape, name)
        self._kinematics = kinematics
        self._idx = np.asarray(arm_q_indices, dtype=int)
        self._X_HS = list(X_HS)
        self._fixed = [(shape, X) for shape, _, X in targets.values() if X is not None]
        self._moving = [(g, shape) for g, (shape, _, X) in targets.items() if X is None]
        self.max_range = float(max_range)
        self._query = self.DeclareAbstractInputPort("query_object", AbstractValue.Make(QueryObject()))
        self._state = self.DeclareVectorInputPort("state", num_states)

    def measure(self, context):
        X_WH = self._kinematics.X_WH(self._state.Eval(context)[self._idx])
        posed = self._fixed
        if self._moving:  # only then is the geometry query worth evaluating
            query = self._query.Eval(context)
            posed = posed + [(shape, query.GetPoseInWorld(g)) for g, shape in self._moving]
        out = np.empty(len(self._X_HS))
        for k, X_HS in enumerate(self._X_HS):
            X_WS = X_WH @ X_HS
            origin, beam = X_WS.translation(), X_WS.rotation().matrix()[:, 0]
            t = min((ray_distance(shape, X, origin, beam) for shape, X in posed), default=np.inf)
            out[k] = min(t, self.max_range)
        return out

    def corrupt(self, clean, z):
        return np.clip(clean + self.noise_std * z, 0.0, self.max_range)

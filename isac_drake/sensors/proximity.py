"""S4, S5: the palm's proximity sensors."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import QueryObject
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform

from isac_drake.sensors.base import SampledSensor
from isac_drake.trial import Channel


class ProximitySensor(SampledSensor):
    """A time-of-flight range finder on the palm, looking along the approach
    axis: the distance to the nearest object (anything but the robot) along
    its beam, saturating at `max_range`.

    The range comes from sphere tracing the beam with signed distances to
    the scene's geometry (SceneGraph has no ray cast).

    Noise: 1.5 mm, a short-range ToF sensor (VL6180X class, 0-100+ mm,
    a few mm ranging accuracy).

    Input ports: query_object (SceneGraph's), body_poses (the plant's), noise.
    Output: measurement (1).
    """

    NOISE_STD = np.array([1.5e-3])

    def __init__(self, channel: Channel, body_index, X_BS, ignore_geometries,
                 period, noise_scale=1.0, max_range=0.15):
        super().__init__((channel,), self.NOISE_STD, period, noise_scale)
        self._body = int(body_index)
        self._X_BS = X_BS
        self._ignore = set(ignore_geometries)
        self.max_range = float(max_range)
        self._query = self.DeclareAbstractInputPort("query_object", AbstractValue.Make(QueryObject()))
        self._poses = self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))

    def measure(self, context):
        query = self._query.Eval(context)
        X_WS = self._poses.Eval(context)[self._body] @ self._X_BS
        origin, beam = X_WS.translation(), X_WS.rotation().matrix()[:, 0]
        t = 0.0
        for _ in range(40):
            d = self._distance(query, origin + t * beam)
            if d < 2e-4:
                return np.array([t])
            t += d
            if t >= self.max_range:
                break
        return np.array([self.max_range])

    def _distance(self, query, p_WQ):
        nearest = self.max_range
        for r in query.ComputeSignedDistanceToPoint(p_WQ, self.max_range):
            if r.id_G not in self._ignore and r.distance < nearest:
                nearest = r.distance
        return max(nearest, 0.0)

    def corrupt(self, clean, z):
        return np.clip(clean + self.noise_std * z, 0.0, self.max_range)

"""Ray casts against SceneGraph shapes (SceneGraph has no ray query).

Exact intersections for the primitive shapes a scene of ours holds (box,
cylinder, sphere, capsule approximated by its cylinder and end spheres);
other shapes are refused when the sensor is built, not silently missed.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.geometry import Box, Capsule, Cylinder, Sphere

SUPPORTED = (Box, Cylinder, Sphere, Capsule)


def check_supported(shape, name: str) -> None:
    if not isinstance(shape, SUPPORTED):
        raise ValueError(f"the proximity sensor cannot ray-cast geometry {name!r} "
                         f"({type(shape).__name__}); supported: box, cylinder, sphere, capsule")


class PosedShape:
    """A shape at a pose, ready for many ray casts (the pose's pieces are
    kept as arrays: a sensor casts at every sample)."""

    def __init__(self, shape, X_WG):
        self.shape = shape
        M = X_WG.GetAsMatrix34()
        self._R_GW = M[:, :3].T.copy()
        self._p_WG = M[:, 3].copy()

    def out_of_reach(self, origins_W, reach: float) -> bool:
        """True if every point of the shape is farther than `reach` from
        every one of origins_W (3, n): no ray from them meets it within
        `reach`. (A lower bound of the distance, shape by shape.)"""
        o = self._R_GW @ (origins_W - self._p_WG[:, None])
        return bool(np.all(_distance_bound(self.shape, o) > reach))

    def distance(self, origin_W, direction_W) -> float:
        """Distance along the unit ray to the shape's surface, or inf."""
        return _in_geometry_frame(self.shape, self._R_GW @ (origin_W - self._p_WG),
                                  self._R_GW @ direction_W)


def _distance_bound(shape, o) -> np.ndarray:
    """A lower bound (n,) of the distance from points o (3, n), in the
    geometry's frame, to the shape."""
    if isinstance(shape, Box):
        half = np.array([shape.width(), shape.depth(), shape.height()])[:, None] / 2
        return np.max(np.abs(o) - half, axis=0)
    if isinstance(shape, Sphere):
        return np.sqrt(np.einsum("ij,ij->j", o, o)) - shape.radius()
    if isinstance(shape, (Cylinder, Capsule)):
        half, r = shape.length() / 2, shape.radius()
        radial = np.hypot(o[0], o[1]) - r
        along = np.abs(o[2]) - half - (r if isinstance(shape, Capsule) else 0.0)
        return np.maximum(radial, along)
    raise TypeError(type(shape).__name__)


def _in_geometry_frame(shape, o, d) -> float:
    if isinstance(shape, Box):
        return _box(o, d, np.array([shape.width(), shape.depth(), shape.height()]) / 2)
    if isinstance(shape, Sphere):
        return _sphere(o, d, np.zeros(3), radius=shape.radius())
    if isinstance(shape, Cylinder):
        return _cylinder(o, d, radius=shape.radius(), half_length=shape.length() / 2)
    if isinstance(shape, Capsule):
        half, r = shape.length() / 2, shape.radius()
        return min(_cylinder(o, d, radius=r, half_length=half),
                   _sphere(o, d, np.array([0, 0, half]), radius=r),
                   _sphere(o, d, np.array([0, 0, -half]), radius=r))
    raise TypeError(type(shape).__name__)


def _first_nonnegative(*ts) -> float:
    hits = [t for t in ts if t >= 0.0]
    return min(hits) if hits else np.inf


def _box(o, d, half) -> float:
    t_near, t_far = -np.inf, np.inf
    for i in range(3):
        if abs(d[i]) < 1e-12:
            if abs(o[i]) > half[i]:
                return np.inf
            continue
        t1, t2 = (-half[i] - o[i]) / d[i], (half[i] - o[i]) / d[i]
        t_near, t_far = max(t_near, min(t1, t2)), min(t_far, max(t1, t2))
    if t_near > t_far or t_far < 0:
        return np.inf
    return max(t_near, 0.0)


def _sphere(o, d, c, *, radius) -> float:
    r = radius
    oc = o - c
    b = oc @ d
    disc = b * b - (oc @ oc - r * r)
    if disc < 0:
        return np.inf
    s = np.sqrt(disc)
    return _first_nonnegative(-b - s, -b + s)


def _cylinder(o, d, *, radius, half_length) -> float:
    """Finite cylinder along z: the side and the two caps. (In Python
    floats: the same IEEE arithmetic as numpy's scalars, several times
    cheaper per operation, and a proximity sensor casts at 100 Hz.)"""
    r, half = radius, half_length
    o0, o1, o2 = o.tolist()
    d0, d1, d2 = d.tolist()
    rr = r * r
    hits = []
    a = d0 ** 2 + d1 ** 2
    if a > 1e-12:
        b = o0 * d0 + o1 * d1
        c = o0 ** 2 + o1 ** 2 - rr
        disc = b * b - a * c
        if disc >= 0:
            s = math.sqrt(disc)
            for t in ((-b - s) / a, (-b + s) / a):
                if t >= 0 and abs(o2 + t * d2) <= half:
                    hits.append(t)
    if abs(d2) > 1e-12:
        for z in (-half, half):
            t = (z - o2) / d2
            p0, p1 = o0 + t * d0, o1 + t * d1
            if t >= 0 and p0 ** 2 + p1 ** 2 <= rr:
                hits.append(t)
    if o0 ** 2 + o1 ** 2 <= rr and abs(o2) <= half:
        return 0.0  # starts inside
    return min(hits) if hits else np.inf

"""Ray casts against primitive shapes, checked against hand-computed hits."""

import numpy as np
import pytest
from pydrake.geometry import Box, Capsule, Cylinder, Mesh, Sphere
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from isac_drake.sim.sensors.raycast import PosedShape, check_supported

X = np.array([1.0, 0.0, 0.0])


@pytest.mark.parametrize("shape, pose, origin, direction, expected", [
    (Box(0.2, 0.4, 0.6), RigidTransform([1.0, 0, 0]), [0, 0, 0], X, 0.9),
    (Box(0.2, 0.4, 0.6), RigidTransform([1.0, 0.5, 0]), [0, 0, 0], X, np.inf),   # passes beside
    (Sphere(0.1), RigidTransform([0.5, 0.06, 0]), [0, 0, 0], X, 0.5 - np.sqrt(0.01 - 0.0036)),
    (Cylinder(0.02, 0.8), RigidTransform([0.52, 0, 1.0]), [0.4, 0, 1.03], X, 0.1),
    (Cylinder(0.02, 0.8), RigidTransform([0.52, 0, 1.0]), [0.4, 0, 1.5], X, np.inf),  # above its top
    # lying on its side (axis along y): the beam meets the curved side head-on
    (Cylinder(0.05, 1.0), RigidTransform(RotationMatrix.MakeXRotation(np.pi / 2), [1.0, 0, 0]),
     [0, 0, 0], X, 0.95),
    (Capsule(0.05, 0.2), RigidTransform([0, 0, 1.0]), [0, 0, 0], np.array([0, 0, 1.0]),
     1.0 - 0.1 - 0.05),
    (Box(0.2, 0.2, 0.2), RigidTransform([1.0, 0, 0]), [0, 0, 0], -X, np.inf),  # behind the ray
    (Box(0.2, 0.2, 0.2), RigidTransform([0.0, 0, 0]), [0, 0, 0], X, 0.0),  # starts inside
])
def test_ray_distance(shape, pose, origin, direction, expected):
    distance = PosedShape(shape, pose).distance(np.array(origin, float), direction)
    assert distance == pytest.approx(expected)


def test_unsupported_shapes_are_refused_by_name():
    with pytest.raises(ValueError, match="my_mesh"):
        check_supported(Mesh("whatever.obj"), "my_mesh")


@pytest.mark.parametrize("shape", [Box(0.2, 0.4, 0.6), Sphere(0.1), Cylinder(0.02, 0.8),
                                   Capsule(0.05, 0.2)], ids=lambda s: type(s).__name__)
def test_a_shape_out_of_reach_is_met_by_no_ray_within_reach(shape):
    """out_of_reach is a lower bound of the distance: when it says no, every
    ray from those origins meets the shape beyond the reach or never; and it
    says no for most origins far away (it is worth asking)."""
    rng = np.random.default_rng(5)
    reach, said_out = 0.15, 0
    for _ in range(400):
        pose = RigidTransform(RotationMatrix(RollPitchYaw(rng.uniform(-np.pi, np.pi, 3))),
                              rng.uniform(-0.6, 0.6, 3))
        posed = PosedShape(shape, pose)
        origins = rng.uniform(-0.8, 0.8, (3, 2))
        if not posed.out_of_reach(origins, reach):
            continue
        said_out += 1
        for k in range(2):
            for _ in range(20):
                d = rng.normal(size=3)
                assert posed.distance(origins[:, k], d / np.linalg.norm(d)) > reach
    assert said_out > 100
    # an origin on the surface is never out of reach
    on_surface = np.array(PosedShape(shape, RigidTransform()).distance(
        np.array([0.0, 0, -2.0]), np.array([0.0, 0, 1.0])))
    assert not PosedShape(shape, RigidTransform()).out_of_reach(
        np.array([[0.0], [0.0], [-2.0 + float(on_surface)]]), 1e-6)

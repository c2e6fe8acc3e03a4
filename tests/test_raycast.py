"""Ray casts against primitive shapes, checked against hand-computed hits."""

import numpy as np
import pytest
from pydrake.geometry import Box, Capsule, Cylinder, Mesh, Sphere
from pydrake.math import RigidTransform, RotationMatrix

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

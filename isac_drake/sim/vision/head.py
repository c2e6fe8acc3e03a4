"""ISAC's pan-tilt head: the model (models/isac_head.sdf, its own model
instance welded to the torso, so the arm's state and controller are
unchanged), its forward kinematics and where to point it.

Angles: pan about the torso's +z (positive turns the camera to the left,
towards +y); tilt about the pan stage's +y (positive looks down). At
(0, 0) the camera looks along +x, level. Both joints are PD-driven in the
plant (`<drake:controller_gains>`): connect
`plant.get_desired_state_input_port(head)` to [q_pan, q_tilt, v_pan, v_tilt].
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from isac_drake.sim.robot import add_model

HEAD_JOINTS = ("head_pan", "head_tilt")
CAMERA_FRAME = "head_camera"
# Dimensions in the torso frame (= world), as scripts/generate_models.py
# writes them (tests/test_perception.py checks they agree).
PAN_AXIS_XY = (-0.08, 0.0)
PAN_Z = 1.40
TILT_Z = 1.48
CAMERA_X = 0.071  # the optical centre on the tilt stage's +x axis
# The PTU's position resolution (PTU-E46-17: 3.086 arc-min per step): the
# angles a robot knows its head at.
ENCODER_STEP_RAD = np.radians(0.0514)
# The tilt stage's axes (x forward, y left, z up) to the camera's (Drake:
# +z out of the lens, +x right, +y down in the image).
_R_TC = RotationMatrix(np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]))


def add_head(plant: MultibodyPlant, isac_instance: ModelInstanceIndex) -> ModelInstanceIndex:
    """Adds the head (before plant.Finalize()) welded to ISAC's torso frame."""
    head = add_model(plant, "isac_head.sdf")
    plant.WeldFrames(plant.GetFrameByName("torso", isac_instance),
                     plant.GetFrameByName("neck", head))
    return head


def camera_pose(pan: float, tilt: float) -> RigidTransform:
    """X_WC of the head camera from the two joint angles (the torso welded
    at the world origin, as robot.add_isac does)."""
    X_WP = RigidTransform(RotationMatrix.MakeZRotation(pan), [*PAN_AXIS_XY, PAN_Z])
    X_PT = RigidTransform(RotationMatrix.MakeYRotation(tilt), [0.0, 0.0, TILT_Z - PAN_Z])
    return X_WP @ X_PT @ RigidTransform(_R_TC, [CAMERA_X, 0.0, 0.0])


def encoder_angles(q) -> np.ndarray:
    """Joint angles as the PTU reports them (whole steps)."""
    return np.round(np.asarray(q, float) / ENCODER_STEP_RAD) * ENCODER_STEP_RAD


def gaze_angles(point_W) -> tuple[float, float]:
    """(pan, tilt) that put `point_W` at the image centre. Exact: the optical
    axis lies along the tilt stage's x axis, which passes through the point
    where the pan and tilt axes meet."""
    d = np.asarray(point_W, float) - np.array([*PAN_AXIS_XY, TILT_Z])
    return float(np.arctan2(d[1], d[0])), float(np.arctan2(-d[2], np.hypot(d[0], d[1])))

"""The pole: where it stands and how it leans (issue 27: a misalignment that
is physical and hidden from the robot).

The pole stands in a holder: its bottom end, the base, sits POLE_LENGTH / 2
below pole.position (the pole's centre when upright; the grasp point too,
at grasp_height 1.0), and it leans about the base by pole.lean_deg =
[roll, pitch], given in the approach frame (x: the approach, world +x from
the robot to the pole; y across it; z up). The sign convention says what a
hand meets: a lean of +a is the misalignment an upright hand has with it,
as if the hand were rolled (pitched) by +a at an upright pole:

* roll, about the approach direction: the paper's wrist-roll categories.
  +roll: the pole's top tilts towards +y.
* pitch, about the horizontal axis across the approach: +pitch: the top
  leans towards the robot (-x).

So the pole's axis is turned by RollPitchYaw(-roll, -pitch, 0), and a hand
at R_WH is misaligned with it by the roll, pitch and yaw of R_WP^T R_WH
(`misalignment_deg`). The grasp point, where the axis crosses grasp_height,
moves with the lean: by (grasp_height - base height) tan(lean) sideways.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from isac_drake.sim.robot import POLE_LENGTH

LEAN_LIMIT_DEG = 20.0  # the wrist rolls the reach map checks (reachability.ROLLS_DEG)


def lean_rotation(lean_deg) -> RotationMatrix:
    """R_WP of a pole leaning by lean_deg [roll, pitch] (module docstring)."""
    roll, pitch = np.radians(np.asarray(lean_deg, dtype=float))
    return RotationMatrix(RollPitchYaw(-roll, -pitch, 0.0))


# Both below add the lean's displacement to the upright pose, so that an
# upright pole stands exactly where pole.position says (bit for bit as before).
_HALF = np.array([0.0, 0.0, POLE_LENGTH / 2])
_UP = np.array([0.0, 0.0, 1.0])


def pole_pose(pole) -> RigidTransform:
    """X_WP of the pole's link (its centre, axis z), leaning about its base
    (pole: a scenario's PoleConfig)."""
    R = lean_rotation(pole.lean_deg)
    return RigidTransform(R, np.asarray(pole.position, dtype=float) + (R.multiply(_HALF) - _HALF))


def grasp_point(pole, lean_deg=None) -> np.ndarray:
    """Where the pole's axis crosses pole.grasp_height [x y z] (lean_deg:
    another lean than the pole's own)."""
    axis = lean_rotation(pole.lean_deg if lean_deg is None else lean_deg).col(2)
    centre = np.asarray(pole.position, dtype=float)
    above_base = float(pole.grasp_height) - (centre[2] - POLE_LENGTH / 2)
    grasp = centre + _UP * (float(pole.grasp_height) - centre[2])
    return grasp + (axis / axis[2] - _UP) * above_base


def misalignment_deg(R_WH: RotationMatrix, lean_deg) -> np.ndarray:
    """[roll, pitch, yaw] of a hand at R_WH relative to a pole leaning by
    lean_deg [deg]: 0 when the hand is aligned with the pole's axis."""
    R = lean_rotation(lean_deg).inverse().multiply(R_WH)
    return np.degrees(RollPitchYaw(R).vector())


def lean_from_slope(slope) -> tuple[float, float]:
    """The lean [roll, pitch] (deg) of an axis of slope (dx/dz, dy/dz), as the
    camera's fit gives it (vision.pole_finder): the inverse of lean_rotation's axis."""
    sx, sy = (float(v) for v in slope)  # axis (-sin p cos r, sin r, cos p cos r) / its z
    pitch = np.arctan(-sx)
    return float(np.degrees(np.arctan(sy * np.cos(pitch)))), float(np.degrees(pitch))

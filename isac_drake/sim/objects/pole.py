"""The pole, the paper's object: a vertical cylinder 2 cm in radius and 0.8
m long (models/pole.sdf), where it stands and how it leans (a misalignment
that is physical and hidden from the robot). The kind's dimensions live
here and nowhere else; `PoleKind` is what the rest of the simulation asks
(sim/objects/__init__.py).

The pole stands in a holder and leans about its bottom end (the base) by
pole.lean_deg = [roll, pitch], given in the approach frame (x: the approach,
world +x from the robot to the pole; y across it; z up). pole.position says
where the grasp point is: the pole's axis crosses the grasp height at its x,
y (and, upright, the pole's centre is there at its z); the holder stands
where the lean puts the base, (grasp height - base height) tan(lean) away.
So a pole drawn anywhere in the region keeps its grasp point in reach, and
where the pole is seen says nothing of how it leans (with the holder fixed
instead, a lean of 20 deg moves the grasp point 15 cm: a small region of
holders would tie the grasp point's place to the lean, a cue no real
set-up offers). The sign convention says what a hand meets: a lean of +a is
the misalignment an upright hand has with it, as if the hand were rolled
(pitched) by +a at an upright pole:

* roll, about the approach direction: the paper's wrist-roll categories.
  +roll: the pole's top tilts towards +y.
* pitch, about the horizontal axis across the approach: +pitch: the top
  leans towards the robot (-x).

So the pole's axis is turned by RollPitchYaw(-roll, -pitch, 0), and a hand
at R_WH is misaligned with it by the roll, pitch and yaw of R_WP^T R_WH
(`misalignment_deg`).
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from isac_drake.sim import robot
from isac_drake.sim.configs import Pole
from isac_drake.sim.vision.pole_finder import PoleFit, find_pole

RADIUS_M = 0.02
LENGTH_M = 0.8  # its link frame at the centre, axis z
MODEL_FILE = "pole.sdf"
BODY = "pole"
LEAN_LIMIT_DEG = 20.0  # the wrist rolls the reach map checks (reachability.ROLLS_DEG)


def lean_rotation(lean_deg) -> RotationMatrix:
    """R_WP of a pole leaning by lean_deg [roll, pitch] (module docstring)."""
    roll, pitch = np.radians(np.asarray(lean_deg, dtype=float))
    return RotationMatrix(RollPitchYaw(-roll, -pitch, 0.0))


def base_point(pole) -> np.ndarray:
    """Where the holder stands: the pole's bottom end [x y z] (upright, half
    its length below pole.position)."""
    axis = lean_rotation(pole.lean_deg).col(2)
    base_z = float(pole.position[2]) - LENGTH_M / 2
    return grasp_point(pole) - axis * (float(pole.grasp_height) - base_z) / axis[2]


def pole_pose(pole) -> RigidTransform:
    """X_WP of the pole's link (its centre, axis z), leaning about its base
    (pole: a scenario's Pole); upright, exactly at pole.position."""
    if tuple(pole.lean_deg) == (0.0, 0.0):
        return RigidTransform(np.asarray(pole.position, dtype=float))
    R = lean_rotation(pole.lean_deg)
    return RigidTransform(R, base_point(pole) + R.col(2) * LENGTH_M / 2)


def grasp_point(pole) -> np.ndarray:
    """Where the pole's axis crosses pole.grasp_height [x y z], whatever its lean."""
    return np.array([float(pole.position[0]), float(pole.position[1]),
                     float(pole.grasp_height)])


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


class PoleKind:
    """The pole as the simulation asks an object kind (sim/objects/__init__.py):
    its model, its pose, its grasp point, its symmetry, the hand's
    misalignment with it and what the camera fits of it."""

    name = "pole"
    model_file = MODEL_FILE
    body = BODY
    symmetry_deg = None  # a cylinder looks the same at every turn about its axis
    turn_deg = 0.0
    reach_turns_deg = (0.0,)  # the hand never needs to orbit a cylinder
    radius_m = RADIUS_M
    lean_limit_deg = LEAN_LIMIT_DEG

    def __init__(self, config: Pole):
        self.config = config

    @property
    def size(self) -> str:
        """Its size in words (a trial file's pole/size)."""
        return f"{1e3 * self.radius_m:g} mm radius"

    @property
    def model_text(self) -> str:
        """models/<model_file>'s text."""
        return robot.model_text(self.model_file)

    @property
    def lean_deg(self) -> tuple[float, float]:
        return float(self.config.lean_deg[0]), float(self.config.lean_deg[1])

    def drawn(self, rng) -> Pole:
        """Its config as a trial stands it: the pole has nothing to draw."""
        return self.config

    def pose(self) -> RigidTransform:
        """X_WO of the model's link."""
        return pole_pose(self.config)

    def grasp_point(self) -> np.ndarray:
        return grasp_point(self.config)

    def near_face_m(self) -> float:
        """How far in front of the axis, along the approach, the palm meets
        the object: the pole's radius."""
        return RADIUS_M

    def misalignment_deg(self, R_WH: RotationMatrix) -> np.ndarray:
        return misalignment_deg(R_WH, self.config.lean_deg)

    def camera_fit(self, depth: np.ndarray, intrinsics, X_WC: np.ndarray, *, height: float,
                   slope_guess=None) -> PoleFit | None:
        """The camera's fit of the pole in one depth image (vision.pole_finder),
        its axis at the known radius."""
        return find_pole(depth, intrinsics, X_WC, radius_prior=RADIUS_M, height=height,
                         slope_guess=slope_guess)

    @staticmethod
    def lean_from_slope(slope) -> tuple[float, float]:
        """The lean [roll, pitch] of the camera's fitted axis slope."""
        return lean_from_slope(slope)

    def problems(self) -> list[str]:
        """What is wrong with the pole's scenario settings (with the key's path)."""
        return standing_problems(self.config, lean_limit_deg=LEAN_LIMIT_DEG)


def standing_problems(config, *, lean_limit_deg: float) -> list[str]:
    """What is wrong with the fields every standing object has
    (sim/configs.StandingObject): its position and its lean."""
    problems = []
    if len(config.position) != 3:
        problems.append("object.position must have 3 numbers (x, y, z)")
    lean = config.lean_deg
    if len(lean) != 2 or max(map(abs, lean)) > lean_limit_deg:
        problems.append(f"object.lean_deg must be [roll, pitch] within "
                        f"+/-{lean_limit_deg:g} deg (the wrist rolls the reach map "
                        f"checks), not {list(lean)}")
    return problems

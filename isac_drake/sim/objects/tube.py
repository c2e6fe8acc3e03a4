"""The square tube: a steel square hollow section of a stock size, standing
as the pole stands (in a holder, leaning about its base by object.lean_deg,
sim/objects/pole.py's convention) and turned about its own axis by
object.turn_deg. The kind's dimensions live here and nowhere else.

The sizes are EN 10219-2's cold-formed square hollow sections (EN
10219-2:2019, Annex B, as mill catalogues list them, e.g. Ruukki's TP
1.2.1). The standard lets a corner's outer radius lie between 1.6 and 2.4
times the wall for walls up to 6 mm (its Table 2); its section properties
take 2 x the wall, and so does this model. Mass per metre: the standard's
area formula at 7850 kg/m^3. The tube is welded to the world, so its mass
moves nothing; it is there for the model's honesty.

The turn: +a is the yaw an unturned hand has with the tube (as +lean is the
roll an upright hand has with the pole). A square looks the same every 90
deg, so the hand's yaw relative to it is wrapped to [-45, 45) deg
(`misalignment_deg`), and a scenario's turn lies within +/-45 deg.

The model: its outer surface is what a hand touches, a square with rounded
corners, built of two crossed boxes and four corner cylinders (rigid
hydroelastic primitives, exact; a pad across a corner's tangent line meets
both a box and a cylinder over a sliver). Its bore is not modelled: the
hand cannot reach it, and the head camera sees the tube's side, its top
end 0.4 m above the grasp.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from isac_drake.sim.configs import Tube
# The tube stands in the pole's holder: its length, base and grasp point are the pole's.
from isac_drake.sim.objects.pole import (
    LENGTH_M, base_point, grasp_point, lean_from_slope, lean_rotation, standing_problems)
from isac_drake.sim.robot import hand_opening
from isac_drake.sim.vision.pole_finder import PoleFit
from isac_drake.sim.vision.tube_finder import TubeSection, find_tube

# side x wall [m] of the stock sizes this model offers (EN 10219-2:2019 Annex B)
STOCK = {"20x20x2": (0.020, 0.002), "25x25x2": (0.025, 0.002), "30x30x2": (0.030, 0.002),
         "40x40x2": (0.040, 0.002), "50x50x2": (0.050, 0.002)}
CORNER_PER_WALL = 2.0  # EN 10219-2's outer corner radius for section properties
STEEL_DENSITY = 7850.0  # [kg/m^3], the standard's
BODY = "tube"
SYMMETRY_DEG = 90.0
TURN_LIMIT_DEG = SYMMETRY_DEG / 2
LEAN_LIMIT_DEG = 20.0  # the wrist rolls the reach map checks, as for the pole
MU = (0.6, 0.5)  # the pole's friction: the same pads on a smooth metal surface


def section(stock: str) -> tuple[float, float, float]:
    """(side, wall, outer corner radius) [m] of a stock size."""
    side, wall = STOCK[stock]
    return side, wall, CORNER_PER_WALL * wall


def area_m2(stock: str) -> float:
    """The section's area (EN 10219-2: 4t(b - t) less the corners' (4 - pi)(ro^2 - ri^2))."""
    side, wall, ro = section(stock)
    ri = ro - wall
    return 4 * wall * (side - wall) - (4 - math.pi) * (ro ** 2 - ri ** 2)


def half_extent_m(stock: str, turn_deg: float) -> float:
    """How far the tube's surface reaches from its axis along a direction at
    turn_deg to a face's normal: half the side at 0, the corner at 45 deg."""
    side, _, r = section(stock)
    a = math.radians(turn_deg)
    return (side / 2 - r) * (abs(math.cos(a)) + abs(math.sin(a))) + r


def tube_rotation(lean_deg, turn_deg: float) -> RotationMatrix:
    """R_WT of a tube leaning by lean_deg [roll, pitch] and turned by turn_deg:
    the lean times the turn about its own axis."""
    return lean_rotation(lean_deg).multiply(RotationMatrix.MakeZRotation(-math.radians(turn_deg)))


def wrap_turn_deg(yaw_deg: float) -> float:
    """A yaw relative to the tube, wrapped to its symmetry: [-45, 45) deg."""
    return (float(yaw_deg) + TURN_LIMIT_DEG) % SYMMETRY_DEG - TURN_LIMIT_DEG


def model_text(stock: str) -> str:
    """The tube's SDFormat model (module docstring)."""
    side, _, r = section(stock)
    mass = STEEL_DENSITY * area_m2(stock) * LENGTH_M
    ixx = mass * (LENGTH_M ** 2 / 12 + side ** 2 / 6)
    izz = mass * side ** 2 / 3
    inner = side - 2 * r
    pieces = [("face_x", f"<box><size>{side:g} {inner:g} {LENGTH_M:g}</size></box>", 0.0, 0.0),
              ("face_y", f"<box><size>{inner:g} {side:g} {LENGTH_M:g}</size></box>", 0.0, 0.0)]
    pieces += [(f"corner_{k}", f"<cylinder><radius>{r:g}</radius><length>{LENGTH_M:g}"
                f"</length></cylinder>", sx * (side / 2 - r), sy * (side / 2 - r))
               for k, (sx, sy) in enumerate([(1, 1), (-1, 1), (-1, -1), (1, -1)])]
    geometry = "\n".join(_piece(name, shape, x, y, r) for name, shape, x, y in pieces)
    return f"""<?xml version="1.0"?>
<sdf version="1.9">
  <model name="{BODY}">
    <link name="{BODY}">
      <inertial><mass>{mass:.6g}</mass>
        <inertia><ixx>{ixx:.6g}</ixx><iyy>{ixx:.6g}</iyy><izz>{izz:.6g}</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
{geometry}
    </link>
  </model>
</sdf>
"""


def _piece(name: str, shape: str, x: float, y: float, corner: float) -> str:
    pose = f"<pose>{x:g} {y:g} 0 0 0 0</pose>"
    return f"""      <visual name="{name}">{pose}<geometry>{shape}</geometry>
        <material><diffuse>0.6 0.62 0.65 1</diffuse></material></visual>
      <collision name="{name}">{pose}<geometry>{shape}</geometry>
        <drake:proximity_properties>
          <drake:mu_static>{MU[0]}</drake:mu_static><drake:mu_dynamic>{MU[1]}</drake:mu_dynamic>
          <drake:rigid_hydroelastic/>
          <drake:mesh_resolution_hint>{corner / 2:g}</drake:mesh_resolution_hint>
        </drake:proximity_properties>
      </collision>"""


class TubeKind:
    """The tube as the simulation asks an object kind (sim/objects/__init__.py)."""

    body = BODY
    symmetry_deg = SYMMETRY_DEG
    lean_limit_deg = LEAN_LIMIT_DEG
    # The reach check asks what the motions ask: no reach orbits yet, and the
    # arm cannot orbit +/-45 deg across the region (scripts/reach_map.py --turns).
    reach_turns_deg = (0.0,)
    name = "tube"

    def __init__(self, config: Tube):
        self.config = config

    @property
    def model_text(self) -> str:
        return model_text(self.config.stock)

    @property
    def size(self) -> str:
        """Its stock size (a trial file's pole/size)."""
        return self.config.stock

    @property
    def radius_m(self) -> float:
        """Half the side: the radius the camera's fit takes (camera_fit)."""
        return STOCK[self.config.stock][0] / 2

    @property
    def lean_deg(self) -> tuple[float, float]:
        return float(self.config.lean_deg[0]), float(self.config.lean_deg[1])

    def drawn(self, rng: np.random.Generator) -> Tube:
        """Its config as a trial stands it: with turn_drawn, the turn drawn
        from rng, uniform over the symmetry (and turn_drawn off, so that the
        trial's own scenario stands it again at that turn)."""
        if not self.config.turn_drawn:
            return self.config
        turn = float(rng.uniform(-TURN_LIMIT_DEG, TURN_LIMIT_DEG))
        return dataclasses.replace(self.config, turn_deg=turn, turn_drawn=False)

    @property
    def turn_deg(self) -> float:
        return float(self.config.turn_deg)

    def pose(self) -> RigidTransform:
        """X_WT of the model's link: in the pole's holder, leaning about its
        base as the pole does (sim/objects/pole.py); the turn leaves the axis
        where the lean puts it."""
        R = tube_rotation(self.lean_deg, self.turn_deg)
        return RigidTransform(R, base_point(self.config) + R.col(2) * LENGTH_M / 2)

    def grasp_point(self) -> np.ndarray:
        """Where the tube's axis crosses object.grasp_height [x y z]."""
        return grasp_point(self.config)

    def near_face_m(self) -> float:
        """How far in front of the axis the palm may meet the tube: its
        corner's reach, so that a pre-grasp clears it at any turn (the robot
        does not know the turn)."""
        return half_extent_m(self.config.stock, TURN_LIMIT_DEG)

    def misalignment_deg(self, R_WH: RotationMatrix) -> np.ndarray:
        """[roll, pitch, yaw] of a hand at R_WH relative to the tube, the yaw
        wrapped to its symmetry."""
        R = tube_rotation(self.lean_deg, self.turn_deg).inverse().multiply(R_WH)
        roll, pitch, yaw = np.degrees(RollPitchYaw(R).vector())
        return np.array([roll, pitch, wrap_turn_deg(yaw)])

    def camera_fit(self, depth: np.ndarray, intrinsics, X_WC: np.ndarray, *, height: float,
                   slope_guess=None) -> PoleFit | None:
        """The camera's fit of the tube: its axis, its lean and its turn
        (vision.tube_finder)."""
        side, _, corner = section(self.config.stock)
        shape = TubeSection(side=side, corner=corner, lean_from_slope=lean_from_slope,
                            rotation=lambda r, p, t: tube_rotation([r, p], t).matrix())
        return find_tube(depth, intrinsics, X_WC, section=shape, height=height,
                         slope_guess=slope_guess)

    @staticmethod
    def lean_from_slope(slope) -> tuple[float, float]:
        return lean_from_slope(slope)

    def problems(self) -> list[str]:
        """What is wrong with the tube's scenario settings (with the key's path)."""
        config = self.config
        problems = standing_problems(config, lean_limit_deg=LEAN_LIMIT_DEG)
        if config.stock not in STOCK:
            return problems + [f"object.stock must be one of {', '.join(STOCK)}, "
                               f"not {config.stock!r}"]
        if config.turn_drawn and config.turn_deg != 0.0:
            problems.append(f"object.turn_deg is {config.turn_deg:g} but object.turn_drawn "
                            "draws the turn: give one of them")
        if not -TURN_LIMIT_DEG <= config.turn_deg < TURN_LIMIT_DEG:
            problems.append(f"object.turn_deg must lie within the square's symmetry, "
                            f"[-45, 45) deg, not {config.turn_deg:g}")
        side = STOCK[config.stock][0]
        hand = hand_opening()
        if side >= min(hand.channel_width_m, hand.finger_reach_m):
            problems.append(
                f"object.stock {config.stock}: the hand cannot close around a {1e3 * side:g} "
                f"mm side (its palm's channel is {1e3 * hand.channel_width_m:.0f} mm wide, "
                f"its fingertips reach {1e3 * hand.finger_reach_m:.0f} mm past the palm)")
        return problems

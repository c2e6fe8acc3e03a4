"""Where the pole is, as the robot's head tells it: fixation.

Two locators share one output layout (PoleEstimateVector) and one set of
ports, so the station wires either:
Both are given the object's kind (sim/objects): what the camera fits of
it, where it stands; vision knows no object's dimensions.
- CameraPoleLocator: the head's depth camera (head_camera.py: its noise,
  dropout and per-trial calibration error, depth scale and pose on the head)
  and the pixel-based fit (pole_finder.py); it turns the head until the
  pole is centred. scenario.perception: !CameraPerception.
- ScenePoleLocator: the true position plus gaussian noise (fast).
  scenario.perception: !ScenePerception.
`add_perception` adds either, wired, except its `motor_state` input (the
station exports it: the command source's motor state).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.containers import namedview
from pydrake.common.value import AbstractValue
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.sensors import CameraInfo, ImageDepth32F

from isac_drake.data.motor import MotorState
from isac_drake.sim.configs import Scenario
from isac_drake.sim.state_groups import StateGroups
from isac_drake.sim.vision.head import camera_pose, encoder_angles, gaze_angles
from isac_drake.sim.vision.head_camera import (
    PERFECT,
    camera_info,
    draw_calibration,
    intrinsics,
)
from isac_drake.sim.vision.depth_noise import depth_corruption
from isac_drake.sim.vision.pole_finder import PoleFit
from isac_drake.sim.vision.render_scene import HeadDepthCamera
from isac_drake.sim.vision.self_filter import self_filtered

# The `pole_estimate` port: x, y [m, world] of the pole's axis and its
# radius [m]; found 1.0 once an estimate exists (before: x, y hold the
# region's centre, radius 0); frames: camera frames fused (0 for the scene).
# lean_roll, lean_pitch [deg]: the camera's fit of the pole's lean (sim/objects/pole.py;
# 0 from the scene locator, which takes the pole as upright). turn [deg]: the
# camera's fit of an object's turn about its axis (a tube's; 0 for the pole and
# from the scene locator).
PoleEstimateVector = namedview("PoleEstimateVector",
                               ["x", "y", "radius", "found", "frames", "lean_roll", "lean_pitch",
                                "turn"])
_ESTIMATE_SIZE = len(PoleEstimateVector.get_fields())

# The head is still enough for a frame below this speed (a frame's pose
# comes from the encoders at the frame's instant).
STILL_RAD_S = 0.05

# What the locator has fused so far (weights: points fitted).
_Track = namedview("CameraLocatorTrack", [
    "taken",  # frames rendered: the noise generator's stream index
    "w", "wx", "wy", "wr", "wrms2", "wsx", "wsy",  # weighted sums of the fits
    "wtc", "wts",  # ... of the turn as cos and sin of k turn (k: a turn of the symmetry)
    "pan", "tilt",  # the gaze commanded
])


def _declare_common_ports(system: LeafSystem) -> None:
    system.DeclareVectorInputPort("head_state", 4)
    system.DeclareVectorInputPort("motor_state", 1)


class CameraPoleLocator(LeafSystem):
    """Fixation with the head camera: while the motor state is FIXATION,
    takes a depth frame at scenario.camera.rate_hz whenever the head is
    still, fits the pole (kind.camera_fit: pole_finder.find_pole, axis fitted at the known
    radius), fuses the frames' fits and turns the head to centre the
    estimate at the grasp height. It starts gazing at the centre of
    scenario.object.region. Outside fixation the depth image is not read (the
    camera does not render) and estimate and gaze are held.

    Input ports:
        depth_image: ImageDepth32F from the head's camera (render_scene.HeadDepthCamera,
            an RgbdSensor's render; noiseless: the camera's noise is drawn
            here, depth_noise.depth_corruption).
        head_state: [pan, tilt, pan_dot, tilt_dot] (plant.get_state_output_port(head)).
        motor_state: [MotorState].
    Output ports:
        pole_estimate: PoleEstimateVector [x, y, radius, found, frames, lean_roll,
            lean_pitch] (the lean: the frames' slopes, fused as their positions are).
        head_desired_state: [pan, tilt, 0, 0] for plant.get_desired_state_input_port(head).

    The camera is not perfectly calibrated (head_camera.py has the sizes and
    their sources): once, at construction, a Calibration is drawn from the
    seed (head_camera.draw_calibration(seed, scenario.camera.calibration_scale),
    its own generator stream), `self.calibration`. Every frame's rendered
    depth is multiplied by its depth_scale before the per-pixel noise, and
    the image, rendered from the camera's true pose, is back-projected from
    the pose the robot believes: camera_pose(encoder angles) @ X_offset.
    calibration_scale 0: perfectly calibrated (bit for bit the uncalibrated
    model's numbers).

    The noise of frame k is drawn from np.random.default_rng([seed, k]); all
    state is in the Context (same seed, same calibration, same images, same
    estimate).
    """

    def __init__(self, scenario: Scenario, camera: CameraInfo, *, kind, seed: int):
        super().__init__()
        self._intrinsics = intrinsics(camera)
        self._grasp_height = float(scenario.object.grasp_height)
        self._kind = kind
        self._seed = int(seed)
        self.calibration = draw_calibration(
            self._seed, scenario.camera.calibration_scale,
            optical_roll_scale=scenario.camera.optical_roll_scale)
        self._corrupt = depth_corruption(
            scenario.camera.depth_noise, focal_px=self._intrinsics.fx,
            noise_scale=scenario.camera.noise_scale, depth_scale=self.calibration.depth_scale)
        self._depth = self.DeclareAbstractInputPort(
            "depth_image", AbstractValue.Make(ImageDepth32F()))
        self._robot_depth = self.DeclareAbstractInputPort(
            "robot_depth_image", AbstractValue.Make(ImageDepth32F()))
        _declare_common_ports(self)
        centre = np.array(scenario.object.region.center, float)
        pan, tilt = gaze_angles([*centre, self._grasp_height])
        estimate = PoleEstimateVector(np.zeros(_ESTIMATE_SIZE))
        estimate.x, estimate.y = centre
        track = _Track(np.zeros(len(_Track.get_fields())))
        track.pan, track.tilt = pan, tilt
        self._state = StateGroups(self, estimate=estimate, track=track)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / scenario.camera.rate_hz, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "pole_estimate", _ESTIMATE_SIZE,
            lambda c, out: out.SetFromVector(self._state.read(c).estimate[:]),
            prerequisites_of_calc=self._state.tickets("estimate"))
        self.DeclareVectorOutputPort(
            "head_desired_state", 4, self._calc_gaze,
            prerequisites_of_calc=self._state.tickets("track"))

    def _calc_gaze(self, context, output: BasicVector) -> None:
        track = self._state.read(context).track
        output.SetFromVector([track.pan, track.tilt, 0.0, 0.0])

    def _update(self, context, discrete_state) -> None:
        motor = self.GetInputPort("motor_state").Eval(context)[0]
        if round(motor) != MotorState.FIXATION:
            return
        head = self.GetInputPort("head_state").Eval(context)
        if np.max(np.abs(head[2:])) > STILL_RAD_S:
            return
        state = self._state.mutable(discrete_state)
        track, estimate = state.track, state.estimate
        fit = self._fit_frame(context, frame=int(track.taken), head_q=head[:2])
        track.taken += 1
        if fit is None:
            return
        track.w += fit.n_points
        track.wx += fit.n_points * fit.x
        track.wy += fit.n_points * fit.y
        track.wr += fit.n_points * fit.radius
        track.wrms2 += fit.n_points * fit.rms_m ** 2
        track.wsx += fit.n_points * fit.slope[0]
        track.wsy += fit.n_points * fit.slope[1]
        estimate.x, estimate.y = track.wx / track.w, track.wy / track.w
        estimate.lean_roll, estimate.lean_pitch = self._kind.lean_from_slope(
            (track.wsx / track.w, track.wsy / track.w))
        estimate.radius = track.wr / track.w
        if self._kind.symmetry_deg is not None:  # a mean that does not break at the wrap
            k = 360.0 / self._kind.symmetry_deg
            track.wtc += fit.n_points * np.cos(np.radians(k * fit.turn_deg))
            track.wts += fit.n_points * np.sin(np.radians(k * fit.turn_deg))
            estimate.turn = np.degrees(np.arctan2(track.wts, track.wtc)) / k
        estimate.found = 1.0
        estimate.frames += 1
        track.pan, track.tilt = gaze_angles([estimate.x, estimate.y, self._grasp_height])

    def _fit_frame(self, context, *, frame: int, head_q) -> PoleFit | None:
        image = self._depth.Eval(context).data
        rng = np.random.default_rng([self._seed, frame])
        calibration = self.calibration
        depth = self_filtered(self._corrupt(image, rng), self._robot_depth.Eval(context).data)
        X_WC = camera_pose(*encoder_angles(head_q)).GetAsMatrix4()
        if calibration is not PERFECT:
            X_WC = X_WC @ calibration.X_offset
        track = self._state.read(context).track
        guess = (track.wsx / track.w, track.wsy / track.w) if track.w > 0 else None
        return self._kind.camera_fit(depth, self._intrinsics, X_WC, height=self._grasp_height,
                                     slope_guess=guess)


class ScenePoleLocator(LeafSystem):
    """Fixation without a camera: the true pole position plus gaussian noise
    of scenario.perception.estimate_std_m per axis (drawn once, from
    `seed`, at construction); found from t = 0; gazes at it.

    Input ports:
        head_state: [pan, tilt, pan_dot, tilt_dot] (unused; the camera locator's ports).
        motor_state: [MotorState] (unused).
    Output ports:
        pole_estimate: PoleEstimateVector [x, y, kind.radius_m, 1, 0, 0, 0, 0] (upright,
            unturned).
        head_desired_state: [pan, tilt, 0, 0].
    """

    def __init__(self, scenario: Scenario, *, kind, seed: int):
        super().__init__()
        _declare_common_ports(self)
        rng = np.random.default_rng(seed)
        xy = kind.grasp_point()[:2] + rng.normal(0.0, scenario.perception.estimate_std_m, 2)
        estimate = PoleEstimateVector(np.array([*xy, kind.radius_m, 1.0, 0.0, 0.0, 0.0, 0.0]))
        pan, tilt = gaze_angles([*xy, scenario.object.grasp_height])
        self.DeclareVectorOutputPort("pole_estimate", _ESTIMATE_SIZE,
                                     lambda c, out: out.SetFromVector(estimate[:]),
                                     prerequisites_of_calc={self.nothing_ticket()})
        self.DeclareVectorOutputPort("head_desired_state", 4,
                                     lambda c, out: out.SetFromVector([pan, tilt, 0.0, 0.0]),
                                     prerequisites_of_calc={self.nothing_ticket()})


def add_perception(builder: DiagramBuilder, scenario: Scenario, *, plant: MultibodyPlant,
                   scene_graph: SceneGraph, head: ModelInstanceIndex, kind,
                   seed: int) -> LeafSystem:
    """Adds the locator "pole_locator" of scenario.perception (one that
    renders: with the head camera) and connects everything but its
    motor_state input. After plant.Finalize(). kind: the object's
    (sim/objects), whose true pose only the camera's renderer is told (the
    camera locator sees it in the depth images alone; the scene locator is
    the truth at the grasp point plus its noise)."""
    if scenario.perception.renders:
        camera = builder.AddNamedSystem("head_camera", HeadDepthCamera(plant, kind=kind))
        builder.Connect(plant.get_state_output_port(), camera.GetInputPort("station_state"))
        locator = builder.AddNamedSystem(
            "pole_locator", CameraPoleLocator(scenario, camera_info(), kind=kind, seed=seed))
        for port in ("depth_image", "robot_depth_image"):
            builder.Connect(camera.GetOutputPort(port), locator.GetInputPort(port))
    else:
        locator = builder.AddNamedSystem(
            "pole_locator", ScenePoleLocator(scenario, kind=kind, seed=seed))
    builder.Connect(plant.get_state_output_port(head), locator.GetInputPort("head_state"))
    builder.Connect(locator.GetOutputPort("head_desired_state"),
                    plant.get_desired_state_input_port(head))
    return locator

"""The head camera's renders, from one render scene per process.

Why not the head's RgbdSensor on the station's own SceneGraph (measured in
docs/benchmarks-history.md, "fast and wide", second pass): a SceneGraph with
a renderer moves every one of the renderer's geometries at every pose
update, that is at every plant step, though the camera renders only while
fixating; and every trial's new Context cloned a new VTK engine, whose first
render set its pipeline up again (~0.24 s a trial).

So the station's SceneGraph has no renderer. The RgbdSensor lives in a
small diagram of its own, built once per process and object model
(`render_scene(model_text, body)`): a kinematic copy of ISAC, its head and
the object on a free joint (a
MultibodyPlant never simulated, posed through Drake's
MultibodyPositionToGeometryPose) and a SceneGraph with the VTK renderer.
`HeadDepthCamera`, in the trial's diagram, poses it from the station's
state and the trial's object each time a frame is read: the same geometry at
the same poses, so the same images. The visual servo reads windows of the
same camera (`RenderScene.render_window`).
"""

from __future__ import annotations

import functools
import threading

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import ColorRenderCamera, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.rendering import MultibodyPositionToGeometryPose
from pydrake.systems.sensors import CameraInfo, ImageDepth32F

from isac_drake.sim.robot import add_isac, add_model_text
from isac_drake.sim.vision.head import add_head
from isac_drake.sim.vision.head_camera import add_head_camera, camera_info, depth_camera, render_core


class RenderScene:
    """ISAC, its head and a free object (its SDFormat model_text, its body
    `body`), for rendering only: the plant is never simulated;
    `render_into(q, output)` poses it (q: its positions) and copies the
    head camera's depth image into `output`."""

    def __init__(self, model_text: str, body: str):
        builder = DiagramBuilder()
        scene_graph = builder.AddNamedSystem("scene_graph", SceneGraph())
        plant = MultibodyPlant(0.0)
        plant.RegisterAsSourceForSceneGraph(scene_graph)
        self.isac = add_isac(plant, scene_graph).isac
        self.head = add_head(plant, self.isac)
        instance = add_model_text(plant, model_text)
        plant.Finalize()
        self.object_body = plant.GetBodyByName(body, instance)
        self.plant = plant  # MultibodyPositionToGeometryPose keeps no reference of its own
        poses = builder.AddNamedSystem("poses", MultibodyPositionToGeometryPose(plant))
        builder.Connect(poses.get_output_port(),
                        scene_graph.get_source_pose_port(plant.get_source_id()))
        builder.ExportInput(poses.get_input_port(), "positions")
        self._sensor = add_head_camera(builder, plant=plant, scene_graph=scene_graph,
                                       head=self.head)
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._sensor_context = self._sensor.GetMyContextFromRoot(self._context)
        self._scene_graph = scene_graph
        self._scene_graph_context = scene_graph.GetMyContextFromRoot(self._context)
        self._lock = threading.Lock()

    def render_window(self, q: np.ndarray, window) -> tuple[np.ndarray, np.ndarray]:
        """Poses the scene at q and renders the head camera's pixels in
        `window` (u0, v0, width, height): (colour (h, w, 4) uint8, depth
        (h, w) float32 [m], noiseless), the same pixels as the full image's
        (a pinhole camera with the principal point shifted: measured equal
        to the full render's crop but for a few edge pixels).

        The colour is aligned to the depth (same intrinsics and pose), as the
        RealSense SDK's rs2::align delivers it (the D435's colour imager sits
        15 mm beside the depth one, with its own lens). Why windows: a frame
        of 64 x 64 px renders in 1.5 ms against 16 ms for the whole image
        in colour and depth (measured), and a tracker reads a window around
        where it expects its target, as blob trackers do."""
        u0, v0, w, h = (int(a) for a in window)
        full = camera_info()
        info = CameraInfo(w, h, full.focal_x(), full.focal_y(), full.center_x() - u0,
                          full.center_y() - v0)
        core = render_core(info)
        frame, X_PC = self._sensor.default_parent_frame_id(), self._sensor.default_X_PB()
        with self._lock:
            self._diagram.get_input_port(0).FixValue(self._context, q)
            query = self._scene_graph.get_query_output_port().Eval(self._scene_graph_context)
            color = query.RenderColorImage(ColorRenderCamera(core), frame, X_PC)
            depth = query.RenderDepthImage(depth_camera(core), frame, X_PC)
        return np.array(color.data), np.array(depth.data)[..., 0]

    def render_color(self, q: np.ndarray) -> np.ndarray:
        """Poses the scene at q and renders the head camera's whole colour
        image: (HEIGHT, WIDTH, 3) uint8 RGB (a new array)."""
        with self._lock:
            self._diagram.get_input_port(0).FixValue(self._context, q)
            image = self._sensor.color_image_output_port().Eval(self._sensor_context)
            return np.array(image.data[..., :3])

    def render_into(self, q: np.ndarray, output: AbstractValue) -> None:
        """Poses the scene at q and copies the depth image into `output`."""
        with self._lock:
            self._diagram.get_input_port(0).FixValue(self._context, q)
            output.set_value(
                self._sensor.depth_image_32F_output_port().Eval(self._sensor_context))


@functools.cache
def render_scene(model_text: str, body: str) -> RenderScene:
    """This process's RenderScene of an object model (built on first use: a
    worker process sets VTK up once, not once a trial)."""
    return RenderScene(model_text, body)


class StationPoser:
    """The render scene's positions for a station's state: its ISAC and
    head positions, the trial's object at its pose (kind: sim/objects)."""

    def __init__(self, station_plant: MultibodyPlant, *, kind):
        scene = render_scene(kind.model_text, kind.body)
        self.scene = scene
        target = scene.plant
        context = target.CreateDefaultContext()
        # The object out of every view: the robot alone, as its self-filter
        # renders it (self_filter.py).
        target.SetFreeBodyPose(context, scene.object_body, RigidTransform([0.0, 0.0, -100.0]))
        self._q_alone = target.GetPositions(context).copy()
        target.SetFreeBodyPose(context, scene.object_body, kind.pose())
        self._q = target.GetPositions(context).copy()
        # Where each station position goes in the render plant's q.
        probe = np.arange(station_plant.num_positions(), dtype=float)
        src, dst = [], []
        for instance in (scene.isac, scene.head):
            name = target.GetModelInstanceName(instance)
            src.extend(station_plant.GetPositionsFromArray(
                station_plant.GetModelInstanceByName(name), probe).astype(int))
            n = target.num_positions(instance)
            slot = np.full(target.num_positions(), -1.0)
            target.SetPositionsInArray(instance, np.arange(n, dtype=float), slot)
            dst.extend(int(np.flatnonzero(slot == k)[0]) for k in range(n))
        self._src, self._dst = np.array(src), np.array(dst)
        self._nq = station_plant.num_positions()
        self.num_station_states = station_plant.num_multibody_states()

    def positions(self, station_state: np.ndarray, *, with_object: bool = True) -> np.ndarray:
        """The render plant's q for the station's state; with_object False:
        the robot alone (the object out of view)."""
        q = (self._q if with_object else self._q_alone).copy()
        q[self._dst] = station_state[:self._nq][self._src]
        return q


class HeadDepthCamera(LeafSystem):
    """The head's depth camera: the depth image of the render scene posed as
    the station is (StationPoser). Renders only when its output is
    evaluated.

    Input ports:
        station_state: the station plant's whole state [q; v].
    Output ports:
        depth_image: ImageDepth32F, noiseless (as RgbdSensor's
            depth_image_32f).
        robot_depth_image: ImageDepth32F, the robot alone at the same
            joint angles (what its self-filter renders: self_filter.py).
    """

    def __init__(self, station_plant: MultibodyPlant, *, kind):
        super().__init__()
        self._poser = StationPoser(station_plant, kind=kind)
        self._state = self.DeclareVectorInputPort(
            "station_state", station_plant.num_multibody_states())
        self.DeclareAbstractOutputPort(
            "depth_image", lambda: AbstractValue.Make(ImageDepth32F()), self._calc,
            prerequisites_of_calc={self._state.ticket()})
        self.DeclareAbstractOutputPort(
            "robot_depth_image", lambda: AbstractValue.Make(ImageDepth32F()), self._calc_robot,
            prerequisites_of_calc={self._state.ticket()})

    def _calc(self, context, output) -> None:
        self._poser.scene.render_into(self._poser.positions(self._state.Eval(context)), output)

    def _calc_robot(self, context, output) -> None:
        q = self._poser.positions(self._state.Eval(context), with_object=False)
        self._poser.scene.render_into(q, output)

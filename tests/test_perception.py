"""The head, its camera and the pole found in its pixels: the fit on a
synthetic image, the head's kinematics against the plant, gaze, rendered
fixation (few frames), the camera's calibration error, determinism and the
head's statics."""

from __future__ import annotations

import importlib.util
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from scipy.spatial.transform import Rotation

from isac_drake.data.motor import MotorState
from isac_drake.sim.objects import add_object, object_kind
from isac_drake.sim.objects.pole import RADIUS_M as POLE_RADIUS
from isac_drake.sim.robot import add_isac
from isac_drake.sim.scenario import Scenario, load_scenario, scenario_at, scenario_leaning
from isac_drake.sim.vision import head as head_mod
from isac_drake.sim.vision import head_camera
from isac_drake.sim.configs import IndependentDepthNoise
from isac_drake.sim.vision.depth_noise import independent_depth as corrupt_depth
from isac_drake.sim.vision.head import HEAD_JOINTS, add_head, camera_pose, gaze_angles
from isac_drake.sim.vision.head_camera import (
    PERFECT,
    camera_info,
    draw_calibration,
    intrinsics,
)
from isac_drake.sim.vision.perception import (
    CameraPoleLocator,
    PoleEstimateVector,
    ScenePoleLocator,
)
from isac_drake.sim.vision.pole_finder import Intrinsics, find_pole

ROOT = Path(__file__).resolve().parents[1]


def _script(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


bench = _script("bench_localization")


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return load_scenario()


@pytest.fixture(scope="module")
def perfect(scenario) -> Scenario:
    """The scenario with a perfectly calibrated camera."""
    return replace(scenario, camera=replace(scenario.camera, calibration_scale=0.0))


# -- the fit, on a synthetic image -------------------------------------------

def _ray_cast(K: Intrinsics, X_WC: RigidTransform, *, axis, radius, sphere) -> np.ndarray:
    """Depth image of a vertical cylinder (z 0.6-1.4) and a sphere (centre,
    radius) beside it; inf where a ray hits nothing."""
    v, u = np.mgrid[:K.height, :K.width]
    d_C = np.stack([(u - K.cx) / K.fx, (v - K.cy) / K.fy, np.ones(u.shape)], axis=-1)
    d = d_C @ X_WC.rotation().matrix().T  # world direction; depth = ray parameter
    p = X_WC.translation()
    depth = np.full(u.shape, np.inf)
    # cylinder: |p_xy + t d_xy - axis|^2 = r^2, nearest root
    o = p[:2] - np.asarray(axis)
    a = (d[..., :2] ** 2).sum(-1)
    b = 2 * (d[..., :2] * o).sum(-1)
    disc = b * b - 4 * a * (o @ o - radius ** 2)
    t = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
    z = p[2] + t * d[..., 2]
    hit = (disc > 0) & (t > 0) & (z > 0.6) & (z < 1.4)
    depth[hit] = t[hit]
    centre, r = np.asarray(sphere[0]), sphere[1]
    oc = p - centre
    b = 2 * (d * oc).sum(-1)
    disc = b * b - 4 * (d * d).sum(-1) * (oc @ oc - r * r)
    t = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * (d * d).sum(-1))
    hit = (disc > 0) & (t > 0) & (t < depth)
    depth[hit] = t[hit]
    return depth


@pytest.mark.parametrize("axis", [(0.45, -0.25), (0.38, -0.10), (0.50, -0.38)])
def test_fit_recovers_a_synthetic_cylinder(axis):
    info = camera_info()
    K = Intrinsics(info.width(), info.height(), info.focal_x(), info.focal_y(),
                   info.center_x(), info.center_y())
    X_WC = camera_pose(*gaze_angles([0.42, -0.22, 1.0]))
    # A "hand" beside the pole at one height must not pull the fit.
    depth = _ray_cast(K, X_WC, axis=axis, radius=0.02,
                      sphere=((axis[0] - 0.06, axis[1] + 0.02, 1.15), 0.05))
    fit = find_pole(depth, K, X_WC.GetAsMatrix4())
    assert fit is not None
    assert np.hypot(fit.x - axis[0], fit.y - axis[1]) < 2e-4 and abs(fit.radius - 0.02) < 2e-4
    noisy = corrupt_depth(depth, focal_px=K.fx, noise_scale=1.0, rng=np.random.default_rng(5))
    fit = find_pole(noisy, K, X_WC.GetAsMatrix4(), radius_prior=0.02)
    assert np.hypot(fit.x - axis[0], fit.y - axis[1]) < 1e-3  # axis at the known radius: 1 mm
    assert abs(fit.radius - 0.02) < 2.5e-3  # the free radius, biased short by noise
    assert fit.n_points > 500


def test_slices_fitted_at_once_find_each_least_squares_centre():
    """The height slices' fixed-radius circles, fitted together by
    Gauss-Newton, are each slice's own least-squares optimum (scipy's,
    converged tight), also on a third of a circle and with outliers."""
    from scipy import optimize
    from isac_drake.sim.vision.pole_finder import circle_centres, kasa_fit, kasa_fits

    rng = np.random.default_rng(3)
    groups, truth = [], []
    for k, arc in enumerate((np.pi, 2 * np.pi / 3, 2 * np.pi)):
        c, n = rng.uniform(-0.5, 0.5, 2), 60 + 40 * k
        a = rng.uniform(0, arc, n) + rng.uniform(0, 6)
        xy = c + POLE_RADIUS * np.column_stack([np.cos(a), np.sin(a)])
        xy += rng.normal(0, 0.001, xy.shape)
        xy[:3] += 0.01  # a few points off the surface
        groups.append(xy)
        truth.append(optimize.least_squares(
            lambda p: np.hypot(*(xy - p).T) - POLE_RADIUS, kasa_fit(xy)[0],
            xtol=1e-15, ftol=1e-15, gtol=1e-15).x)
    xy = np.concatenate(groups)
    labels = np.repeat(np.arange(3), [len(g) for g in groups])
    centres = circle_centres(xy, labels, 3, radius=POLE_RADIUS)
    np.testing.assert_allclose(centres, truth, atol=1e-9)
    # and the algebraic fits together are the one-at-a-time ones (normal equations)
    c, r = kasa_fits(xy, labels, 3)
    for k, g in enumerate(groups):
        ck, rk = kasa_fit(g)
        np.testing.assert_allclose(c[k], ck, atol=1e-9)
        assert r[k] == pytest.approx(rk, abs=1e-9)


def test_no_pole_in_an_empty_or_flat_image():
    K = intrinsics(camera_info())
    X_WC = camera_pose(0.0, 0.5).GetAsMatrix4()
    assert find_pole(np.full((K.height, K.width), np.inf), K, X_WC) is None
    assert find_pole(np.full((K.height, K.width), 0.8), K, X_WC) is None  # a wall


# -- the head ------------------------------------------------------------------

def _plant_with_head(builder=None):
    """ISAC (no pole) and its head in a finalized plant, in `builder` if given."""
    plant, _ = AddMultibodyPlant(Scenario().plant_config, builder or DiagramBuilder())
    handles = add_isac(plant, None)
    head = add_head(plant, handles.isac)
    plant.Finalize()
    return plant, handles, head


def test_head_constants_match_the_generated_model():
    gen = _script("generate_models")
    assert head_mod.PAN_AXIS_XY == gen.NECK_BASE[:2]
    assert (head_mod.PAN_Z, head_mod.TILT_Z) == (gen.PAN_Z, gen.TILT_Z)
    assert head_mod.CAMERA_X == gen.CAMERA_X
    assert HEAD_JOINTS == tuple(j[0] for j in gen.HEAD_JOINTS)


def test_camera_pose_is_the_plants_head_camera_frame():
    plant, handles, head = _plant_with_head()
    assert plant.num_positions(handles.isac) == 9  # the arm's state is unchanged
    assert plant.num_positions(head) == 2
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName("head_camera", head)
    for pan, tilt in [(0.0, 0.0), (-0.4, 0.7), (0.3, -0.2), (1.2, 1.0)]:
        plant.SetPositions(context, head, [pan, tilt])
        X = frame.CalcPoseInWorld(context)
        assert np.allclose(X.GetAsMatrix4(), camera_pose(pan, tilt).GetAsMatrix4(), atol=1e-12)
    # (0, 0): level, looking along +x; image +x is the robot's right (-y), +y down.
    R = camera_pose(0.0, 0.0).rotation().matrix()
    assert np.allclose(R[:, 2], [1, 0, 0]) and np.allclose(R[:, 0], [0, -1, 0])
    assert np.allclose(R[:, 1], [0, 0, -1])
    assert camera_pose(0.0, 0.5).rotation().matrix()[2, 2] < 0  # positive tilt looks down


@pytest.mark.parametrize("point", [(0.45, -0.25, 1.0), (0.3, 0.2, 1.3), (0.6, -0.5, 0.7)])
def test_gaze_angles_centre_a_point_in_the_image(point):
    p_C = camera_pose(*gaze_angles(point)).inverse() @ np.asarray(point)
    info = camera_info()
    u = info.focal_x() * p_C[0] / p_C[2] + info.center_x()
    v = info.focal_y() * p_C[1] / p_C[2] + info.center_y()
    assert p_C[2] > 0
    assert abs(u - info.center_x()) < 1e-9 and abs(v - info.center_y()) < 1e-9


def test_head_holds_still_under_gravity():
    builder = DiagramBuilder()
    plant, handles, head = _plant_with_head(builder)
    q = plant.GetDefaultPositions(handles.isac)
    builder.Connect(builder.AddSystem(ConstantVectorSource(np.zeros(2 * len(q)))).get_output_port(),
                    plant.get_desired_state_input_port(handles.isac))
    command = np.array([-0.4, 0.8])
    builder.Connect(builder.AddSystem(ConstantVectorSource([*command, 0, 0])).get_output_port(),
                    plant.get_desired_state_input_port(head))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    plant_context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(plant_context, head, command)
    simulator.AdvanceTo(0.5)
    x_half = plant.GetPositionsAndVelocities(plant_context, head).copy()
    simulator.AdvanceTo(1.0)
    x = plant.GetPositionsAndVelocities(plant_context, head)
    assert np.all(np.abs(x[:2] - command) < 2e-3)  # the PD's sag under the camera's weight
    assert np.all(np.abs(x[2:]) < 1e-4) and np.allclose(x[:2], x_half[:2], atol=1e-6)


# -- fixation, rendered --------------------------------------------------------

def test_rendered_pole_is_the_calibrated_cameras(scenario):
    """The VTK render's optical axis sits half a pixel off CameraInfo's
    principal point; head_camera.intrinsics() has it where it is."""
    diagram, plant, _, _ = bench.fixation_diagram(scenario, (0.45, -0.25), seed=0)
    context = diagram.CreateDefaultContext()
    head = plant.GetModelInstanceByName("isac_head")
    pan_tilt = gaze_angles([0.45, -0.25, 1.0])
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), head, pan_tilt)
    sensor = diagram.GetSubsystemByName("head_camera")
    depth = sensor.GetOutputPort("depth_image").Eval(sensor.GetMyContextFromRoot(context)).data
    X_WC = camera_pose(*pan_tilt).GetAsMatrix4()
    info = camera_info()
    calibrated = find_pole(depth, intrinsics(info), X_WC)
    nominal = find_pole(depth, replace(intrinsics(info), cx=info.center_x(), cy=info.center_y()),
                        X_WC)
    assert np.hypot(calibrated.x - 0.45, calibrated.y + 0.25) < 1e-4
    assert np.hypot(nominal.x - 0.45, nominal.y + 0.25) > 1e-3


def test_shared_render_scene_renders_what_the_stations_own_scene_graph_would(scenario):
    """The camera renders from a scene of its own (render_scene.py): for a
    turned head, an arm away from home and a pole off the region's centre,
    the depth image is bit for bit that of an RgbdSensor on the station's
    own SceneGraph; and a second trial's pole moves in it."""
    xy, pan_tilt = (0.41, -0.31), [0.3, 0.5]
    diagram, plant, _, _ = bench.fixation_diagram(scenario, xy, seed=0)
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    isac = plant.GetModelInstanceByName("isac")
    q = plant.GetPositions(plant_context, isac)
    q[:3] += [0.2, -0.3, 0.4]
    plant.SetPositions(plant_context, isac, q)
    plant.SetPositions(plant_context, plant.GetModelInstanceByName("isac_head"), pan_tilt)
    camera = diagram.GetSubsystemByName("head_camera")
    shared = camera.GetOutputPort("depth_image").Eval(camera.GetMyContextFromRoot(context)).data

    builder = DiagramBuilder()
    own_plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    handles = add_isac(own_plant, scene_graph)
    add_object(own_plant, object_kind(scenario_at(scenario, xy).object))
    own_head = add_head(own_plant, handles.isac)
    own_plant.Finalize()
    sensor = head_camera.add_head_camera(builder, plant=own_plant, scene_graph=scene_graph,
                                         head=own_head)
    own = builder.Build()
    own_context = own.CreateDefaultContext()
    own_plant.SetPositions(own_plant.GetMyMutableContextFromRoot(own_context),
                           plant.GetPositions(plant_context))
    direct = sensor.depth_image_32F_output_port().Eval(sensor.GetMyContextFromRoot(own_context))
    assert np.isfinite(shared).sum() > 1000  # the pole and the arm are in view
    assert np.array_equal(shared, direct.data, equal_nan=True)

    other, other_plant, _, _ = bench.fixation_diagram(scenario, (0.47, -0.10), seed=0)
    other_context = other.CreateDefaultContext()
    other_plant.SetPositions(other_plant.GetMyMutableContextFromRoot(other_context),
                             plant.GetPositions(plant_context))
    moved = other.GetSubsystemByName("head_camera")
    moved = moved.GetOutputPort("depth_image").Eval(moved.GetMyContextFromRoot(other_context))
    assert not np.array_equal(moved.data, shared, equal_nan=True)


FIXATION_POLES = [(0.38, -0.12), (0.44, -0.24), (0.48, -0.36)]


@pytest.mark.parametrize("xy", FIXATION_POLES)
def test_fixation_finds_the_pole_in_the_region(perfect, xy):
    """The axis to 2 mm. The free radius reads wide: the stereo matcher
    fattens the pole's silhouette (depth_noise.FATTENING_PX, 2 px a side, 7
    mm at 0.8 m), which the axis, fitted at the known radius, shrugs off."""
    estimate, _ = bench.run_fixation(perfect, xy, seed=11)
    assert estimate.found == 1.0 and estimate.frames >= 2
    assert np.hypot(estimate.x - xy[0], estimate.y - xy[1]) < 2e-3
    assert 0 < estimate.radius - POLE_RADIUS < 7e-3


def _ideal_noise(scenario: Scenario) -> Scenario:
    """The scenario with the camera's ideal, independent per-pixel noise."""
    return replace(scenario, camera=replace(scenario.camera, depth_noise=IndependentDepthNoise()))


def test_a_perfect_camera_gives_the_uncalibrated_models_numbers(perfect):
    """calibration_scale 0 with the independent per-pixel noise: the estimate
    that camera model gave before calibration error was drawn (recorded
    then, same pole and seed, and again with the robot's self-filter, which
    moved it by 0.01 mm)."""
    assert draw_calibration(11, 0.0) is PERFECT
    estimate, _ = bench.run_fixation(_ideal_noise(perfect), (0.44, -0.24), seed=11)
    assert estimate[:5] == pytest.approx(
        [0.43998884052287845, -0.23998149036516037, 0.01936234642122164, 1.0, 3.0],
        abs=1e-9)
    assert abs(estimate.lean_roll) < 0.2 and abs(estimate.lean_pitch) < 0.2  # upright


@pytest.mark.parametrize("lean", [(10.0, 0.0), (-6.0, 8.0)])
def test_the_cameras_lean_fit_sees_only_what_it_renders(scenario, lean):
    """Fixation at a leaning pole, told nothing of the lean (the scenario
    it is given stands the pole upright; only the renderer and the plant
    have the leaning pose): the same estimate as when told; the lean fitted
    to within a degree, the axis at the grasp height to within 12 mm, with
    the camera's noise and calibration error (an upright pole's error: 4.9
    mm median, 9.6 mm 95th percentile in the quick study; the depth scale's
    1 % is 6-9 mm at this range)."""
    from isac_drake.sim.objects.pole import grasp_point

    xy = (0.45, -0.25)
    leaning = scenario_leaning(scenario_at(scenario, xy), lean)
    told, _ = bench.run_fixation(leaning, xy, seed=4)
    hidden, _ = bench.run_fixation(scenario, xy, seed=4, truth=leaning.object)
    assert np.array_equal(told[:], hidden[:])
    assert hidden.found == 1.0
    np.testing.assert_allclose([hidden.lean_roll, hidden.lean_pitch], lean, atol=1.0)
    truth = grasp_point(leaning.object)
    assert np.hypot(hidden.x - truth[0], hidden.y - truth[1]) < 12e-3


@pytest.mark.parametrize("xy", FIXATION_POLES)
def test_a_miscalibrated_camera_is_off_by_its_calibration(scenario, perfect, xy):
    """calibration_scale 1: still found, the error grows, and it is the drawn
    calibration's: the true gaze point mapped through the depth scale and
    the believed pose lands where the estimate is (within 1 mm, with the
    independent per-pixel noise, whose fit is unbiased)."""
    assert scenario.camera.calibration_scale == 1.0
    estimate, log = bench.run_fixation(_ideal_noise(scenario), xy, seed=11, log_period=0.05)
    exact, _ = bench.run_fixation(_ideal_noise(perfect), xy, seed=11)
    assert estimate.found == 1.0 and estimate.frames >= 2
    error = np.hypot(estimate.x - xy[0], estimate.y - xy[1])
    assert error > np.hypot(exact.x - xy[0], exact.y - xy[1]) + 1e-3
    calibration = draw_calibration(11, 1.0)
    X_WC = camera_pose(*log[1][:2, -1]).GetAsMatrix4()
    p_C = np.linalg.inv(X_WC) @ [*xy, 1.0, 1.0]
    p_C[:3] *= calibration.depth_scale
    predicted = X_WC @ calibration.X_offset @ p_C
    assert np.hypot(predicted[0] - estimate.x, predicted[1] - estimate.y) < 1e-3


def test_calibration_draws_have_the_documented_size():
    draws = [draw_calibration(seed) for seed in range(3000)]
    s = np.array([c.depth_scale - 1.0 for c in draws])
    w = np.array([Rotation.from_matrix(c.X_offset[:3, :3]).as_rotvec() for c in draws])
    t = np.array([c.X_offset[:3, 3] for c in draws])
    # N(0, 1 %) truncated at 2 sigma: std 0.88 sigma.
    assert np.abs(s).max() <= head_camera.DEPTH_SCALE_BOUND
    assert np.abs(s).max() > 0.95 * head_camera.DEPTH_SCALE_BOUND
    assert np.std(s) == pytest.approx(0.8796 * head_camera.DEPTH_SCALE_STD, rel=0.06)
    assert abs(np.mean(s)) < 0.1 * head_camera.DEPTH_SCALE_STD
    for sample, std in [(w, head_camera.EXTRINSIC_ROT_STD_RAD),
                        (t, head_camera.EXTRINSIC_TRANS_STD_M)]:
        assert np.std(sample, axis=0) == pytest.approx([std] * 3, rel=0.06)
        assert np.all(np.abs(np.mean(sample, axis=0)) < 0.1 * std)
    # The sizes scale with calibration_scale; the draw is the seed's.
    half = draw_calibration(5, 0.5)
    assert half.depth_scale - 1.0 == pytest.approx(0.5 * s[5], rel=1e-12)
    assert half.X_offset[:3, 3] == pytest.approx(0.5 * t[5], rel=1e-12)
    assert Rotation.from_matrix(half.X_offset[:3, :3]).as_rotvec() == pytest.approx(
        0.5 * w[5], rel=1e-9)
    again = draw_calibration(5)
    assert again.depth_scale == draws[5].depth_scale
    assert np.array_equal(again.X_offset, draws[5].X_offset)
    assert draw_calibration(6).depth_scale != again.depth_scale


def test_a_pole_out_of_view_is_not_found(scenario):
    estimate, log = bench.run_fixation(scenario, (0.45, 0.6), seed=1, log_period=0.1)
    assert estimate.found == 0.0 and estimate.frames == 0
    # The head stays at its first gaze, the region's centre.
    pan, tilt = gaze_angles([*scenario.object.region.center, scenario.object.grasp_height])
    assert np.allclose(log[1][:2, -1], [pan, tilt], atol=2e-3)


def test_same_seed_same_estimate_and_head_motion(scenario):
    """With the calibration error (calibration_scale 1): same seed, same
    calibration and estimate, bit for bit; another seed, another camera."""
    assert scenario.camera.calibration_scale == 1.0
    a, log_a = bench.run_fixation(scenario, (0.42, -0.2), seed=3, log_period=0.01)
    b, log_b = bench.run_fixation(scenario, (0.42, -0.2), seed=3, log_period=0.01)
    c, _ = bench.run_fixation(scenario, (0.42, -0.2), seed=4)
    assert np.array_equal(a[:], b[:]) and np.array_equal(log_a[1], log_b[1])
    assert not np.array_equal(a[:], c[:])
    one, other = (CameraPoleLocator(scenario, camera_info(), kind=object_kind(scenario.object), seed=k).calibration for k in (3, 4))
    assert one.depth_scale == draw_calibration(3).depth_scale
    assert one.depth_scale != other.depth_scale
    assert not np.array_equal(one.X_offset, other.X_offset)


def _locator_alone(system, motor_state, *, head_state=(0.0, 0.0, 0.0, 0.0)):
    builder = DiagramBuilder()
    locator = builder.AddSystem(system)
    builder.Connect(builder.AddSystem(ConstantVectorSource(list(head_state))).get_output_port(),
                    locator.GetInputPort("head_state"))
    builder.Connect(builder.AddSystem(ConstantVectorSource([float(motor_state)])).get_output_port(),
                    locator.GetInputPort("motor_state"))
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.5)
    context = locator.GetMyContextFromRoot(simulator.get_context())
    return (PoleEstimateVector(locator.GetOutputPort("pole_estimate").Eval(context).copy()),
            locator.GetOutputPort("head_desired_state").Eval(context))


def test_camera_locator_reads_no_image_outside_fixation(scenario):
    # depth_image is left unconnected: evaluating it would raise.
    estimate, gaze = _locator_alone(CameraPoleLocator(scenario, camera_info(), kind=object_kind(scenario.object),
                                                      seed=0),
                                    MotorState.SERVO)
    assert estimate.found == 0.0 and estimate.frames == 0
    assert np.allclose(estimate[:2], scenario.object.region.center)
    assert np.allclose(gaze[:2], gaze_angles([*scenario.object.region.center,
                                              scenario.object.grasp_height]))


def test_scene_locator_is_the_truth_plus_its_noise(scenario):
    from isac_drake.sim.configs import ScenePerception

    truth = (0.44, -0.27, 1.0)
    scenario = scenario_at(scenario, truth[:2])
    scenario.perception = ScenePerception()
    kind = object_kind(scenario.object)
    estimate, gaze = _locator_alone(ScenePoleLocator(scenario, kind=kind, seed=2),
                                    MotorState.FIXATION)
    again, _ = _locator_alone(ScenePoleLocator(scenario, kind=kind, seed=2), MotorState.SERVO)
    std = scenario.perception.estimate_std_m
    assert estimate.found == 1.0 and np.array_equal(estimate[:], again[:])
    assert 0 < np.hypot(estimate.x - truth[0], estimate.y - truth[1]) < 5 * std
    pan, tilt = gaze_angles([estimate.x, estimate.y, scenario.object.grasp_height])
    assert np.allclose(gaze, [pan, tilt, 0, 0])


def test_the_optical_axis_rotation_scales_alone():
    """camera.optical_roll_scale: the calibration's rotation about the
    optical axis (the camera frame's z) scaled, the rest as drawn."""
    from scipy.spatial.transform import Rotation

    def rotvec(c):
        return Rotation.from_matrix(c.X_offset[:3, :3]).as_rotvec()

    base, double = draw_calibration(9), draw_calibration(9, optical_roll_scale=2.0)
    np.testing.assert_allclose(rotvec(double), rotvec(base) * [1, 1, 2], atol=1e-12)
    assert double.depth_scale == base.depth_scale
    np.testing.assert_array_equal(double.X_offset[:3, 3], base.X_offset[:3, 3])
    assert draw_calibration(9, optical_roll_scale=1.0).X_offset.tobytes() == base.X_offset.tobytes()

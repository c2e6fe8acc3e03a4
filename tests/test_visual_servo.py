"""The reach's visual servo: the hand's marker found from pixels, the law
that closes the reach on the marker-to-pole offset, what happens when the
camera loses the hand, and the scenario's refusals."""

from __future__ import annotations

import numpy as np
import pytest

from isac_drake.sim.scenario import ScenarioError, scenario_from_yaml
from isac_drake.sim.vision.depth_noise import independent_depth as corrupt_depth
from isac_drake.sim.vision.head_camera import camera_info, intrinsics
from isac_drake.sim.vision.marker_finder import MIN_PIXELS, find_marker, fit_sphere, marker_mask

RADIUS = 0.02
GREEN = np.array([30, 160, 50, 255], np.uint8)
SKY = np.array([204, 229, 255, 255], np.uint8)


def sphere_images(centre_C, radius=RADIUS):
    """A colour and a depth image of a green ball at centre_C (camera frame)
    before a far grey wall, rendered by casting each pixel's ray."""
    K = intrinsics(camera_info())
    v, u = np.mgrid[0:K.height, 0:K.width]
    rays = np.stack([(u - K.cx) / K.fx, (v - K.cy) / K.fy, np.ones_like(u, float)], -1)
    c = np.asarray(centre_C, float)
    a = (rays ** 2).sum(-1)
    b = -2 * rays @ c
    disc = b * b - 4 * a * (c @ c - radius ** 2)
    hit = disc > 0
    t = np.where(hit, (-b - np.sqrt(np.where(hit, disc, 0))) / (2 * a), 3.0)
    depth = np.where(hit, t, 3.0).astype(np.float32)  # z = t (the ray's z is 1)
    color = np.where(hit[..., None], GREEN, SKY).astype(np.uint8)
    return color, depth, K


def test_the_marker_is_found_where_it_is_from_its_colour_and_depth():
    centre = np.array([0.05, -0.03, 0.7])
    color, depth, K = sphere_images(centre)
    X_WC = np.eye(4)
    X_WC[:3, 3] = [1.0, 2.0, 3.0]
    fit = find_marker(color, depth, K, X_WC, radius=RADIUS)
    assert fit is not None and not fit.at_border
    # the sphere's centre, not its visible surface (which is ~r nearer)
    np.testing.assert_allclose(fit.xyz, centre + [1.0, 2.0, 3.0], atol=2e-4)
    u = K.cx + K.fx * centre[0] / centre[2]
    assert fit.uv[0] == pytest.approx(u, abs=0.5)


def test_with_the_cameras_depth_noise_the_fit_errs_about_a_millimetre():
    centre = np.array([0.0, 0.02, 0.8])
    color, depth, K = sphere_images(centre)
    errors = []
    for k in range(20):
        rng = np.random.default_rng([3, k])
        fit = find_marker(color, depth, K, np.eye(4), radius=RADIUS,
                          corrupt=lambda crop: corrupt_depth(crop, focal_px=K.fx, noise_scale=1.0,
                                                             rng=rng))
        errors.append(np.linalg.norm(np.array(fit.xyz) - centre))
    # 4.7 mm per pixel at 0.8 m over ~100 pixels
    assert 0.1e-3 < np.median(errors) < 1.5e-3


def test_a_marker_too_small_or_not_there_is_not_found():
    color, depth, K = sphere_images([0.0, 0.0, 0.7], radius=0.003)  # a few pixels
    assert marker_mask(color).sum() < MIN_PIXELS
    assert find_marker(color, depth, K, np.eye(4), radius=0.003) is None
    color, depth, K = sphere_images([5.0, 0.0, 0.7])  # out of view
    assert find_marker(color, depth, K, np.eye(4), radius=RADIUS) is None


def test_the_sphere_fit_drops_points_that_are_not_on_it():
    rng = np.random.default_rng(0)
    centre = np.array([0.01, 0.0, 0.6])
    d = rng.normal(size=(200, 3))
    d[:, 2] = -np.abs(d[:, 2])  # the cap that faces the camera
    points = centre + RADIUS * d / np.linalg.norm(d, axis=1, keepdims=True)
    points[:15] += [0.0, 0.0, 0.05]  # the palm behind it
    fitted, keep = fit_sphere(points, radius=RADIUS)
    np.testing.assert_allclose(fitted, centre, atol=1e-4)
    assert not keep[:15].any() and keep[15:].all()


@pytest.mark.parametrize("text, message", [
    ("servo: lidar\n", "servo 'lidar' is no choice: write servo: !VisualServo {} or !OpenLoopServo {}"),
    ("servo: !Lidar {}\n", "'servo' is '!Lidar'; choose one of !VisualServo, !OpenLoopServo"),
    ("perception: !ScenePerception {}\n",
     "servo !VisualServo needs perception !CameraPerception .*not !ScenePerception"),
    ("servo: !VisualServo {rate_hz: 0.0}\n", "servo.rate_hz must be > 0, not 0.0"),
    ("servo: !VisualServo {gain: 2.0}\n", "servo.gain must be within (0, 2), not 2.0"),
    ("servo: !VisualServo {gain: 0.0}\n", "servo.gain must be within (0, 2), not 0.0"),
    ("servo: !VisualServo {hold_s: -1.0}\n", "servo.hold_s must be >= 0"),
    # a file from before the typed choices: the visual servo's settings under visual_servo
    ("visual_servo: {gain: 2.0}\n", "servo.gain must be within (0, 2), not 2.0"),
])
def test_a_bad_servo_setting_is_refused_with_its_key(text, message):
    with pytest.raises(ScenarioError, match=message.replace("(", r"\(").replace(")", r"\)")):
        scenario_from_yaml(text)


def test_scene_perception_with_the_open_loop_servo_is_accepted():
    from isac_drake.sim.configs import OpenLoopServo, ScenePerception

    scenario = scenario_from_yaml("perception: !ScenePerception {}\nservo: !OpenLoopServo {}\n")
    assert isinstance(scenario.servo, OpenLoopServo)
    assert isinstance(scenario.perception, ScenePerception)
    # a file from before the typed choices names them by a word
    older = scenario_from_yaml("perception: scene\nservo: open_loop\n")
    assert isinstance(older.servo, OpenLoopServo) and isinstance(older.perception, ScenePerception)


def test_a_marker_the_camera_cannot_resolve_at_the_farthest_pole_is_refused():
    from isac_drake.sim.vision.marker_view import marker_problems

    from isac_drake.sim.objects import object_kind
    from isac_drake.sim.scenario import load_scenario

    scenario = load_scenario()
    near_face_m = object_kind(scenario.object).near_face_m()
    assert marker_problems(scenario, near_face_m=near_face_m) == []
    (problem,) = marker_problems(scenario, near_face_m=near_face_m, radius=0.004)
    # the farthest corner of the region, with the pixels it would cover
    assert "object.region: at its farthest corner (0.500, -0.400)" in problem
    assert "fewer than the 40" in problem and "servo: !OpenLoopServo {}" in problem


# -- in the loop ----------------------------------------------------------------

SEED = 5  # a camera whose calibration puts fixation's estimate 7 mm off


def _servo_trial(model, servo, *, calibration=1.0):
    from isac_drake.data.reach import ReachSpec
    from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO, load_scenario
    from isac_drake.sim.trial_diagrams import run_autonomous_trial

    scenario = load_scenario(default=AUTONOMOUS_SCENARIO)
    from isac_drake.sim.configs import OpenLoopServo, VisualServo

    scenario.servo = VisualServo() if servo == "visual" else OpenLoopServo()
    scenario.camera.calibration_scale = calibration
    scenario.object.position = [0.45, -0.3, 1.0]
    return run_autonomous_trial(scenario, model, ReachSpec(0.0, 0.0, 0.0), seed=SEED,
                                trial_id=f"servo_{servo}", reflex=False)


@pytest.fixture(scope="module")
def servo_pair(smc_model):
    return _servo_trial(smc_model, "visual"), _servo_trial(smc_model, "open_loop")


def test_the_visual_servo_cancels_the_cameras_calibration_error(servo_pair):
    visual, open_loop = servo_pair
    assert visual.servo.mode == "visual" and open_loop.servo.mode == "open_loop"
    assert visual.pole.error_m > 4e-3  # fixation's estimate, the same in both
    assert visual.pole == open_loop.pole
    # open loop the palm carries the estimate's error; closed on the image it does not
    assert np.linalg.norm(open_loop.servo.placement_error_m[:2]) > 4e-3
    assert np.linalg.norm(visual.servo.placement_error_m) < 1.5e-3
    frames = visual.servo.frames
    assert len(frames) >= 10 and all(f.found for f in frames)
    # The correction converges: the last frames show an offset error of the
    # noise's size (the marker's fit errs about a millimetre a frame, and
    # the camera's error at the hand moves as the hand does), under half
    # the first frame's.
    last = np.median([f.residual_m for f in frames[-4:]])
    assert last < 2e-3 and last < 0.5 * frames[0].residual_m
    assert frames[0].residual_m > 2e-3
    assert not open_loop.servo.frames and visual.outcome.success and open_loop.outcome.success


def test_the_servos_frames_and_placement_survive_the_trial_file(servo_pair, tmp_path):
    from isac_drake.data.trial_file import load_trial, save_trial

    visual, _ = servo_pair
    back = load_trial(save_trial(visual, tmp_path))
    assert back.servo == visual.servo


def test_same_seed_same_servo(smc_model, servo_pair):
    again = _servo_trial(smc_model, "visual")
    assert again.servo == servo_pair[0].servo
    np.testing.assert_array_equal(again.signals, servo_pair[0].signals)


def test_a_servo_that_loses_the_hand_ends_the_trial_as_servo_lost(smc_model, monkeypatch,
                                                                   tmp_path):
    from isac_drake.data.trial_file import load_trial, save_trial
    from isac_drake.runs.summary import format_autonomous_table, summarize_autonomous
    import isac_drake.sim.vision.visual_servo as vs

    monkeypatch.setattr(vs, "find_marker", lambda *a, **k: None)  # the hand never seen
    trial = _servo_trial(smc_model, "visual")
    assert trial.servo_lost and not trial.outcome.success
    states = [e.state for e in trial.motor_events]
    assert states == ["fixation", "servo"]  # it ended in the reach
    frames = trial.servo.frames
    assert frames and not any(f.found for f in frames)
    hold = 0.5  # servo.hold_s: the last frame comes just past it
    assert frames[-1].time - trial.motor_events[1].time == pytest.approx(hold + 0.1, abs=0.11)
    back = load_trial(save_trial(trial, tmp_path))
    assert back.servo_lost and np.isnan(back.servo.placed_offset_m).all()
    assert np.isnan(back.servo.frames[0].residual_m)
    summary = summarize_autonomous([trial], (0,), reflex=False)
    assert summary["servo_lost"] == 1 and summary["by_roll"]["0"]["servo_lost"] == 1
    assert summary["placement"]["n"] == 0 and summary["placement"]["servo_lost"] == 1
    assert "servo lost: 1" in format_autonomous_table(summary)


def test_the_trial_plot_shows_the_servos_residual(servo_pair, tmp_path):
    from isac_drake.apps.plots import plot_trial

    visual, open_loop = servo_pair
    drawn = plot_trial(visual, tmp_path / "visual.png")
    assert drawn["groups"][-1] == "visual servo"
    assert "visual servo placed the palm" in drawn["servo"]
    drawn = plot_trial(open_loop, tmp_path / "open.png")
    assert "visual servo" not in drawn["groups"]
    assert "open-loop servo placed the palm" in drawn["servo"]


def test_the_console_shows_the_marker_the_camera_found_and_the_residual():
    from isac_drake.apps.interactive import show_servo
    from isac_drake.data.trial import ServoFrame

    class Page:
        def __init__(self):
            self.labels, self.values = {}, {}

        def label(self, key, text):
            self.labels[key] = text

        def set_value(self, name, value):
            self.values[name] = value

    class Meshcat:
        def __init__(self):
            self.objects = {}

        def HasPath(self, path):  # noqa: N802 (Meshcat's names)
            return path in self.objects

        def SetObject(self, path, shape, rgba):  # noqa: N802
            assert path not in self.objects, "the shape is sent once"
            self.objects[path] = shape

        def SetTransform(self, path, X):  # noqa: N802
            self.objects[path + ":X"] = X.translation()

    page, meshcat = Page(), Meshcat()
    frame = ServoFrame(1.2, True, (0.3, -0.2, 1.1), (0.3, -0.2, 1.1), (200.0, 120.0), 150,
                       (0.004, -0.003), 0.0012)
    show_servo(page, meshcat, frame, lost=False)
    # the label changes only with the status (a changed label re-adds what is below it)
    assert page.labels["servo"] == "visual servo: marker found"
    assert page.values["servo residual [mm]"] == pytest.approx(1.2)
    np.testing.assert_allclose(meshcat.objects["/servo_marker:X"], [0.3, -0.2, 1.1])
    missing = ServoFrame(1.3, False, (np.nan,) * 3, (0.3, -0.2, 1.1), (np.nan, np.nan), 0,
                         (0.004, -0.003), np.nan)
    show_servo(page, meshcat, frame, lost=False)  # the next frame only moves it
    show_servo(page, meshcat, missing, lost=True)
    assert page.labels["servo"] == "visual servo: hand LOST (marker not seen)"


def test_the_reach_ends_where_its_motion_does(servo_pair, smc_model):
    """Not before the motor program's reach has run its course, whatever its
    learned event says: the palm is where the servo put it."""
    for trial in servo_pair:
        events = trial.motor_events
        i = [e.state for e in events].index("servo")
        assert events[i + 1].time - events[i].time >= smc_model.program.durations["servo"] - 0.011


def _commanded_xy_acceleration(trial, state):
    """The commanded hand position's largest acceleration [m/s^2] in the
    horizontal plane during the episode of `state` (its second difference)."""
    events = trial.motor_events
    i = [e.state for e in events].index(state)
    t0, t1 = events[i].time, events[i + 1].time
    t = np.asarray(trial.command_times)
    inside = (t >= t0) & (t < t1)
    xy = np.asarray(trial.commands)[inside][:, :2]
    dt = float(np.median(np.diff(t)))
    return float(np.max(np.linalg.norm(np.diff(xy, 2, axis=0), axis=1)) / dt ** 2)


def test_the_servos_corrections_are_blended_in_not_stepped(servo_pair):
    """A correction held as a step between frames jerks the arm at every
    frame; blended in over a frame it moves the command no harder than the
    reach itself does."""
    visual, open_loop = servo_pair
    assert _commanded_xy_acceleration(visual, "servo") < 1.5 * _commanded_xy_acceleration(
        open_loop, "servo")


def test_the_approach_starts_with_the_hand_at_rest(servo_pair, smc_model):
    """The reach ends when its last correction is carried out: over the stop
    rule's baseline samples the wrist's torque moves no more with the visual
    servo than open loop, well under the learned threshold."""
    event = smc_model.events["approach"]
    spreads = []
    for trial in servo_pair:
        names = list(trial.channel_names)
        cols = [names.index(c) for c in event.channels]
        t_start = next(e.time for e in trial.motor_events if e.state == "approach")
        i = int(np.searchsorted(trial.times, t_start))
        window = np.asarray(trial.signals)[i:i + event.baseline_samples][:, cols]
        spreads.append(float(np.max(np.ptp(window, axis=0))))
    assert spreads[0] < max(2.0 * spreads[1], 0.2 * event.threshold)
    assert spreads[0] < 0.5 * event.threshold

"""The open world: poles anywhere in the region, found by the camera, the
reach following them, S1 relative to the fixation target; and the bad
scenarios refused at load."""

from __future__ import annotations

import numpy as np
import pytest

from isac_drake.data.trial import PoleRecord
from isac_drake.data.trial_file import load_trial, save_trial
from isac_drake.runs.planning import draw_positions, plan_batch, plan_per_roll
from isac_drake.sim.scenario.reachability import reachable
from isac_drake.sim.scenario import (
    ScenarioError, load_scenario, scenario_at, scenario_from_yaml, teaching_positions)
from isac_drake.smc.signals.episodes import episodes
from isac_drake.smc.signals.frames import relative_to_target


def test_teaching_grid_is_3x3_cell_centres_of_the_region_and_fixed_is_the_pole():
    s = load_scenario()
    (x_lo, x_hi), (y_lo, y_hi) = s.object.region.bounds()
    grid = teaching_positions(s)
    assert len(grid) == 9
    xs, ys = sorted({round(x, 9) for x, _ in grid}), sorted({round(y, 9) for _, y in grid})
    np.testing.assert_allclose(xs, x_lo + (x_hi - x_lo) * np.array([1, 3, 5]) / 6)
    np.testing.assert_allclose(ys, y_lo + (y_hi - y_lo) * np.array([1, 3, 5]) / 6)
    assert all(reachable(x, y, s.object.grasp_height, near_face_m=0.02) for x, y in grid)
    s.teaching.layout = "fixed"
    assert teaching_positions(s) == [tuple(s.object.position[:2])]


def test_the_default_region_is_reachable_and_one_step_beyond_it_is_not():
    s = load_scenario()
    (x_lo, x_hi), _ = s.object.region.bounds()
    y = s.object.region.center[1]
    assert reachable(x_hi, y, 1.0, near_face_m=0.02) and not reachable(x_hi + 0.10, y, 1.0, near_face_m=0.02)


@pytest.mark.parametrize("text, message", [
    ("object:\n  region: {center: [0.80, -0.20], size: [0.2, 0.2]}\n",
     "object.region (center [0.8, -0.2], size [0.2, 0.2]) is not within the arm's reach"),
    ("teaching: {grid: [0, 3]}\n", "teaching.grid must be [rows, columns] with at least one"),
    ("camera: {rate_hz: 0}\n", "camera.rate_hz must be > 0, not 0.0"),
    ("perception: !Lidar {}\n",
     "'perception' is '!Lidar'; choose one of !CameraPerception, !ScenePerception"),
    ("teaching: {layout: spiral}\n", "teaching.layout must be 'grid' or 'fixed'"),
    ("autonomy: {method: !DecideByClassifier {templates: nearest}}\n",
     "autonomy.method.templates must be 'pooled' or 'blended'"),
])
def test_bad_world_settings_are_refused_at_load_with_the_key(text, message):
    with pytest.raises(ScenarioError, match="scenario my.yaml: .*" + message.replace("[", r"\[")
                       .replace("]", r"\]").replace("(", r"\(").replace(")", r"\)")):
        scenario_from_yaml(text, origin="my.yaml", defaults=load_scenario())


def test_teleop_with_an_unreachable_region_exits_2_and_leaves_no_folder(tmp_path, capsys):
    from isac_drake.apps.cli import main

    bad = tmp_path / "far.yaml"
    bad.write_text("object:\n  region: {center: [0.80, -0.20], size: [0.2, 0.2]}\n")
    out = tmp_path / "data"
    assert main(["teleop", "--out", str(out), "--scenario", str(bad), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "not within the arm's reach" in err and err.count("\n") == 1
    assert not out.exists()


def test_batch_plans_every_category_at_every_position_with_stable_seeds():
    grid = teaching_positions(load_scenario())
    specs = plan_batch(2, 5, positions=grid)
    assert len(specs) == 2 * 9 * 3 and len({s.seed for s in specs}) == len(specs)
    assert specs[0].trial_id == "p0_roll+00_0000" and specs[0].pole_xy == grid[0]
    # more trials keep the first ones exactly
    assert plan_batch(3, 5, positions=grid)[:len(specs)] == specs
    # the fixed layout keeps the paper's ids and seeds
    assert [s.trial_id for s in plan_batch(1, 5)] == ["roll+00_0000", "roll+10_0000",
                                                      "roll-10_0000"]


def test_held_out_poles_are_uniform_in_the_region_seeded_and_shared_by_the_rolls():
    region = load_scenario().object.region
    (x_lo, x_hi), (y_lo, y_hi) = region.bounds()
    xy = np.array(draw_positions(400, region, 1))
    assert np.all((xy[:, 0] >= x_lo) & (xy[:, 0] <= x_hi) & (xy[:, 1] >= y_lo) & (xy[:, 1] <= y_hi))
    assert abs(xy[:, 0].mean() - region.center[0]) < 0.01  # uniform: centred
    assert draw_positions(5, region, 1) == draw_positions(5, region, 1) != draw_positions(5, region, 2)
    specs = plan_per_roll(4, (-10, 0, 10), 3, region=region)
    assert len({s.pole_xy for s in specs}) == 4
    assert [s.pole_xy for s in specs[:3]] == [specs[0].pole_xy] * 3


def test_s1_relative_to_the_target_moves_only_the_arm_position():
    names = ("arm_x", "force_x", "arm_y", "arm_z", "arm_roll")
    x = np.arange(10.0).reshape(2, 5)
    out = relative_to_target(x, names, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(out[:, [1, 4]], x[:, [1, 4]])
    np.testing.assert_array_equal(out[:, [0, 2, 3]], x[:, [0, 2, 3]] - [1.0, 2.0, 3.0])
    assert x[0, 0] == 0.0  # a copy


def test_prepare_does_not_see_where_the_pole_stood(aligned_trial):
    """The same trial moved with its pole by (dx, dy): the same features."""
    from isac_drake.smc.signals.features import prepare

    shift = np.array([-0.07, 0.12, 0.0])
    moved = aligned_trial.signals.copy()
    for k, name in enumerate(("arm_x", "arm_y", "arm_z")):
        moved[:, aligned_trial.channel_names.index(name)] += shift[k]
    p = aligned_trial.pole
    elsewhere = aligned_trial.replace(
        trial_id="moved", signals=moved,
        pole=PoleRecord(true_xy=tuple(np.add(p.true_xy, shift[:2])), found=True,
                        estimate_xy=tuple(np.add(p.estimate_xy, shift[:2])),
                        radius_m=p.radius_m, grasp_height=p.grasp_height, source=p.source))
    a = prepare([aligned_trial, elsewhere], "approach")
    np.testing.assert_allclose(a.X[0], a.X[1], atol=1e-12)


def test_a_trial_records_the_camera_estimate_and_the_truth(aligned_trial, tmp_path):
    p = aligned_trial.pole
    assert p.source == "camera" and p.found
    assert p.true_xy == tuple(load_scenario().object.position[:2])
    # the camera's calibration error bounds it (a 2 % depth scale at ~0.75 m
    # and the pose offset: head_camera.draw_calibration; bench_localization)
    assert 0.0 < p.error_m < 0.015
    assert 0.015 < p.radius_m < 0.025
    back = load_trial(save_trial(aligned_trial, tmp_path))
    assert back.pole == p
    np.testing.assert_array_equal(back.fixation_target, [*p.estimate_xy, p.grasp_height])


def test_a_pole_out_of_view_ends_the_trial_as_not_found(tmp_path):
    from isac_drake.sim.trial_diagrams import run_trial

    scenario = scenario_at(load_scenario(), (0.45, 0.95))  # far to ISAC's left
    trial = run_trial(scenario, 0, 3, trial_id="lost")
    assert not trial.pole.found and not trial.pole_found
    assert [e.state for e in trial.motor_events] == ["fixation"]
    assert not trial.outcome.success and trial.times[-1] < 1.0
    assert np.isnan(trial.pole.error_m)
    back = load_trial(save_trial(trial, tmp_path))
    assert back.pole == trial.pole


def test_the_scene_estimate_is_the_truth_plus_its_noise():
    from isac_drake.sim.configs import ScenePerception
    from isac_drake.sim.trial_diagrams import run_trial

    scenario = load_scenario()
    scenario.perception = ScenePerception()
    a = run_trial(scenario, 0, 4, trial_id="a")
    b = run_trial(scenario, 0, 4, trial_id="a")
    assert a.pole.source == "scene" and a.pole == b.pole
    assert 0.0 < a.pole.error_m < 5 * scenario.perception.estimate_std_m
    np.testing.assert_array_equal(a.signals, b.signals)


def test_the_learned_reach_is_relative_to_the_pole(smc_model):
    program = smc_model.program
    # the operator's pre-grasp: palm 5 cm short of the pole's surface, level
    assert program.pregrasp[0] == pytest.approx(-(0.02 + 0.06 + 0.05), abs=0.003)
    assert abs(program.pregrasp[1]) < 0.003 and abs(program.pregrasp[2]) < 0.003
    assert program.servo_progress[0] == pytest.approx(0.0, abs=1e-9)
    assert program.servo_progress[-1] == pytest.approx(1.0, abs=1e-6)
    start, target = np.array([0.2, -0.24, 1.1, 0, 0, 0]), np.array([0.45, -0.1, 1.0])
    np.testing.assert_allclose(program.reach_pose(start, target, 0.0), start)
    np.testing.assert_allclose(program.reach_pose(start, target, 1.0)[:3],
                               target + program.pregrasp[:3])


def test_taught_at_one_pole_the_robot_grasps_a_pole_elsewhere(smc_model):
    """The model of the fixed pole's trials, a pole 10 cm nearer and 13 cm to
    the left: the reach follows the camera's estimate and the grasp holds
    (a reach without pitch or yaw error: what is tested is where it goes)."""
    from isac_drake.sim.scenario import AUTONOMOUS_SCENARIO
    from isac_drake.sim.trial_diagrams import run_autonomous_trial

    scenario = scenario_at(load_scenario(default=AUTONOMOUS_SCENARIO), (0.42, -0.12))
    scenario.autonomy.reach_error.pitch_yaw_scale = 0.0
    trial = run_autonomous_trial(scenario, smc_model, 0, seed=21, trial_id="elsewhere",
                                 reflex=False)
    assert trial.pole.true_xy == (0.42, -0.12) and trial.pole.error_m < 0.015
    assert trial.outcome.success


# ------------------------------------------- templates that follow the pole


def _at(trial, xy):
    return trial.replace(pole=PoleRecord(true_xy=xy, found=True, estimate_xy=xy, radius_m=0.02,
                                         grasp_height=1.0, source="scene"))


def test_blend_weights_are_the_nearest_positions_by_inverse_distance():
    from isac_drake.smc.classifiers.local_templates import NEAREST, LocalTemplates

    grid = np.array([(x, y) for x in (0.0, 0.1, 0.2) for y in (0.0, 0.1)])
    local = LocalTemplates(positions=grid, classifiers=[None] * len(grid))
    near, w = local.weights([0.02, 0.0])
    assert len(near) == NEAREST and list(near[:2]) == [0, 2]
    assert w.sum() == pytest.approx(1.0) and w[0] > w[1] > 0
    d = np.hypot(*(grid[near] - [0.02, 0.0]).T)
    np.testing.assert_allclose(w, (1 / d) / (1 / d).sum())
    near, w = local.weights(grid[4])  # on a teaching position: it counts most
    assert near[0] == 4 and w[0] > 0.5


def test_a_model_taught_at_several_poles_blends_their_templates_and_keeps_them_in_its_file(
        tmp_path):
    from synthetic_trials import make_trial

    from isac_drake.smc.model import learn
    from isac_drake.smc.model_file import load_model, save_model

    xy = [(0.40, -0.30), (0.45, -0.20)]
    trials = [_at(make_trial(c, r), xy[r % 2]) for c in (0, 10, -10) for r in range(6)]
    model = learn(trials)
    np.testing.assert_array_equal(model.local.positions, np.array(xy))
    assert learn([_at(t, xy[0]) for t in trials]).local is None  # one pole: nothing to blend
    back = load_model(save_model(model, tmp_path / "m.h5"))
    np.testing.assert_array_equal(back.local.positions, model.local.positions)
    for t in trials[:6]:
        signals = next(e.signals for e in episodes(t) if e.state == model.classifier_episode)
        target = t.fixation_target
        assert back.classify(signals, "lag0", target) == model.classify(signals, "lag0", target)
        # at a teaching position the blend leans on that position's templates
        obs = model.observation(signals, target)
        _, pooled = model.classify_observation(obs, "lag0")
        _, blended = model.classify_observation(obs, "lag0", target=target)
        assert pooled != blended

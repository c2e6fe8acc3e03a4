"""The pole that leans (sim/objects/pole.py): its pose about its base, the grasp
point that moves with it, the sign convention checked by the contact
physics, the scenario's refusals, and the autonomy's lean mode."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix

from isac_drake.sim.configs import AimCameraLean
from isac_drake.sim.objects.pole import LEAN_LIMIT_DEG, grasp_point, misalignment_deg, pole_pose
from isac_drake.sim.objects.pole import LENGTH_M as POLE_LENGTH
from isac_drake.sim.scenario import (
    AUTONOMOUS_SCENARIO, ScenarioError, load_scenario, scenario_from_yaml, scenario_leaning)

# A pole in the middle of the reach map: a +/-10 deg lean keeps its grasp point in reach.
MIDDLE = "object: {position: [0.45, -0.25, 1.0], region: {center: [0.45, -0.25], size: [0.0, 0.0]}}\n"


def pole_at(lean, text=MIDDLE):
    return scenario_leaning(scenario_from_yaml(text, defaults=load_scenario()), lean).object


def test_an_upright_pole_stands_exactly_where_the_scenario_says():
    pole = load_scenario().object
    assert pole.lean_deg == [0.0, 0.0]
    X = pole_pose(pole)
    np.testing.assert_array_equal(X.translation(), pole.position)
    np.testing.assert_array_equal(np.abs(X.rotation().matrix()), np.eye(3))
    np.testing.assert_array_equal(grasp_point(pole), [*pole.position[:2], pole.grasp_height])


@pytest.mark.parametrize("lean, axis, sign", [((10.0, 0.0), 1, +1), ((-10.0, 0.0), 1, -1),
                                              ((0.0, 10.0), 0, -1), ((0.0, -10.0), 0, +1)])
def test_the_pole_leans_about_its_holder_and_keeps_its_grasp_point(lean, axis, sign):
    """+roll: the top towards +y; +pitch: towards the robot (-x); the grasp
    point stays where pole.position says, the holder (the base) stands
    (grasp height - base height) tan(lean) the other way."""
    from isac_drake.sim.objects.pole import base_point

    pole = pole_at(lean)
    upright = pole_at((0.0, 0.0))
    X = pole_pose(pole)
    np.testing.assert_allclose(X.multiply([0.0, 0.0, -POLE_LENGTH / 2]), base_point(pole),
                               atol=1e-12)
    np.testing.assert_array_equal(grasp_point(pole), grasp_point(upright))
    lever = pole.grasp_height - base_point(upright)[2]
    expected = np.zeros(3)
    expected[axis] = -sign * lever * np.tan(np.radians(10.0))
    np.testing.assert_allclose(base_point(pole) - base_point(upright), expected, atol=1e-12)
    # the grasp point lies on the axis
    local = X.inverse().multiply(grasp_point(pole))
    np.testing.assert_allclose(local[:2], 0.0, atol=1e-12)


def test_a_lean_is_the_misalignment_an_upright_hand_has_with_it():
    upright_hand = RotationMatrix()
    np.testing.assert_allclose(misalignment_deg(upright_hand, (10.0, 0.0)), [10.0, 0.0, 0.0],
                               atol=1e-9)
    np.testing.assert_allclose(misalignment_deg(upright_hand, (0.0, -7.0)), [0.0, -7.0, 0.0],
                               atol=1e-9)
    rolled = RotationMatrix(RollPitchYaw(np.radians(-10.0), 0.0, 0.0))
    np.testing.assert_allclose(misalignment_deg(rolled, (10.0, 0.0)), 0.0, atol=1e-9)
    # as the hand's own roll at an upright pole
    np.testing.assert_allclose(misalignment_deg(rolled, (0.0, 0.0)), [-10.0, 0.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("text, key", [
    ("object: {lean_deg: [25.0, 0.0]}", "object.lean_deg must be [roll, pitch] within +/-20"),
    ("object: {lean_deg: [1.0]}", "object.lean_deg must be [roll, pitch]"),
    ("object: {lean_deg: [a, b]}", "could not convert string to float"),  # no traceback
    ("autonomy: {misalignment: tilt}", "autonomy.misalignment must be .wrist. or .lean."),
    ("autonomy: {aim: along}", "autonomy.aim 'along' is no choice: write aim: !AimUpright {} "
                               "or !AimCameraLean {} or !AimOracle {}"),
    ("autonomy: {aim: !AimOracle {}}", "autonomy.aim !AimOracle aims along the pole's true lean"),
    ("perception: !ScenePerception {}\nservo: !OpenLoopServo {}\n"
     "autonomy: {aim: !AimCameraLean {}}",
     "autonomy.aim !AimCameraLean needs perception !CameraPerception"),
    ("autonomy: {misalignment: lean, reach_error: {roll_deg: [-30.0, 30.0]}}",
     "autonomy.reach_error.roll_deg leans the pole"),
])
def test_a_lean_outside_what_the_scenario_allows_is_refused_with_its_key(text, key):
    with pytest.raises(ScenarioError, match=key.replace("[", r"\[").replace("+", r"\+")):
        scenario_from_yaml(text, defaults=load_scenario())


def test_poles_lean_anywhere_in_the_region_and_their_grasp_points_stay_in_reach():
    """The default region with the autonomy and the teaching leaning its
    poles by up to 20 deg loads (the grasp points stay where the reach map
    has them); the fixed pole out of reach is refused as upright."""
    scenario_from_yaml("autonomy: {misalignment: lean}\nteaching: {misalignment: lean}\n"
                       "object: {lean_deg: [20.0, -20.0]}", defaults=load_scenario())
    assert LEAN_LIMIT_DEG == 20.0
    with pytest.raises(ScenarioError, match=r"object.position \[0.7, -0.25, 1.0\] is not within"):
        scenario_from_yaml("object: {position: [0.7, -0.25, 1.0], lean_deg: [5.0, 0.0]}",
                           defaults=load_scenario())


@pytest.mark.slow
def test_the_contact_physics_decide_what_a_lean_does_to_a_grasp():
    """At a pole leaning +10 deg the operator's upright hand slips off, as a
    hand rolled +10 deg does at an upright pole; rolled -10 deg, it holds."""
    from isac_drake.sim.trial_diagrams import run_trial

    base = scenario_from_yaml(MIDDLE + "perception: !ScenePerception {}\nservo: !OpenLoopServo {}\n",
                              defaults=load_scenario())
    leaning = scenario_leaning(base, (10.0, 0.0))
    upright = run_trial(leaning, 0, 7, trial_id="lean_upright_hand")
    rolled = run_trial(leaning, -10, 7, trial_id="lean_rolled_hand")
    assert not upright.outcome.success
    assert rolled.outcome.success
    assert "lean_deg: [10.0, 0.0]" in rolled.scenario_text
    np.testing.assert_allclose(rolled.pole.true_xy, grasp_point(leaning.object)[:2])


@pytest.mark.slow
def test_leaning_autonomy_commands_no_error_and_records_the_misalignment(smc_model):
    """autonomy.misalignment lean: the drawn roll leans the pole, the hand
    is commanded no error; the trial records the lean in its scenario and
    its first reach's misalignment with the pole, which is about the lean."""
    from isac_drake.data.reach import ReachSpec
    from isac_drake.sim.trial_diagrams import build_autonomous_trial, run_autonomous_trial

    scenario = scenario_from_yaml(
        MIDDLE + "perception: !ScenePerception {}\nservo: !OpenLoopServo {}\n"
        "autonomy: {misalignment: lean, reach_error: {roll_deg: [-10.0, 10.0]}}\n",
        defaults=load_scenario(default=AUTONOMOUS_SCENARIO))
    reach = ReachSpec(roll_deg=8.0, pitch_deg=0.0, yaw_deg=0.0)
    built = build_autonomous_trial(scenario, smc_model, reach, seed=3, reflex=False)
    p = built.params
    assert (p.actual_roll_deg, p.actual_pitch_deg, p.actual_yaw_deg) == (0.0, 0.0, 0.0)
    assert p.leaning == 1.0 and (p.lean_roll_deg, p.lean_pitch_deg) == (8.0, 0.0)  # the jig's
    assert built.scenario.object.lean_deg == [p.lean_roll_deg, p.lean_pitch_deg]
    assert scenario.object.lean_deg == [0.0, 0.0]  # the run's scenario is left as it was
    trial = run_autonomous_trial(scenario, smc_model, reach, seed=3, trial_id="lean",
                                 reflex=False)
    op = trial.draws
    assert f"lean_deg: [{op['lean_roll_deg']}, {op['lean_pitch_deg']}]" in trial.scenario_text
    # the hand aims upright: its misalignment is the lean, up to the arm's own error
    assert abs(op["actual_roll_deg"] - op["lean_roll_deg"]) < 1.5
    assert abs(op["actual_pitch_deg"] - op["lean_pitch_deg"]) < 2.5
    again = run_autonomous_trial(scenario, smc_model, reach, seed=3, trial_id="lean",
                                 reflex=False)
    assert again.signals.tobytes() == trial.signals.tobytes()


@pytest.mark.slow
def test_the_camera_lean_aim_aligns_the_hand_with_the_axis_it_fitted(smc_model):
    """autonomy.aim camera_lean: the reach turns the hand by the camera's fit
    of the lean (recorded in the trial), so its first reach is about
    aligned; aimed upright, the same draw is misaligned by the lean."""
    from isac_drake.data.reach import ReachSpec
    from isac_drake.sim.trial_diagrams import run_autonomous_trial

    reach = ReachSpec(roll_deg=10.0, pitch_deg=-5.0, yaw_deg=0.0)
    first = {}
    for aim, tag in (("upright", "AimUpright"), ("camera_lean", "AimCameraLean")):
        scenario = scenario_from_yaml(
            MIDDLE + f"autonomy: {{misalignment: lean, aim: !{tag} {{}}, "
                     "reach_error: {roll_deg: [-10.0, 10.0]}}\n",
            defaults=load_scenario(default=AUTONOMOUS_SCENARIO))
        trial = run_autonomous_trial(scenario, smc_model, reach, seed=5, trial_id=aim,
                                     reflex=False)
        assert trial.pole.found
        np.testing.assert_allclose(trial.pole.estimate_lean_deg, trial.pole.lean_deg, atol=1.0)
        first[aim] = np.array([trial.draws["actual_roll_deg"],
                               trial.draws["actual_pitch_deg"]])
        assert trial.draws["aim_lean"] is (aim == "camera_lean")
    np.testing.assert_allclose(first["upright"], trial.pole.lean_deg, atol=2.5)
    assert np.all(np.abs(first["camera_lean"]) < 2.5)


@pytest.mark.slow
def test_on_the_jig_the_category_leans_the_pole_and_the_operator_aims_upright():
    """teaching.misalignment lean: a +10 deg trial stands the pole leaning
    +10 deg (recorded: the jig's setting, in the trial's pole record and its
    scenario), the operator's intended roll is 0, the reach is misaligned by
    about the lean as S1 measures it, and the grasp fails by the physics."""
    from isac_drake.sim.trial_diagrams import run_trial
    from isac_drake.smc.reflex.labels import measured_misalignment

    scenario = scenario_from_yaml(MIDDLE + "perception: !ScenePerception {}\nservo: !OpenLoopServo {}\n"
                                  "teaching: {misalignment: lean}\n", defaults=load_scenario())
    trial = run_trial(scenario, 10, 7, trial_id="jig")
    assert trial.category == 10 and trial.pole.lean_deg[0] == 10.0
    assert abs(trial.pole.lean_deg[1]) < 4 * scenario.teaching.jig_pitch_std_deg
    assert f"lean_deg: [10.0, {trial.pole.lean_deg[1]}]" in trial.scenario_text
    assert trial.draws["category_deg"] == 0.0
    label = measured_misalignment(trial)
    assert abs(label[0] - 10.0) < 1.5 + abs(trial.draws["roll_deg"])
    assert abs(label[1] - trial.pole.lean_deg[1]) < 1.5 + abs(trial.draws["pitch_deg"])
    assert not trial.outcome.success
    with pytest.raises(ScenarioError, match="teaching.misalignment must be"):
        scenario_from_yaml("teaching: {misalignment: jig}", defaults=load_scenario())


@pytest.mark.slow
def test_a_leaning_pole_the_camera_cannot_find_is_a_saved_failed_grasp(smc_model, tmp_path):
    """A leaning pole the head camera does not find (the lean world's
    selection draw 10, its pole moved out of the camera's view to (0.25,
    +0.3)): "pole not found", the trial saved as a failed grasp (not
    dropped as a failure to simulate, its misalignment NaN), its reach
    never made (reached 0) and its misalignment that of the hand as
    commanded."""
    import dataclasses

    from isac_drake.runs.autonomous import run_autonomous
    from isac_drake.runs.planning import plan_drawn
    from isac_drake.sim.scenario import scenario_to_yaml
    from isac_drake.smc.model_file import save_model
    from isac_drake.studies.lean_world.run import lean_scenario

    scenario = lean_scenario(teaching=False)
    scenario.autonomy.aim = AimCameraLean()
    spec = dataclasses.replace(plan_drawn(20, 101, region=scenario.object.region)[10],
                               pole_xy=(0.25, 0.3))
    model_path = save_model(smc_model, tmp_path / "m.h5")
    _, trials, result = run_autonomous([spec], scenario_to_yaml(scenario), model_path=model_path,
                                       categories=smc_model.categories, reflex=False,
                                       out=tmp_path / "run", progress=False)
    assert not result.failures and len(trials) == 1
    trial = trials[0]
    assert not trial.pole_found and not trial.outcome.success
    assert trial.draws["reached"] is False
    # the hand as commanded (upright: no reach made, no fit to aim along)
    np.testing.assert_allclose([trial.draws[f"actual_{a}_deg"] for a in ("roll", "pitch", "yaw")],
                               misalignment_deg(RotationMatrix(), trial.pole.lean_deg), atol=1e-9)


@pytest.mark.slow
def test_a_batch_on_the_jig_resumes(tmp_path):
    """Each jig trial records the scenario with its own lean: a resumed
    batch keeps them (it refused them as 'recorded with another scenario')."""
    from isac_drake.runs.planning import plan_batch
    from isac_drake.runs.runner import run_batch
    from isac_drake.runs.trial_functions import simulate_trial
    from isac_drake.sim.scenario import scenario_to_yaml

    scenario = scenario_from_yaml(MIDDLE + "perception: !ScenePerception {}\nservo: !OpenLoopServo {}\n"
                                  "teaching: {misalignment: lean}\n", defaults=load_scenario())
    specs = plan_batch(1, 3, (-6, 6))
    text = scenario_to_yaml(scenario)
    first = run_batch(specs, text, tmp_path, jobs=1, progress=False, trial_fn=simulate_trial)
    assert len(first.saved) == 2 and not first.failures
    again = run_batch(specs, text, tmp_path, jobs=1, progress=False, trial_fn=simulate_trial)
    assert sorted(again.skipped) == sorted(first.saved) and not again.saved

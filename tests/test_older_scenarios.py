"""A scenario or trial file written before today's keys reads as what it
meant (sim/scenario/older_files.py): choices named by a word (the
supervisor's method with a classifier's settings beside it among them), the
visual servo's settings under visual_servo:, the pole under pole:."""

from __future__ import annotations

import re

import pytest
from pydrake.common.yaml import yaml_dump_typed

from isac_drake.sim.configs import (
    CameraPerception, DecideByClassifier, DecideByEstimate, DecideByS1Rule, OpenLoopServo,
    ScenePerception, VisualServo)
from isac_drake.sim.scenario import (
    AUTONOMOUS_SCENARIO, ScenarioError, load_scenario, scenario_from_yaml)

OLDER = ("pole:\n  lean_deg: [2.0, 0.0]\nperception: camera\nservo: visual\n"
         "visual_servo: {rate_hz: 12.0, gain: 0.6, hold_s: 0.4}\n")
TODAY = ("object:\n  lean_deg: [2.0, 0.0]\nperception: !CameraPerception {}\n"
         "servo: !VisualServo {rate_hz: 12.0, gain: 0.6, hold_s: 0.4}\n")


def test_an_older_file_reads_as_todays_file_that_says_the_same():
    older = scenario_from_yaml(OLDER, defaults=load_scenario())
    today = scenario_from_yaml(TODAY, defaults=load_scenario())
    assert yaml_dump_typed(older) == yaml_dump_typed(today)
    assert older.servo == VisualServo(rate_hz=12.0, gain=0.6, hold_s=0.4)
    assert isinstance(older.perception, CameraPerception)


def test_an_older_open_loop_file_keeps_its_choice_and_drops_the_servos_settings():
    s = scenario_from_yaml("perception: scene\nservo: open_loop\nvisual_servo: {gain: 0.6}\n"
                           "operator: {pole_estimate_std_m: 0.002, pull_m: 0.009}\n")
    assert isinstance(s.servo, OpenLoopServo)
    assert s.perception == ScenePerception(estimate_std_m=0.002) and s.operator.pull_m == 0.009
    camera = scenario_from_yaml("operator: {pole_estimate_std_m: 0.002}\n")
    assert isinstance(camera.perception, CameraPerception)  # it measures its own error


@pytest.mark.parametrize("text, message", [
    ("perception: lidar\n",
     "perception 'lidar' is no choice: write perception: !CameraPerception {} or "
     "!ScenePerception {}"),
    ("servo: !OpenLoopServo {gain: 0.5}\n", "unknown key 'servo.gain'"),
])
def test_a_choice_that_is_none_is_refused_in_one_line(text, message):
    with pytest.raises(ScenarioError, match=message) as info:
        scenario_from_yaml(text, "my.yaml")
    assert "\n" not in str(info.value) and "my.yaml" in str(info.value)


def test_an_older_aim_named_by_a_word_reads_as_its_choice():
    from isac_drake.sim.configs import AimCameraLean

    s = scenario_from_yaml("autonomy: {aim: camera_lean, misalignment: lean}\n")
    assert isinstance(s.autonomy.aim, AimCameraLean) and s.autonomy.misalignment == "lean"


@pytest.mark.parametrize("older, today", [
    ("autonomy: {method: lag0, correction: category, templates: blended}\n",
     DecideByClassifier(name="lag0", correction="category", templates="blended")),
    # a classifier named alone kept the settings' older defaults beside it
    ("autonomy: {method: svd}\n", DecideByClassifier(name="svd", correction="estimate")),
    ("autonomy: {method: estimate, correction: category, templates: blended}\n",
     DecideByEstimate()),
    ("autonomy: {method: s1_rule, correction: estimate}\n", DecideByS1Rule()),
    ("autonomy: {correction: category}\n", DecideByEstimate()),  # the built-in method's
])
def test_an_older_method_named_by_a_word_reads_as_its_choice(older, today):
    """A classifier's correction and templates go inside its choice; beside
    another method they did nothing and are dropped."""
    s = scenario_from_yaml(older, defaults=load_scenario(default=AUTONOMOUS_SCENARIO))
    assert s.autonomy.method == today


def test_an_older_trial_files_scenario_reads_as_todays():
    """A trial file's scenario is the whole dump: method, correction and
    templates side by side."""
    today = load_scenario(default=AUTONOMOUS_SCENARIO)
    older = yaml_dump_typed(today).replace(
        "  method: {}\n", "  method: lag0\n  correction: category\n  templates: blended\n")
    assert "method: lag0" in older
    s = scenario_from_yaml(older)
    assert s.autonomy.method == DecideByClassifier(correction="category", templates="blended")
    s.autonomy.method = DecideByEstimate()
    assert yaml_dump_typed(s) == yaml_dump_typed(today)


@pytest.mark.parametrize("text, message", [
    ("autonomy: {method: knn}\n",
     "autonomy.method 'knn' is no choice: write method: !DecideByEstimate {}, "
     "!DecideByS1Rule {} or !DecideByClassifier {name: lag0 | maxlag | corr_less_auto | svd "
     "| mlp}"),
    ("autonomy: {method: !DecideByClassifier {}, templates: blended}\n",
     "autonomy.templates beside a method's tag: a classifier's settings go inside it, "
     "method: !DecideByClassifier {name: lag0, templates: blended}"),
    ("autonomy: {method: !DecideByClassifier {name: knn}}\n",
     "autonomy.method.name must be one of lag0, maxlag, corr_less_auto, svd, mlp, not 'knn'"),
    ("autonomy: {method: !DecideByClassifier {correction: angle}}\n",
     "autonomy.method.correction must be 'category' or 'estimate', not 'angle'"),
    ("autonomy: {method: !DecideByS1Rule {name: lag0}}\n",
     "unknown key 'autonomy.method.name'; known keys here: (none)"),
])
def test_a_method_that_is_none_is_refused_at_load_with_its_key(text, message):
    with pytest.raises(ScenarioError, match=re.escape(message)) as info:
        scenario_from_yaml(text, "my.yaml")
    assert "\n" not in str(info.value) and "my.yaml" in str(info.value)

"""Scenario files: typo checking, validation, the shipped default."""

from __future__ import annotations

import dataclasses
import re

import pytest

from isac_drake.sim.scenario import (
    AUTONOMOUS_SCENARIO, AutonomyConfig, OperatorConfig, Scenario, ScenarioError,
    default_scenario_path, load_scenario, scenario_data, scenario_from_yaml, scenario_to_yaml)


def test_unknown_top_level_key_is_refused_by_name():
    with pytest.raises(ScenarioError, match="speeed"):
        scenario_from_yaml("speeed: 1\n")


def test_unknown_nested_key_is_refused_by_name():
    with pytest.raises(ScenarioError, match="speeed") as info:
        scenario_from_yaml("operator: {speeed: 1}\n", origin="my_trial.yaml")
    assert "my_trial.yaml" in str(info.value)  # says which file


def test_unknown_key_in_a_sensor_is_refused():
    with pytest.raises(ScenarioError, match="rate_hertz"):
        scenario_from_yaml("sensors: {touch: {rate_hertz: 50}}\n")


def test_a_range_needs_two_numbers():
    with pytest.raises(ScenarioError, match=r"operator\.servo_s must be a range \[lo, hi\]") as info:
        scenario_from_yaml("operator: {servo_s: [0.3]}\n")
    assert "[0.3]" in str(info.value)


def test_a_range_must_be_ordered():
    with pytest.raises(ScenarioError, match=r"operator\.reaction_delay_s"):
        scenario_from_yaml("operator: {reaction_delay_s: [0.3, 0.1]}\n")


def test_bad_rates_and_periods_are_refused_together():
    with pytest.raises(ScenarioError) as info:
        scenario_from_yaml("sensors: {touch: {rate_hz: 0}}\ncontrol_period_s: -1\n")
    message = str(info.value)
    assert "sensors.touch.rate_hz must be > 0" in message
    assert "control_period_s must be > 0" in message


def test_scenario_error_is_a_value_error():
    assert issubclass(ScenarioError, ValueError)


def test_missing_file_is_named(tmp_path):
    missing = tmp_path / "nowhere" / "trial.yaml"
    with pytest.raises(ScenarioError, match="cannot read scenario") as info:
        load_scenario(missing)
    assert str(missing) in str(info.value)


def test_a_file_names_only_what_it_changes(tmp_path):
    path = tmp_path / "fast.yaml"
    path.write_text("sensors:\n  force_torque: {rate_hz: 50.0}\noperator:\n  pull_m: 0.01\n")
    s = load_scenario(path)
    assert s.sensors.force_torque.rate_hz == 50.0
    assert s.sensors.force_torque.noise_scale == 1.0  # untouched sibling keeps its default
    assert s.operator.pull_m == 0.01
    assert s.operator.servo_s == OperatorConfig().servo_s
    assert s.plant_config.time_step == Scenario().plant_config.time_step


def test_default_yaml_equals_the_dataclass_defaults():
    path = default_scenario_path()
    assert path.name == "teleop_trial.yaml"
    loaded = load_scenario()
    defaults = Scenario()
    # Drake's config structs have no value equality: compare the rest field
    # by field, and everything through its YAML form.
    for f in dataclasses.fields(Scenario):
        if f.name not in ("plant_config", "simulator_config"):
            assert getattr(loaded, f.name) == getattr(defaults, f.name), f.name
    assert scenario_to_yaml(loaded) == scenario_to_yaml(defaults)
    # and the file spells out every value (it documents the defaults) but
    # the autonomy's, which diagrams/autonomous_reflex.yaml spells out
    spelled = scenario_data(scenario_to_yaml(defaults))
    del spelled["autonomy"]
    assert scenario_data(path.read_text()) == spelled


def test_autonomous_yaml_spells_out_the_autonomy_defaults():
    path = default_scenario_path(AUTONOMOUS_SCENARIO)
    loaded = load_scenario(default=AUTONOMOUS_SCENARIO)
    assert loaded.autonomy == AutonomyConfig()
    assert loaded.max_duration_s > Scenario().max_duration_s  # room for the re-approaches
    assert set(scenario_data(path.read_text())["autonomy"]) == {
        f.name for f in dataclasses.fields(AutonomyConfig)}


def _merged(base: dict, changes: dict) -> dict:
    out = dict(base)
    for key, value in changes.items():
        out[key] = _merged(base[key], value) if isinstance(value, dict) else value
    return out


def test_the_autonomous_yaml_changes_only_its_keys_of_the_teleop_yaml():
    teleop = scenario_data(scenario_to_yaml(load_scenario()))
    autonomous = scenario_data(scenario_to_yaml(load_scenario(default=AUTONOMOUS_SCENARIO)))
    changes = scenario_data(default_scenario_path(AUTONOMOUS_SCENARIO).read_text())
    assert autonomous == _merged(teleop, changes)
    assert autonomous["max_duration_s"] != teleop["max_duration_s"]


def test_scenarios_load_over_the_teleop_yaml(tmp_path, monkeypatch):
    """Layered as Drake does: the shipped teleop_trial.yaml first, then the
    autonomous file over it, then a user's file over the built-in files of
    the command that loads it, so a change to the teleop file reaches them
    all and a one-key file for an autonomous run keeps the autonomous file's
    settings (its max_duration_s among them)."""
    import isac_drake.sim.scenario.loading as scenario_module

    shipped = {name: default_scenario_path(name)
               for name in ("teleop_trial.yaml", AUTONOMOUS_SCENARIO)}
    teleop = tmp_path / "teleop_trial.yaml"
    teleop.write_text(shipped["teleop_trial.yaml"].read_text().replace(
        "pull_m: 0.008", "pull_m: 0.009"))
    monkeypatch.setattr(scenario_module, "default_scenario_path",
                        lambda name="teleop_trial.yaml": teleop if name == "teleop_trial.yaml"
                        else shipped[name])
    assert scenario_module.load_scenario().operator.pull_m == 0.009
    autonomous = scenario_module.load_scenario(default=AUTONOMOUS_SCENARIO)
    assert autonomous.operator.pull_m == 0.009 and autonomous.max_duration_s == 25.0
    mine = tmp_path / "mine.yaml"
    mine.write_text("autonomy: {max_retries: 1}\n")
    layered = scenario_module.load_scenario(mine, default=AUTONOMOUS_SCENARIO)
    assert layered.operator.pull_m == 0.009 and layered.autonomy.max_retries == 1
    assert layered.max_duration_s == 25.0  # the autonomous file's, not the teleop one's
    assert scenario_module.load_scenario(mine).max_duration_s == Scenario().max_duration_s


def test_the_lean_world_file_layers_over_the_command_that_loads_it():
    """diagrams/lean_world.yaml, given to `autonomous --scenario`, runs with
    the autonomous file's settings, as its header says."""
    lean = default_scenario_path("lean_world.yaml")
    assert "over\n# diagrams/autonomous_reflex.yaml for the autonomy" in lean.read_text()
    autonomous = load_scenario(lean, default=AUTONOMOUS_SCENARIO)
    assert autonomous.max_duration_s == 25.0 and autonomous.autonomy.misalignment == "lean"
    assert load_scenario(lean).max_duration_s == 15.0  # to teach: over teleop_trial.yaml


def test_the_simulator_config_is_drakes_and_validated():
    s = scenario_from_yaml("simulator_config: {accuracy: 0.001}\n")
    assert s.simulator_config.accuracy == 0.001
    assert s.simulator_config.integration_scheme == "runge_kutta3"  # the rest: defaults
    with pytest.raises(ScenarioError, match=re.escape("unknown key 'simulator_config.acuracy'")):
        scenario_from_yaml("simulator_config: {acuracy: 0.001}\n")
    with pytest.raises(ScenarioError, match=re.escape("simulator_config.integration_scheme")):
        scenario_from_yaml("simulator_config: {integration_scheme: rk99}\n")
    with pytest.raises(ScenarioError, match=re.escape("unknown key 'plant_config.time_stepp'")):
        scenario_from_yaml("plant_config: {time_stepp: 0.001}\n")


@pytest.mark.parametrize("text, needle", [
    ("autonomy: {method: knn}", "autonomy.method"),
    ("autonomy: {method: !DecideByClassifier {name: knn}}", "autonomy.method.name must be one of"),
    ("autonomy: {method: !DecideByClassifier {correction: angle}}",
     "autonomy.method.correction"),
    ("autonomy: {max_retries: -1}", "autonomy.max_retries"),
    ("autonomy: {reflexes: true}", "unknown key 'autonomy.reflexes'"),
    ("autonomy: {min_score: 1.5}", "autonomy.min_score must be within [-1, 1]"),
    ("autonomy: {min_score: .nan}", "autonomy.min_score"),
    ("autonomy: {axes: [roll, twist]}", "autonomy.axes must name each of roll, pitch, yaw"),
    ("autonomy: {axes: [roll, roll]}", "autonomy.axes"),
])
def test_bad_autonomy_settings_are_named(text, needle):
    with pytest.raises(ScenarioError, match=re.escape(needle)):
        scenario_from_yaml(text)


def test_yaml_round_trip_keeps_a_change():
    s = Scenario()
    s.operator.approach_speed_mps = [0.01, 0.02]
    s.plant_config.time_step = 0.001
    back = scenario_from_yaml(scenario_to_yaml(s))
    assert back.operator.approach_speed_mps == [0.01, 0.02]
    assert back.plant_config.time_step == 0.001
    assert scenario_to_yaml(back) == scenario_to_yaml(s)


def test_defaults_are_not_shared_between_instances():
    a, b = Scenario(), Scenario()
    a.operator.servo_s[0] = 9.0
    a.sensors.touch.noise_scale = 0.0
    assert b.operator.servo_s == [1.3, 1.7]
    assert b.sensors.touch.noise_scale == 1.0

"""The scenario of a trial: what the world and the robot are, from YAML.

    loading.py       the loader: config structs (sim/configs.py) read by
                     yaml_load_typed, layered over the built-in files
    checks.py        the checks of the values once loaded
    reachability.py  where the arm can grasp: the reach map's inverse
                     kinematics, which the checks ask

Everything a caller needs is importable from here:
`from isac_drake.sim.scenario import load_scenario, Scenario`.
"""

from isac_drake.sim.configs import (
    AutonomyConfig, CameraConfig, CameraPerception, DecideByClassifier, DecideByEstimate,
    DecideByS1Rule, OpenLoopServo, OperatorConfig,
    OutcomeConfig, Pole, ReachErrorConfig, RegionConfig, Scenario, ScenePerception,
    TeachingConfig, Tube, VisualServo)
from isac_drake.sim.scenario.loading import (
    AUTONOMOUS_SCENARIO, TELEOP_SCENARIO, ScenarioError, default_scenario_path, load_scenario,
    scenario_at, scenario_data, scenario_from_yaml, scenario_leaning, scenario_to_yaml,
    teaching_positions)
from isac_drake.sim.sensors.settings import ForceTorqueConfig, SensorConfig, SensorsConfig

__all__ = [
    "AUTONOMOUS_SCENARIO", "TELEOP_SCENARIO", "AutonomyConfig", "CameraConfig",
    "CameraPerception", "DecideByClassifier", "DecideByEstimate", "DecideByS1Rule",
    "ForceTorqueConfig", "OpenLoopServo", "OperatorConfig",
    "OutcomeConfig", "Pole", "ReachErrorConfig", "RegionConfig", "Scenario", "ScenarioError",
    "ScenePerception", "SensorConfig", "SensorsConfig", "TeachingConfig", "Tube", "VisualServo",
    "default_scenario_path", "load_scenario",
    "scenario_at", "scenario_data", "scenario_from_yaml", "scenario_leaning",
    "scenario_to_yaml", "teaching_positions",
]

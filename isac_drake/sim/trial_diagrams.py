"""One teleoperated trial: build the diagram, simulate it, return the Trial."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator, SimulatorStatus
from pydrake.systems.framework import Diagram, DiagramBuilder

from isac_drake.sim.perception import ScenePoleEstimator
from isac_drake.sim.robot import ARM_JOINTS, HAND, HOME_Q, IsacHandles
from isac_drake.sim.scenario import Scenario, scenario_to_yaml
from isac_drake.sim.station import BUS_CHANNELS, initialize_station, make_station, station_plant
from isac_drake.sim.recorder import TrialRecorder
from isac_drake.sim.sources.operator import OperatorParams, TeleopSource, sample_operator
from isac_drake.data.trial import Trial
from isac_drake.sim.visualization import add_visualization


class SimulationError(RuntimeError):
    """A trial whose simulation did not complete."""


@dataclass
class TrialDiagram:
    diagram: Diagram
    recorder: TrialRecorder
    operator: OperatorParams


def home_hand_pose(plant):
    """X_WH with the arm at HOME_Q."""
    context = plant.CreateDefaultContext()
    isac = plant.GetModelInstanceByName("isac")
    for name, value in zip(ARM_JOINTS, HOME_Q):
        plant.GetJointByName(name, isac).set_angle(context, float(value))
    return plant.GetBodyByName(HAND, isac).EvalPoseInWorld(context)


def connect_command_source(builder: DiagramBuilder, station, source) -> None:
    """The command source (teleop or autonomy) sees the bus and drives the station."""
    builder.Connect(station.GetOutputPort("sensor_bus"), source.GetInputPort("sensor_bus"))
    builder.Connect(source.GetOutputPort("hand_pose_command"),
                    station.GetInputPort("hand_pose_command"))
    builder.Connect(source.GetOutputPort("finger_command"), station.GetInputPort("finger_command"))


def finish_trial_diagram(builder: DiagramBuilder, station, source, scenario: Scenario, handles,
                         visualize: str, name: str):
    """Adds the recorder and the visualizer, builds the Diagram `name`;
    returns (diagram, recorder)."""
    scene_graph = station.GetSubsystemByName("scene_graph")
    recorder = TrialRecorder(builder, station, source, scenario, handles,
                             handles.pad_geometries(scene_graph.model_inspector()))
    add_visualization(builder, station, visualize)
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram, recorder


def build_teleop_trial(scenario: Scenario, category: float, seed: int,
                       visualize: str = "none") -> TrialDiagram:
    """The diagram "teleop_trial": station + operator + recorder."""
    rng = np.random.default_rng(seed)
    pole = ScenePoleEstimator(tuple(scenario.pole.position), scenario.operator.pole_estimate_std_m)
    operator = sample_operator(scenario.operator, category, rng, pole)

    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_station(scenario))
    plant = station_plant(station)
    handles = IsacHandles(plant, plant.GetModelInstanceByName("isac"), None)
    teleop = builder.AddNamedSystem("teleop", TeleopSource(
        operator, scenario.operator, [c.name for c in BUS_CHANNELS], home_hand_pose(plant),
        scenario.pole.grasp_height, scenario.operator_period_s))
    connect_command_source(builder, station, teleop)
    diagram, recorder = finish_trial_diagram(builder, station, teleop, scenario, handles,
                                             visualize, "teleop_trial")
    return TrialDiagram(diagram, recorder, operator)


def simulate_until_done(diagram: Diagram, scenario: Scenario, seed: int, trial_id: str,
                        visualize: str = "none", who: str = "the operator"):
    """Simulates a trial diagram (with a "station") until its command source
    reports termination; returns the root context. Seeds the noise from
    `seed`; real time when visualized."""
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.SetRandomContext(context, RandomGenerator(int(seed) % 2**32))
    initialize_station(diagram.GetSubsystemByName("station"), context)
    if visualize != "none":
        simulator.set_target_realtime_rate(1.0)
    simulator.Initialize()
    status = simulator.AdvanceTo(scenario.max_duration_s)
    if status.reason() != SimulatorStatus.ReturnReason.kReachedTerminationCondition:
        raise SimulationError(
            f"trial {trial_id}: {who} had not finished after {scenario.max_duration_s} s "
            "of simulated time (raise max_duration_s in the scenario?)")
    return context  # (pybind keeps the simulator alive with its context)


def run_trial(scenario: Scenario, category: int, seed: int, trial_id: str,
              visualize: str = "none") -> Trial:
    """Simulates one teleoperated trial. Same scenario and seed: the same
    trial, bit for bit."""
    built = build_teleop_trial(scenario, category, seed, visualize)
    context = simulate_until_done(built.diagram, scenario, seed, trial_id, visualize)
    return built.recorder.trial(
        context, trial_id=trial_id, category=category, seed=seed,
        scenario_text=scenario_to_yaml(scenario), operator=built.operator.as_dict())

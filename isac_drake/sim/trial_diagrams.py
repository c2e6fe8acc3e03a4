"""The two trial diagrams, built and simulated, each trial returned as a Trial:

    teleop_trial       station + scripted operator (TeleopSource) + recorder
    autonomous_reflex  station + autonomous source + SMC supervisor + recorder

Same scenario and seed (and model): the same trial, bit for bit (but for
the supervisor's measured latency_ms and cpu_ms).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorStatus
from pydrake.systems.framework import Diagram, DiagramBuilder

from isac_drake.data.trial import ServoRecord, Trial
from isac_drake.sim.objects import object_kind, standing_for_trial
from isac_drake.sim.recording.recorder import TrialRecorder
from isac_drake.sim.robot import ARM_JOINTS, HAND, HOME_Q, IsacHandles
from isac_drake.sim.scenario import Scenario, scenario_leaning, scenario_to_yaml
from isac_drake.sim.sensors.bus import BUS_NAMES, bus_period
from isac_drake.sim.sources.autonomy import AutonomousSource
from isac_drake.sim.sources.draws import AutonomousParams, leaning, sample_autonomy
from isac_drake.sim.sources.operator import OperatorParams, TeleopSource, sample_operator
from isac_drake.sim.station import initialize_station, make_station, station_plant
from isac_drake.sim.supervisor import SmcSupervisor
from isac_drake.sim.supervisor_method import supervisor_arguments
from isac_drake.sim.visualization import visualization
from isac_drake.smc.model import SmcModel


class SimulationError(RuntimeError):
    """A trial whose simulation did not complete."""


@dataclass
class TrialDiagram:
    diagram: Diagram
    recorder: TrialRecorder
    operator: OperatorParams
    scenario: Scenario  # the trial's own: on the jig, the pole leaning by the category


@dataclass
class AutonomousDiagram:
    diagram: Diagram
    recorder: TrialRecorder
    params: AutonomousParams
    supervisor: SmcSupervisor | None
    scenario: Scenario  # the trial's own: the pole leaning as params say


def home_hand_pose(plant):
    """X_WH with the arm at HOME_Q."""
    context = plant.CreateDefaultContext()
    isac = plant.GetModelInstanceByName("isac")
    for name, value in zip(ARM_JOINTS, HOME_Q):
        plant.GetJointByName(name, isac).set_angle(context, float(value))
    return plant.GetBodyByName(HAND, isac).EvalPoseInWorld(context)


def connect_command_source(builder: DiagramBuilder, station, source) -> None:
    """The command source (teleop or autonomy) sees the bus and the pole
    estimate and drives the station (its motor state tells the perception
    when to look)."""
    builder.Connect(station.GetOutputPort("sensor_bus"), source.GetInputPort("sensor_bus"))
    builder.Connect(station.GetOutputPort("pole_estimate"), source.GetInputPort("pole_estimate"))
    builder.Connect(source.GetOutputPort("motor_state"), station.GetInputPort("motor_state"))
    builder.Connect(source.GetOutputPort("hand_pose_command"),
                    station.GetInputPort("hand_pose_command"))
    builder.Connect(source.GetOutputPort("finger_command"), station.GetInputPort("finger_command"))


def _add_station(builder: DiagramBuilder, scenario: Scenario, visualize: str, *, seed: int,
                 servo: bool = False):
    """The station "station" (with the `visualize` visualizers, and the
    visual servo with servo=True); returns (station, handles)."""
    station = builder.AddNamedSystem("station", make_station(
        scenario, seed=seed, visualization=visualization(visualize), servo=servo))
    plant = station_plant(station)
    return station, IsacHandles(plant, plant.GetModelInstanceByName("isac"))


def _finish(builder: DiagramBuilder, station, source, *, scenario: Scenario, handles,
            name: str):
    """Adds the recorder, builds the Diagram `name`; returns (diagram, recorder)."""
    scene_graph = station.GetSubsystemByName("scene_graph")
    recorder = TrialRecorder(builder, station, source, scenario=scenario, handles=handles,
                             pad_geometries=handles.pad_geometries(scene_graph.model_inspector()))
    diagram = builder.Build()
    diagram.set_name(name)
    return diagram, recorder


def _sample_period(scenario: Scenario) -> float:
    """The bus's: that of the fastest sensor."""
    return bus_period(scenario.sensors)


# -- teleoperated --------------------------------------------------------------

@dataclass
class TrialAssembly:
    """A trial diagram before it is built: its builder with the station and
    the command source (and the supervisor) added and wired; the recorder
    (or a benchmark's loggers) comes next."""

    builder: DiagramBuilder
    station: Diagram
    source: object
    handles: IsacHandles
    params: object  # OperatorParams or AutonomousParams
    supervisor: SmcSupervisor | None = None
    scenario: Scenario | None = None  # the trial's own (the pole's lean drawn)


def assemble_teleop_trial(scenario: Scenario, category: float, seed: int, *,
                          visualize: str = "none") -> TrialAssembly:
    """Station + operator, wired, not built. With teaching.misalignment
    "lean" the category leans the pole (the jig) and the operator aims
    upright (his intended roll, category_deg, is 0)."""
    rng = np.random.default_rng(seed)
    jig = scenario.teaching.misalignment == "lean"
    operator = sample_operator(scenario.operator, 0.0 if jig else category, rng)
    if jig:  # (its draw after the operator's: his draws as at an upright pole)
        pitch = float(rng.normal(0.0, scenario.teaching.jig_pitch_std_deg))
        scenario = scenario_leaning(scenario, (float(category), pitch))
    scenario = standing_for_trial(scenario, seed)

    builder = DiagramBuilder()
    station, handles = _add_station(builder, scenario, visualize, seed=seed)
    teleop = builder.AddNamedSystem("teleop", TeleopSource(
        operator, scenario.operator, BUS_NAMES,
        X_WH_home=home_hand_pose(handles.plant), grasp_height=scenario.object.grasp_height,
        near_face_m=object_kind(scenario.object).near_face_m(),
        period=scenario.operator_period_s))
    connect_command_source(builder, station, teleop)
    return TrialAssembly(builder, station, teleop, handles, operator, scenario=scenario)


def build_teleop_trial(scenario: Scenario, category: float, seed: int, *,
                       visualize: str = "none") -> TrialDiagram:
    """The diagram "teleop_trial": station + operator + recorder."""
    a = assemble_teleop_trial(scenario, category, seed, visualize=visualize)
    diagram, recorder = _finish(a.builder, a.station, a.source, scenario=a.scenario,
                                handles=a.handles, name="teleop_trial")
    return TrialDiagram(diagram, recorder, a.params, a.scenario)


def run_trial(scenario: Scenario, category: int, seed: int, *, trial_id: str | None = None,
              visualize: str = "none") -> Trial:
    """Simulates one teleoperated trial. Same scenario and seed: the same
    trial, bit for bit. trial_id: the file name it is saved under (default:
    from the roll and the seed, ``roll+10_seed3``)."""
    trial_id = default_trial_id(category, seed) if trial_id is None else trial_id
    built = build_teleop_trial(scenario, category, seed, visualize=visualize)
    context = simulate_until_done(built.diagram, scenario, seed, trial_id=trial_id,
                                  visualize=visualize)
    return built.recorder.trial(
        context, trial_id=trial_id, category=category, seed=seed,
        scenario_text=scenario_to_yaml(built.scenario), draws=built.operator.as_dict())


def default_trial_id(category: float, seed: int) -> str:
    """A trial's id when none is given: its roll and its seed."""
    return f"roll{int(round(category)):+03d}_seed{int(seed)}"


# -- autonomous ----------------------------------------------------------------

def assemble_autonomous_trial(scenario: Scenario, model: SmcModel, reach, *,
                              seed: int, visualize: str = "none", supervisor: bool = True,
                              reflex: bool | None = None) -> TrialAssembly:
    """Station + autonomous source (+ supervisor), wired, not built. reach:
    a data.reach.ReachSpec, or a number: that roll (pitch and yaw drawn)."""
    model.check_channels(BUS_NAMES)
    rng = np.random.default_rng(seed)
    a = scenario.autonomy
    params = sample_autonomy(a, reach, rng, operator=scenario.operator,
                             reflex=reflex)
    scenario = standing_for_trial(scenario, seed)
    if a.misalignment == "lean":
        params = leaning(params, oracle=a.aim.knows_the_lean)
        scenario = scenario_leaning(scenario, [params.lean_roll_deg, params.lean_pitch_deg])
        turn = object_kind(scenario.object).turn_deg
        if a.aim.knows_the_lean and a.aim.meets_turn and turn != 0.0:  # the true turn too
            params = replace(params, orbit_deg=-float(turn))
    if params.reflex and not supervisor:
        raise ValueError("the reflex needs the supervisor")
    sample_period = _sample_period(scenario)

    builder = DiagramBuilder()
    station, handles = _add_station(builder, scenario, visualize, seed=seed, servo=True)
    visual = station.HasOutputPort("servo_correction")  # the scenario's servo is visual
    source = builder.AddNamedSystem("autonomy", AutonomousSource(
        model, params, BUS_NAMES, X_WH_home=home_hand_pose(handles.plant),
        grasp_height=scenario.object.grasp_height, period=scenario.operator_period_s,
        sample_period=sample_period,
        servo_period=1.0 / scenario.servo.rate_hz if visual else 0.0))
    connect_command_source(builder, station, source)
    if visual:
        builder.Connect(station.GetOutputPort("servo_correction"),
                        source.GetInputPort("servo_correction"))
    smc = None
    if supervisor:
        smc = builder.AddNamedSystem("supervisor", SmcSupervisor(
            model, BUS_NAMES, sample_period, **supervisor_arguments(a.method),
            min_score=a.min_score, axes=tuple(a.axes), acting=params.reflex))
        builder.Connect(station.GetOutputPort("sensor_bus"), smc.GetInputPort("sensor_bus"))
        builder.Connect(source.GetOutputPort("motor_state"), smc.GetInputPort("motor_state"))
        builder.Connect(source.GetOutputPort("fixation_target"),
                        smc.GetInputPort("fixation_target"))
        if params.reflex:
            builder.Connect(smc.GetOutputPort("correction_command"),
                            source.GetInputPort("correction_command"))
    return TrialAssembly(builder, station, source, handles, params, smc, scenario)


def build_autonomous_trial(scenario: Scenario, model: SmcModel, reach, *, seed: int,
                           visualize: str = "none", supervisor: bool = True,
                           reflex: bool | None = None) -> AutonomousDiagram:
    """The diagram "autonomous_reflex". reflex (default: scenario.autonomy.reflex)
    off keeps the supervisor, which records its verdicts, but nothing acts on
    them; supervisor=False leaves it out (for benchmarks)."""
    a = assemble_autonomous_trial(scenario, model, reach, seed=seed, visualize=visualize,
                                  supervisor=supervisor, reflex=reflex)
    diagram, recorder = _finish(a.builder, a.station, a.source, scenario=a.scenario,
                                handles=a.handles, name="autonomous_reflex")
    return AutonomousDiagram(diagram, recorder, a.params, a.supervisor, a.scenario)


def run_autonomous_trial(scenario: Scenario, model: SmcModel, reach, *, seed: int,
                         trial_id: str | None = None, visualize: str = "none",
                         supervisor: bool = True, reflex: bool | None = None) -> Trial:
    """Simulates one autonomous trial; the grasp outcome comes from physics.
    Same scenario, model and seed: the same trial, bit for bit (but for the
    decisions' measured latency_ms and cpu_ms). trial_id: as run_trial's (``auto_seed3``)."""
    trial_id = f"auto_seed{int(seed)}" if trial_id is None else trial_id
    built = build_autonomous_trial(scenario, model, reach, seed=seed, visualize=visualize,
                                   supervisor=supervisor, reflex=reflex)
    context = simulate_until_done(built.diagram, scenario, seed, trial_id=trial_id,
                                  visualize=visualize, who="the autonomous run")
    decisions = ()
    if built.supervisor is not None:
        decisions = built.supervisor.decisions(built.supervisor.GetMyContextFromRoot(context))
    return built.recorder.trial(
        context, trial_id=trial_id, category=int(round(built.params.roll_deg)), seed=seed,
        scenario_text=scenario_to_yaml(built.scenario), draws=built.params.as_dict(),
        decisions=decisions, servo=servo_record(built.diagram, context, scenario.servo))


def servo_record(diagram: Diagram, context, servo) -> ServoRecord:
    """How the autonomous trial's reach was servoed (servo: the scenario's
    choice), but for where the palm ended (the recorder measures it from the
    joint log)."""
    source = diagram.GetSubsystemByName("autonomy")
    frames, mode = (), servo.name
    if servo.sees_the_hand:
        servo = diagram.GetSubsystemByName("station").GetSubsystemByName("visual_servo")
        frames = servo.frames(servo.GetMyContextFromRoot(context))
    nan3 = (float("nan"),) * 3
    return ServoRecord(mode=mode, lost=source.servo_lost(source.GetMyContextFromRoot(context)),
                       taught_offset_m=tuple(float(v) for v in source.taught_palm_offset()),
                       placed_offset_m=nan3, frames=frames)


# -- simulating ------------------------------------------------------------------

def trial_simulator(diagram: Diagram, scenario: Scenario, seed: int, *,
                    visualize: str = "none") -> Simulator:
    """The initialized Simulator of a trial diagram, at t = 0, as
    `simulate_until_done` runs it (the one place that sets a trial's
    simulator up, so that a trial simulated again is the same trial)."""
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    diagram.SetRandomContext(context, RandomGenerator(int(seed) % 2**32))
    initialize_station(diagram.GetSubsystemByName("station"), context)
    if visualize != "none" and scenario.simulator_config.target_realtime_rate == 0.0:
        simulator.set_target_realtime_rate(1.0)
    simulator.Initialize()
    return simulator


def simulate_until_done(diagram: Diagram, scenario: Scenario, seed: int, *, trial_id: str,
                        visualize: str = "none", who: str = "the operator"):
    """Simulates a trial diagram (with a "station") under the scenario's
    simulator_config until its command source reports termination; returns
    the root context. Seeds the noise from `seed`; real time when visualized
    (unless the config asks for another rate)."""
    simulator = trial_simulator(diagram, scenario, seed, visualize=visualize)
    context = simulator.get_mutable_context()
    status = simulator.AdvanceTo(scenario.max_duration_s)
    if status.reason() != SimulatorStatus.ReturnReason.kReachedTerminationCondition:
        raise SimulationError(
            f"trial {trial_id}: {who} had not finished after {scenario.max_duration_s} s "
            "of simulated time (raise max_duration_s in the scenario?)")
    return context  # (pybind keeps the simulator alive with its context)

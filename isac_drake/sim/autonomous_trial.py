"""One autonomous trial: the diagram "autonomous_reflex" (station + autonomous
source + supervisor + recorder), simulated, returned as a Trial."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder

from isac_drake.sim.sources.autonomy import AutonomousParams, AutonomousSource
from isac_drake.sim.recorder import TrialRecorder
from isac_drake.sim.robot import IsacHandles
from isac_drake.sim.scenario import Scenario, scenario_to_yaml
from isac_drake.sim.trial_diagrams import (
    connect_command_source, finish_trial_diagram, home_hand_pose, simulate_until_done)
from isac_drake.smc.model import SmcModel
from isac_drake.sim.station import BUS_CHANNELS, make_station, station_plant
from isac_drake.sim.supervisor import SmcSupervisor
from isac_drake.data.trial import Trial

BUS_NAMES = tuple(c.name for c in BUS_CHANNELS)


@dataclass
class AutonomousDiagram:
    diagram: Diagram
    recorder: TrialRecorder
    params: AutonomousParams
    supervisor: SmcSupervisor | None


def sample_params(scenario: Scenario, roll_deg: float, rng: np.random.Generator,
                  reflex: bool | None = None) -> AutonomousParams:
    a = scenario.autonomy
    return AutonomousParams(
        roll_deg=float(roll_deg),
        actual_roll_deg=float(roll_deg + rng.normal(0.0, a.roll_error_std_deg)),
        reflex=a.reflex if reflex is None else bool(reflex),
        max_retries=int(a.max_retries), verdict_timeout_s=float(a.verdict_timeout_s),
        approach_timeout_factor=float(a.approach_timeout_factor))


def build_autonomous_trial(scenario: Scenario, model: SmcModel, roll_deg: float, seed: int,
                           visualize: str = "none", supervisor: bool = True,
                           reflex: bool | None = None) -> AutonomousDiagram:
    """The diagram "autonomous_reflex". reflex (default: scenario.autonomy.reflex)
    off keeps the supervisor, which records its verdicts, but nothing acts on
    them; supervisor=False leaves it out (for benchmarks)."""
    model.check_channels(BUS_NAMES)
    rng = np.random.default_rng(seed)
    params = sample_params(scenario, roll_deg, rng, reflex)
    if params.reflex and not supervisor:
        raise ValueError("the reflex needs the supervisor")
    s = scenario.sensors
    sample_period = 1.0 / max(c.rate_hz for c in (s.arm_position, s.finger_position,
                                                  s.force_torque, s.proximity, s.touch))

    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_station(scenario))
    plant = station_plant(station)
    handles = IsacHandles(plant, plant.GetModelInstanceByName("isac"), None)
    source = builder.AddNamedSystem("autonomy", AutonomousSource(
        model, params, BUS_NAMES, home_hand_pose(plant), scenario.operator_period_s,
        sample_period))
    connect_command_source(builder, station, source)
    smc = None
    if supervisor:
        a = scenario.autonomy
        smc = builder.AddNamedSystem("supervisor", SmcSupervisor(
            model, BUS_NAMES, sample_period, method=a.method, min_score=a.min_score,
            correction=a.correction))
        builder.Connect(station.GetOutputPort("sensor_bus"), smc.GetInputPort("sensor_bus"))
        builder.Connect(source.GetOutputPort("motor_state"), smc.GetInputPort("motor_state"))
        if params.reflex:
            builder.Connect(smc.GetOutputPort("correction_command"),
                            source.GetInputPort("correction_command"))
    diagram, recorder = finish_trial_diagram(builder, station, source, scenario, handles,
                                             visualize, "autonomous_reflex")
    return AutonomousDiagram(diagram, recorder, params, smc)


def run_autonomous_trial(scenario: Scenario, model: SmcModel, roll_deg: float, seed: int,
                         trial_id: str, visualize: str = "none", supervisor: bool = True,
                         reflex: bool | None = None) -> Trial:
    """Simulates one autonomous trial; the grasp outcome comes from physics.
    Same scenario, model and seed: the same trial, bit for bit (but for the
    decisions' measured latency_ms)."""
    built = build_autonomous_trial(scenario, model, roll_deg, seed, visualize, supervisor, reflex)
    context = simulate_until_done(built.diagram, scenario, seed, trial_id, visualize,
                                  who="the autonomous run")
    decisions = ()
    if built.supervisor is not None:
        decisions = built.supervisor.decisions(built.supervisor.GetMyContextFromRoot(context))
    return built.recorder.trial(
        context, trial_id=trial_id, category=int(round(roll_deg)), seed=seed,
        scenario_text=scenario_to_yaml(scenario), operator=built.params.as_dict(),
        decisions=decisions)

"""The head camera's colour video of a recorded trial, by simulating the
trial again.

No trial file holds pixels: `head_camera_frames(trial)` builds the trial's
diagram from its own recorded scenario (`trial.scenario_text`, the trial's
scenario with the pole as it stood) and seed, simulates it, and at each of
the trial's bus times renders the head camera's colour image from the
plant's state then. The camera is the render scene's RgbdSensor
(vision/render_scene.py), posed from the station's state as the perception's
depth camera is: it exists whichever perception the scenario runs, and
rendering it never touches the trial's diagram, so the simulation is the
recorded one. Once the trial has ended, its signals are compared with the
file's, bit for bit; a trial that does not simulate again as recorded raises
ExportError (its frames would be of another trial).

Stopping the simulator at each bus time does not change the trial: the
plant and every sensor are discrete (sampled), so where the simulator stops
between their updates changes no state; the comparison checks it anyway.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from pydrake.systems.analysis import SimulatorStatus

from isac_drake.data.lerobot_export import ExportError
from isac_drake.data.trial import Trial
from isac_drake.sim.objects import object_kind
from isac_drake.sim.scenario import scenario_from_yaml
from isac_drake.sim.station import station_plant
from isac_drake.sim.trial_diagrams import build_teleop_trial, trial_simulator
from isac_drake.sim.vision.head_camera import HEIGHT, WIDTH
from isac_drake.sim.vision.render_scene import StationPoser

__all__ = ["FRAME_SHAPE", "head_camera_frames", "same_recording"]

FRAME_SHAPE = (HEIGHT, WIDTH, 3)


def same_recording(again: Trial, recorded: Trial) -> bool:
    """Whether a trial simulated again logged what the file holds: the bus
    (times and signals), the joints, the commands and the motor events,
    exactly."""
    pairs = [(again.times, recorded.times), (again.signals, recorded.signals),
             (again.joint_times, recorded.joint_times),
             (again.joint_positions, recorded.joint_positions),
             (again.command_times, recorded.command_times),
             (again.commands, recorded.commands)]
    if not all(np.array_equal(np.asarray(a), np.asarray(b)) for a, b in pairs):
        return False
    return ([(e.time, e.state) for e in again.motor_events]
            == [(e.time, e.state) for e in recorded.motor_events])


def head_camera_frames(trial: Trial) -> Iterator[np.ndarray]:
    """The head camera's colour image, (HEIGHT, WIDTH, 3) uint8 RGB, at each
    of `trial.times`, from the trial simulated again (a generator: it
    simulates as it is read). After the last frame it simulates the trial
    to its end and raises ExportError if the trial differs from the file's.
    Teleoperated trials only (an autonomous trial needs its SMC model)."""
    if trial.autonomous:
        raise ExportError(f"trial {trial.trial_id} is autonomous: --video simulates "
                          "teleoperated trials only (an autonomous one needs its SMC model)")
    scenario = scenario_from_yaml(trial.scenario_text, f"trial {trial.trial_id}")
    built = build_teleop_trial(scenario, trial.category, trial.seed)
    simulator = trial_simulator(built.diagram, scenario, trial.seed)
    context = simulator.get_mutable_context()
    plant = station_plant(built.diagram.GetSubsystemByName("station"))
    plant_context = plant.GetMyContextFromRoot(context)
    poser = StationPoser(plant, kind=object_kind(built.scenario.object))
    done = SimulatorStatus.ReturnReason.kReachedTerminationCondition
    for t in np.asarray(trial.times, float):
        if context.get_time() < t:
            status = simulator.AdvanceTo(t)
            if status.reason() == done and context.get_time() < t:
                raise _not_as_recorded(trial)  # it ended before the recorded trial did
        yield poser.scene.render_color(poser.positions(plant.GetPositionsAndVelocities(
            plant_context)))
    status = simulator.AdvanceTo(scenario.max_duration_s)
    if status.reason() != done:
        raise _not_as_recorded(trial)
    again = built.recorder.trial(context, trial_id=trial.trial_id, category=trial.category,
                                 seed=trial.seed, scenario_text=trial.scenario_text,
                                 draws=built.operator.as_dict())
    if not same_recording(again, trial):
        raise _not_as_recorded(trial)


def _not_as_recorded(trial: Trial) -> ExportError:
    return ExportError(f"trial {trial.trial_id} does not simulate again as recorded "
                       "(another version of the simulation, or an altered file): no video of it")

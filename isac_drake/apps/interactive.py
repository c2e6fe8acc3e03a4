"""The interactive teleoperation session: the console (sim/sources/console.py)
drives the station in real time in Meshcat; every completed recording is
saved into a dataset folder (`isac-smc interactive`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from isac_drake.data.motor import MotorState
from isac_drake.sim.scenario import Scenario

STATUS_PERIOD_S = 0.2
VIEW_PERIOD_S = 1 / 30


class ConsoleStatus:
    """On-page text: the motor state, the contact force and the recording
    state, as labels of (inert) buttons and a read-out slider."""

    def __init__(self, meshcat):
        self._meshcat = meshcat
        self._labels: dict[str, str] = {}
        meshcat.AddSlider("contact force [N]", 0.0, 200.0, 0.1, 0.0)

    def _label(self, key: str, text: str):
        old = self._labels.get(key)
        if old == text:
            return
        if old is not None:
            self._meshcat.DeleteButton(old)
        self._meshcat.AddButton(text)
        self._labels[key] = text

    def show(self, state: MotorState, force_n: float, recording: bool, *, saved: int):
        self._label("state", f"motor state: {state.label}")
        self._label("recording", "● recording (Space stops)" if recording
                    else f"not recording ({saved} saved)")
        self._meshcat.SetSliderValue("contact force [N]", min(200.0, round(force_n, 1)))


def total_contact_force(contact_results) -> float:
    """Sum of the contact force magnitudes (hydroelastic and point) [N]."""
    total = 0.0
    for i in range(contact_results.num_hydroelastic_contacts()):
        total += np.linalg.norm(contact_results.hydroelastic_contact_info(i).F_Ac_W().translational())
    for i in range(contact_results.num_point_pair_contacts()):
        total += np.linalg.norm(contact_results.point_pair_contact_info(i).contact_force())
    return float(total)


def next_trial_id(out, category: int) -> str:
    from isac_drake.data.trial_file import trial_path

    n = 0
    while trial_path(out, f"human_roll{category:+03d}_{n:04d}").exists():
        n += 1
    return f"human_roll{category:+03d}_{n:04d}"


def run_session(scenario: Scenario, category: int, out, *, meshcat, say=print,
                should_stop=lambda: False) -> list:
    """Runs the console until Quit (or `should_stop()`); saves every
    completed recording into the dataset folder `out`; returns their paths."""
    session = _build_session(scenario, category, meshcat)
    # Look at the hand and the pole from the front right.
    pole = np.asarray(scenario.pole.position, dtype=float)
    meshcat.SetCameraPose(pole + [0.55, -0.9, 0.35], pole + [-0.12, 0.0, 0.0])
    saved: list = []
    try:
        _loop(session, out, saved=saved, say=say, should_stop=should_stop)
    except KeyboardInterrupt:
        if session.console()[0]:
            say("interrupted while recording: that recording is discarded (stop it with Space "
                "to keep it)")
        raise
    return saved


@dataclass
class _Session:
    """The running diagram "interactive_teleop" and what the loop reads."""

    simulator: object
    context: object
    source: object  # the InteractiveSource
    station: object
    recorder: object
    status: ConsoleStatus
    category: int
    scenario_text: str

    def console(self):
        """[recording (0/1), recordings started, record start time]."""
        return self.source.GetOutputPort("console").Eval(
            self.source.GetMyContextFromRoot(self.context))


def _build_session(scenario: Scenario, category: int, meshcat) -> _Session:
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from isac_drake.sim.recorder import TrialRecorder
    from isac_drake.sim.robot import IsacHandles
    from isac_drake.sim.scenario import scenario_to_yaml
    from isac_drake.sim.sensors.bus import BUS_CHANNELS
    from isac_drake.sim.sources.console import InteractiveSource
    from isac_drake.sim.station import initialize_station, make_station, station_plant
    from isac_drake.sim.trial_diagrams import connect_command_source, home_hand_pose
    from isac_drake.sim.visualization import meshcat_visualization

    builder = DiagramBuilder()
    # 30 frames per second keep a software-rendered browser responsive.
    station = builder.AddNamedSystem("station", make_station(
        scenario, visualization=meshcat_visualization(meshcat, VIEW_PERIOD_S)))
    plant = station_plant(station)
    handles = IsacHandles(plant, plant.GetModelInstanceByName("isac"), None)
    source = builder.AddNamedSystem("console", InteractiveSource(
        meshcat, scenario, category, X_WH_home=home_hand_pose(plant), n_bus=len(BUS_CHANNELS),
        period=scenario.operator_period_s))
    connect_command_source(builder, station, source)
    scene_graph = station.GetSubsystemByName("scene_graph")
    recorder = TrialRecorder(builder, station, source, scenario=scenario, handles=handles,
                             pad_geometries=handles.pad_geometries(scene_graph.model_inspector()))
    diagram = builder.Build()
    diagram.set_name("interactive_teleop")
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    initialize_station(station, context)
    simulator.set_target_realtime_rate(1.0)
    simulator.Initialize()
    return _Session(simulator, context, source, station, recorder, ConsoleStatus(meshcat),
                    category, scenario_to_yaml(scenario))


def _loop(session: _Session, out, *, saved: list, say, should_stop) -> None:
    context = session.context
    source_context = session.source.GetMyContextFromRoot(context)
    station_context = session.station.GetMyContextFromRoot(context)
    recordings, start, last_status = 0, None, -1.0
    while not (session.source.quit_requested() or should_stop()):
        session.simulator.AdvanceTo(context.get_time() + 0.05)
        recording, count, _ = session.console()
        if count > recordings:  # a recording began: start the logs afresh
            recordings, start = int(count), context.get_time()
            session.recorder.clear(context)
            say(f"recording trial {recordings} (category {session.category:+d} deg)")
        elif not recording and start is not None:
            _save(session, out, recording_number=recordings, start=start, saved=saved, say=say)
            start = None
        if context.get_time() - last_status >= STATUS_PERIOD_S:
            last_status = context.get_time()
            port = session.source.GetOutputPort("motor_state")
            state = MotorState(int(port.Eval(source_context)[0]))
            force = total_contact_force(
                session.station.GetOutputPort("contact_results").Eval(station_context))
            session.status.show(state, force, bool(recording), saved=len(saved))


def _save(session: _Session, out, *, recording_number: int, start: float, saved: list,
          say) -> None:
    """Saves the recording that started at `start` (if it is a whole trial)."""
    from isac_drake.data.dataset import write_manifest
    from isac_drake.data.trial_file import save_trial

    category = session.category
    try:
        trial = session.recorder.trial(
            session.context, trial_id=next_trial_id(out, category), category=category,
            seed=recording_number, scenario_text=session.scenario_text,
            operator={"category_deg": float(category), "human": 1.0}, start=start)
    except ValueError as e:
        say(f"recording {recording_number} not saved: {e}; press Hold (5) and Release (6) "
            "before stopping the recording")
        return
    saved.append(save_trial(trial, out))
    write_manifest(out)
    say(f"saved {saved[-1]}: {len(trial.motor_events)} motor events, grasp "
        f"{'held' if trial.outcome.success else 'not held'}")

"""A person at the controls: the Meshcat page as the teleoperation console.

Keys (and the page's buttons) jog the hand target in Cartesian space and
roll the wrist; the motor-state buttons command the transitions; a gamepad
jogs too once the browser reports one (`Meshcat.GetGamepad()`). A recorded
trial's motor events are exactly the presses of the motor-state buttons.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import LeafSystem

from isac_drake.data.motor import MotorState
from isac_drake.sim.robot import PALM_X, POLE_RADIUS
from isac_drake.sim.scenario import Scenario
from isac_drake.sim.sources.operator import approach_axis, min_jerk, pose_vector

JOG_STEP_M = 0.005
JOG_STEP_RAD = np.radians(2.0)
APPROACH_SPEED_MPS = 0.02
SERVO_S = 1.5
SMOOTHING_S = 0.1  # the pose command follows the target with this time constant
GAMEPAD_SPEED_MPS = 0.05
GAMEPAD_DEADZONE = 0.15


@dataclass(frozen=True)
class Control:
    label: str
    keycode: str
    action: str  # "jog", a motor state's label, "record" or "quit"
    axis: int = -1  # jog: 0-2 x y z, 3 roll
    sign: float = 0.0


CONTROLS = (
    Control("x+ toward the pole (W)", "KeyW", "jog", 0, +1.0),
    Control("x- (S)", "KeyS", "jog", 0, -1.0),
    Control("y+ left (A)", "KeyA", "jog", 1, +1.0),
    Control("y- right (D)", "KeyD", "jog", 1, -1.0),
    Control("z+ up (R)", "KeyR", "jog", 2, +1.0),
    Control("z- down (F)", "KeyF", "jog", 2, -1.0),
    Control("roll+ (E)", "KeyE", "jog", 3, +1.0),
    Control("roll- (Q)", "KeyQ", "jog", 3, -1.0),
    Control("Servo to pre-grasp (1)", "Digit1", "servo"),
    Control("Approach (2)", "Digit2", "approach"),
    Control("Stop (3)", "Digit3", "stop"),
    Control("Grasp (4)", "Digit4", "grasp"),
    Control("Hold: pull test (5)", "Digit5", "hold"),
    Control("Release (6)", "Digit6", "release"),
    Control("Record start/stop (Space)", "Space", "record"),
    Control("Quit (Escape)", "Escape", "quit"),
)

# Discrete state "console".
_TARGET = slice(0, 6)
_COMMAND = slice(6, 12)
_FROM = slice(12, 18)
_TO = slice(18, 24)
_T_MOTION, _DURATION, _APPROACHING, _RECORDING, _RECORD_START, _RECORDINGS = range(24, 30)
_CLICKS = 30  # then one click count per control
_GAMEPAD = _CLICKS + len(CONTROLS)  # previous gamepad button states (4)
_GAMEPAD_BUTTONS = {0: "approach", 1: "stop", 2: "grasp", 3: "release"}


class InteractiveSource(LeafSystem):
    """Command source driven by a person through a Meshcat page.

    Input ports:
        sensor_bus: the robot's sensor bus (unused by the person's commands,
            declared so that the source is wired like the others).
    Output ports (those of TeleopSource):
        hand_pose_command, finger_command, motor_state, motor_command.
        console: [recording (0/1), recordings started, record start time].

    Jogs move a target pose by JOG_STEP_M / JOG_STEP_RAD per press; the
    pose command follows it smoothly. Servo moves the target to the
    pre-grasp pose with the chosen category's roll (min-jerk); approach moves
    it along the approach axis until stop; hold pulls it back (the holding
    test) and release retracts it. Recording starts in fixation.
    """

    def __init__(self, meshcat, scenario: Scenario, category_deg: float, X_WH_home: RigidTransform,
                 n_bus: int, period: float):
        super().__init__()
        self._meshcat, self._cfg, self._period = meshcat, scenario.operator, period
        home = pose_vector(X_WH_home)
        pole = scenario.pole.position
        self._pregrasp = np.array([pole[0] - POLE_RADIUS - PALM_X - self._cfg.standoff_m, pole[1],
                                   scenario.pole.grasp_height, np.radians(category_deg), 0.0, 0.0])
        for c in CONTROLS:
            meshcat.AddButton(c.label, c.keycode)
        self.DeclareVectorInputPort("sensor_bus", n_bus)
        self._motor = self.DeclareDiscreteState(np.array([float(MotorState.FIXATION)]))
        self._finger = self.DeclareDiscreteState(np.zeros(1))
        console = np.zeros(_GAMEPAD + len(_GAMEPAD_BUTTONS))
        console[_TARGET] = console[_COMMAND] = console[_FROM] = console[_TO] = home
        self._console = self.DeclareDiscreteState(console)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "hand_pose_command", lambda: AbstractValue.Make(RigidTransform()), self._calc_pose,
            prerequisites_of_calc={self.discrete_state_ticket(self._console)})
        self.DeclareStateOutputPort("finger_command", self._finger)
        self.DeclareStateOutputPort("motor_state", self._motor)
        self.DeclareVectorOutputPort("motor_command", 7, self._calc_command,
                                     prerequisites_of_calc={self.all_state_ticket()})
        self.DeclareVectorOutputPort(
            "console", 3, self._calc_console,
            prerequisites_of_calc={self.discrete_state_ticket(self._console)})

    def _calc_pose(self, context, output):
        x = context.get_discrete_state(self._console).get_value()[_COMMAND]
        output.get_mutable_value().set(RollPitchYaw(x[3:]).ToRotationMatrix(), x[:3])

    def _calc_command(self, context, output):
        x = context.get_discrete_state(self._console).get_value()[_COMMAND]
        output.SetFromVector(np.append(x, context.get_discrete_state(self._finger).get_value()))

    def _calc_console(self, context, output):
        c = context.get_discrete_state(self._console).get_value()
        output.SetFromVector([c[_RECORDING], c[_RECORDINGS], c[_RECORD_START]])

    def quit_requested(self) -> bool:
        return self._meshcat.GetButtonClicks("Quit (Escape)") > 0

    def _presses(self, c, gamepad) -> list[Control]:
        """Controls pressed since the last update, one entry per click."""
        pressed = []
        for k, ctl in enumerate(CONTROLS):
            clicks = self._meshcat.GetButtonClicks(ctl.label)
            pressed += [ctl] * max(0, int(clicks - c[_CLICKS + k]))
            c[_CLICKS + k] = clicks
        if gamepad.index is not None:
            for k, (button, action) in enumerate(_GAMEPAD_BUTTONS.items()):
                down = float(len(gamepad.button_values) > button
                             and gamepad.button_values[button] > 0.5)
                if down and not c[_GAMEPAD + k]:
                    pressed.append(next(x for x in CONTROLS if x.action == action))
                c[_GAMEPAD + k] = down
        return pressed

    def _move(self, c, t, target, duration):
        c[_FROM], c[_TO] = c[_TARGET], target
        c[_T_MOTION], c[_DURATION] = t, duration

    def _update(self, context, discrete_state):
        t = context.get_time()
        c = context.get_discrete_state(self._console).get_value().copy()
        state = MotorState(int(context.get_discrete_state(self._motor).GetAtIndex(0)))
        finger = context.get_discrete_state(self._finger).GetAtIndex(0)
        cfg = self._cfg
        gamepad = self._meshcat.GetGamepad()  # once per tick: buttons and sticks
        for ctl in self._presses(c, gamepad):
            axis = approach_axis(c[_TARGET][3:])
            if ctl.action == "jog":
                c[_DURATION] = 0.0  # a jog takes over from a motion
                c[_APPROACHING] = 0.0
                c[_TARGET.start + ctl.axis] += ctl.sign * (
                    JOG_STEP_RAD if ctl.axis == 3 else JOG_STEP_M)
            elif ctl.action == "record":
                c[_RECORDING] = 0.0 if c[_RECORDING] else 1.0
                if c[_RECORDING]:
                    c[_RECORD_START], c[_RECORDINGS] = t, c[_RECORDINGS] + 1
                    state = MotorState.FIXATION
            elif ctl.action == "quit":
                pass
            else:
                state = MotorState[ctl.action.upper()]
                c[_APPROACHING] = float(state == MotorState.APPROACH)
                c[_DURATION] = 0.0  # each press takes over from the motion before
                if state == MotorState.SERVO:
                    self._move(c, t, self._pregrasp, SERVO_S)
                elif state == MotorState.GRASP:
                    finger = 1.0
                elif state == MotorState.HOLD:
                    self._move(c, t, np.r_[c[_TARGET][:3] - cfg.pull_m * axis, c[_TARGET][3:]],
                               cfg.pull_s)
                elif state == MotorState.RELEASE:
                    finger = 0.0
                    self._move(c, t, np.r_[c[_TARGET][:3] - cfg.retract_m * axis,
                                           c[_TARGET][3:]], cfg.release_s)
        if c[_DURATION] > 0:
            s = (t - c[_T_MOTION]) / c[_DURATION]
            c[_TARGET] = c[_FROM] + min_jerk(s) * (c[_TO] - c[_FROM])
            if s >= 1.0:
                c[_DURATION] = 0.0
        if c[_APPROACHING]:
            c[_TARGET][:3] += APPROACH_SPEED_MPS * self._period * approach_axis(c[_TARGET][3:])
        if gamepad.index is not None and len(gamepad.axes) >= 4:
            a = np.asarray(gamepad.axes[:4], dtype=float)
            a[np.abs(a) < GAMEPAD_DEADZONE] = 0.0
            # left stick: x (forward = up on the stick), y; right stick: z, roll
            c[_TARGET][:3] += GAMEPAD_SPEED_MPS * self._period * np.array([-a[1], -a[0], -a[3]])
            c[_TARGET][3] += 5 * JOG_STEP_RAD * self._period * a[2]
        c[_COMMAND] += min(1.0, self._period / SMOOTHING_S) * (c[_TARGET] - c[_COMMAND])
        discrete_state.get_mutable_vector(self._console).set_value(c)
        discrete_state.get_mutable_vector(self._motor).SetAtIndex(0, float(state))
        discrete_state.get_mutable_vector(self._finger).SetAtIndex(0, finger)


# -- the session: simulate in real time, record trials on request -----------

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

    def show(self, state: MotorState, force_n: float, recording: bool, saved: int):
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
    from isac_drake.data.dataset import trial_path

    n = 0
    while trial_path(out, f"human_roll{category:+03d}_{n:04d}").exists():
        n += 1
    return f"human_roll{category:+03d}_{n:04d}"


def run_session(scenario: Scenario, category: int, out, meshcat, say=print,
                should_stop=lambda: False) -> list:
    """Runs the console until Quit (or `should_stop()`); saves every
    completed recording into the dataset folder `out`; returns their paths."""
    from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams
    from pydrake.multibody.meshcat import ContactVisualizer, ContactVisualizerParams
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from isac_drake.sim.recorder import TrialRecorder
    from isac_drake.sim.robot import IsacHandles
    from isac_drake.sim.scenario import scenario_to_yaml
    from isac_drake.sim.trial_diagrams import connect_command_source, home_hand_pose
    from isac_drake.sim.station import BUS_CHANNELS, initialize_station, make_station, station_plant

    builder = DiagramBuilder()
    station = builder.AddNamedSystem("station", make_station(scenario))
    plant = station_plant(station)
    handles = IsacHandles(plant, plant.GetModelInstanceByName("isac"), None)
    source = builder.AddNamedSystem("console", InteractiveSource(
        meshcat, scenario, category, home_hand_pose(plant), len(BUS_CHANNELS),
        scenario.operator_period_s))
    connect_command_source(builder, station, source)
    scene_graph = station.GetSubsystemByName("scene_graph")
    recorder = TrialRecorder(builder, station, source, scenario, handles,
                             handles.pad_geometries(scene_graph.model_inspector()))
    # 30 frames per second keep a software-rendered browser responsive.
    MeshcatVisualizer.AddToBuilder(builder, station.GetOutputPort("query_object"), meshcat,
                                   MeshcatVisualizerParams(publish_period=VIEW_PERIOD_S))
    ContactVisualizer.AddToBuilder(builder, station.GetOutputPort("contact_results"), meshcat,
                                   ContactVisualizerParams(publish_period=VIEW_PERIOD_S,
                                                           newtons_per_meter=100.0))
    diagram = builder.Build()
    diagram.set_name("interactive_teleop")
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    initialize_station(station, context)
    simulator.set_target_realtime_rate(1.0)
    simulator.Initialize()
    status = ConsoleStatus(meshcat)
    # Look at the hand and the pole from the front right.
    pole = np.asarray(scenario.pole.position, dtype=float)
    meshcat.SetCameraPose(pole + [0.55, -0.9, 0.35], pole + [-0.12, 0.0, 0.0])
    source_context = source.GetMyContextFromRoot(context)
    saved: list = []
    scenario_text = scenario_to_yaml(scenario)
    try:
        _loop(simulator, context, source, station, recorder, status, out, category, say,
              should_stop, saved, scenario_text)
    except KeyboardInterrupt:
        recording = source.GetOutputPort("console").Eval(source_context)[0]
        if recording:
            say("interrupted while recording: that recording is discarded (stop it with Space "
                "to keep it)")
        raise
    return saved


def _loop(simulator, context, source, station, recorder, status, out, category, say,
          should_stop, saved, scenario_text):
    from isac_drake.data.dataset import save_trial, write_manifest

    source_context = source.GetMyContextFromRoot(context)
    station_context = station.GetMyContextFromRoot(context)
    recordings, start, last_status = 0, None, -1.0
    while not (source.quit_requested() or should_stop()):
        simulator.AdvanceTo(context.get_time() + 0.05)
        recording, count, _ = source.GetOutputPort("console").Eval(source_context)
        if count > recordings:  # a recording began: start the logs afresh
            recordings, start = int(count), context.get_time()
            recorder.clear(context)
            say(f"recording trial {recordings} (category {category:+d} deg)")
        elif not recording and start is not None:
            trial_id = next_trial_id(out, category)
            try:
                trial = recorder.trial(context, trial_id=trial_id, category=category,
                                       seed=recordings, scenario_text=scenario_text,
                                       operator={"category_deg": float(category), "human": 1.0},
                                       start=start)
            except ValueError as e:
                say(f"recording {recordings} not saved: {e}; press Hold (5) and Release (6) "
                    "before stopping the recording")
            else:
                saved.append(save_trial(trial, out))
                write_manifest(out)
                say(f"saved {saved[-1]}: {len(trial.motor_events)} motor events, grasp "
                    f"{'held' if trial.outcome.success else 'not held'}")
            start = None
        if context.get_time() - last_status >= STATUS_PERIOD_S:
            last_status = context.get_time()
            state = MotorState(int(source.GetOutputPort("motor_state").Eval(source_context)[0]))
            force = total_contact_force(
                station.GetOutputPort("contact_results").Eval(station_context))
            status.show(state, force, bool(recording), len(saved))

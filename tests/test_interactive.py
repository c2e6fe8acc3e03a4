"""The console's command source, without a browser: a stand-in Meshcat
whose button clicks and gamepad the test sets (the browser test is
test_browser_teleop.py)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from isac_drake.sim.sources.console import (
    APPROACH_SPEED_MPS, CONTROLS, JOG_STEP_M, JOG_STEP_RAD, InteractiveSource)
from isac_drake.data.motor import MotorState
from isac_drake.sim.scenario import Scenario

PERIOD = 0.01


class FakeMeshcat:
    def __init__(self):
        self.clicks = {}
        self.gamepad = SimpleNamespace(index=None, button_values=[], axes=[])

    def AddButton(self, name, keycode=""):
        self.clicks.setdefault(name, 0)

    def GetButtonClicks(self, name):
        return self.clicks[name]

    def GetGamepad(self):
        return self.gamepad

    def press(self, action, axis=-1, sign=0.0):
        ctl = next(c for c in CONTROLS if c.action == action and c.axis == axis and c.sign == sign)
        self.clicks[ctl.label] += 1


@pytest.fixture
def console():
    from pydrake.math import RigidTransform, RollPitchYaw

    meshcat = FakeMeshcat()
    home = RigidTransform(RollPitchYaw(0, 0, 0), [0.35, -0.25, 1.15])
    source = InteractiveSource(meshcat, Scenario(), 10, X_WH_home=home, n_bus=19, period=PERIOD)
    context = source.CreateDefaultContext()
    source.GetInputPort("sensor_bus").FixValue(context, np.zeros(19))

    def step(n=1):
        for _ in range(n):
            context.SetTime(context.get_time() + PERIOD)
            context.SetDiscreteState(source.EvalUniquePeriodicDiscreteUpdate(context))

    def command():
        return source.GetOutputPort("motor_command").Eval(context)

    def state():
        return MotorState(int(source.GetOutputPort("motor_state").Eval(context)[0]))

    return SimpleNamespace(meshcat=meshcat, source=source, context=context, step=step,
                           command=command, state=state)


def test_every_control_is_a_button_with_a_key(console):
    assert set(console.meshcat.clicks) == {c.label for c in CONTROLS}
    assert len({c.keycode for c in CONTROLS}) == len(CONTROLS)


def test_jogs_move_the_hand_command_in_the_pressed_direction(console):
    start = console.command().copy()
    for _ in range(3):
        console.meshcat.press("jog", 2, +1.0)  # z+
    console.meshcat.press("jog", 3, -1.0)  # roll-
    console.step(200)  # the command follows the target smoothly
    moved = console.command() - start
    assert moved[2] == pytest.approx(3 * JOG_STEP_M, abs=1e-6)
    assert moved[3] == pytest.approx(-JOG_STEP_RAD, abs=1e-6)
    assert np.allclose(moved[[0, 1, 4, 5]], 0.0) and moved[6] == 0.0  # fingers open
    assert console.state() == MotorState.FIXATION  # a jog changes no motor state


def test_motor_state_buttons_and_what_they_do(console):
    m = console.meshcat
    m.press("record")
    console.step()
    recording, count, start = console.source.GetOutputPort("console").Eval(console.context)
    assert (recording, count) == (1.0, 1.0) and start == pytest.approx(PERIOD)
    m.press("servo")
    console.step(200)
    assert console.state() == MotorState.SERVO
    assert np.degrees(console.command()[3]) == pytest.approx(10.0, abs=0.1)  # the category's roll
    before = console.command().copy()
    m.press("approach")
    console.step(100)
    assert console.state() == MotorState.APPROACH
    advance = console.command()[:3] - before[:3]
    assert np.linalg.norm(advance) == pytest.approx(APPROACH_SPEED_MPS * 1.0, rel=0.15)
    m.press("stop")
    console.step(50)
    held = console.command().copy()
    console.step(50)
    assert console.state() == MotorState.STOP
    np.testing.assert_allclose(console.command(), held, atol=1e-4)  # only the smoothing settles
    m.press("grasp")
    console.step()
    assert console.state() == MotorState.GRASP and console.command()[6] == 1.0
    m.press("release")
    console.step()
    assert console.state() == MotorState.RELEASE and console.command()[6] == 0.0
    m.press("record")
    console.step()
    assert console.source.GetOutputPort("console").Eval(console.context)[0] == 0.0


def test_gamepad_sticks_jog_and_buttons_press(console):
    m = console.meshcat
    start = console.command().copy()
    m.gamepad = SimpleNamespace(index=0, button_values=[0.0] * 4, axes=[0.0, -1.0, 0.0, 0.05])
    console.step(100)  # 1 s of the left stick pushed forward; the right one in its deadzone
    moved = console.command() - start
    assert moved[0] > 0.03 and abs(moved[1]) < 1e-9 and abs(moved[2]) < 1e-9
    m.gamepad.button_values = [1.0, 0.0, 0.0, 0.0]  # A: approach
    console.step(3)  # held down: one press, not three
    assert console.state() == MotorState.APPROACH

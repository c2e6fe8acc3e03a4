"""The head camera renders only the frames that fixation and the visual
servo read, and nothing between them."""

from __future__ import annotations

import pytest


def _state_at(trial, t: float) -> str:
    """The motor state a system updating at t sees (the one in force before t)."""
    events = trial.motor_events
    before = [e for e in events if e.time <= t - 1e-9]
    return (before[-1] if before else events[0]).state


@pytest.fixture
def counted(monkeypatch):
    """Every render of the render scene and every frame read, with its time."""
    from isac_drake.sim.vision import render_scene as rs
    from isac_drake.sim.vision.visual_servo import VisualServo

    log = {"depth": 0, "window": 0, "reads": []}

    def count(kind, method):
        def wrapped(self, *args, **kwargs):
            log[kind] += 1
            return method(self, *args, **kwargs)
        return wrapped

    def timed(kind, method):
        def wrapped(self, context, *args, **kwargs):
            log["reads"].append((kind, context.get_time()))
            return method(self, context, *args, **kwargs)
        return wrapped

    monkeypatch.setattr(rs.RenderScene, "render_into", count("depth", rs.RenderScene.render_into))
    monkeypatch.setattr(rs.RenderScene, "render_window",
                        count("window", rs.RenderScene.render_window))
    monkeypatch.setattr(rs.HeadDepthCamera, "_calc", timed("fixation", rs.HeadDepthCamera._calc))
    monkeypatch.setattr(rs.HeadDepthCamera, "_calc_robot",
                        timed("robot", rs.HeadDepthCamera._calc_robot))
    monkeypatch.setattr(VisualServo, "_take_frame", timed("servo", VisualServo._take_frame))
    return log


def test_the_camera_renders_only_the_frames_fixation_and_the_servo_read(smc_model, counted):
    from conftest import _autonomous

    trial = _autonomous(smc_model, 0, False, seed=7)
    fixation = [t for kind, t in counted["reads"] if kind == "fixation"]
    servo = [t for kind, t in counted["reads"] if kind == "servo"]
    assert fixation and servo
    # Fixation's frames are the depth renders, two each (the scene, and the
    # robot alone for its self-filter), all while fixating.
    robot = [t for kind, t in counted["reads"] if kind == "robot"]
    assert robot == fixation and counted["depth"] == 2 * len(fixation)
    assert {_state_at(trial, t) for t in fixation} == {"fixation"}
    # The servo's frames are those the trial records, all in the reach; each
    # renders one window, and the whole image too when the marker leaves it.
    assert len(servo) == len(trial.servo.frames)
    assert {_state_at(trial, t) for t in servo} == {"servo"}
    assert len(servo) <= counted["window"] <= 2 * len(servo)
    # At 10 Hz: about the fixation's and the reach's durations, no more.
    durations = {e.state: b.time - e.time
                 for e, b in zip(trial.motor_events, trial.motor_events[1:])}
    assert len(fixation) <= 10 * durations["fixation"] + 1
    assert len(servo) <= 10 * durations["servo"] + 1

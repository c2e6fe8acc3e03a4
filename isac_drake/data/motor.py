"""Motor states (the behaviours of the grasping task) and motor events."""

from __future__ import annotations

import enum

import numpy as np

from isac_drake.data.trial import MotorEvent


class MotorState(enum.IntEnum):
    """The motor states of a reach-and-grasp trial, in their order.

    FIXATION: the head fixates the pole (its pose is estimated), the arm rests.
    SERVO: the reach to the pre-grasp pose (autonomous: visually servoed,
        sim/vision/visual_servo.py; teleoperated: the operator's own).
    APPROACH: the hand moves along its approach axis towards the pole.
    STOP: stopped at contact, the hand resting against the pole.
    GRASP: the fingers close until they stall.
    HOLD: the grasp is held while the arm pulls a little (the holding test).
    RELEASE: the fingers open and the hand retracts.
    """

    FIXATION = 0
    SERVO = 1
    APPROACH = 2
    STOP = 3
    GRASP = 4
    HOLD = 5
    RELEASE = 6

    @property
    def label(self) -> str:
        return self.name.lower()


def events_from_log(times: np.ndarray, states: np.ndarray) -> tuple[MotorEvent, ...]:
    """Motor events from a sampled motor-state signal: one event at the first
    sample and one wherever the state changes."""
    states = np.rint(np.asarray(states, dtype=float)).astype(int)
    events = []
    previous = None
    for t, s in zip(times, states):
        if s != previous:
            events.append(MotorEvent(float(t), MotorState(s).label))
            previous = s
    return tuple(events)

"""Synthetic teleoperated trials with known answers, for the SMC tests (no
simulation, no pydrake).

The synthetic dataset: every trial has the seven motor states with random
durations, sampled at 100 Hz. In each episode a channel follows a smooth
template of (category, channel, episode) evaluated at the warped episode
phase u in [0, 1) (a per-trial duration and a mild non-linear warp), plus
white noise; "proximity_2" is instead a smooth random signal drawn anew for
every trial (uninformative) and "touch_1" is exactly constant.
"""

from __future__ import annotations

import numpy as np

from isac_drake.data.trial import Channel, MotorEvent, Outcome, Trial
from isac_drake.smc.signals.episodes import MOTOR_STATES

BUS = (
    [(n, "m", "S1") for n in ("arm_x", "arm_y", "arm_z")]
    + [(n, "rad", "S1") for n in ("arm_roll", "arm_pitch", "arm_yaw")]
    + [(n, "rad", "S2") for n in ("finger_1", "finger_2", "thumb")]
    + [(n, "N", "S3") for n in ("force_x", "force_y", "force_z")]
    + [(n, "N m", "S3") for n in ("torque_x", "torque_y", "torque_z")]
    + [("proximity_1", "m", "S4"), ("proximity_2", "m", "S5"),
       ("touch_1", "N", "S6"), ("touch_2", "N", "S7")])
CHANNELS = tuple(Channel(*c) for c in BUS)
NAMES = tuple(c.name for c in CHANNELS)
STATES = MOTOR_STATES
DURATIONS = {  # (min, max) [s]
    "fixation": (0.3, 0.5), "servo": (1.0, 1.5), "approach": (0.8, 1.4), "stop": (0.2, 0.4),
    "grasp": (0.5, 0.8), "hold": (0.5, 0.8), "release": (0.4, 0.6)}
DT = 0.01
RANDOM_CHANNEL = "proximity_2"
CONSTANT_CHANNEL = "touch_1"
NOISE = 0.05


def template(category: int, channel: int, episode: int, u: np.ndarray) -> np.ndarray:
    """A smooth signal on u in [0, 1], fixed by (category, channel, episode);
    different categories give clearly different shapes."""
    rng = np.random.default_rng([abs(category) * 2 + (category < 0), channel, episode])
    a = rng.normal(size=3)
    ph = rng.uniform(0, 2 * np.pi, size=3)
    return 2.0 + sum(a[i] * np.sin(np.pi * (i + 1) * u + ph[i]) for i in range(3))


def make_trial(category: int, r: int, states=STATES, noise=NOISE) -> Trial:
    rng = np.random.default_rng([7, abs(category) * 2 + (category < 0), r])
    dur = [rng.uniform(*DURATIONS[s]) for s in states]
    starts = np.concatenate([[0.0], np.cumsum(dur)])
    times = np.arange(0.0, starts[-1], DT)
    signals = np.empty((times.size, len(CHANNELS)))
    for p in range(len(states)):
        m = (times >= starts[p] - 1e-9) & (times < starts[p + 1] - 1e-9)
        u = (times[m] - starts[p]) / dur[p]
        u = u ** rng.uniform(0.9, 1.1)  # a mild non-linear warp on top of the duration
        for j in range(len(CHANNELS)):
            signals[m, j] = template(category, j, p, u)
    signals += noise * rng.normal(size=signals.shape)
    # An uninformative channel: a smooth signal drawn anew for every trial.
    jr = NAMES.index(RANDOM_CHANNEL)
    f = rng.uniform(0.5, 3.0, size=4)
    signals[:, jr] = sum(rng.normal() * np.sin(2 * np.pi * f[i] * times + rng.uniform(0, 6))
                         for i in range(4))
    signals[:, NAMES.index(CONSTANT_CHANNEL)] = 0.25
    events = tuple(MotorEvent(float(t), s) for t, s in zip(starts[:-1], states))
    return Trial(
        trial_id=f"cat{category:+d}_{r:02d}", times=times, signals=signals, channels=CHANNELS,
        motor_events=events, category=category,
        outcome=Outcome(success=category == 0, slip_m=0.0, grip_force_n=0.0),
        joint_times=times[:1], joint_positions=np.zeros((1, 1)), joint_names=("j",),
        seed=r, scenario_text="")

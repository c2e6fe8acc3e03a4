"""The motor program: the operator's commands averaged over the successful
teleoperated trials, time-normalized per episode (as the group later did on
NASA's Robonaut), for the autonomous controller to play.

Per episode it holds the mean duration and the mean commanded hand pose at
`samples` points of normalized time, both in the world (`command`) and
relative to the hand's sensed pose at the episode's start (`offset`: what
the hand was commanded to do from where it was, e.g. the pull of the hold
test). The approach is open-ended (it ends at contact): its parameter is the
steady commanded speed along the approach axis.

The reach (the servo episode) follows the pole: its end, the pre-grasp
pose, is learned relative to each trial's fixation target (the perceived
pole at the grasp height), and its course as the fraction of the way from
the start to that end (`servo_progress`), so a pole taught at one place and
found at another gets the same reach, moved.

Pure numpy: no pydrake.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from isac_drake.data.trial import COMMAND_NAMES
from isac_drake.smc.signals.episodes import check_sequences

POSE_COMMANDS = COMMAND_NAMES[:6]
POSE_CHANNELS = ("arm_x", "arm_y", "arm_z", "arm_roll", "arm_pitch", "arm_yaw")
SAMPLES = 50
STEADY = (0.25, 0.75)  # the part of the approach at its steady speed (normalized time)


@dataclass
class MotorProgram:
    states: tuple[str, ...]
    durations: dict[str, float]
    command: dict[str, np.ndarray]  # state -> (samples, 6) world X_WH [x y z r p y]
    offset: dict[str, np.ndarray]  # state -> (samples, 6) minus the sensed pose at start
    approach_speed_mps: float
    n_trials: int
    # The reach relative to the pole: the pre-grasp pose minus the fixation
    # target [dx dy dz roll pitch yaw], and the mean fraction of the way from
    # the servo's start to it at each sample of normalized time (0 -> 1).
    pregrasp: np.ndarray = None
    servo_progress: np.ndarray = None

    def reach_pose(self, start: np.ndarray, target: np.ndarray, s: float) -> np.ndarray:
        """The servo's commanded pose at normalized time s, from the pose
        `start` toward the pre-grasp pose of the fixation target `target`
        [x y z]."""
        return start + _row(self.servo_progress, s) * (self.pregrasp_pose(target) - start)

    def pregrasp_pose(self, target: np.ndarray) -> np.ndarray:
        """The pre-grasp pose [x y z roll pitch yaw] of the fixation target [x y z]."""
        goal = self.pregrasp.copy()
        goal[:3] += target
        return goal

    def at(self, table: dict[str, np.ndarray], state: str, s: float) -> np.ndarray:
        """Row of `table[state]` at normalized time s in [0, 1] (linear)."""
        return _row(table[state], s)


def _row(rows: np.ndarray, s: float):
    """rows (samples, ...) at normalized time s in [0, 1], linearly interpolated."""
    x = min(max(float(s), 0.0), 1.0) * (rows.shape[0] - 1)
    i = min(int(x), rows.shape[0] - 2)
    return rows[i] + (x - i) * (rows[i + 1] - rows[i])


def learn_motor_program(trials, samples: int = SAMPLES) -> MotorProgram:
    """Averages the commands of the successful trials among `trials`."""
    ok = [t for t in trials if t.outcome.success]
    if not ok:
        raise ValueError("no successful trial to learn the motor program from: the "
                         "autonomous controller repeats what worked")
    missing = [t.trial_id for t in ok if len(t.command_times) == 0]
    if missing:
        raise ValueError(f"trial {missing[0]} has no recorded motor commands (recorded by an "
                         "older isac_drake?): record the dataset again")
    states = check_sequences(ok)
    pose_cols = [ok[0].channel_names.index(c) for c in POSE_CHANNELS]
    u = np.linspace(0.0, 1.0, samples)
    durations, command, offset = {}, {}, {}
    speeds, pregrasp, progress = [], [], []
    for p, state in enumerate(states):
        cmd, off, dur = [], [], []
        for t in ok:
            t0 = t.motor_events[p].time
            t1 = t.motor_events[p + 1].time if p + 1 < len(states) else t.command_times[-1]
            dur.append(t1 - t0)
            tc = t.command_times
            poses = np.column_stack([np.interp(t0 + u * (t1 - t0), tc, t.commands[:, j])
                                     for j in range(len(POSE_COMMANDS))])
            start = t.signals[np.searchsorted(t.times, t0 - 1e-9)][pose_cols]
            cmd.append(poses)
            off.append(poses - start)
            if state == "servo":
                end = poses[-1].copy()
                end[:3] -= t.fixation_target
                pregrasp.append(end)
                way = poses[-1, :3] - poses[0, :3]
                progress.append((poses[:, :3] - poses[0, :3]) @ way / max(way @ way, 1e-12))
            if state == "approach":
                a, b = t0 + STEADY[0] * (t1 - t0), t0 + STEADY[1] * (t1 - t0)
                pa, pb = (np.array([np.interp(x, tc, t.commands[:, j]) for j in range(3)])
                          for x in (a, b))
                speeds.append(np.linalg.norm(pb - pa) / (b - a))
        durations[state] = float(np.mean(dur))
        command[state] = np.mean(cmd, axis=0)
        offset[state] = np.mean(off, axis=0)
    if "approach" not in states:
        raise ValueError("the trials have no approach episode")
    reach = ({"pregrasp": np.mean(pregrasp, axis=0), "servo_progress": np.mean(progress, axis=0)}
             if pregrasp else {})  # no servo episode: a program without a reach
    return MotorProgram(tuple(states), durations, command, offset, float(np.mean(speeds)), len(ok),
                        **reach)

"""What the misalignment estimate learns from: the reach's misalignment as a
teaching set-up measures it, never the simulator's draws.

A teaching set-up knows two things (docs/design.md: "what the robot knows,
what the teacher knows, what only the simulator knows"): the hand's pose
from the arm's own kinematics (S1, recorded on the bus) and, when the
teacher stands the object on a jig, its lean (`PoleRecord.lean_deg`:
the jig's setting, sim/objects/pole.py's convention) and a tube's turn
(`PoleRecord.turn_deg`, the yaw wrapped to its symmetry). The label of a trial is the
hand's orientation at the pre-grasp pose (S1's roll, pitch and yaw averaged
over the last PREGRASP_S of the reach, the hand at rest before the
approach) relative to that pole. The operator's sampled errors (his
intended roll, his person's error) are the simulator's and are never read.
The jig's lean is teaching-time information: the autonomy has none of it.

Pure numpy + scipy: no pydrake (scipy's 'xyz' Euler angles are Drake's
RollPitchYaw: R = Rz(yaw) Ry(pitch) Rx(roll)).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from isac_drake.smc.signals.episodes import episodes

PREGRASP_S = 0.1  # the reach's last 0.1 s: the hand still at the pre-grasp pose
ORIENTATION = ("arm_roll", "arm_pitch", "arm_yaw")  # S1 [rad]


def pole_rotation(lean_deg, turn_deg: float = 0.0) -> Rotation:
    """R_WO of an object leaning by lean_deg [roll, pitch] and turned about
    its own axis by turn_deg (sim/objects/pole.py: RollPitchYaw(-roll,
    -pitch, 0); sim/objects/tube.py: that times RotZ(-turn))."""
    roll, pitch = np.radians(np.asarray(lean_deg, dtype=float))
    R = Rotation.from_euler("xyz", [-roll, -pitch, 0.0])
    return R if turn_deg == 0.0 else R * Rotation.from_euler("z", -np.radians(turn_deg))


def wrapped(yaw_deg, symmetry_deg: float):
    """yaw wrapped to [-symmetry/2, symmetry/2) (symmetry 0: as it is)."""
    if not symmetry_deg:
        return yaw_deg
    return (np.asarray(yaw_deg, dtype=float) + symmetry_deg / 2) % symmetry_deg - symmetry_deg / 2


def relative_misalignment(hand_rpy_rad, lean_deg, turn_deg: float = 0.0,
                          symmetry_deg: float = 0.0) -> np.ndarray:
    """[roll, pitch, yaw] [deg] of a hand at RollPitchYaw(hand_rpy_rad)
    relative to an object leaning by lean_deg and turned by turn_deg (0:
    aligned), the yaw wrapped to the object's symmetry (0: none)."""
    R = pole_rotation(lean_deg, turn_deg).inv() * Rotation.from_euler("xyz", hand_rpy_rad)
    angles = np.degrees(R.as_euler("xyz"))
    if symmetry_deg:
        angles[2] = wrapped(angles[2], symmetry_deg)
    return angles


def known_setting(trial) -> tuple[tuple[float, float], float, float]:
    """What a teaching set-up knows of the object of `trial`: (its lean, its
    turn, its symmetry [deg]), the jig's settings; an upright, unturned pole
    for a trial recorded without a pole record."""
    if trial.pole is None:
        return (0.0, 0.0), 0.0, 0.0
    p = trial.pole
    return tuple(p.lean_deg), float(p.turn_deg), float(p.symmetry_deg)


def symmetry_of(trials) -> float:
    """The symmetry about its axis [deg] of the object the trials grasped
    (learning refuses trials of two objects; 0: every turn alike, the pole)."""
    return max((known_setting(t)[2] for t in trials), default=0.0)


def pregrasp_orientation(trial) -> np.ndarray | None:
    """S1's roll, pitch, yaw [rad] averaged over the first reach's (servo
    episode's) last PREGRASP_S, None if the trial has no reach."""
    names = trial.channel_names
    cols = [names.index(c) for c in ORIENTATION]
    for ep in episodes(trial):
        if ep.state == "servo" and len(ep.times):
            keep = ep.times >= ep.times[-1] - PREGRASP_S
            rpy = ep.signals[keep][:, cols]
            # the mean of the rotations (angles near +/-pi would not average)
            return Rotation.from_euler("xyz", rpy).mean().as_euler("xyz")
    return None


def measured_misalignment(trial) -> np.ndarray:
    """The label: [roll, pitch, yaw] [deg] of the first reach's hand (S1 at
    the pre-grasp pose) relative to the object the set-up knows
    (known_setting), the yaw wrapped to its symmetry. NaN where the trial
    has no reach (its object was not found)."""
    rpy = pregrasp_orientation(trial)
    if rpy is None:
        return np.full(3, np.nan)
    lean, turn, symmetry = known_setting(trial)
    return relative_misalignment(rpy, lean, turn, symmetry)

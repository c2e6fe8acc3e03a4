"""A recorded trial: what the robot sensed, what the motors did, what happened.

Pure numpy (no pydrake) so that `isac_drake.smc` and offline tools can use it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

CATEGORIES = (0, 10, -10)  # the paper's three reach outcomes (--layout fixed, Tables 2-6)
# The default teaching rolls over the pole region: they span the autonomy's
# reach errors (uniform in +/-20 deg), so the misalignment estimate does not
# extrapolate, in steps of 6 deg that a person's 2 deg roll spread fills in
# (diagrams/teleop_trial.yaml); 7 rolls x 9 positions x 2 = 126 trials.
TEACHING_ROLLS = (-20, -12, -6, 0, 6, 12, 20)
"""Commanded wrist roll of a trial's reach, in degrees (the paper's outcomes)."""


@dataclass(frozen=True)
class Channel:
    """One scalar signal of the sensor bus."""

    name: str
    unit: str
    sensor: str  # "S1".."S7", the paper's Table 1


@dataclass(frozen=True)
class MotorEvent:
    """A motor-state change: from `time` on, the motors are in `state`."""

    time: float
    state: str


@dataclass(frozen=True)
class Outcome:
    """The physical result of the grasp, decided from contact physics only.

    success: the hand held the pole through the pull test.
    slip_m: how far the hand moved away from the pole during the pull [m].
    grip_force_n: total normal force on the finger and thumb pads at the end
        of the pull [N].
    pad_forces_n: that force per pad, in the order of `pad_names`.
    pull_force_n: how much harder the hand pulled on the wrist along the
        approach axis at the end of the pull than at its start, from the
        wrist F/T sensor [N] (the pole's resistance to the pull).
    first_contact_s: when the robot first touched the object before its
        first grasp, however lightly: the simulator's truth from the
        contacts, never a sensor's [s]; None when it did not (or a trial
        file from before it was recorded).
    """

    success: bool
    slip_m: float
    grip_force_n: float
    pad_forces_n: tuple[float, ...] = ()
    pad_names: tuple[str, ...] = ()
    pull_force_n: float = 0.0
    first_contact_s: float | None = None


COMMAND_NAMES = ("x", "y", "z", "roll", "pitch", "yaw", "fingers")
"""Columns of `Trial.commands`: the commanded hand pose X_WH [m, rad] (as
x y z and roll pitch yaw) and the finger command (1 close, 0 open)."""


@dataclass(frozen=True)
class Decision:
    """One verdict of the supervisory SMC classifier (autonomous trials).

    time: when the verdict was available [s]; episode_end: when the
        classified (pre-grasp) episode ended [s].
    category: the estimated category; scores: per category, in `categories`.
    roll_estimate_deg: the model's continuous roll estimate.
    low_confidence: the best score was below the supervisor's floor (a
        classifier's verdict), or the interval straddled the acceptance
        window (the estimate's: verdict "uncertain").
    correction_deg: the wrist-roll correction commanded (0: none).
    latency_ms: wall-clock time of the classification (a measurement, not
        part of the simulated state's determinism: it includes whatever
        else ran on the core meanwhile).
    cpu_ms: the CPU time the classification's thread spent on it (as
        latency_ms, a measurement; machine load changes it far less; 0 when
        the trial file holds none).
    verdict: "aligned", "misaligned", "uncertain" (the estimate's) or
        "aligned", "misaligned", "low confidence" (a classifier's).
    estimate_deg, half_width_deg: (roll, pitch, yaw) of this episode's
        estimate and its 90 % interval's half-width; fused_deg,
        fused_half_width_deg: fused over the trial's approaches so far, what
        is left now (() when the trial file holds none).
    pitch_correction_deg, yaw_correction_deg: the other axes' corrections.
    axis_verdicts: (roll, pitch, yaw) each axis's ("not observable": not
        judged); the trial's `verdict` is the worst of them.
    """

    time: float
    episode_end: float
    category: int
    categories: tuple[int, ...]
    scores: tuple[float, ...]
    roll_estimate_deg: float
    low_confidence: bool
    correction_deg: float
    latency_ms: float
    verdict: str = ""
    estimate_deg: tuple[float, ...] = ()
    half_width_deg: tuple[float, ...] = ()
    fused_deg: tuple[float, ...] = ()
    fused_half_width_deg: tuple[float, ...] = ()
    pitch_correction_deg: float = 0.0
    yaw_correction_deg: float = 0.0
    axis_verdicts: tuple[str, ...] = ()
    cpu_ms: float = 0.0

    def __deepcopy__(self, memo):
        # Immutable (frozen; scalars and tuples), so a copy is the same
        # value. Drake clones a Python abstract state with deepcopy at every
        # update, and the supervisor's log of these is one, updated at 100 Hz.
        return self


PAPER_POLE_SIZE = "20 mm radius"  # the one object a trial file held before the kinds


def object_label(kind: str, size: str) -> str:
    """An object in words, as a model records what it was taught on:
    "pole, 20 mm radius"."""
    return f"{kind}, {size}"


@dataclass(frozen=True)
class PoleRecord:
    """Where the pole stood, and where the robot's fixation put it.

    true_xy: the pole axis in the world [m] (the scene's truth).
    found: fixation found the pole (False: the trial ended there, "pole not
        found", and nothing after fixation happened).
    estimate_xy, radius_m: fixation's estimate (0 when not found).
    grasp_height: the grasp's height on the axis [m].
    source: what estimated it ("camera" or "scene").
    lean_deg: [roll, pitch] the pole leaned about its base (sim/objects/pole.py):
        at teaching, the jig's setting (what a teaching set-up knows, a
        label's source); in an autonomous trial the simulator's truth,
        never an input. 0, 0 when the trial file holds no lean.
    estimate_lean_deg: the camera's fit of that lean (0, 0 from the scene
        locator, and when not found).
    lean_known: False for a trial file without the lean's attributes (its
        lean read as 0, 0: such a file's pole stood upright).
    kind: the object's kind ("pole", "tube": sim/objects); "pole" in a file
        from before the object was a directive.
    size: its size in words ("20 mm radius", "30x30x2"): the paper's pole's
        in a file from before.
    estimate_turn_deg: the camera's fit of the turn (0 from the scene
        locator, for the pole, and when not found).
    turn_deg: its turn about its own axis, the simulator's truth as the lean
        is (sim/objects/tube.py; 0 for the pole); at teaching on a jig that
        draws it (object.turn_drawn), the jig's setting.
    symmetry_deg: the turn about its axis that looks the same (90 for the
        square tube; 0: every turn, the pole and a file from before).
    """

    true_xy: tuple[float, float]
    found: bool
    estimate_xy: tuple[float, float]
    radius_m: float
    grasp_height: float
    source: str
    lean_deg: tuple[float, float] = (0.0, 0.0)
    estimate_lean_deg: tuple[float, float] = (0.0, 0.0)
    lean_known: bool = True
    kind: str = "pole"
    turn_deg: float = 0.0
    size: str = PAPER_POLE_SIZE
    estimate_turn_deg: float = 0.0
    symmetry_deg: float = 0.0

    @property
    def object_label(self) -> str:
        """The object in words, e.g. "pole, 20 mm radius"."""
        return object_label(self.kind, self.size)

    @property
    def target(self) -> np.ndarray:
        """The fixation target [x y z]: the estimated axis at the grasp height."""
        return np.array([*self.estimate_xy, self.grasp_height], dtype=float)

    @property
    def error_m(self) -> float:
        """Horizontal distance from the estimate to the true axis (NaN: not found)."""
        if not self.found:
            return float("nan")
        return float(np.hypot(self.estimate_xy[0] - self.true_xy[0],
                              self.estimate_xy[1] - self.true_xy[1]))


@dataclass(frozen=True)
class ServoFrame:
    """One camera frame of the visual servo (sim/vision/visual_servo.py).

    time: when the frame was taken [s].
    found: the marker was found in it (False: marker_xyz, uv and
        residual_m are NaN, pixels the blob's size if any).
    marker_xyz: the marker's centre as the camera saw it (the world as the
        camera believes it) [m]; marker_fk_xyz: where the arm's kinematics
        put it at that instant [m].
    uv: the marker blob's centroid in the image [px]; pixels: its size.
    correction_xy: the reach's correction after this frame [m, world x y].
    residual_m: the offset error this frame showed, before the correction
        moved [m] (NaN without the marker).
    """

    time: float
    found: bool
    marker_xyz: tuple[float, float, float]
    marker_fk_xyz: tuple[float, float, float]
    uv: tuple[float, float]
    pixels: int
    correction_xy: tuple[float, float]
    residual_m: float

    def __deepcopy__(self, memo):
        return self  # immutable: Drake copies abstract state at every update


@dataclass(frozen=True)
class ServoRecord:
    """How an autonomous trial's reach was servoed to the pole.

    mode: "visual" (the head camera sees the hand's marker and the pole) or
        "open_loop" (to the fixation estimate, nothing seen on the way).
    lost: the camera lost the marker for longer than the servo holds its
        last fit, and the trial ended there ("servo lost").
    frames: the visual servo's camera frames (none open loop).
    taught_offset_m: the palm's pre-grasp position relative to the pole it
        aims at, as the motor program has it [x y z, m].
    placed_offset_m: the palm's position at the end of the first reach
        relative to the true pole's axis at the grasp height [m] (NaN: the
        reach never ended).
    """

    mode: str
    lost: bool
    taught_offset_m: tuple[float, float, float]
    placed_offset_m: tuple[float, float, float]
    frames: tuple[ServoFrame, ...] = ()

    @property
    def placement_error_m(self) -> np.ndarray:
        """Where the palm ended the reach against where it was taught to,
        relative to the true pole [x y z, m]."""
        return np.asarray(self.placed_offset_m) - np.asarray(self.taught_offset_m)


# The draws that are flags: reflex (the reflex may act), drawn (the roll was
# drawn, not fixed by the run), leaning (the pole leans instead of the
# reach erring), aim_lean (the reach aims along the camera's fit of the
# pole), reached (the first reach ended), human (recorded from a person in
# the browser).
DRAW_FLAGS = frozenset({"reflex", "drawn", "leaning", "aim_lean", "aim_turn", "reached", "human"})


def as_draws(values) -> dict[str, float | bool]:
    """A trial's draws with each flag a bool: a flag given as a number (0 or
    1, as the simulator's parameter records and trial files of format
    version 1 may hold it) is its truth value."""
    return {str(k): bool(v) if k in DRAW_FLAGS else v for k, v in dict(values).items()}


@dataclass
class Trial:
    """One teleoperated (or autonomous) reach-and-grasp trial.

    times: (K,) sample times of the sensor bus [s].
    signals: (K, N) bus samples, column j is `channels[j]`.
    motor_events: every motor-state change, the first at the start.
    category: commanded wrist roll [deg]; `outcome` is what physics made of it.
    joint_times, joint_positions, joint_names: the plant's joint positions
        for replay, (K_q,), (K_q, n_q), (n_q,).
    draws: what the trial drew from its seed (name -> value): a
        teleoperated trial's operator model's draws (commanded roll, errors,
        timing), an autonomous trial's parameters (reach error, reflex on...);
        the names in DRAW_FLAGS are flags (bool), the others numbers.
    command_times, commands: the motor commands, (K_c,), (K_c, 7) with the
        columns `COMMAND_NAMES` (empty if not recorded).
    decisions: the supervisor's verdicts (autonomous trials only).
    pole: where the pole stood and fixation's estimate (None: a trial file
        without /pole; the fixation target is then the world origin).
    servo: how the reach was servoed (autonomous trials; None: teleoperated,
        or a trial file without /servo).
    """

    trial_id: str
    times: np.ndarray
    signals: np.ndarray
    channels: tuple[Channel, ...]
    motor_events: tuple[MotorEvent, ...]
    category: int
    outcome: Outcome
    joint_times: np.ndarray
    joint_positions: np.ndarray
    joint_names: tuple[str, ...]
    seed: int
    scenario_text: str
    draws: dict[str, float | bool] = field(default_factory=dict)
    command_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    commands: np.ndarray = field(default_factory=lambda: np.zeros((0, len(COMMAND_NAMES))))
    decisions: tuple[Decision, ...] = ()
    pole: PoleRecord | None = None
    servo: ServoRecord | None = None

    def __post_init__(self):
        self.draws = as_draws(self.draws)

    @property
    def autonomous(self) -> bool:
        """Recorded by the autonomous controller (not teleoperated): its
        parameters carry the reflex's setting."""
        return "reflex" in self.draws

    @property
    def servo_lost(self) -> bool:
        return self.servo is not None and self.servo.lost

    @property
    def fixation_target(self) -> np.ndarray:
        """[x y z] the arm's S1 position is expressed against in the SMC
        (zeros without a pole record: the world frame)."""
        return self.pole.target if self.pole is not None else np.zeros(3)

    @property
    def pole_found(self) -> bool:
        return self.pole is None or self.pole.found

    @property
    def channel_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.channels)

    @property
    def channel_units(self) -> tuple[str, ...]:
        return tuple(c.unit for c in self.channels)

    def signal(self, name: str) -> np.ndarray:
        """The samples of the channel called `name`."""
        try:
            j = self.channel_names.index(name)
        except ValueError:
            raise KeyError(
                f"trial {self.trial_id} has no channel {name!r}; it has "
                f"{', '.join(self.channel_names)}"
            ) from None
        return self.signals[:, j]

    def replace(self, **changes) -> "Trial":
        return dataclasses.replace(self, **changes)

"""The scenario of a trial: dataclasses loaded from YAML by yaml_load_typed.

Unknown keys are refused (typo checking for free); every field has a
default, so a YAML file names only what it changes. Files are layered as
Drake layers configs (yaml_load_typed's `defaults`): the built-in
`diagrams/teleop_trial.yaml` (shipped as package data too) over the
dataclass defaults, then an autonomous run's `autonomous_reflex.yaml` over
it, then a user's file over the built-in file(s) of the command that
loads it (`load_scenario`).
"""


import copy
import dataclasses as dc
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from isac_drake.errors import IsacError
from isac_drake.sim.scenario_checks import scenario_problems


class ScenarioError(IsacError, ValueError):
    """A scenario file that cannot be used; the message says why."""


@dataclass
class SensorConfig:
    """rate_hz: sampling rate; the value is held between samples.
    noise_scale: multiplies the sensor's documented noise (0: noiseless)."""

    rate_hz: float = 100.0
    noise_scale: float = 1.0


@dataclass
class ForceTorqueConfig(SensorConfig):
    """The wrist F/T (S3): besides rate_hz and noise_scale (which scales every
    imperfection below too; 0: a perfect sensor), bias_scale x the per-trial
    zero offset and drift_scale x the random-walk drift of
    sensors/force_torque.py; tare_s: the sensor is tared over this window
    from the trial's start, while the hand is at rest (0: never tared, it
    reads the hand's weight plus the offset)."""

    bias_scale: float = 1.0
    drift_scale: float = 1.0
    tare_s: float = 0.2


@dataclass
class SensorsConfig:
    arm_position: SensorConfig = field(default_factory=SensorConfig)
    finger_position: SensorConfig = field(default_factory=SensorConfig)
    force_torque: ForceTorqueConfig = field(default_factory=ForceTorqueConfig)
    proximity: SensorConfig = field(default_factory=SensorConfig)
    touch: SensorConfig = field(default_factory=SensorConfig)


@dataclass
class OperatorConfig:
    """The scripted human at the controls; [lo, hi] ranges are sampled
    uniformly per trial, *_std are gaussian standard deviations. The pose
    errors and the reaction time are a person's, sized from published
    figures (the sources are cited in diagrams/teleop_trial.yaml and in
    sources/operator.py): roll about the approach axis around the intended
    category, pitch and yaw of the approach around level and straight at
    the pole, position across the approach (y and z)."""

    fixation_s: list[float] = field(default_factory=lambda: [0.3, 0.5])
    servo_s: list[float] = field(default_factory=lambda: [1.3, 1.7])
    standoff_m: float = 0.05  # palm to pole surface at the pre-grasp pose
    position_error_std_m: float = 0.003  # pre-grasp error, across the approach
    roll_error_std_deg: float = 2.0  # around the intended category
    pitch_error_std_deg: float = 3.0  # of the approach axis, around level
    yaw_error_std_deg: float = 3.0  # of the approach axis, around straight at the pole
    approach_speed_mps: list[float] = field(default_factory=lambda: [0.015, 0.03])
    speed_ramp_s: float = 0.15  # people ramp speed; a step jolts the F/T
    contact_threshold_n: float = 1.0  # force change the operator notices
    reaction_delay_s: list[float] = field(default_factory=lambda: [0.15, 0.3])
    stop_pause_s: list[float] = field(default_factory=lambda: [0.25, 0.45])
    grasp_wait_s: list[float] = field(default_factory=lambda: [0.15, 0.3])
    pull_m: float = 0.008  # the holding test: a small pull along -approach
    pull_s: float = 0.5
    pull_hold_s: float = 0.4
    release_s: float = 0.7
    retract_m: float = 0.04
    pole_estimate_std_m: float = 0.001  # fixation: the pole's position estimate


@dataclass
class RegionConfig:
    """A patch of the floor plan, axis-aligned: center [x, y] and size
    [dx, dy] in metres (world frame)."""

    center: list[float] = field(default_factory=lambda: [0.425, -0.225])
    size: list[float] = field(default_factory=lambda: [0.15, 0.35])

    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """((x_lo, x_hi), (y_lo, y_hi))."""
        (cx, cy), (sx, sy) = self.center, self.size
        return (cx - sx / 2, cx + sx / 2), (cy - sy / 2, cy + sy / 2)


@dataclass
class PoleConfig:
    """position: where the pole stands in a single trial (the fixed layout's
    pole; a batch sets it per trial): its centre when upright, its base in
    the holder half its length below. region: where poles may stand (the
    open world). grasp_height: the grasp's height on the pole's axis.
    lean_deg: [roll, pitch] the pole leans about its base, in the approach
    frame, +a being the misalignment an upright hand has with it (roll: the
    paper's wrist-roll categories; pitch: the top towards the robot); the
    grasp point moves with it (sim/pole.py). A batch sets it per trial
    (autonomy.misalignment: lean); 0, 0 is the paper's upright pole."""

    position: list[float] = field(default_factory=lambda: [0.52, -0.25, 1.0])
    grasp_height: float = 1.0
    region: RegionConfig = field(default_factory=RegionConfig)
    lean_deg: list[float] = field(default_factory=lambda: [0.0, 0.0])


@dataclass
class TeachingConfig:
    """Where the operator teaches: layout "grid" (grid[0] x grid[1] positions
    spread over the pole region, corners inset by half a cell) or "fixed"
    (pole.position only, the paper's set-up). misalignment: what a taught
    roll (a trial's category) is: "wrist" (the operator rolls the hand by it
    at an upright pole: the paper's set-up) or "lean" (the teacher stands
    the pole on a jig leaning by it, sim/pole.py, and the operator aims the
    hand at the pole he sees, upright, with a person's error: as the
    autonomy aims). jig_pitch_std_deg: on the jig, each trial's pitch lean
    is drawn gaussian with this spread (the teacher's setting, known: the
    spread the estimate needs, the autonomy's drawn pitch)."""

    layout: str = "grid"
    grid: list[int] = field(default_factory=lambda: [3, 3])
    misalignment: str = "wrist"
    jig_pitch_std_deg: float = 3.0


@dataclass
class CameraConfig:
    """The head's depth camera. rate_hz: frames per second while it is
    needed (fixation); noise_scale: x the datasheet's depth noise;
    calibration_scale: x the calibration errors drawn per trial (depth
    scale, the camera's pose on the head; 0: perfectly calibrated).
    optical_roll_scale: x that pose's rotation about the optical axis on top
    (0.2 deg per axis, cited in vision/head_camera.py: it tilts every line
    the camera sees, the lean fit's roll among them)."""

    rate_hz: float = 10.0
    noise_scale: float = 1.0
    calibration_scale: float = 1.0
    optical_roll_scale: float = 1.0


@dataclass
class VisualServoConfig:
    """The autonomous reach's visual servo (sim/vision/visual_servo.py), with
    `servo: visual`. rate_hz: camera frames per second during the reach
    (and every re-approach); gain: the share of the offset error a frame
    corrects (the error scales by 1 - gain per frame: stable within
    (0, 2), without overshoot up to 1); hold_s: how long the last fit is
    held while the marker is not seen before the trial ends "servo lost"."""

    rate_hz: float = 10.0
    gain: float = 0.5
    hold_s: float = 0.5


@dataclass
class OutcomeConfig:
    """A grasp holds when, after the pull, the hand slipped less than
    max_slip_m and the pads still press with at least min_grip_force_n."""

    max_slip_m: float = 0.004
    min_grip_force_n: float = 1.0


@dataclass
class ReachErrorConfig:
    """An autonomous reach's error, drawn per trial (autonomy.reach_error):
    the hand's wrist roll about its approach axis uniform in roll_deg
    [lo, hi]; pitch and yaw gaussian with pitch_yaw_scale x the operator's
    spread (operator.pitch_error_std_deg, yaw_error_std_deg). The position
    error is the perception's own (the camera's measured error; with
    perception "scene", operator.pole_estimate_std_m)."""

    roll_deg: list[float] = field(default_factory=lambda: [-20.0, 20.0])
    pitch_yaw_scale: float = 1.0


@dataclass
class AutonomyConfig:
    """The autonomous trial (diagrams/autonomous_reflex.yaml): the SMC
    model's motor program and learned events drive the robot; the
    supervisor classifies every pre-grasp episode.

    reflex: act on the supervisor's verdicts (False: record them only).
    method: how the supervisor decides: "estimate" (the misalignment
        estimate's interval against the learned acceptance windows,
        smc/reflex/), "s1_rule" (minus S1's own orientation relative to
        the pole taken as upright: the simplest rule on what the robot
        knows, smc/reflex/s1_rule.py) or one of the paper's classifiers
        (lag0, maxlag, corr_less_auto, svd, mlp).
    axes: the axes the estimate's verdict may correct (of roll, pitch,
        yaw; the model corrects only those it finds observable).
    min_score: a classifier's verdict whose best score is lower is
        low-confidence (in [-1, 1]: its scores are correlations).
    correction: with a classifier, "estimate": every verdict but a
        confident "aligned" rolls back by the model's roll estimate (a
        low-confidence one too) and is checked again; "category": a
        confident misaligned verdict rolls back by its category, a
        low-confidence one not at all.
    templates: lag0's characteristic signals, "pooled" over the teaching
        positions or "blended" from the 3 nearest to the fixation target
        (smc/classifiers/local_templates.py; a model taught at one pole has only pooled).
    max_retries: re-approaches after a misaligned verdict, at most.
    verdict_timeout_s: how long the grasp waits for a verdict.
    roll_error_std_deg: execution error around a reach error the run fixes
        (--rolls, a sweep's value), on every axis that is fixed.
    approach_timeout_factor: stop an approach that felt nothing after this
        many times its learned duration.
    reach_error: where the reach errors come from when a run fixes none.
    misalignment: where a trial's reach error goes: "wrist" (the autonomy
        commands it to its own wrist at an upright pole: a diagnostic, S1
        reports it) or "lean" (the pole leans by its roll and pitch, the
        hidden misalignment, sim/pole.py; the autonomy commands no error of
        its own and aims at the pole as it perceives it).
    aim: how the reach aims the hand at the pole: "upright" (as the paper's
        fixation: at the estimated position at the grasp height, the pole
        taken as upright) or "camera_lean" (along the head camera's fit of
        the pole's axis too; needs perception "camera") or "oracle" (along
        the pole's true lean, which only the simulator knows: a bound, never
        a default; needs misalignment "lean").
    """

    reflex: bool = True
    method: str = "estimate"
    axes: list[str] = field(default_factory=lambda: ["roll", "pitch", "yaw"])
    min_score: float = 0.5
    correction: str = "estimate"
    templates: str = "pooled"
    max_retries: int = 3
    verdict_timeout_s: float = 0.1
    roll_error_std_deg: float = 1.0
    approach_timeout_factor: float = 3.0
    reach_error: ReachErrorConfig = field(default_factory=ReachErrorConfig)
    misalignment: str = "wrist"
    aim: str = "upright"


@dataclass
class Scenario:
    plant_config: MultibodyPlantConfig = field(default_factory=lambda: MultibodyPlantConfig(
        time_step=0.005, contact_model="hydroelastic_with_fallback",
        discrete_contact_approximation="sap"))
    # Applied with ApplySimulatorConfig (a trial starts at start_time 0;
    # a visualized one runs in real time unless target_realtime_rate says).
    simulator_config: SimulatorConfig = field(default_factory=SimulatorConfig)
    control_period_s: float = 0.01  # arm: differential inverse kinematics
    finger_control_period_s: float = 0.01
    operator_period_s: float = 0.01
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    # Where fixation's pole estimate comes from: "camera" (the head's depth
    # camera) or "scene" (the true position plus pole_estimate_std_m: fast).
    perception: str = "camera"
    camera: CameraConfig = field(default_factory=CameraConfig)
    # How an autonomous reach closes on the pole: "visual" (the head camera
    # sees the hand's marker and the pole; needs perception "camera") or
    # "open_loop" (to the fixation estimate). Teleoperated trials keep the
    # operator's own placement.
    servo: str = "visual"
    visual_servo: VisualServoConfig = field(default_factory=VisualServoConfig)
    operator: OperatorConfig = field(default_factory=OperatorConfig)
    pole: PoleConfig = field(default_factory=PoleConfig)
    teaching: TeachingConfig = field(default_factory=TeachingConfig)
    outcome: OutcomeConfig = field(default_factory=OutcomeConfig)
    autonomy: AutonomyConfig = field(default_factory=AutonomyConfig)
    max_duration_s: float = 15.0


def teaching_positions(scenario: Scenario) -> list[tuple[float, float]]:
    """The pole positions [x, y] the operator teaches at: the cell centres
    of teaching.grid over the pole region (layout "grid"), or pole.position
    (layout "fixed")."""
    t = scenario.teaching
    if t.layout == "fixed":
        return [(float(scenario.pole.position[0]), float(scenario.pole.position[1]))]
    (x_lo, x_hi), (y_lo, y_hi) = scenario.pole.region.bounds()
    rows, cols = (int(n) for n in t.grid)
    xs = x_lo + (x_hi - x_lo) * (np.arange(rows) + 0.5) / rows
    ys = y_lo + (y_hi - y_lo) * (np.arange(cols) + 0.5) / cols
    return [(float(x), float(y)) for x in xs for y in ys]


def scenario_at(scenario: Scenario, pole_xy) -> Scenario:
    """A copy of `scenario` with the pole standing at pole_xy [x, y]."""
    out = copy.deepcopy(scenario)
    out.pole.position = [float(pole_xy[0]), float(pole_xy[1]), float(scenario.pole.position[2])]
    return out


def scenario_leaning(scenario: Scenario, lean_deg) -> Scenario:
    """A copy of `scenario` with the pole leaning by lean_deg [roll, pitch]."""
    out = copy.deepcopy(scenario)
    out.pole.lean_deg = [float(lean_deg[0]), float(lean_deg[1])]
    return out


TELEOP_SCENARIO = "teleop_trial.yaml"
AUTONOMOUS_SCENARIO = "autonomous_reflex.yaml"


def default_scenario_path(name: str = TELEOP_SCENARIO) -> Path:
    here = Path(__file__).resolve().parents[1]  # the isac_drake package
    for candidate in (here / "diagrams", here.parent / "diagrams"):
        if (candidate / name).is_file():
            return candidate / name
    raise FileNotFoundError(f"diagrams/{name} is missing from the installation")


def load_scenario(path: "str | Path | None" = None, default: str = TELEOP_SCENARIO) -> Scenario:
    """Loads a scenario in layers, as Drake layers configs: the built-in
    teleop_trial.yaml (it names every default), then the built-in `default`
    of diagrams/ over it (autonomous_reflex.yaml for an autonomous run),
    then your file at `path` (None: none) over those. Each file over
    another names only what it changes."""
    scenario = _load_file(default_scenario_path(TELEOP_SCENARIO), defaults=Scenario())
    if default != TELEOP_SCENARIO:
        scenario = _load_file(default_scenario_path(default), defaults=scenario)
    if path is not None:
        scenario = _load_file(Path(path), defaults=scenario)
    return scenario


def _load_file(path: Path, *, defaults: Scenario) -> Scenario:
    try:
        text = path.read_text()
    except OSError as e:
        raise ScenarioError(f"cannot read scenario {path}: {e.strerror or e}") from None
    return scenario_from_yaml(text, origin=str(path), defaults=defaults)


def scenario_from_yaml(text: str, origin: str = "<text>", *,
                       defaults: Scenario | None = None) -> Scenario:
    """The scenario of a YAML text over `defaults` (None: Scenario())."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"scenario {origin} is not valid YAML: {e}") from None
    if data is not None and not isinstance(data, dict):
        raise ScenarioError(f"scenario {origin}: expected a mapping of keys, not {type(data).__name__}")
    _check_keys(data or {}, Scenario, "", origin=origin)
    try:
        scenario = yaml_load_typed(schema=Scenario, data=text,
                                   defaults=defaults if defaults is not None else Scenario())
    except (RuntimeError, ValueError, TypeError) as e:  # pydrake's loader: a value of the wrong type
        raise ScenarioError(f"scenario {origin}: {e}") from None
    _validate(scenario, origin)
    return scenario


def _fields(schema) -> "dict | None":
    """name -> type of a dataclass's or a Drake config struct's fields
    (None: neither)."""
    if dc.is_dataclass(schema):
        return {f.name: f.type for f in dc.fields(schema)}
    drake_fields = getattr(schema, "__fields__", None)  # e.g. SimulatorConfig
    return None if drake_fields is None else {f.name: f.type for f in drake_fields}


def _check_keys(data: dict, schema, path: str, *, origin: str) -> None:
    """Names an unknown key with its full path (Drake's loader names only
    the key)."""
    fields = _fields(schema)
    for key, value in data.items():
        if key not in fields:
            raise ScenarioError(
                f"scenario {origin}: unknown key '{path}{key}'; known keys here: "
                f"{', '.join(fields)}")
        if isinstance(value, dict) and _fields(fields[key]) is not None:
            _check_keys(value, fields[key], f"{path}{key}.", origin=origin)


def scenario_to_yaml(scenario: Scenario) -> str:
    return yaml_dump_typed(scenario)


def _validate(s: Scenario, origin: str) -> None:
    problems = scenario_problems(s)
    if problems:
        raise ScenarioError(f"scenario {origin}: " + "; ".join(problems))

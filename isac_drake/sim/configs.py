"""The config structs a Scenario is made of, one dataclass per YAML mapping.

Each field carries its meaning in an attribute docstring (the string right
below it, as Sphinx and mkdocstrings read them). Its unit is the field
name's suffix (_m, _s, _deg, _hz, _n, _mps) or, where the name has none, a
bracket that opens its docstring: [m], [deg], [1] for a plain number, [x]
for a factor, [text] for a choice. docs/scenario.md is generated from them
(scripts/write_docs.py), and a test refuses a field without both. The
sensors' own structs live with the sensors (sim/sensors/settings.py).
"""

from dataclasses import dataclass, field

from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from isac_drake.sim.sensors.settings import SensorsConfig
from isac_drake.sim.supervisor_method import (
    DecideByClassifier, DecideByEstimate, DecideByS1Rule)


@dataclass
class OperatorConfig:
    """The scripted person at the controls. [lo, hi] ranges are drawn
    uniformly per trial; *_std are gaussian standard deviations. The pose
    errors and the reaction time are a person's, sized from published
    figures (cited in diagrams/teleop_trial.yaml and sim/sources/operator.py)."""

    fixation_s: list[float] = field(default_factory=lambda: [0.3, 0.5])
    """[lo, hi] How long the operator fixates the pole."""
    servo_s: list[float] = field(default_factory=lambda: [1.3, 1.7])
    """[lo, hi] How long the reach to the pre-grasp pose takes."""
    standoff_m: float = 0.05
    """Palm to pole surface at the pre-grasp pose."""
    position_error_std_m: float = 0.003
    """The pre-grasp position error across the approach (y and z)."""
    roll_error_std_deg: float = 2.0
    """The wrist roll's error about the approach axis, around the taught roll."""
    pitch_error_std_deg: float = 3.0
    """The approach axis's pitch error, around level."""
    yaw_error_std_deg: float = 3.0
    """The approach axis's yaw error, around straight at the pole."""
    approach_speed_mps: list[float] = field(default_factory=lambda: [0.015, 0.03])
    """[lo, hi] The guarded approach's speed."""
    speed_ramp_s: float = 0.15
    """People ramp speed: a step would jolt the F/T sensor."""
    contact_threshold_n: float = 1.0
    """The force change the operator notices as contact."""
    reaction_delay_s: list[float] = field(default_factory=lambda: [0.15, 0.3])
    """[lo, hi] From feeling contact to commanding the stop."""
    stop_pause_s: list[float] = field(default_factory=lambda: [0.25, 0.45])
    """[lo, hi] The pause after the stop, before the grasp."""
    grasp_wait_s: list[float] = field(default_factory=lambda: [0.15, 0.3])
    """[lo, hi] The wait after the fingers close, before the holding test."""
    pull_m: float = 0.008
    """The holding test: a small pull along minus the approach."""
    pull_s: float = 0.5
    """How long the pull takes."""
    pull_hold_s: float = 0.4
    """How long the pulled hand is held before the outcome is judged."""
    release_s: float = 0.7
    """How long the release takes."""
    retract_m: float = 0.04
    """How far the hand retracts after the release."""


@dataclass
class RegionConfig:
    """A patch of the floor plan, axis-aligned, in the world frame."""

    center: list[float] = field(default_factory=lambda: [0.425, -0.225])
    """[m] The patch's centre [x, y]."""
    size: list[float] = field(default_factory=lambda: [0.15, 0.35])
    """[m] The patch's size [dx, dy]."""

    def bounds(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """((x_lo, x_hi), (y_lo, y_hi))."""
        (cx, cy), (sx, sy) = self.center, self.size
        return (cx - sx / 2, cx + sx / 2), (cy - sy / 2, cy + sy / 2)


@dataclass
class StandingObject:
    """Where an object stands and how it leans: the fields every object kind
    has (sim/objects)."""

    position: list[float] = field(default_factory=lambda: [0.52, -0.25, 1.0])
    """[m] Where the object stands in a single trial (the fixed layout's; a batch
    sets it per trial): its centre [x, y, z] when upright."""
    grasp_height: float = 1.0
    """[m] The grasp's height on the object's axis."""
    region: RegionConfig = field(default_factory=RegionConfig)
    """Where objects may stand: a rectangle whose 5 cm grid points all pass the reach
    check (scripts/reach_map.py); not the largest, and the arm reaches some
    places outside it."""
    lean_deg: list[float] = field(default_factory=lambda: [0.0, 0.0])
    """[roll, pitch] The object's lean about its base in the approach frame; +a is the
    misalignment an upright hand has with it (roll: the paper's wrist-roll
    categories; pitch: the top towards the robot); within +/-20 deg. A batch sets
    it per trial; 0, 0 is the paper's upright pole."""


@dataclass
class Pole(StandingObject):
    """The paper's pole, the object to grasp (sim/objects/pole.py): a
    cylinder 2 cm in radius, 0.8 m long."""


@dataclass
class Tube(StandingObject):
    """A square steel tube of a stock size (sim/objects/tube.py): EN 10219-2
    cold-formed square hollow section, 0.8 m long, turned about its own axis."""

    stock: str = "30x30x2"
    """[text] Its size, side x side x wall in mm, one of sim/objects/tube.py's STOCK
    (EN 10219-2 square hollow sections; the corner radius is the standard's 2 x wall).
    The default is the largest the hand closes around with the operator's errors, and
    the one whose grasp the turn costs most (docs/simulation.md, "The square tube")."""
    turn_deg: float = 0.0
    """The tube's turn about its own axis: +a is the yaw an unturned hand has with it;
    within its symmetry, +/-45 deg. A batch sets it per trial."""
    turn_drawn: bool = False
    """[yes/no] Whether each trial draws its turn, uniform over the symmetry
    ([-45, 45) deg) from the trial's seed, in place of turn_deg: at teaching the
    jig's setting (the teacher knows it: a label's source), in an autonomous trial
    the simulator's hidden truth. The trial's file records the turn drawn."""


@dataclass
class TeachingConfig:
    """Where and how the operator teaches."""

    layout: str = "grid"
    """[text] "grid": grid[0] x grid[1] positions over the pole region, corners
    inset by half a cell; "fixed": pole.position only (the paper's set-up)."""
    grid: list[int] = field(default_factory=lambda: [3, 3])
    """[1] Rows and columns of teaching positions (layout "grid")."""
    misalignment: str = "wrist"
    """[text] What a taught roll (a trial's category) is: "wrist" (the operator
    rolls the hand by it at an upright pole: the paper's) or "lean" (a jig leans
    the pole by it and the operator aims upright at the pole he sees)."""
    jig_pitch_std_deg: float = 3.0
    """On the jig, each trial's pitch lean is drawn gaussian with this spread."""


@dataclass
class StereoDepthNoise:
    """A D435-class stereo camera's depth errors (sim/vision/depth_noise.py):
    disparity noise correlated over the 9 x 9 matching window, the occlusion
    shadow and flying pixels at depth edges, dropout. The default."""


@dataclass
class IndependentDepthNoise:
    """The same per-pixel RMS drawn independently at every pixel, with
    independent dropout and no edge effects: an ideal no stereo camera has,
    for comparison (sim/vision/depth_noise.py)."""


@dataclass
class CameraConfig:
    """The head's depth camera (sim/vision/head_camera.py)."""

    rate_hz: float = 10.0
    """Frames per second while fixating; nothing is rendered otherwise."""
    noise_scale: float = 1.0
    """[x] The datasheet's depth noise times this."""
    depth_noise: StereoDepthNoise | IndependentDepthNoise = field(
        default_factory=StereoDepthNoise)
    """[choice] What the camera does to a depth image: !StereoDepthNoise {} (a stereo
    matcher's errors) or !IndependentDepthNoise {} (the ideal, for comparison)."""
    calibration_scale: float = 1.0
    """[x] The calibration errors drawn per trial (depth scale, the camera's pose on
    the head) times this (0: perfectly calibrated)."""
    optical_roll_scale: float = 1.0
    """[x] The pose's rotation about the optical axis (0.2 deg, cited in
    sim/vision/head_camera.py) times this, on top: it tilts every line seen,
    the lean fit's roll among them."""


@dataclass
class CameraPerception:
    """Fixation's pole estimate from the head's depth camera
    (sim/vision/perception.py CameraPoleLocator). The default."""

    name = "camera"  # what a trial file records (its pole's `source`)
    renders = True   # it renders the head camera's images


@dataclass
class ScenePerception:
    """Fixation's pole estimate from the scene: the true position plus
    gaussian noise; nothing is rendered (fast)."""

    name = "scene"
    renders = False

    estimate_std_m: float = 0.001
    """The error of fixation's pole position, per axis (the camera measures its
    own)."""


@dataclass
class VisualServo:
    """The autonomous reach closes on what the head camera sees: the hand's
    marker ball and the pole (sim/vision/visual_servo.py). The default."""

    name = "visual"      # what a trial file records (its servo's `mode`)
    sees_the_hand = True  # needs a perception that renders

    rate_hz: float = 10.0
    """Camera frames per second during every reach and re-approach."""
    gain: float = 0.5
    """[1] The share of the offset error a frame corrects (stable within (0, 2),
    without overshoot up to 1)."""
    hold_s: float = 0.5
    """How long the last fit is held while the marker is not seen, before the trial
    ends "servo lost"."""


@dataclass
class OpenLoopServo:
    """The autonomous reach goes to the fixation estimate; nothing is seen on
    the way."""

    name = "open_loop"
    sees_the_hand = False


@dataclass
class OutcomeConfig:
    """When a grasp holds (data/grasp.py)."""

    max_slip_m: float = 0.004
    """The hand's slip during the pull must stay below this."""
    min_grip_force_n: float = 1.0
    """After the pull, the pads must still press with at least this."""


@dataclass
class ReachErrorConfig:
    """An autonomous reach's error, drawn per trial when a run fixes none.
    The position error is the perception's own."""

    roll_deg: list[float] = field(default_factory=lambda: [-20.0, 20.0])
    """[lo, hi] The wrist roll about the approach axis, uniform (with misalignment
    "lean": the lean's roll)."""
    pitch_yaw_scale: float = 1.0
    """[x] Pitch and yaw are gaussian with the operator's spread times this (with
    misalignment "lean": the lean's pitch)."""


@dataclass
class AimUpright:
    """The reach aims at the pole taken as upright: the paper's fixation. The
    default."""

    name = "upright"
    fits_the_lean = False   # aims along the head camera's fit of the pole's axis
    knows_the_lean = False  # aims along the true lean, which only the simulator knows
    meets_turn = False      # orbits to meet an object's turn (a tube's: sim/objects/tube.py)


@dataclass
class AimCameraLean:
    """The reach aims along the head camera's fit of the pole's axis; needs
    !CameraPerception."""

    name = "camera_lean"
    fits_the_lean = True
    knows_the_lean = False
    meets_turn: bool = False
    """[yes/no] Whether the hand also orbits to meet the turn the camera fitted (a
    tube's; sim/motion.orbited_about_axis), or keeps its approach: the default, since
    this hand holds a tube at any turn and the arm cannot orbit everywhere
    (docs/simulation.md, "The square tube")."""


@dataclass
class AimOracle:
    """The reach aims along the pole's true lean, which only the simulator
    knows: a bound, never a method; needs autonomy.misalignment "lean"."""

    name = "oracle"
    fits_the_lean = False
    knows_the_lean = True
    meets_turn: bool = False
    """[yes/no] Whether the hand also orbits to meet the object's true turn (a tube's),
    or keeps its approach (the default, as !AimCameraLean's)."""


@dataclass
class AutonomyConfig:
    """The autonomous trial (diagrams/autonomous_reflex.yaml): the SMC
    model's motor program and learned events drive the robot; the
    supervisor judges every pre-grasp episode (docs/reflex.md)."""

    reflex: bool = True
    """[yes/no] Act on the supervisor's verdicts (false: record them only)."""
    method: DecideByEstimate | DecideByS1Rule | DecideByClassifier = field(
        default_factory=DecideByEstimate)
    """[choice] How the supervisor decides: !DecideByEstimate {} (the misalignment
    estimate's interval against the learned acceptance windows), !DecideByS1Rule {}
    (minus S1's own orientation relative to the pole taken as upright) or
    !DecideByClassifier {name, correction, templates} (one of the paper's classifiers:
    lag0, maxlag, corr_less_auto, svd, mlp)."""
    axes: list[str] = field(default_factory=lambda: ["roll", "pitch", "yaw"])
    """[text] The axes the estimate's verdict may correct, of roll, pitch, yaw (the
    model corrects only those it finds observable)."""
    min_score: float = 0.5
    """[1] A classifier's verdict whose best score (a correlation, in [-1, 1]) is
    lower is low-confidence."""
    max_retries: int = 3
    """[1] Re-approaches after a misaligned verdict, at most."""
    verdict_timeout_s: float = 0.1
    """How long the grasp waits for a verdict."""
    roll_error_std_deg: float = 1.0
    """The execution error around a reach error the run fixes (--rolls, a sweep's
    value), on every axis that is fixed."""
    approach_timeout_factor: float = 3.0
    """[x] Stop an approach that felt nothing after this many times its learned
    duration."""
    reach_error: ReachErrorConfig = field(default_factory=ReachErrorConfig)
    """Where a trial's reach error comes from when the run fixes none."""
    misalignment: str = "wrist"
    """[text] Where a trial's reach error goes: "wrist" (commanded to the autonomy's
    own wrist at an upright pole: a diagnostic, S1 reports it) or "lean" (the pole
    leans by its roll and pitch, hidden; the autonomy aims at the pole it sees)."""
    aim: AimUpright | AimCameraLean | AimOracle = field(default_factory=AimUpright)
    """[choice] How the reach aims the hand: !AimUpright {} (the paper's fixation: the
    pole taken as upright), !AimCameraLean {} (along the head camera's fit of the
    pole's axis; needs !CameraPerception) or !AimOracle {} (along the true lean,
    which only the simulator knows: a bound; needs misalignment "lean")."""


@dataclass
class Scenario:
    """One trial's world and its settings: the top of a scenario YAML file."""

    plant_config: MultibodyPlantConfig = field(default_factory=lambda: MultibodyPlantConfig(
        time_step=0.005, contact_model="hydroelastic_with_fallback",
        discrete_contact_approximation="sap"))
    """Drake's MultibodyPlantConfig: the plant's step, its contact model and solver."""
    simulator_config: SimulatorConfig = field(default_factory=SimulatorConfig)
    """Drake's SimulatorConfig, applied with ApplySimulatorConfig (a trial starts at
    start_time 0; a visualized one runs in real time unless target_realtime_rate
    says)."""
    control_period_s: float = 0.01
    """The arm controller's period (differential inverse kinematics)."""
    finger_control_period_s: float = 0.01
    """The finger controller's period."""
    operator_period_s: float = 0.01
    """The command source's decision period (operator or autonomy)."""
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    """The sensors S1-S7 of the paper's Table 1."""
    perception: CameraPerception | ScenePerception = field(default_factory=CameraPerception)
    """[choice] Where fixation's pole estimate comes from: !CameraPerception {} (the
    head's depth camera) or !ScenePerception {estimate_std_m} (the true position
    plus that noise: fast)."""
    camera: CameraConfig = field(default_factory=CameraConfig)
    """The head's depth camera."""
    servo: VisualServo | OpenLoopServo = field(default_factory=VisualServo)
    """[choice] How an autonomous reach closes on the pole: !VisualServo {...} (the head
    camera sees the hand's marker and the pole; needs !CameraPerception) or
    !OpenLoopServo {} (to the fixation estimate). Teleoperated trials keep the
    operator's placement."""
    operator: OperatorConfig = field(default_factory=OperatorConfig)
    """The scripted operator of teleoperated trials."""
    object: Pole | Tube = field(default_factory=Pole)
    """[choice] The object to grasp and where it stands: !Pole {...} (the paper's;
    untagged, the pole) or !Tube {stock, turn_deg, ...} (a square tube)."""
    teaching: TeachingConfig = field(default_factory=TeachingConfig)
    """Where and how the operator teaches."""
    outcome: OutcomeConfig = field(default_factory=OutcomeConfig)
    """When a grasp holds."""
    autonomy: AutonomyConfig = field(default_factory=AutonomyConfig)
    """Autonomous trials: the reflex and the reach errors."""
    max_duration_s: float = 15.0
    """Simulated time a trial may take: one that has not finished by then fails
    with an error (no trial file is saved for it)."""

"""Shared fixtures: full teleoperated trials (each simulated once per session)
and a short-simulation helper for the station alone.

A trial simulates ~7 s in ~2.5 s of wall time; the trials below are the
only full simulations of tests/test_sensors.py, test_simulation.py and
test_scenario.py, and they all use the default Scenario() (with noise off
where the name says so) and fixed seeds.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest

SENSOR_NAMES = ("arm_position", "finger_position", "force_torque", "proximity", "touch")

ALIGNED_SEED = 1
OTHER_SEED = 7
ROLLED_PLUS_SEED = 2
# A typical -10 trial: every operator error within 1 sigma. Not seed 3: it
# draws a 2-3 sigma operator (roll -5.9 deg, pitch +10 deg, 7.7 mm aside)
# whose grasp holds, as such an outlier may.
ROLLED_MINUS_SEED = 19


def noise_free(scenario=None):
    """A scenario (default: Scenario()) with every sensor's noise off, the
    head camera's and its calibration error too."""
    from isac_drake.sim.scenario import Scenario

    scenario = scenario if scenario is not None else Scenario()
    for name in SENSOR_NAMES:
        getattr(scenario.sensors, name).noise_scale = 0.0
    scenario.camera.noise_scale = scenario.camera.calibration_scale = 0.0
    return scenario


def episode_mask(trial, state: str) -> np.ndarray:
    """Bus samples (trial.times) that fall inside the motor state `state`."""
    events = trial.motor_events
    names = [e.state for e in events]
    i = names.index(state)
    t0 = events[i].time
    t1 = events[i + 1].time if i + 1 < len(events) else np.inf
    return (trial.times >= t0 - 1e-9) & (trial.times < t1 - 1e-9)


def event_time(trial, state: str) -> float:
    for e in trial.motor_events:
        if e.state == state:
            return e.time
    raise KeyError(state)


def _run(category, seed, scenario=None, trial_id=None):
    from isac_drake.sim.scenario import Scenario
    from isac_drake.sim.trial_diagrams import run_trial

    scenario = scenario if scenario is not None else _calibrated(Scenario())
    return run_trial(scenario, category, seed, trial_id=trial_id or f"cat{category:+d}_s{seed}")


def _calibrated(scenario):
    """The scenario with a perfectly calibrated head camera: the SMC tests'
    models learn from 2 trials per category, too few to average out a
    camera calibration error drawn anew each trial (that error is tested in
    test_perception and measured by the experiment)."""
    scenario.camera.calibration_scale = 0.0
    return scenario


@pytest.fixture(scope="session")
def tools():
    """The helpers above, for tests: tools.noise_free(scenario=None),
    tools.episode_mask(trial, state), tools.event_time(trial, state)."""
    return SimpleNamespace(noise_free=noise_free, episode_mask=episode_mask,
                           event_time=event_time)


@pytest.fixture(scope="session")
def aligned_trial():
    """Category 0, default scenario (with noise)."""
    return _run(0, ALIGNED_SEED)


@pytest.fixture(scope="session")
def aligned_trial_repeat():
    """The aligned trial again: same scenario, same seed."""
    return _run(0, ALIGNED_SEED)


@pytest.fixture(scope="session")
def aligned_trial_other_seed():
    return _run(0, OTHER_SEED)


@pytest.fixture(scope="session")
def quiet_aligned_trial():
    """Category 0 with every sensor's noise off."""
    return _run(0, ALIGNED_SEED, noise_free(), "quiet_cat+0")


@pytest.fixture(scope="session")
def rolled_plus_trial():
    """Category +10 (wrist rolled 10 degrees), default scenario."""
    return _run(10, ROLLED_PLUS_SEED)


@pytest.fixture(scope="session")
def rolled_minus_trial():
    """Category -10, default scenario."""
    return _run(-10, ROLLED_MINUS_SEED)


# -- the station alone, driven by a constant command -------------------------

@dataclass
class StationSnapshot:
    time: float
    bus: np.ndarray
    isac_state: np.ndarray
    plant_context: object  # the plant's context in a clone of the root context at `time`
    root_context: object  # (keeps that clone alive)


class StationRun:
    """The station diagram driven by a constant hand-pose command (fingers
    open), started at q_arm by `initialize_station`."""

    def __init__(self, scenario, q_arm=None, X_WH_command=None, seed=0):
        from pydrake.common import RandomGenerator
        from pydrake.common.value import AbstractValue
        from pydrake.systems.analysis import Simulator
        from pydrake.systems.framework import DiagramBuilder
        from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource

        from isac_drake.data.motor import MotorState
        from isac_drake.sim.robot import HOME_Q, HandKinematics
        from isac_drake.sim.trial_diagrams import home_hand_pose
        from isac_drake.sim.sensors.bus import BUS_NAMES
        from isac_drake.sim.station import initialize_station, make_station, station_plant

        q_arm = HOME_Q if q_arm is None else np.asarray(q_arm, dtype=float)
        builder = DiagramBuilder()
        self.station = builder.AddNamedSystem("station", make_station(scenario))
        self.plant = station_plant(self.station)
        if X_WH_command is None:
            X_WH_command = (home_hand_pose(self.plant) if q_arm is HOME_Q
                            else HandKinematics().X_WH(q_arm))
        self.X_WH_command = X_WH_command
        pose = builder.AddSystem(ConstantValueSource(AbstractValue.Make(X_WH_command)))
        fingers = builder.AddSystem(ConstantVectorSource([0.0]))
        builder.Connect(pose.get_output_port(), self.station.GetInputPort("hand_pose_command"))
        builder.Connect(fingers.get_output_port(), self.station.GetInputPort("finger_command"))
        # Not fixating: the head camera stays dark (the perception has its own tests).
        motor = builder.AddSystem(ConstantVectorSource([float(MotorState.SERVO)]))
        builder.Connect(motor.get_output_port(), self.station.GetInputPort("motor_state"))
        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        self.context = self.simulator.get_mutable_context()
        self.diagram.SetRandomContext(self.context, RandomGenerator(seed))
        initialize_station(self.station, self.context, q_arm)
        self.simulator.Initialize()
        self.names = list(BUS_NAMES)

    def advance(self, t: float) -> StationSnapshot:
        self.simulator.AdvanceTo(t)
        station_context = self.station.GetMyContextFromRoot(self.context)
        bus = self.station.GetOutputPort("sensor_bus").Eval(station_context).copy()
        state = self.station.GetOutputPort("isac_state").Eval(station_context).copy()
        root = self.context.Clone()
        plant_context = self.plant.GetMyContextFromRoot(root)
        return StationSnapshot(self.context.get_time(), bus, state, plant_context, root)

    def channels(self, snapshot: StationSnapshot, *names) -> np.ndarray:
        return np.array([snapshot.bus[self.names.index(n)] for n in names])


@pytest.fixture(scope="session")
def station_run():
    """Factory: station_run(scenario, q_arm=None, X_WH_command=None, seed=0)
    -> StationRun (commanded pose default: the FK of q_arm, HOME_Q's being
    simulate.home_hand_pose)."""
    return StationRun


@pytest.fixture(scope="session")
def quiet_home_station():
    """A noise-free station held at HOME_Q, settled for 0.5 s, the pole 10 cm
    ahead of the palm (within the proximity sensors' range)."""
    scenario = noise_free()
    scenario.object.position = [0.37, -0.24, 1.0]
    run = StationRun(scenario)
    return run, run.advance(0.5)


# -- the learned reflex -------------------------------------------------------

REFLEX_SEED = 11


@pytest.fixture(scope="session")
def teaching_trials(aligned_trial, aligned_trial_other_seed, rolled_plus_trial,
                    rolled_minus_trial):
    """2 teleoperated trials per category."""
    return [aligned_trial, aligned_trial_other_seed, rolled_plus_trial, rolled_minus_trial,
            _run(10, 4), _run(-10, 5)]


@pytest.fixture(scope="session")
def smc_model(teaching_trials):
    """An SMC model learned from 2 teleoperated trials per category."""
    from isac_drake.smc.model import learn

    return learn(teaching_trials)


def _autonomous(model, roll, reflex, seed=REFLEX_SEED, method=None):
    """An autonomous trial of `model`, its reach's only error the roll (no
    pitch or yaw: the reflex corrects the roll, these trials isolate it; the
    study measures the whole distribution). method (autonomy.method) by
    default lag0 corrected by its category: these fixtures test the paper's
    classifier in the loop, and the 6-trial fixture model's roll regression
    is too weak to converge (a test of the estimate loop's mechanics uses
    `estimate_reflex_trial`; `verdict_reflex_trial` the estimate's verdict)."""
    from isac_drake.sim.trial_diagrams import run_autonomous_trial
    from isac_drake.sim.scenario import (
        AUTONOMOUS_SCENARIO, DecideByClassifier, load_scenario)

    scenario = _calibrated(load_scenario(default=AUTONOMOUS_SCENARIO))
    scenario.autonomy.method = (DecideByClassifier(name="lag0", correction="category")
                                if method is None else method)
    scenario.autonomy.reach_error.pitch_yaw_scale = 0.0
    return run_autonomous_trial(scenario, model, roll, seed=seed,
                                trial_id=f"auto{roll:+d}_{'reflex' if reflex else 'none'}",
                                reflex=reflex)


@pytest.fixture(scope="session")
def reflex_trial(smc_model):
    """Autonomous, +10 deg start, reflex on."""
    return _autonomous(smc_model, 10, True)


@pytest.fixture(scope="session")
def estimate_reflex_trial(smc_model):
    """Autonomous, +10 deg start, reflex on, correcting by the roll estimate."""
    from isac_drake.sim.scenario import DecideByClassifier

    return _autonomous(smc_model, 10, True,
                       method=DecideByClassifier(name="lag0", correction="estimate"))


@pytest.fixture(scope="session")
def verdict_model(smc_model):
    """The 6-trial model with a roll window of +/-4 deg put in by hand: its
    outcomes (2 held of 6) show none, and the estimate's verdict needs one.
    Its estimate, from 6 trials, is poor: tests with it check how the loop
    acts on the verdicts, not what they are. It sits at the edge of being
    informative in roll (out of fold RMS 8.48 deg against the labels' own
    8.47 with S1's labels, 8.29 against 8.50 with the operator's draws), so
    the roll is taken as informative here, by hand too, for the loop to judge it."""
    import dataclasses

    from isac_drake.smc.reflex.window import AcceptanceWindows

    estimate = smc_model.misalignment
    y_rms = estimate.y_rms_deg.copy()
    y_rms[0] = max(y_rms[0], 1.01 * estimate.cv_rms_deg[0])

    windows = AcceptanceWindows(
        mean=np.zeros(6), scale=np.ones(6), coef=np.array([0, 0, 0, -0.2, 0, 0]),
        intercept=3.0, lo_deg=np.array([-4.0, np.nan, np.nan]),
        hi_deg=np.array([4.0, np.nan, np.nan]), level=np.full(3, 1 / (1 + np.exp(0.2))),
        n_trials=6, n_held=2)
    return dataclasses.replace(smc_model, windows=windows,
                               misalignment=dataclasses.replace(estimate, y_rms_deg=y_rms))


@pytest.fixture(scope="session")
def verdict_reflex_trial(verdict_model):
    """Autonomous, +10 deg start, reflex on, the estimate's verdict (method estimate)."""
    from isac_drake.sim.scenario import DecideByEstimate

    return _autonomous(verdict_model, 10, True, method=DecideByEstimate())


@pytest.fixture(scope="session")
def reflex_trial_repeat(smc_model):
    return _autonomous(smc_model, 10, True)


@pytest.fixture(scope="session")
def no_reflex_trial(smc_model):
    """The same start (same seed) with the reflex off."""
    return _autonomous(smc_model, 10, False)

"""The operator: a scripted human teleoperating the reach and grasp.

`sample_operator` draws one trial's operator (timings, speeds, errors
around the intended wrist roll) from a seeded generator; `TeleopSource` is
the command source that plays it inside the diagram, reacting to what the
robot senses (contact, fingers at rest) as a person watching it would.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import EventStatus, LeafSystem

from isac_drake.data.motor import MotorState
from isac_drake.sim.perception import PoleEstimator
from isac_drake.sim.robot import PALM_X, POLE_RADIUS
from isac_drake.sim.scenario import OperatorConfig


@dataclass(frozen=True)
class OperatorParams:
    """One trial's operator, all drawn by `sample_operator`."""

    category_deg: float
    roll_deg: float  # the roll actually commanded: category plus error
    pregrasp_dy_m: float
    pregrasp_dz_m: float
    fixation_s: float
    servo_s: float
    approach_speed_mps: float
    reaction_delay_s: float
    stop_pause_s: float
    grasp_wait_s: float
    pole_x: float  # the fixation's estimate of the pole axis
    pole_y: float

    def as_dict(self) -> dict[str, float]:
        return {k: float(v) for k, v in asdict(self).items()}


def sample_operator(config: OperatorConfig, category_deg: float, rng: np.random.Generator,
                    pole: PoleEstimator) -> OperatorParams:
    def uniform(lo_hi):
        return float(rng.uniform(*lo_hi))

    estimate = pole.estimate(rng).position
    return OperatorParams(
        category_deg=float(category_deg),
        roll_deg=float(category_deg + rng.normal(0.0, config.roll_error_std_deg)),
        pregrasp_dy_m=float(rng.normal(0.0, config.position_error_std_m)),
        pregrasp_dz_m=float(rng.normal(0.0, config.position_error_std_m)),
        fixation_s=uniform(config.fixation_s),
        servo_s=uniform(config.servo_s),
        approach_speed_mps=uniform(config.approach_speed_mps),
        reaction_delay_s=uniform(config.reaction_delay_s),
        stop_pause_s=uniform(config.stop_pause_s),
        grasp_wait_s=uniform(config.grasp_wait_s),
        pole_x=float(estimate[0]),
        pole_y=float(estimate[1]),
    )


def min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


# Layout of the discrete state "plan". The hand pose command is a function
# of time evaluated from it, so it is smooth at any controller rate.
_T0, _KIND, _T_MOTION, _DURATION, _T_STOP, _T_CONTACT, _T_STILL = range(7)
_F0 = slice(7, 10)  # force at the start of the approach
_FINGERS_REF = slice(10, 13)
_FROM = slice(13, 19)  # pose [x y z r p y] at the start of the current motion
_TO = slice(19, 25)  # and its target
_PLAN_SIZE = 25
_HOLD_POSE, _MIN_JERK, _APPROACH = 0.0, 1.0, 2.0


class TeleopSource(LeafSystem):
    """Command source that plays an `OperatorParams` through the motor states.

    Input ports:
        sensor_bus: the robot's sensor bus (the operator watches the contact
            force, the finger positions and the hand's pose on it).
    Output ports:
        hand_pose_command: X_WH desired for the hand (RigidTransform).
        finger_command: [1] close, [0] open.
        motor_state: [MotorState] now in force.
        motor_command: [x y z roll pitch yaw fingers], the hand pose command
            as a vector and the finger command (for the record).

    The trial ends (the simulation reports termination) once the hand has
    released and retracted.
    """

    def __init__(self, params: OperatorParams, config: OperatorConfig, channel_names,
                 X_WH_home: RigidTransform, grasp_height: float, period: float):
        super().__init__()
        self.params = params
        self._cfg = config
        self._period = period
        self._idx_force = [channel_names.index(n) for n in ("force_x", "force_y", "force_z")]
        self._idx_fingers = [channel_names.index(n) for n in ("finger_1", "finger_2", "thumb")]
        self._idx_pose = [channel_names.index(n) for n in
                          ("arm_x", "arm_y", "arm_z", "arm_roll", "arm_pitch", "arm_yaw")]
        self._home = pose_vector(X_WH_home)
        roll = np.radians(params.roll_deg)
        self._pregrasp = np.array([
            params.pole_x - POLE_RADIUS - PALM_X - config.standoff_m,
            params.pole_y + params.pregrasp_dy_m,
            grasp_height + params.pregrasp_dz_m,
            roll, 0.0, 0.0])

        self._bus = self.DeclareVectorInputPort("sensor_bus", len(channel_names))
        self._motor = self.DeclareDiscreteState(np.array([float(MotorState.FIXATION)]))
        self._finger = self.DeclareDiscreteState(np.zeros(1))
        plan = np.zeros(_PLAN_SIZE)
        plan[_FROM] = plan[_TO] = self._home
        plan[_T_CONTACT] = plan[_T_STOP] = -1.0
        self._plan = self.DeclareDiscreteState(plan)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "hand_pose_command", lambda: AbstractValue.Make(RigidTransform()),
            self._calc_pose, prerequisites_of_calc={
                self.time_ticket(), self.discrete_state_ticket(self._plan)})
        self.DeclareStateOutputPort("finger_command", self._finger)
        self.DeclareStateOutputPort("motor_state", self._motor)
        self.DeclareVectorOutputPort("motor_command", 7, self._calc_command,
                                     prerequisites_of_calc={
                                         self.time_ticket(), self.all_state_ticket()})

    def _calc_command(self, context, output):
        x = self.pose_at(context.get_discrete_state(self._plan).get_value(), context.get_time())
        output.SetFromVector(np.append(x, context.get_discrete_state(self._finger).get_value()))

    def _calc_pose(self, context, output):
        x = self.pose_at(context.get_discrete_state(self._plan).get_value(), context.get_time())
        output.get_mutable_value().set(RollPitchYaw(x[3:]).ToRotationMatrix(), x[:3])

    def pose_at(self, plan, t) -> np.ndarray:
        """The commanded hand pose [x y z roll pitch yaw] at time t."""
        kind, tau = plan[_KIND], t - plan[_T_MOTION]
        if kind == _MIN_JERK:
            return _blend(plan[_FROM], plan[_TO], min_jerk(tau / plan[_DURATION]))
        pose = plan[_FROM].copy()
        if kind == _APPROACH:
            pose[:3] += self._approach_distance(plan, t) * approach_axis(pose[3:])
        return pose

    def _approach_distance(self, plan, t):
        """Distance moved along the approach axis: speed ramped up from the
        start and, once stopped, ramped down, as a person moves a joystick."""
        v, ramp = self.params.approach_speed_mps, self._cfg.speed_ramp_s
        t_stop = plan[_T_STOP] if plan[_T_STOP] >= 0 else t

        def up(tau):
            tau = max(tau, 0.0)
            return v * tau * tau / (2 * ramp) if tau < ramp else v * (tau - ramp / 2)

        tau_s = t_stop - plan[_T_MOTION]
        s = up(tau_s)
        u = min(max(t - t_stop, 0.0), ramp)
        v_s = v * min(max(tau_s, 0.0) / ramp, 1.0)
        return s + v_s * (u - u * u / (2 * ramp))

    # -- the operator's decisions, once per period ---------------------------
    def _update(self, context, discrete_state):
        t = context.get_time()
        p, cfg = self.params, self._cfg
        state = MotorState(int(context.get_discrete_state(self._motor).get_value()[0]))
        plan = context.get_discrete_state(self._plan).get_value().copy()
        finger = context.get_discrete_state(self._finger).get_value()[0]
        bus = self._bus.Eval(context)
        pose = self.pose_at(plan, t)
        axis = approach_axis(pose[3:])
        elapsed = t - plan[_T0]
        new_state = state
        done = False

        def move(kind, target, duration=1.0):
            plan[_KIND], plan[_T_MOTION], plan[_DURATION] = kind, t, duration
            plan[_FROM], plan[_TO] = pose, target

        if state == MotorState.FIXATION:
            if elapsed >= p.fixation_s:
                new_state = MotorState.SERVO
                move(_MIN_JERK, self._pregrasp, p.servo_s)
        elif state == MotorState.SERVO:
            if elapsed >= p.servo_s:
                new_state = MotorState.APPROACH
                plan[_F0] = bus[self._idx_force]
                move(_APPROACH, pose)
        elif state == MotorState.APPROACH:
            felt = np.linalg.norm(bus[self._idx_force] - plan[_F0]) > cfg.contact_threshold_n
            if felt and plan[_T_CONTACT] < 0:
                plan[_T_CONTACT] = t
            touched = plan[_T_CONTACT] >= 0 and t - plan[_T_CONTACT] >= p.reaction_delay_s
            missed = self._approach_distance(plan, t) > cfg.standoff_m + 0.05  # never felt it
            if touched or missed:
                new_state = MotorState.STOP
                plan[_T_STOP] = t
        elif state == MotorState.STOP:
            if elapsed >= p.stop_pause_s:
                new_state = MotorState.GRASP
                finger = 1.0
                plan[_FINGERS_REF] = bus[self._idx_fingers]
                plan[_T_STILL] = t
                move(_HOLD_POSE, pose)
        elif state == MotorState.GRASP:
            fingers = bus[self._idx_fingers]
            if np.max(np.abs(fingers - plan[_FINGERS_REF])) > 0.02:
                plan[_FINGERS_REF], plan[_T_STILL] = fingers, t
            settled = t - plan[_T_STILL] >= 0.15 + p.grasp_wait_s
            if settled or elapsed > 3.0:
                new_state = MotorState.HOLD
                # Pull from where the hand really is (the command may be
                # pressed ahead of it), pull_m back along the approach axis.
                target = pose.copy()
                target[:3] = bus[self._idx_pose][:3] - cfg.pull_m * axis
                move(_MIN_JERK, target, cfg.pull_s)
        elif state == MotorState.HOLD:
            if elapsed >= cfg.pull_s + cfg.pull_hold_s:
                new_state = MotorState.RELEASE
                finger = 0.0
                target = pose.copy()
                target[:3] -= cfg.retract_m * axis
                move(_MIN_JERK, target, cfg.release_s)
        elif state == MotorState.RELEASE:
            done = elapsed >= cfg.release_s + 0.2

        if new_state != state:
            plan[_T0] = t
        discrete_state.get_mutable_vector(self._motor).set_value([float(new_state)])
        discrete_state.get_mutable_vector(self._finger).set_value([finger])
        discrete_state.get_mutable_vector(self._plan).set_value(plan)
        if done:
            return EventStatus.ReachedTermination(self, "released and retracted")
        return EventStatus.Succeeded()


def pose_vector(X: RigidTransform) -> np.ndarray:
    return np.concatenate([X.translation(), RollPitchYaw(X.rotation()).vector()])


def _blend(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    return a + s * (b - a)


def approach_axis(rpy) -> np.ndarray:
    return RollPitchYaw(rpy).ToRotationMatrix().matrix()[:, 0].copy()

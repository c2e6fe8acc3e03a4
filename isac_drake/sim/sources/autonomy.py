"""The autonomous command source: the task without the operator.

It plays the SMC model's motor program (the operator's commands averaged
over the successful teleoperated trials, time-normalized per episode) and
changes motor state on the model's learned sensory events: a timed event
after its learned duration, a sensory one when its feature crosses the
learned threshold, plus the learned delay. There is no threshold of its own.

With the reflex on, the end of the pre-grasp episode waits for the
supervisor's verdict before the fingers close: on a misaligned verdict the
hand backs off to the pre-grasp pose with its wrist rolled by the commanded
correction, approaches again and is classified again (at most `max_retries`
times); otherwise it grasps.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import EventStatus, LeafSystem

from isac_drake.data.motor import MotorState
from isac_drake.smc.events import level
from isac_drake.smc.model import SmcModel, require_autonomy
from isac_drake.sim.sources.operator import approach_axis, min_jerk, pose_vector

RAMP_S = 0.15  # speed ramp at the approach's start and stop (smooth, not a trigger)


@dataclass(frozen=True)
class AutonomousParams:
    """One autonomous trial: the reach's wrist-roll error and the policy."""

    roll_deg: float  # the trial's nominal roll error (the experiment's factor)
    actual_roll_deg: float  # with the execution error added
    reflex: bool
    max_retries: int
    verdict_timeout_s: float
    approach_timeout_factor: float

    def as_dict(self) -> dict[str, float]:
        return {k: float(v) for k, v in asdict(self).items()}


# The discrete state "plan".
(_T0, _T_STOP, _T_DET, _N_BASE, _RETRIES, _SEEN, _ROLL, _T_MOVE, _KIND, _DUR,
 _AWAIT) = range(11)
_ANCHOR = slice(11, 17)  # sensed hand pose at the state's start
_FROM = slice(17, 23)  # commanded pose at the state's start
_TO = slice(23, 29)  # target of a retreat
_BASE_SIZE = 6
_BASE = slice(29, 29 + _BASE_SIZE)  # running sum of the event feature's baseline samples
_PLAN_SIZE = 29 + _BASE_SIZE
_PROGRAM, _RETREAT = 0.0, 1.0


class AutonomousSource(LeafSystem):
    """Command source that performs the reach and grasp from an SMC model.

    Input ports:
        sensor_bus: the robot's sensor bus.
        correction_command: [count, roll correction (rad), low confidence,
            category] from the SmcSupervisor (declared only with the reflex).
    Output ports (those of TeleopSource):
        hand_pose_command: X_WH desired for the hand (RigidTransform).
        finger_command: [1] close, [0] open.
        motor_state: [MotorState] now in force.
        motor_command: [x y z roll pitch yaw fingers] (for the record).

    The simulation reports termination once the hand has released and
    retracted.
    """

    def __init__(self, model: SmcModel, params: AutonomousParams, channel_names,
                 X_WH_home: RigidTransform, period: float, sample_period: float):
        super().__init__()
        require_autonomy(model)
        model.check_channels(channel_names)
        self.params = params
        self._sample_period = sample_period
        self._program, self._events = model.program, model.events
        self._verdict_state = MotorState[model.classifier_episode.upper()]
        self._names = tuple(channel_names)
        self._pose_idx = [self._names.index(n) for n in
                          ("arm_x", "arm_y", "arm_z", "arm_roll", "arm_pitch", "arm_yaw")]
        self._event_idx = {s: [self._names.index(c) for c in ev.channels]
                           for s, ev in self._events.items()}
        wide = [ev.name for ev in self._events.values() if len(ev.channels) > _BASE_SIZE]
        if wide:
            raise ValueError(f"learned event feature(s) {', '.join(wide)} have more than "
                             f"{_BASE_SIZE} channels")
        self._home = pose_vector(X_WH_home)
        self._bus = self.DeclareVectorInputPort("sensor_bus", len(channel_names))
        self._correction = (self.DeclareVectorInputPort("correction_command", 4)
                            if params.reflex else None)
        self._motor = self.DeclareDiscreteState(np.array([float(MotorState.FIXATION)]))
        self._finger = self.DeclareDiscreteState(np.zeros(1))
        plan = np.zeros(_PLAN_SIZE)
        plan[_ANCHOR] = plan[_FROM] = self._home
        plan[_T_STOP] = plan[_T_DET] = -1.0
        plan[_ROLL] = np.radians(params.actual_roll_deg)
        self._plan = self.DeclareDiscreteState(plan)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareAbstractOutputPort(
            "hand_pose_command", lambda: AbstractValue.Make(RigidTransform()),
            self._calc_pose, prerequisites_of_calc={self.time_ticket(), self.all_state_ticket()})
        self.DeclareStateOutputPort("finger_command", self._finger)
        self.DeclareStateOutputPort("motor_state", self._motor)
        self.DeclareVectorOutputPort("motor_command", 7, self._calc_command,
                                     prerequisites_of_calc={
                                         self.time_ticket(), self.all_state_ticket()})

    # -- the command, a function of time and the plan -------------------------
    def _pose(self, context) -> np.ndarray:
        state = MotorState(int(context.get_discrete_state(self._motor).GetAtIndex(0)))
        return self.pose_at(state, context.get_discrete_state(self._plan).get_value(),
                            context.get_time())

    def _calc_pose(self, context, output):
        x = self._pose(context)
        output.get_mutable_value().set(RollPitchYaw(x[3:]).ToRotationMatrix(), x[:3])

    def _calc_command(self, context, output):
        output.SetFromVector(np.append(self._pose(context),
                                       context.get_discrete_state(self._finger).get_value()))

    def pose_at(self, state: MotorState, plan: np.ndarray, t: float) -> np.ndarray:
        """The commanded hand pose [x y z roll pitch yaw] at time t."""
        prog, tau = self._program, t - plan[_T0]
        s = tau / plan[_DUR] if plan[_DUR] > 0 else 1.0
        if state == MotorState.SERVO:
            if plan[_KIND] == _RETREAT:
                return plan[_FROM] + min_jerk(s) * (plan[_TO] - plan[_FROM])
            pose = prog.at(prog.command, "servo", s)
            pose[3] += plan[_ROLL] * min_jerk(s)
            return pose
        if state in (MotorState.APPROACH, MotorState.STOP):
            pose = plan[_FROM].copy()
            pose[:3] += self._approach_distance(plan, t) * approach_axis(pose[3:])
            return pose
        if state in (MotorState.HOLD, MotorState.RELEASE):
            return plan[_ANCHOR] + prog.at(prog.offset, state.label, s)
        return plan[_FROM].copy()

    def _approach_distance(self, plan, t):
        """Along the approach axis at the learned speed, ramped at the start
        and after the stop."""
        v = self._program.approach_speed_mps
        t_move = plan[_T_MOVE]
        t_stop = plan[_T_STOP] if plan[_T_STOP] >= 0 else t

        def up(tau):
            tau = max(tau, 0.0)
            return v * tau * tau / (2 * RAMP_S) if tau < RAMP_S else v * (tau - RAMP_S / 2)

        tau_s = t_stop - t_move
        u = min(max(t - t_stop, 0.0), RAMP_S)
        v_s = v * min(max(tau_s, 0.0) / RAMP_S, 1.0)
        return up(tau_s) + v_s * (u - u * u / (2 * RAMP_S))

    # -- the decisions, once per period ---------------------------------------
    def _enter(self, state, plan, t, pose, bus, kind=_PROGRAM):
        plan[_T0] = t
        plan[_KIND] = kind
        plan[_DUR] = self._program.durations.get(state.label, 0.0)
        plan[_FROM] = pose
        plan[_ANCHOR] = bus[self._pose_idx]
        plan[_T_DET], plan[_N_BASE], plan[_BASE] = -1.0, 0.0, 0.0
        if state == MotorState.APPROACH:
            plan[_T_STOP], plan[_T_MOVE] = -1.0, t

    def _event_fired(self, state, plan, t, bus) -> bool:
        """The learned event that ends `state` (detection in the plan)."""
        ev = self._events.get(state.label)
        elapsed = t - plan[_T0]
        if ev is None:  # the last episode: its learned duration
            return elapsed >= self._program.durations.get(state.label, 0.0)
        if not ev.sensory:
            return elapsed >= ev.duration_s
        if plan[_T_DET] < 0:
            x = bus[self._event_idx[state.label]]
            k = int(plan[_N_BASE])
            if k < ev.baseline_samples:
                plan[_BASE.start:_BASE.start + len(x)] += x
                plan[_N_BASE] = k + 1
            else:
                baseline = plan[_BASE.start:_BASE.start + len(x)] / k
                if level(x, baseline) > ev.threshold:
                    # The bus seen at this tick was sampled one period ago.
                    plan[_T_DET] = t - self._sample_period
        return plan[_T_DET] >= 0 and t - plan[_T_DET] >= ev.delay_s - 1e-9

    def _update(self, context, discrete_state):
        t = context.get_time()
        p = self.params
        state = MotorState(int(context.get_discrete_state(self._motor).GetAtIndex(0)))
        plan = context.get_discrete_state(self._plan).get_value().copy()
        finger = context.get_discrete_state(self._finger).GetAtIndex(0)
        bus = self._bus.Eval(context)
        pose = self.pose_at(state, plan, t)
        new_state, done = state, False

        if state == MotorState.APPROACH:
            timeout = t - plan[_T0] > p.approach_timeout_factor * self._program.durations["approach"]
            if self._event_fired(state, plan, t, bus) or timeout:
                new_state = MotorState.STOP
                plan[_T_STOP] = t
        elif state == MotorState.GRASP and plan[_AWAIT] > 0:
            new_state = self._await_verdict(context, plan, t, pose, bus)
            if new_state == MotorState.GRASP and plan[_AWAIT] == 0:
                finger = 1.0
        elif state == MotorState.RELEASE:
            done = self._event_fired(state, plan, t, bus)
        elif self._event_fired(state, plan, t, bus):
            new_state = MotorState[self._events[state.label].next_state.upper()]

        if new_state != state:
            if new_state == MotorState.STOP:  # keeps decelerating along the approach
                plan[_T0] = t
                plan[_DUR] = self._program.durations.get("stop", 0.0)
                plan[_T_DET], plan[_N_BASE], plan[_BASE] = -1.0, 0.0, 0.0
            elif not (state == MotorState.GRASP and new_state == MotorState.SERVO):
                self._enter(new_state, plan, t, pose, bus)
            if new_state == MotorState.GRASP:
                if p.reflex and state == self._verdict_state:
                    plan[_AWAIT] = t + p.verdict_timeout_s
                else:
                    finger = 1.0
            elif new_state == MotorState.RELEASE:
                finger = 0.0
        discrete_state.get_mutable_vector(self._motor).SetAtIndex(0, float(new_state))
        discrete_state.get_mutable_vector(self._finger).SetAtIndex(0, finger)
        discrete_state.get_mutable_vector(self._plan).set_value(plan)
        if done:
            return EventStatus.ReachedTermination(self, "released and retracted")
        return EventStatus.Succeeded()

    def _await_verdict(self, context, plan, t, pose, bus) -> MotorState:
        """GRASP with the fingers still open: act on the supervisor's verdict."""
        count, correction, low, _ = self._correction.Eval(context)
        if count > plan[_SEEN]:
            plan[_SEEN] = count
            plan[_AWAIT] = 0.0
            if correction != 0.0 and not low and plan[_RETRIES] < self.params.max_retries:
                plan[_RETRIES] += 1
                plan[_ROLL] += correction
                target = self._program.command["servo"][-1].copy()
                target[3] += plan[_ROLL]
                self._enter(MotorState.SERVO, plan, t, pose, bus, kind=_RETREAT)
                plan[_TO] = target
                return MotorState.SERVO
        elif t >= plan[_AWAIT]:  # no verdict in time: grasp as it is
            plan[_AWAIT] = 0.0
        if plan[_AWAIT] == 0.0:
            plan[_T0] = t  # the grasp's learned duration runs from the closing
        return MotorState.GRASP

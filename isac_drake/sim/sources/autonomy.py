"""The autonomous command source: the task without the operator.

It plays the SMC model's motor program (the operator's commands averaged
over the successful teleoperated trials, time-normalized per episode) and
changes motor state on the model's learned sensory events: a timed event
after its learned duration, a sensory one when its feature crosses the
learned threshold, plus the learned delay. There is no threshold of its own.

The reach (servo) aims at fixation's estimate of the pole; with the visual
servo (sim/vision/visual_servo.py) its target moves by the servo's correction as
the head camera sees the hand close in, and a servo that lost the hand ends
the trial. Each new correction is blended in over one servo period
(min-jerk): held between frames as a step, it jerked the arm at every
frame, and the wrist's torque rang for 0.1 s after it. A correction that
comes once the reach's motion is over is not taken, and the reach ends when
its last correction is carried out, so the approach starts with the hand
at rest, as in the teaching, where its stop rule takes its baseline.

With the reflex on, the end of the pre-grasp episode waits for the
supervisor's verdict before the fingers close: on a verdict with a
correction the hand backs off to the pre-grasp pose with its wrist turned by
the commanded roll (and pitch, yaw) correction, approaches again and is classified again (at most `max_retries`
times); otherwise it grasps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.containers import namedview
from pydrake.math import RigidTransform
from pydrake.systems.framework import EventStatus

from isac_drake.data.motor import MotorState
from isac_drake.sim.motion import (
    POSE_CHANNELS, approach_axis, min_jerk, min_jerk_blend, orbited_about_axis, pose_vector,
    ramped_distance, turned_about_palm)
from isac_drake.sim.robot import PALM_X
from isac_drake.sim.sources.command_outputs import CommandOutputs
from isac_drake.sim.sources.draws import AutonomousParams
from isac_drake.sim.state_groups import StateGroups
from isac_drake.sim.supervisor import CorrectionCommand
from isac_drake.sim.vision.perception import PoleEstimateVector
from isac_drake.sim.vision.visual_servo import LOST, ServoCorrection
from isac_drake.smc.events import level
from isac_drake.smc.model import SmcModel, require_autonomy

RAMP_S = 0.15  # speed ramp at the approach's start and stop (smooth, not a trigger)


# The plan's scalars (its poses and the event baseline are state groups of
# their own).
_Plan = namedview("AutonomyPlan", [
    "t0",  # the current motor state's start (the grasp's: its closing)
    "t_stop", "t_det",  # approach stopped, learned event detected (-1: not yet)
    "n_base",  # baseline samples of the event feature summed so far
    "retries", "seen",  # re-approaches so far; verdicts acted on so far
    "roll",  # the wrist roll added to the motor program [rad]
    "pitch", "yaw",  # the reach's pitch and yaw errors [rad], with their corrections
    "t_move",  # the approach's start
    "kind",  # of the state's motion: _PROGRAM or _RETREAT
    "dur",  # the state's learned duration
    "await_until",  # the grasp waits for a verdict until then (0: not waiting)
    # The visual servo's correction of the reach's target [m, world x y]:
    # blended (min-jerk, over one servo period from t_c) from c0 to c1, the
    # servo's latest.
    "c0x", "c0y", "c1x", "c1y", "t_c",
    "orbit",  # the reach carried round the object's axis to meet its turn [rad]
    "servo_lost",  # 1: the trial ended because the servo lost the hand
])
_PROGRAM, _RETREAT = 0.0, 1.0


@dataclass(frozen=True)
class _Tick:
    """What the source goes by at one update."""

    state: MotorState  # in force until this update
    t: float
    bus: np.ndarray
    pose: np.ndarray  # the hand pose command now


class AutonomousSource(CommandOutputs):
    """Command source that performs the reach and grasp from an SMC model.

    Input ports:
        sensor_bus: the robot's sensor bus.
        pole_estimate: the perception's (perception.PoleEstimateVector); the
            reach aims at it as it is at the end of fixation.
        correction_command: [count, roll correction (rad), low confidence,
            category, pitch and yaw corrections (rad)]
            (supervisor.CorrectionCommand) from the SmcSupervisor
            (declared only with the reflex).
        servo_correction: visual_servo.ServoCorrection, the visual servo's
            correction of the reach's target (declared only with a
            servo_period; without it the reach is open loop, to the
            fixation estimate).
    Output ports (those of TeleopSource):
        hand_pose_command: X_WH desired for the hand (RigidTransform).
        finger_command: [1] close, [0] open.
        motor_state: [MotorState] now in force.
        motor_command: [x y z roll pitch yaw fingers] (for the record).
        fixation_target: [x y z radius status] (command_outputs.FixationTarget).

    State (discrete groups): motor, finger (the two outputs), fixation
    (what fixation found), plan (_Plan),
    anchor (the sensed hand pose at the state's start), pose_from (the
    commanded pose then), pose_to (a retreat's target) and baseline (the
    running sum of the event feature's baseline samples).

    The simulation reports termination once the hand has released and
    retracted, at the end of fixation when the pole was not found, or
    during a reach when the visual servo lost the hand ("servo lost").
    """

    def __init__(self, model: SmcModel, params: AutonomousParams, channel_names, *,
                 X_WH_home: RigidTransform, grasp_height: float, period: float,
                 sample_period: float, servo_period: float = 0.0):
        super().__init__()
        require_autonomy(model)
        model.check_channels(channel_names)
        self.params = params
        self._sample_period = sample_period
        self._grasp_height = grasp_height
        self._program, self._events = model.program, model.events
        self._verdict_state = MotorState[model.classifier_episode.upper()]
        self._names = tuple(channel_names)
        self._pose_idx = [self._names.index(n) for n in POSE_CHANNELS]
        self._event_idx = {s: [self._names.index(c) for c in ev.channels]
                           for s, ev in self._events.items()}
        widest = max((len(ev.channels) for ev in self._events.values()), default=0)
        home = pose_vector(X_WH_home)
        self._bus = self.DeclareVectorInputPort("sensor_bus", len(channel_names))
        self._declare_pole_input()
        self._correction = (self.DeclareVectorInputPort("correction_command",
                                                        len(CorrectionCommand.get_fields()))
                            if params.reflex else None)
        self._servo = (self.DeclareVectorInputPort("servo_correction",
                                                   len(ServoCorrection.get_fields()))
                       if servo_period > 0 else None)
        self._blend_s = float(servo_period)
        plan = _Plan(np.zeros(len(_Plan.get_fields())))
        plan.t_stop = plan.t_det = -1.0
        plan.roll = np.radians(params.actual_roll_deg)
        plan.pitch = np.radians(params.actual_pitch_deg)
        plan.yaw = np.radians(params.actual_yaw_deg)
        plan.orbit = np.radians(params.orbit_deg)
        self._state = StateGroups(
            self, motor=[float(MotorState.FIXATION)], finger=[0.0],
            fixation=self.initial_fixation(), plan=plan, anchor=home,
            pose_from=home, pose_to=np.zeros(6), baseline=np.zeros(max(widest, 1)))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self._declare_command_outputs({self.all_state_ticket()})

    def taught_palm_offset(self) -> np.ndarray:
        """The palm's pre-grasp position relative to the pole the reach aims
        at, as the motor program has it [x y z, m] (a reach's roll, pitch and
        yaw errors turn the hand about the palm: they leave it there)."""
        pose = self._program.pregrasp
        return pose[:3] + PALM_X * approach_axis(pose[3:])

    def servo_lost(self, context) -> bool:
        """Whether the trial ended because the visual servo lost the hand."""
        plan = _Plan(context.get_discrete_state(self._state.index("plan")).get_value())
        return plan.servo_lost > 0

    # -- the command, a function of time and the plan -------------------------
    def pose_at(self, s, t: float) -> np.ndarray:
        """The commanded hand pose [x y z roll pitch yaw] at time t, from
        the state groups `s`."""
        state, plan = MotorState(int(s.motor[0])), s.plan
        prog, tau = self._program, t - plan.t0
        phase = tau / plan.dur if plan.dur > 0 else 1.0
        if state == MotorState.SERVO:
            if plan.kind == _RETREAT:  # to the pre-grasp pose, as the servo places it now
                cx, cy = self._correction_at(plan, t)
                return min_jerk_blend(s.pose_from, s.pose_to + [cx, cy, 0, 0, 0, 0], phase)
            f, (cx, cy) = s.fixation, self._correction_at(plan, t)
            target = np.array([f.x + cx, f.y + cy, f.z])
            pose = prog.reach_pose(s.pose_from, target, phase)
            # The reach's error grows with the reach, the palm where the program puts it.
            pose = turned_about_palm(pose, np.array([plan.roll, plan.pitch, plan.yaw])
                                     * min_jerk(phase))
            return _orbited(pose, target, plan.orbit * min_jerk(phase))
        if state in (MotorState.APPROACH, MotorState.STOP):
            pose = s.pose_from.copy()
            pose[:3] += ramped_distance(t, plan.t_move, plan.t_stop,
                                        speed_mps=prog.approach_speed_mps,
                                        ramp_s=RAMP_S) * approach_axis(pose[3:])
            return pose
        if state in (MotorState.HOLD, MotorState.RELEASE):
            return s.anchor + prog.at(prog.offset, state.label, phase)
        return s.pose_from.copy()

    def _correction_at(self, plan, t: float) -> tuple[float, float]:
        """The servo's correction the reach carries at time t [m, world x y]."""
        w = min_jerk((t - plan.t_c) / self._blend_s) if self._blend_s > 0 else 1.0
        return (plan.c0x + w * (plan.c1x - plan.c0x), plan.c0y + w * (plan.c1y - plan.c0y))

    def _take_correction(self, plan, tick: _Tick, servo) -> None:
        """Start blending in the servo's new correction, unless the reach's
        motion is over (the approach then starts from where the hand is)."""
        if (servo.x, servo.y) == (plan.c1x, plan.c1y) or tick.t - plan.t0 >= plan.dur - 1e-9:
            return
        plan.c0x, plan.c0y = self._correction_at(plan, tick.t)
        plan.c1x, plan.c1y, plan.t_c = servo.x, servo.y, tick.t

    def _motion_over(self, tick: _Tick, plan) -> bool:
        """Whether the reach's motion is over and its last correction carried out."""
        return (tick.t - plan.t0 >= plan.dur - 1e-9
                and (self._blend_s == 0 or tick.t - plan.t_c >= self._blend_s - 1e-9))

    # -- the decisions, once per period ---------------------------------------
    def _enter(self, s, tick: _Tick, state: MotorState, *, kind: float = _PROGRAM) -> None:
        plan = s.plan
        plan.t0 = tick.t
        plan.kind = kind
        plan.dur = self._program.durations.get(state.label, 0.0)
        s.pose_from[:] = tick.pose
        s.anchor[:] = tick.bus[self._pose_idx]
        plan.t_det, plan.n_base = -1.0, 0.0
        s.baseline[:] = 0.0
        if state == MotorState.APPROACH:
            plan.t_stop, plan.t_move = -1.0, tick.t

    def _event_fired(self, s, tick: _Tick) -> bool:
        """The learned event that ends the current state (detection in the plan)."""
        plan, label = s.plan, tick.state.label
        ev = self._events.get(label)
        elapsed = tick.t - plan.t0
        if ev is None:  # the last episode: its learned duration
            return elapsed >= self._program.durations.get(label, 0.0)
        if not ev.sensory:
            return elapsed >= ev.duration_s
        if plan.t_det < 0:
            x = tick.bus[self._event_idx[label]]
            k = int(plan.n_base)
            if k < ev.baseline_samples:
                s.baseline[:len(x)] += x
                plan.n_base = k + 1
            else:
                baseline = s.baseline[:len(x)] / k
                if level(x, baseline) > ev.threshold:
                    # The bus seen at this tick was sampled one period ago.
                    plan.t_det = tick.t - self._sample_period
        return plan.t_det >= 0 and tick.t - plan.t_det >= ev.delay_s - 1e-9

    def _update(self, context, discrete_state):
        s = self._state.mutable(discrete_state)
        t = context.get_time()
        state = MotorState(int(s.motor[0]))
        tick = _Tick(state, t, self._bus.Eval(context), self._pose.Eval(context))
        if self._servo is not None and state == MotorState.SERVO:
            servo = ServoCorrection(self._servo.Eval(context))
            if servo.status == LOST:
                s.plan.servo_lost = 1.0
                return EventStatus.ReachedTermination(self, "servo lost")
            self._take_correction(s.plan, tick, servo)
        new_state, done = self._next_state(context, s, tick)
        if state == MotorState.FIXATION and new_state != state:
            if not self._end_fixation(context, s.fixation, grasp_height=self._grasp_height):
                return EventStatus.ReachedTermination(self, "pole not found")
            if self.params.aim_lean:  # align the hand with the axis the camera fitted
                estimate = PoleEstimateVector(self._pole_estimate.Eval(context))
                s.plan.roll -= np.radians(estimate.lean_roll)
                s.plan.pitch -= np.radians(estimate.lean_pitch)
                if self.params.aim_turn:  # and meet the turn it fitted
                    s.plan.orbit -= np.radians(estimate.turn)
        if new_state != state:
            self._transition(s, tick, new_state)
        s.motor[0] = float(new_state)
        if done:
            return EventStatus.ReachedTermination(self, "released and retracted")
        return EventStatus.Succeeded()

    def _next_state(self, context, s, tick: _Tick) -> tuple[MotorState, bool]:
        """(the state after this tick, whether the trial is done)."""
        state, plan = tick.state, s.plan
        if state == MotorState.APPROACH:
            timeout = (tick.t - plan.t0
                       > self.params.approach_timeout_factor * self._program.durations["approach"])
            if self._event_fired(s, tick) or timeout:
                plan.t_stop = tick.t
                return MotorState.STOP, False
        elif state == MotorState.GRASP and plan.await_until > 0:
            new_state = self._await_verdict(context, s, tick)
            if new_state == MotorState.GRASP and plan.await_until == 0:
                s.finger[0] = 1.0
            return new_state, False
        elif state == MotorState.RELEASE:
            return state, self._event_fired(s, tick)
        elif state == MotorState.SERVO and plan.kind == _RETREAT:
            # The reach's learned event ends a retreat too, but it may never
            # come on a retreat of a few centimetres (e.g. a proximity change
            # learned over the whole reach): then the retreat ends once its
            # motion and the event's learned delay are over.
            ev = self._events.get("servo")
            late = tick.t - plan.t0 >= plan.dur + (ev.delay_s if ev is not None else 0.0)
            if (self._event_fired(s, tick) or late) and self._motion_over(tick, plan):
                return MotorState.APPROACH, False
            return state, False
        elif state == MotorState.SERVO and self._reach_overdue(tick, plan):
            return MotorState.APPROACH, False
        elif self._event_fired(s, tick):
            if state == MotorState.SERVO and not self._motion_over(tick, plan):
                # The reach ends where its motion does: its learned event (the
                # pole coming into the palm's proximity range, plus the
                # learned delay) fires early at poles near the hand's start,
                # and cut the reach up to 1 cm short and high of the pre-grasp pose.
                return state, False
            return MotorState[self._events[state.label].next_state.upper()], False
        return state, False

    def _reach_overdue(self, tick: _Tick, plan) -> bool:
        """The reach's learned event has not come within approach_timeout_factor
        times its motion and the event's learned delay: an object already
        near the palm when the reach starts (a near pole or tube) may never
        change the proximity reading by the learned threshold, and the reach
        would wait for ever. It ends there, as a timed-out approach does."""
        ev = self._events.get("servo")
        wait = plan.dur + (ev.delay_s if ev is not None else 0.0)
        return tick.t - plan.t0 > self.params.approach_timeout_factor * wait

    def _transition(self, s, tick: _Tick, new_state: MotorState) -> None:
        state, plan = tick.state, s.plan
        if new_state == MotorState.STOP:  # keeps decelerating along the approach
            plan.t0 = tick.t
            plan.dur = self._program.durations.get("stop", 0.0)
            plan.t_det, plan.n_base = -1.0, 0.0
            s.baseline[:] = 0.0
        elif not (state == MotorState.GRASP and new_state == MotorState.SERVO):
            self._enter(s, tick, new_state)
        if new_state == MotorState.GRASP:
            if self.params.reflex and state == self._verdict_state:
                plan.await_until = tick.t + self.params.verdict_timeout_s
            else:
                s.finger[0] = 1.0
        elif new_state == MotorState.RELEASE:
            s.finger[0] = 0.0

    def _await_verdict(self, context, s, tick: _Tick) -> MotorState:
        """GRASP with the fingers still open: act on the supervisor's verdict."""
        plan = s.plan
        verdict = CorrectionCommand(self._correction.Eval(context))
        if verdict.count > plan.seen:
            plan.seen = verdict.count
            plan.await_until = 0.0
            turn = (verdict.correction_rad, verdict.pitch_correction_rad,
                    verdict.yaw_correction_rad)
            if any(turn) and plan.retries < self.params.max_retries:
                plan.retries += 1
                plan.roll += turn[0]
                plan.pitch += turn[1]
                plan.yaw += turn[2]
                f = s.fixation
                target = _orbited(turned_about_palm(self._program.pregrasp_pose(
                    np.array([f.x, f.y, f.z])), [plan.roll, plan.pitch, plan.yaw]),
                    np.array([f.x, f.y]), plan.orbit)
                self._enter(s, tick, MotorState.SERVO, kind=_RETREAT)
                s.pose_to[:] = target
                return MotorState.SERVO
        elif tick.t >= plan.await_until:  # no verdict in time: grasp as it is
            plan.await_until = 0.0
        if plan.await_until == 0.0:
            plan.t0 = tick.t  # the grasp's learned duration runs from the closing
        return MotorState.GRASP


def _orbited(pose: np.ndarray, centre, orbit: float) -> np.ndarray:
    """The pose carried round the vertical line through centre by `orbit`
    [rad] (motion.orbited_about_axis); a reach that does not orbit keeps its
    pose exactly."""
    return pose if orbit == 0.0 else orbited_about_axis(pose, centre[:2], orbit)

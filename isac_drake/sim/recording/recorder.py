"""Trial recording: loggers in the diagram, a Trial out of them afterwards."""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from isac_drake.data.grasp import judge_grasp, truth_log
from isac_drake.data.motor import events_from_log
from isac_drake.data.trial import Outcome, PoleRecord, ServoRecord, Trial
from isac_drake.sim.recording.pad_force_probe import FirstContactProbe, PadForceProbe
from isac_drake.sim.objects import object_kind
from isac_drake.sim.robot import ARM_JOINTS, PALM_X, hand_kinematics
from isac_drake.sim.configs import Scenario
from isac_drake.sim.sensors.bus import BUS_CHANNELS, BUS_NAMES, bus_period
from isac_drake.sim.sources.command_outputs import FOUND
from isac_drake.sim.vision.perception import PoleEstimateVector


PAD_LOG_PERIOD_S = 0.02  # the true pad forces, only for judging the hold


class TrialRecorder:
    """Adds the loggers of a trial to `builder`: every bus channel at the
    fastest sensor rate (from the first sample after t = 0), the motor state
    at the operator's rate, the ISAC joint positions (for replay and the
    ground truth of the hand's pose) and the pads' true forces during the
    hold, which judge the grasp. After the simulation, `trial(...)`
    assembles the Trial."""

    def __init__(self, builder: DiagramBuilder, station, command_source, *, scenario: Scenario,
                 handles, pad_geometries):
        period = bus_period(scenario.sensors)
        self._scenario = scenario
        self._kind = object_kind(scenario.object)
        self._source = command_source
        self._bus_period = period
        self._plant = handles.plant
        self._isac = handles.isac
        self._bus = LogVectorOutput(station.GetOutputPort("sensor_bus"), builder, period)
        self._bus.set_name("bus_log")
        self._motor = LogVectorOutput(command_source.GetOutputPort("motor_state"), builder,
                                      scenario.operator_period_s)
        self._motor.set_name("motor_log")
        self._commands = LogVectorOutput(command_source.GetOutputPort("motor_command"), builder,
                                         scenario.operator_period_s)
        self._commands.set_name("command_log")
        self._joints = LogVectorOutput(station.GetOutputPort("isac_state"), builder, period)
        self._joints.set_name("joint_log")
        self._arm_q = [handles.q_index(n) for n in ARM_JOINTS]
        probe = builder.AddNamedSystem("pad_force_probe", PadForceProbe(pad_geometries))
        builder.Connect(command_source.GetOutputPort("motor_state"),
                        probe.GetInputPort("motor_state"))
        for port in ("contact_results", "query_object"):
            builder.Connect(station.GetOutputPort(port), probe.GetInputPort(port))
        self._pads = LogVectorOutput(probe.get_output_port(), builder, PAD_LOG_PERIOD_S)
        self._pads.set_name("pad_force_log")
        self._contact = builder.AddNamedSystem("first_contact_probe", FirstContactProbe(
            robot_geometries=_collision_geometries(self._plant, self._plant.GetBodyIndices(
                self._isac)),
            object_geometries=_collision_geometries(self._plant, [
                self._plant.GetBodyByName(self._kind.body).index()]),
            period=period))
        builder.Connect(command_source.GetOutputPort("motor_state"),
                        self._contact.GetInputPort("motor_state"))
        builder.Connect(station.GetOutputPort("contact_results"),
                        self._contact.GetInputPort("contact_results"))

    def clear(self, root_context) -> None:
        """Forgets everything logged so far (a new recording starts)."""
        for sink in (self._bus, self._motor, self._commands, self._joints, self._pads):
            sink.FindMutableLog(root_context).Clear()
        self._contact.GetMyMutableContextFromRoot(root_context).SetDiscreteState([-1.0])

    def trial(self, root_context, *, trial_id, category, seed, scenario_text, draws,
              decisions=(), servo: ServoRecord | None = None, start: float = 0.0) -> Trial:
        """The Trial logged from `start` on (times shifted so that it
        starts at 0: a recording cut out of a longer session). With a
        `servo` record, where the palm ended the first reach is measured
        here (placed_offset_m) and a trial the servo lost has failed."""
        def log(sink):
            data = sink.FindLog(root_context)
            return data.sample_times().copy() - start, data.data().T.copy()

        # A logger at t_k sees a sampled system's state from before its
        # update at t_k, i.e. the sample taken at t_(k-1): stamp it so. The
        # sample at t = 0 precedes the first physics step (no forces yet):
        # the record starts one sample on.
        times, signals = log(self._bus)
        times = times - self._bus_period
        keep = times > 0.0
        times, signals = times[keep], signals[keep]
        motor_t, motor_x = log(self._motor)
        motor_t = motor_t - self._scenario.operator_period_s
        started = motor_t >= 0.0
        motor_t, motor_x = motor_t[started], motor_x[started]
        events = events_from_log(motor_t, motor_x[:, 0])
        # The command is a function of time: its log is stamped as it is.
        command_t, commands = _from_zero(*log(self._commands))
        joint_t, joint_x = _from_zero(*log(self._joints))
        pad_t, pads = _from_zero(*log(self._pads))
        # The truth table at the pad samples (a subset of the joint samples).
        at = np.searchsorted(joint_t, pad_t)
        assert np.allclose(joint_t[at], pad_t)
        ft = [BUS_NAMES.index(n) for n in ("force_x", "force_y", "force_z")]
        truth = truth_log(pad_t, joint_x[at][:, self._arm_q], pads, ft_times=times,
                          ft_forces=signals[:, ft], kinematics=hand_kinematics())
        pole = self.pole_record(root_context)
        lost = servo is not None and servo.lost
        outcome = (judge_grasp(pad_t, truth, events, config=self._scenario.outcome)
                   if pole.found and not lost
                   else Outcome(success=False, slip_m=0.0, grip_force_n=0.0))
        first = self._contact.first_contact_s(self._contact.GetMyContextFromRoot(root_context))
        outcome = dataclasses.replace(
            outcome, first_contact_s=None if first is None else first - start)
        if servo is not None:
            servo = dataclasses.replace(servo, placed_offset_m=self._palm_after_reach(
                events, joint_t, joint_x[:, self._arm_q]))
        draws = dict(draws)
        if draws.get("leaning"):
            # The first reach's misalignment with the leaning pole: the
            # simulator's truth, beside what the robot senses (never an input).
            # A reach that never ended (pole not found): the hand as commanded.
            X_WH = _hand_after_reach(events, joint_t, joint_x[:, self._arm_q])
            R_WH = X_WH.rotation() if X_WH is not None else RotationMatrix(RollPitchYaw(
                np.radians([draws[f"actual_{a}_deg"] for a in ("roll", "pitch", "yaw")])))
            angles = self._kind.misalignment_deg(R_WH)
            draws.update({f"actual_{axis}_deg": float(v)
                          for axis, v in zip(("roll", "pitch", "yaw"), angles)})
            draws["reached"] = X_WH is not None
        nq = self._plant.num_positions(self._isac)
        names = joint_names(self._plant, self._isac)
        return Trial(
            trial_id=trial_id, times=times, signals=signals, channels=BUS_CHANNELS,
            motor_events=events, category=int(category), outcome=outcome,
            joint_times=joint_t, joint_positions=joint_x[:, :nq], joint_names=names,
            seed=int(seed), scenario_text=scenario_text, draws=draws,
            command_times=command_t, commands=commands, decisions=tuple(decisions), pole=pole,
            servo=servo)

    def _palm_after_reach(self, events, joint_t, arm_q) -> tuple[float, float, float]:
        """The palm's centre at the end of the first reach (servo), relative
        to the true pole's axis at the grasp height [m]; NaN if it never ended."""
        X_WH = _hand_after_reach(events, joint_t, arm_q)
        if X_WH is None:
            return (float("nan"),) * 3
        palm = X_WH.multiply(np.array([PALM_X, 0.0, 0.0]))
        grasp = self._kind.grasp_point()
        return tuple(float(v) for v in palm - grasp)

    def pole_record(self, root_context) -> PoleRecord:
        """Where the pole stood and what the command source's fixation found."""
        source_context = self._source.GetMyContextFromRoot(root_context)
        x, y, z, radius, status = self._source.GetOutputPort("fixation_target").Eval(
            source_context)
        found = status == FOUND
        kind = self._kind
        estimate = PoleEstimateVector(
            self._source.GetInputPort("pole_estimate").Eval(source_context))
        return PoleRecord(
            true_xy=tuple(float(v) for v in kind.grasp_point()[:2]), found=bool(found),
            estimate_xy=(float(x), float(y)) if found else (0.0, 0.0),
            radius_m=float(radius) if found else 0.0,
            grasp_height=float(self._scenario.object.grasp_height),
            source=self._scenario.perception.name,
            lean_deg=kind.lean_deg,
            estimate_lean_deg=((float(estimate.lean_roll), float(estimate.lean_pitch)) if found
                               else (0.0, 0.0)),
            kind=kind.name, turn_deg=float(kind.turn_deg), size=kind.size,
            estimate_turn_deg=float(estimate.turn) if found else 0.0,
            symmetry_deg=float(kind.symmetry_deg or 0.0))


def _hand_after_reach(events, joint_t, arm_q):
    """X_WH at the end of the first reach (servo); None if it never ended."""
    ends = [ev.time for prev, ev in zip(events, events[1:]) if prev.state == "servo"]
    if not ends:
        return None
    k = min(int(np.searchsorted(joint_t, ends[0])), len(joint_t) - 1)
    return hand_kinematics().X_WH(arm_q[k])


def _from_zero(times, values):
    keep = times >= 0.0
    return times[keep], values[keep]


def joint_names(plant, instance) -> tuple[str, ...]:
    """Names of the instance's q entries, in order."""
    joints = sorted((plant.get_joint(j) for j in plant.GetJointIndices(instance)
                     if plant.get_joint(j).num_positions() == 1),
                    key=lambda j: j.position_start())
    return tuple(j.name() for j in joints)


def _collision_geometries(plant, bodies) -> list:
    """The collision geometry ids of `bodies` (body indices) of `plant`."""
    return [g for b in bodies for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]

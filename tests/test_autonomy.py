"""The learned reflex in the loop: autonomous source + SmcSupervisor in one
diagram (short simulations: the fixtures in conftest.py run each trial once)."""

from __future__ import annotations

import numpy as np
import pytest

from isac_drake.data.motor import MotorState
from isac_drake.data.trial_file import load_trial, save_trial
from isac_drake.sim.sensors.bus import BUS_NAMES
from isac_drake.smc.events import detect
from isac_drake.smc.signals.episodes import episodes

PERIOD = 0.01


def states(trial):
    return [e.state for e in trial.motor_events]


def stop_episodes(trial):
    return [ep for ep in episodes(trial) if ep.state == "stop"]


def test_a_plus10_start_is_detected_corrected_and_the_grasp_holds(reflex_trial):
    first, second = reflex_trial.decisions
    assert first.category == 10 and not first.low_confidence
    assert first.correction_deg == -10.0  # correction: category
    # the re-approach is not corrected again: aligned, or (6 noisy teaching
    # trials) a low-confidence verdict, which category mode does not act on
    assert second.correction_deg == 0.0 and (second.category == 0 or second.low_confidence)
    assert states(reflex_trial) == ["fixation", "servo", "approach", "stop", "grasp", "servo",
                                    "approach", "stop", "grasp", "hold", "release"]
    # The wrist really rolled back: the sensed roll at each stop.
    roll = reflex_trial.signal("arm_roll")
    stops = stop_episodes(reflex_trial)
    actual = reflex_trial.draws["actual_roll_deg"]
    at_first = np.degrees(np.mean(stops[0].signals[:, BUS_NAMES.index("arm_roll")]))
    at_second = np.degrees(np.mean(stops[1].signals[:, BUS_NAMES.index("arm_roll")]))
    assert at_first == pytest.approx(actual, abs=1.5)
    assert at_second == pytest.approx(actual - 10.0, abs=1.5)
    assert roll.shape == reflex_trial.times.shape
    # and physics says the grasp held
    out = reflex_trial.outcome
    assert out.success and out.slip_m < 0.004 and out.grip_force_n > 1.0


def test_the_estimate_loop_corrects_by_each_estimate_until_aligned_or_out_of_retries(
        estimate_reflex_trial):
    """The mechanics of correction "estimate" (the 6-trial model's estimates
    are poor: what it decides is not tested here, how it acts on it is)."""
    trial = estimate_reflex_trial
    decisions = trial.decisions
    retries = int(trial.draws["max_retries"])
    assert 1 <= len(decisions) <= 1 + retries
    for d in decisions:  # every verdict but a confident "aligned" is corrected by its estimate
        aligned = d.category == 0 and not d.low_confidence
        assert d.correction_deg == (0.0 if aligned else -d.roll_estimate_deg)
    last = decisions[-1]
    assert (last.category == 0 and not last.low_confidence) or len(decisions) == 1 + retries
    n = len(decisions)
    assert states(trial) == (["fixation", "servo", "approach", "stop", "grasp"]
                             + ["servo", "approach", "stop", "grasp"] * (n - 1)
                             + ["hold", "release"])
    # the wrist rolled by each correction: the sensed roll at each stop
    expected = trial.draws["actual_roll_deg"]
    for ep, d in zip(stop_episodes(trial), decisions):
        sensed = np.degrees(np.mean(ep.signals[:, BUS_NAMES.index("arm_roll")]))
        assert sensed == pytest.approx(expected, abs=1.5)
        expected += d.correction_deg


def test_without_the_reflex_the_same_start_fails(no_reflex_trial, reflex_trial):
    (verdict,) = no_reflex_trial.decisions  # still classified, not acted on
    assert verdict.category == 10
    assert verdict.scores == reflex_trial.decisions[0].scores  # same reach up to there
    assert states(no_reflex_trial) == ["fixation", "servo", "approach", "stop", "grasp", "hold",
                                       "release"]
    assert not no_reflex_trial.outcome.success


def test_online_decisions_equal_the_offline_classification_of_the_recorded_episodes(
        reflex_trial, smc_model):
    stops = stop_episodes(reflex_trial)
    assert len(stops) == len(reflex_trial.decisions)
    events = reflex_trial.motor_events
    for ep, d in zip(stops, reflex_trial.decisions):
        target = reflex_trial.fixation_target
        category, scores = smc_model.classify(ep.signals, "lag0", target)
        assert category == d.category
        np.testing.assert_allclose([scores[c] for c in d.categories], d.scores,
                                   rtol=1e-12, atol=1e-12)
        estimate, half = smc_model.estimate(smc_model.estimate_features(ep.signals, target))
        assert tuple(estimate) == d.estimate_deg and tuple(half) == d.half_width_deg
        assert estimate[0] == d.roll_estimate_deg
        # the episode the supervisor classified ended at the next motor event
        end = next(e.time for e in events if e.time > ep.times[-1] - 1e-9)
        assert d.episode_end == pytest.approx(end, abs=1e-9)
        assert d.time == pytest.approx(end + PERIOD, abs=1e-9)
        assert 0.0 < d.latency_ms < 50.0
        # the decision's own CPU time: never more than the wall time around it
        assert 0.0 < d.cpu_ms <= d.latency_ms + 0.5


def test_supervisor_fed_a_recorded_teleop_trial_decides_as_offline(rolled_minus_trial, smc_model):
    from isac_drake.sim.supervisor import SmcSupervisor

    sup = SmcSupervisor(smc_model, BUS_NAMES, PERIOD, method="lag0")
    context = sup.CreateDefaultContext()
    bus, motor = sup.GetInputPort("sensor_bus"), sup.GetInputPort("motor_state")
    target = rolled_minus_trial.fixation_target
    sup.GetInputPort("fixation_target").FixValue(context, [*target, 0.02, 1.0])
    for ep in episodes(rolled_minus_trial):
        for t, x in zip(ep.times, ep.signals):
            # At t + PERIOD the supervisor sees the sample and the motor state of t.
            bus.FixValue(context, x)
            motor.FixValue(context, [float(MotorState[ep.state.upper()])])
            context.SetTime(t + PERIOD)
            sup.ExecuteForcedEvents(context, publish=False)  # the periodic update's tick
    (d,) = sup.decisions(context)
    (stop,) = stop_episodes(rolled_minus_trial)
    category, scores = smc_model.classify(stop.signals, "lag0", target)
    assert d.category == category == -10
    np.testing.assert_allclose(d.scores, [scores[c] for c in d.categories], rtol=1e-12)
    assert sup.GetOutputPort("category").Eval(context)[0] == -10
    np.testing.assert_allclose(sup.GetOutputPort("scores").Eval(context), d.scores)
    count, correction, low, cat, pitch, yaw = sup.GetOutputPort("correction_command").Eval(
        context)
    assert (count, low, cat) == (1, 0, -10) and correction == pytest.approx(np.radians(10))
    assert pitch == yaw == 0.0  # a classifier corrects the roll only


def test_a_verdict_reaches_the_outputs_one_tick_after_the_decision(rolled_minus_trial, smc_model):
    """The decision log is abstract state, written by an unrestricted update,
    which runs before the other systems' discrete updates at the same tick:
    the outputs show a decision from the next tick on, as a discrete
    update's result would be (the timing the autonomy acts on)."""
    from isac_drake.sim.supervisor import SmcSupervisor

    sup = SmcSupervisor(smc_model, BUS_NAMES, PERIOD, method="lag0")
    context = sup.CreateDefaultContext()
    sup.GetInputPort("fixation_target").FixValue(
        context, [*rolled_minus_trial.fixation_target, 0.02, 1.0])
    command = sup.GetOutputPort("correction_command")
    _feed(sup, context, rolled_minus_trial, until_decision=True)
    (d,) = sup.decisions(context)
    assert d.time == context.get_time()
    before = context.Clone()  # the log is copied with the context
    assert command.Eval(context)[0] == 0 and np.isnan(sup.GetOutputPort("category").Eval(context)[0])
    context.SetTime(d.time + PERIOD)
    assert command.Eval(context)[0] == 1 and sup.GetOutputPort("category").Eval(context)[0] == -10
    assert sup.decisions(before) == (d,)

def test_state_changes_follow_the_learned_events(reflex_trial, smc_model):
    events = smc_model.events
    ev = events["approach"]
    assert ev.sensory  # contact is felt, not timed
    t = {}
    for p, e in enumerate(reflex_trial.motor_events):
        t.setdefault(e.state, []).append(e.time)
    approach = next(ep for ep in episodes(reflex_trial) if ep.state == "approach")
    cols = [BUS_NAMES.index(c) for c in ev.channels]
    i = detect(approach.signals[:, cols], ev.threshold, ev.baseline_samples)
    assert i is not None
    delay = t["stop"][0] - approach.times[i]
    assert ev.delay_s - 1e-9 <= delay <= ev.delay_s + PERIOD + 1e-9
    # timed events: after their learned duration (to the controller's tick)
    fixation = t["servo"][0] - t["fixation"][0]
    # (the first tick at or after it: within float round-off on either side)
    assert events["fixation"].duration_s - 1e-9 <= fixation <= (
        events["fixation"].duration_s + PERIOD + 1e-9)


def test_same_seed_same_autonomous_trial(reflex_trial, reflex_trial_repeat):
    a, b = reflex_trial, reflex_trial_repeat
    np.testing.assert_array_equal(a.signals, b.signals)
    np.testing.assert_array_equal(a.commands, b.commands)
    assert a.motor_events == b.motor_events and a.outcome == b.outcome
    # the decisions too, but for the measured wall-clock latency
    assert [d.__class__(**{**vars(d), "latency_ms": 0.0, "cpu_ms": 0.0}) for d in a.decisions] == \
        [d.__class__(**{**vars(d), "latency_ms": 0.0, "cpu_ms": 0.0}) for d in b.decisions]


def test_autonomous_trial_file_round_trip(reflex_trial, tmp_path):
    back = load_trial(save_trial(reflex_trial, tmp_path))
    assert back.decisions == reflex_trial.decisions
    np.testing.assert_array_equal(back.commands, reflex_trial.commands)
    np.testing.assert_array_equal(back.command_times, reflex_trial.command_times)
    assert back.draws == reflex_trial.draws and back.category == 10


def test_the_diagram_and_its_no_reflex_variant(smc_model):
    from isac_drake.sim.trial_diagrams import build_autonomous_trial
    from isac_drake.sim.scenario import Scenario

    on = build_autonomous_trial(Scenario(), smc_model, 0, seed=0, reflex=True)
    off = build_autonomous_trial(Scenario(), smc_model, 0, seed=0, reflex=False)
    for built in (on, off):
        assert built.diagram.get_name() == "autonomous_reflex"
        for name in ("station", "autonomy", "supervisor"):
            built.diagram.GetSubsystemByName(name)
    assert on.diagram.GetSubsystemByName("autonomy").HasInputPort("correction_command")
    assert not off.diagram.GetSubsystemByName("autonomy").HasInputPort("correction_command")
    bare = build_autonomous_trial(Scenario(), smc_model, 0, seed=0, supervisor=False,
                                  reflex=False)
    assert not bare.diagram.HasSubsystemNamed("supervisor")
    with pytest.raises(ValueError, match="needs the supervisor"):
        build_autonomous_trial(Scenario(), smc_model, 0, seed=0, supervisor=False, reflex=True)


def test_supervisor_refuses_a_model_it_cannot_use(smc_model):
    from isac_drake.smc.model import ChannelMismatchError
    from isac_drake.sim.supervisor import SmcSupervisor

    with pytest.raises(ChannelMismatchError, match="missing touch_2"):
        SmcSupervisor(smc_model, BUS_NAMES[:-1], PERIOD)
    with pytest.raises(ValueError, match="no 'knn' classifier"):
        SmcSupervisor(smc_model, BUS_NAMES, PERIOD, method="knn")
    with pytest.raises(ValueError, match="axes must be among roll, pitch, yaw, not twist"):
        SmcSupervisor(smc_model, BUS_NAMES, PERIOD, axes=("roll", "twist"))
    import dataclasses

    bare = dataclasses.replace(smc_model, windows=None, reflex_problem="all 6 teaching grasps held")
    with pytest.raises(ValueError, match="no acceptance window .all 6 teaching grasps held"):
        SmcSupervisor(bare, BUS_NAMES, PERIOD)
    SmcSupervisor(bare, BUS_NAMES, PERIOD, method="lag0")  # a classifier needs none


def test_the_scenarios_method_gives_the_supervisors_arguments():
    """autonomy.method's struct, read in one place (sim/supervisor_method.py),
    names what the supervisor and the model call the same."""
    from isac_drake.sim.configs import DecideByClassifier, DecideByEstimate, DecideByS1Rule
    from isac_drake.sim.supervisor import ESTIMATE
    from isac_drake.sim.supervisor_method import (
        CLASSIFIERS, decides_by_estimate, supervisor_arguments)
    from isac_drake.smc.classifiers.methods import METHODS
    from isac_drake.smc.reflex.s1_rule import S1_RULE

    assert CLASSIFIERS == tuple(METHODS)
    # the estimate and the rule record lag0's pooled scores beside their verdicts
    assert supervisor_arguments(DecideByEstimate()) == {
        "method": ESTIMATE, "correction": "category", "templates": "pooled"}
    assert supervisor_arguments(DecideByS1Rule())["method"] == S1_RULE
    assert supervisor_arguments(DecideByClassifier("svd", "estimate", "blended")) == {
        "method": "svd", "correction": "estimate", "templates": "blended"}
    assert decides_by_estimate(DecideByEstimate())
    assert not decides_by_estimate(DecideByS1Rule()) and not decides_by_estimate(
        DecideByClassifier())
    with pytest.raises(TypeError, match="autonomy.method is a str"):
        supervisor_arguments("lag0")


def test_a_decision_is_copied_as_itself_and_cannot_change():
    """Drake clones the supervisor's log (a Python abstract state) with
    deepcopy at every update: a Decision, frozen, is its own copy."""
    import copy
    import dataclasses

    from isac_drake.data.trial import Decision

    d = Decision(time=1.0, episode_end=0.99, category=10, categories=(-10, 0, 10),
                 scores=(0.1, 0.2, 0.7), roll_estimate_deg=9.0, low_confidence=False,
                 correction_deg=-9.0, latency_ms=1.0)
    log = (d, d)
    assert copy.deepcopy(log) is log and copy.deepcopy(d) is d
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.category = 0


# -- the estimate's verdict in the loop ---------------------------------------


def test_the_estimates_verdict_acts_as_the_model_decides_offline(verdict_reflex_trial,
                                                                 verdict_model):
    trial, smc_model = verdict_reflex_trial, verdict_model
    decisions = trial.decisions
    retries = int(trial.draws["max_retries"])
    assert 1 <= len(decisions) <= 1 + retries
    assert smc_model.observable_axes() == (True, False, False)
    for d in decisions:
        assert d.verdict in ("aligned", "misaligned", "uncertain")
        assert d.low_confidence == (d.verdict == "uncertain")
        assert d.axis_verdicts[0] == d.verdict  # only the roll is judged
        assert d.axis_verdicts[1:] == ("not observable", "not observable")
        assert d.correction_deg in (0.0, -d.fused_deg[0])
    # re-approached exactly after the verdicts that commanded a correction
    assert len(stop_episodes(trial)) == len(decisions)
    assert all(d.correction_deg != 0 for d in decisions[:-1])
    # pitch and yaw: no window there, nothing corrected
    assert all(d.pitch_correction_deg == d.yaw_correction_deg == 0.0 for d in decisions)
    # online = offline: every verdict is the model's verdict of the recorded
    # estimates, with the corrections made before each approach subtracted
    made = np.zeros(3)
    applied = []
    for k, d in enumerate(decisions):
        applied.append(made.copy())
        v = smc_model.verdict([x.estimate_deg for x in decisions[:k + 1]],
                              [x.half_width_deg for x in decisions[:k + 1]], applied)
        assert v.label == d.verdict and v.correction_deg[0] == d.correction_deg
        np.testing.assert_allclose(v.fused_deg, d.fused_deg, rtol=0, atol=0)
        made += [d.correction_deg, d.pitch_correction_deg, d.yaw_correction_deg]
    # the wrist turned by each correction: the sensed roll at each stop
    expected = trial.draws["actual_roll_deg"]
    for ep, d in zip(stop_episodes(trial), decisions):
        sensed = np.degrees(np.mean(ep.signals[:, BUS_NAMES.index("arm_roll")]))
        assert sensed == pytest.approx(expected, abs=1.5)
        expected += d.correction_deg
    # the trial file keeps every field of the verdicts
    assert load_trial(save_trial(trial, _tmp(trial))).decisions == decisions


def _tmp(trial):
    import tempfile

    return tempfile.mkdtemp(prefix=f"isac_{trial.trial_id}_")


def test_the_verdict_trial_was_corrected_at_least_once(verdict_reflex_trial):
    """The fixture exercises a correction (else the test above checks little)."""
    assert verdict_reflex_trial.decisions[0].correction_deg != 0.0


def test_a_classifier_decides_without_the_estimate_where_the_model_has_none(
        rolled_minus_trial, smc_model):
    import dataclasses

    from isac_drake.sim.supervisor import SmcSupervisor

    bare = dataclasses.replace(smc_model, misalignment=None, windows=None,
                               reflex_problem="4 trials: the misalignment estimate needs 5")
    with pytest.raises(ValueError, match="correction 'estimate' needs the model's misalignment"):
        SmcSupervisor(bare, BUS_NAMES, PERIOD, method="lag0", correction="estimate")
    sup = SmcSupervisor(bare, BUS_NAMES, PERIOD, method="lag0", correction="category")
    context = sup.CreateDefaultContext()
    sup.GetInputPort("fixation_target").FixValue(
        context, [*rolled_minus_trial.fixation_target, 0.02, 1.0])
    _feed(sup, context, rolled_minus_trial)
    (d,) = sup.decisions(context)
    assert d.category == -10 and d.correction_deg == 10.0 and d.estimate_deg == ()


def _feed(sup, context, trial, *, until_decision: bool = False) -> None:
    """A recorded trial through the supervisor without a Simulator: at
    t + PERIOD it sees the sample and the motor state of t."""
    for ep in episodes(trial):
        for t, x in zip(ep.times, ep.signals):
            sup.GetInputPort("sensor_bus").FixValue(context, x)
            sup.GetInputPort("motor_state").FixValue(context, [float(MotorState[ep.state.upper()])])
            context.SetTime(t + PERIOD)
            sup.ExecuteForcedEvents(context, publish=False)
            if until_decision and sup.decisions(context):
                return


def test_a_reach_whose_learned_event_never_comes_ends_as_a_timed_out_approach(smc_model):
    """A servo event the reach cannot meet (its proximity threshold 1 km):
    the reach ends approach_timeout_factor times its motion and the event's
    delay after it began, and the trial goes on to its grasp, not to the
    scenario's time limit."""
    import dataclasses

    from conftest import _autonomous

    ev = smc_model.events["servo"]
    never = dataclasses.replace(smc_model, events={**smc_model.events, "servo": dataclasses.replace(
        ev, channels=("proximity_1",), threshold=1e3, unit="m", baseline_samples=5)})
    trial = _autonomous(never, 0, False)
    states = [e.state for e in trial.motor_events]
    assert states[:3] == ["fixation", "servo", "approach"] and "grasp" in states
    t_servo, t_approach = trial.motor_events[1].time, trial.motor_events[2].time
    wait = factor = trial.draws["approach_timeout_factor"]
    wait *= smc_model.program.durations["servo"] + ev.delay_s  # the motion, then the delay
    assert wait - 0.05 < t_approach - t_servo < wait + 0.05
    assert never.events["servo"].sensory and factor > 1.0

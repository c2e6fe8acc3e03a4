"""The S1 rule (smc/reflex/s1_rule.py): minus the hand's own orientation,
relative to the pole taken as upright. Offline and in the supervisor."""

from __future__ import annotations

import numpy as np
import pytest

from isac_drake.data.motor import MotorState
from isac_drake.sim.sensors.bus import BUS_NAMES
from isac_drake.smc.reflex.s1_rule import TOLERANCE_DEG, s1_correction, s1_misalignment
from isac_drake.smc.signals.episodes import episodes

PERIOD = 0.01


def _samples(rpy_deg, n=20):
    X = np.zeros((n, len(BUS_NAMES)))
    for c, v in zip(("arm_roll", "arm_pitch", "arm_yaw"), rpy_deg):
        X[:, BUS_NAMES.index(c)] = np.radians(v)
    return X


def test_s1_reads_the_hands_own_roll_and_pitch_and_corrects_past_the_tolerance():
    m = s1_misalignment(_samples([10.0, -2.0, 0.5]), BUS_NAMES)
    np.testing.assert_allclose(m, [10.0, -2.0, 0.5], atol=0.05)
    np.testing.assert_allclose(s1_correction(m), [-m[0], -m[1], 0.0])
    np.testing.assert_array_equal(s1_correction([0.5 * TOLERANCE_DEG, 0.0, 0.0]), 0.0)
    # the episode's end counts: a hand that turned during it reads as it ended
    X = np.vstack([_samples([0.0, 0.0, 0.0]), _samples([-10.0, 0.0, 0.0])])
    assert s1_misalignment(X, BUS_NAMES)[0] == pytest.approx(-10.0, abs=0.05)


def test_the_s1_rule_refuses_a_bus_without_s1_or_samples():
    with pytest.raises(ValueError, match="arm_roll"):
        s1_misalignment(np.zeros((3, 2)), ("force_x", "force_y"))
    with pytest.raises(ValueError, match="without samples"):
        s1_misalignment(np.zeros((0, len(BUS_NAMES))), BUS_NAMES)


def test_the_supervisor_with_the_s1_rule_undoes_a_commanded_minus_10_roll(rolled_minus_trial,
                                                                          smc_model):
    """A teleoperated -10 deg reach at the upright pole, fed through the
    supervisor: S1 knows the roll, and the rule commands +10."""
    from isac_drake.sim.configs import DecideByS1Rule
    from isac_drake.sim.supervisor import SmcSupervisor
    from isac_drake.sim.supervisor_method import supervisor_arguments

    sup = SmcSupervisor(smc_model, BUS_NAMES, PERIOD, **supervisor_arguments(DecideByS1Rule()))
    context = sup.CreateDefaultContext()
    bus, motor = sup.GetInputPort("sensor_bus"), sup.GetInputPort("motor_state")
    sup.GetInputPort("fixation_target").FixValue(
        context, [*rolled_minus_trial.fixation_target, 0.02, 1.0])
    for ep in episodes(rolled_minus_trial):
        for t, x in zip(ep.times, ep.signals):
            bus.FixValue(context, x)
            motor.FixValue(context, [float(MotorState[ep.state.upper()])])
            context.SetTime(t + PERIOD)
            sup.ExecuteForcedEvents(context, publish=False)
    (d,) = sup.decisions(context)
    assert d.verdict == "misaligned" and d.category == -10
    assert d.correction_deg == pytest.approx(10.0, abs=1.0)
    assert abs(d.pitch_correction_deg) < 5.0

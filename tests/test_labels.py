"""The misalignment labels (smc/reflex/labels.py): what a teaching set-up
measures (S1's hand at the pre-grasp pose, the jig's lean), never the
simulator's draws; the same rotations as sim/objects/pole.py's."""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix

from isac_drake.sim.objects.pole import misalignment_deg
from isac_drake.smc.reflex.labels import (
    known_setting, measured_misalignment, pregrasp_orientation, relative_misalignment)


def test_the_labels_rotations_are_the_poles():
    rng = np.random.default_rng(0)
    for _ in range(20):
        rpy = rng.uniform(-0.4, 0.4, 3)
        lean = rng.uniform(-20, 20, 2)
        ours = relative_misalignment(rpy, lean)
        drakes = misalignment_deg(RotationMatrix(RollPitchYaw(rpy)), lean)
        np.testing.assert_allclose(ours, drakes, atol=1e-9)


def test_the_labels_rotations_are_the_tubes():
    """Lean and turn together, the yaw wrapped to the square's symmetry: the
    tube kind's own misalignment (sim/objects/tube.py), at turns across the wrap."""
    from isac_drake.sim.configs import Tube
    from isac_drake.sim.objects.tube import TubeKind

    rng = np.random.default_rng(1)
    for turn in (-44.0, -20.0, 0.0, 30.0, 44.5):
        rpy = rng.uniform(-0.3, 0.3, 3)
        lean = rng.uniform(-15, 15, 2)
        ours = relative_misalignment(rpy, lean, turn, 90.0)
        kind = TubeKind(Tube(lean_deg=list(lean), turn_deg=turn))
        drakes = kind.misalignment_deg(RotationMatrix(RollPitchYaw(rpy)))
        np.testing.assert_allclose(ours, drakes, atol=1e-9)
        assert -45.0 <= ours[2] < 45.0


def test_on_a_jig_the_turn_is_the_hands_yaw_relative_to_it_wrapped(rolled_plus_trial):
    """A tube turned +40 on the jig: the hand meets it at its yaw relative
    to the upright pole plus 40 (+a is the yaw an unturned hand has with
    it: sim/objects/tube.py), wrapped; turned -50 it is the same tube (+40
    modulo 90): the same label."""
    def tube(turn):
        return dataclasses.replace(rolled_plus_trial, pole=dataclasses.replace(
            rolled_plus_trial.pole, kind="tube", turn_deg=turn, symmetry_deg=90.0))

    upright = measured_misalignment(rolled_plus_trial)
    at_40 = measured_misalignment(tube(40.0))
    np.testing.assert_allclose(at_40[2], upright[2] + 40.0 - 90.0 * (upright[2] + 40.0 >= 45),
                               atol=0.3)
    np.testing.assert_allclose(measured_misalignment(tube(-50.0)), at_40, atol=1e-9)


def test_a_label_is_s1s_hand_relative_to_the_known_pole(rolled_plus_trial, aligned_trial):
    """The hand rolled +10 at the upright pole: labelled about +10 (the
    operator's person's error included, as S1 sees it), within S1's noise
    of the roll it really had."""
    for trial in (rolled_plus_trial, aligned_trial):
        assert known_setting(trial) == ((0.0, 0.0), 0.0, 0.0) and trial.pole.lean_known
        label = measured_misalignment(trial)
        np.testing.assert_allclose(label[0], trial.draws["roll_deg"], atol=0.3)
        np.testing.assert_allclose(label[1], trial.draws["pitch_deg"], atol=0.5)
        rpy = pregrasp_orientation(trial)
        assert rpy.shape == (3,) and np.all(np.abs(rpy) < 0.5)


def test_on_a_jig_the_label_is_the_hand_relative_to_the_jigs_lean(rolled_plus_trial):
    """The hand rolled +10 meets a pole on a jig leaning -10 aligned (the
    label ~ 0), one leaning +10 misaligned by +20 (a lean +a is what an
    upright hand meets as +a: sim/objects/pole.py)."""
    def on_jig(lean):
        return dataclasses.replace(rolled_plus_trial, pole=dataclasses.replace(
            rolled_plus_trial.pole, lean_deg=lean))

    upright = measured_misalignment(rolled_plus_trial)
    np.testing.assert_allclose(measured_misalignment(on_jig((-10.0, 0.0)))[0], upright[0] - 10.0,
                               atol=0.2)
    np.testing.assert_allclose(measured_misalignment(on_jig((10.0, 0.0)))[0], upright[0] + 10.0,
                               atol=0.2)
    np.testing.assert_allclose(measured_misalignment(on_jig((0.0, 5.0)))[1], upright[1] + 5.0,
                               atol=0.3)


def test_the_labels_never_read_the_operators_draws(aligned_trial, aligned_trial_other_seed,
                                                  rolled_plus_trial, rolled_minus_trial):
    """Scrambled operator parameters (every draw, the intended roll too):
    the same labels, the same learned estimate and windows."""
    from isac_drake.smc.model import learn

    trials = [aligned_trial, aligned_trial_other_seed, rolled_plus_trial, rolled_minus_trial]
    rng = np.random.default_rng(1)
    scrambled = [dataclasses.replace(t, draws={k: float(rng.normal(0, 30))
                                               for k in t.draws}) for t in trials]
    for a, b in zip(trials, scrambled):
        assert a.draws != b.draws
        np.testing.assert_array_equal(measured_misalignment(a), measured_misalignment(b))
    model, again = learn(trials * 2), learn(scrambled * 2)
    np.testing.assert_array_equal(model.misalignment.angles_deg, again.misalignment.angles_deg)
    assert (model.windows is None) == (again.windows is None)
    for field in dataclasses.fields(model.windows) if model.windows is not None else ():
        np.testing.assert_array_equal(getattr(model.windows, field.name),
                                      getattr(again.windows, field.name))

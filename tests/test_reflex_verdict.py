"""The estimate's verdict (smc/reflex/): the misalignment estimator and its
interval, the acceptance windows from outcomes, fusion and the decision."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from isac_drake.smc.reflex.estimator import (
    conformal_half_width, fit_misalignment, summarize)
from isac_drake.smc.reflex.verdict import (
    ALIGNED, MIN_GAIN, MISALIGNED, NOT_JUDGED, UNCERTAIN, decide, fuse, held_as_it_is,
    observable)
from isac_drake.smc.reflex.window import AcceptanceWindows, WindowError, fit_windows


def _episodes(angles, rng, k=12):
    """Episodes whose channels carry the roll through a saturating contact
    (tanh), the pitch linearly and the yaw not at all, plus noise."""
    n = len(angles)
    t = np.linspace(0.0, 1.0, k)
    X = rng.normal(0.0, 0.05, (n, 4, k))
    X[:, 0] += np.tanh(angles[:, 0] / 12.0)[:, None] * (0.5 + t)  # a torque
    X[:, 1] += 0.03 * angles[:, 1][:, None]  # a force
    X[:, 2] += 0.4 * (np.abs(angles[:, 0]) > 8)[:, None]  # posts touched
    return X


def _angles(n, rng):
    return np.column_stack([rng.uniform(-20, 20, n), rng.normal(0, 3, n), rng.normal(0, 3, n)])


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(0)
    A = _angles(120, rng)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fit_misalignment(_episodes(A, rng), A), rng


def test_the_estimate_learns_a_saturating_roll_and_its_interval_covers_held_out_cases(fitted):
    est, rng = fitted
    A = _angles(400, np.random.default_rng(1))
    X = _episodes(A, np.random.default_rng(2))
    mean, spread = est.predict(X)
    err = mean - A
    # roll and pitch are carried, yaw is not (its R^2 near 0, its spread wide)
    assert np.median(np.abs(err[:, 0])) < 1.5 and np.median(np.abs(err[:, 1])) < 1.0
    assert est.r2[0] > 0.9 and est.r2[1] > 0.8 and est.r2[2] < 0.2
    half = est.half_widths(mean, spread)
    coverage = np.mean(np.abs(err) <= half, axis=0)
    assert np.all((coverage > 0.8) & (coverage < 0.98)), coverage
    assert np.median(half[:, 2]) > 3 * np.median(half[:, 1])
    # one episode: the same numbers
    e, h = est(X[0])
    np.testing.assert_allclose(e, mean[0]) and np.testing.assert_allclose(h, half[0])


def test_the_estimate_predicts_what_scikit_learn_does_and_survives_its_arrays(fitted):
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    est, rng = fitted
    X = _episodes(_angles(5, rng), rng)
    again = type(est).from_arrays(est.to_arrays())
    np.testing.assert_array_equal(again.predict(X)[0], est.predict(X)[0])
    j = 0
    kernel = (ConstantKernel(est.constant[j], "fixed") * RBF(est.length_scale[j], "fixed")
              + WhiteKernel(est.noise[j], "fixed"))
    Z = est.X_train
    gp = GaussianProcessRegressor(kernel, normalize_y=True, optimizer=None)
    # refit on the training targets recovered from alpha: y_norm = K alpha
    K = kernel(Z)
    y = est.y_mean[j] + est.y_std[j] * (K @ est.alpha[j])
    gp.fit(Z, y)
    Zx = (summarize(X) - est.x_mean) / est.x_scale
    mu, sd = gp.predict(Zx, return_std=True)
    mean, spread = est.predict(X)
    np.testing.assert_allclose(mean[:, j], mu, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(spread[:, j], sd, rtol=1e-5, atol=1e-6)


def _turned_episodes(angles, rng, k=12):
    """Episodes whose channels carry a square's turn as a contact would: the
    same at turns 90 deg apart (cos and sin of 4 x turn), plus noise."""
    X = rng.normal(0.0, 0.3, (len(angles), 3, k))
    a = np.radians(4.0 * angles[:, 2])
    X[:, 0] += np.cos(a)[:, None]
    X[:, 1] += np.sin(a)[:, None]
    return X


def test_a_turn_is_estimated_across_the_wrap_of_its_symmetry():
    """Yaw labels over [-45, 45): fitted as sin/cos of 4 yaw, turns near the
    wrap (+44 and -44 deg: 2 deg apart) are read as themselves, and the
    out-of-fold error is smaller than the yaw fitted as it is (whose
    residuals across the wrap count 88 deg). The residuals are wrapped and
    the interval covers."""
    rng = np.random.default_rng(4)
    A = np.column_stack([rng.normal(0, 3, 80), rng.normal(0, 3, 80), rng.uniform(-45, 45, 80)])
    X = _turned_episodes(A, rng)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        square = fit_misalignment(X, A, symmetry_deg=90.0)
        plain = fit_misalignment(X, A)
    test = np.array([[0.0, 0.0, 44.0], [0.0, 0.0, -44.0], [0.0, 0.0, 10.0]])
    Xt = _turned_episodes(test, np.random.default_rng(5))
    yaw = square.predict(Xt)[0][:, 2]
    err = (yaw - test[:, 2] + 45.0) % 90.0 - 45.0
    assert np.all(np.abs(err) < 4.0), yaw
    assert np.all((yaw >= -45.0) & (yaw < 45.0))
    assert square.r2[2] > 0.9 and np.all(np.abs(square.cv_residuals_deg[:, 2]) < 45.0)
    assert square.r2[2] > plain.r2[2]
    again = type(square).from_arrays(square.to_arrays())
    np.testing.assert_array_equal(again.predict(Xt)[0], square.predict(Xt)[0])
    B = np.column_stack([np.zeros(300), np.zeros(300), rng.uniform(-45, 45, 300)])
    mean, spread = square.predict(_turned_episodes(B, rng))
    miss = np.abs((mean[:, 2] - B[:, 2] + 45.0) % 90.0 - 45.0)
    coverage = np.mean(miss <= square.half_widths(mean, spread)[:, 2])
    assert 0.8 < coverage < 0.99, coverage


def test_the_estimate_refuses_what_it_cannot_learn_from():
    rng = np.random.default_rng(3)
    A = _angles(10, rng)
    X = _episodes(A, rng)
    with pytest.raises(ValueError, match="at least 5 trials"):
        fit_misalignment(X[:3], A[:3])
    with pytest.raises(ValueError, match="roll, pitch and yaw"):
        fit_misalignment(X, A[:, :1])
    with pytest.raises(ValueError, match="finite"):
        fit_misalignment(np.where(X == X[0, 0, 0], np.nan, X), A)


def test_the_conformal_half_width_is_the_rank_the_coverage_asks_for():
    r = np.arange(1.0, 20.0)  # 19 residuals: ceil(0.9 * 20) = 18th
    assert conformal_half_width(r, 0.9) == 18.0
    assert conformal_half_width(r[:3], 0.9) == 3.0  # too few: the largest


def _outcomes(n, rng, *, sharp=0.08):
    """Held with P = sigmoid(3 - sharp roll^2 - 0.02 yaw^2): a roll window of
    about +/-6 deg, a yaw one wider, none along pitch."""
    A = np.column_stack([rng.uniform(-20, 20, n), rng.normal(0, 3, n), rng.uniform(-20, 20, n)])
    p = 1 / (1 + np.exp(-(3 - sharp * A[:, 0]**2 - 0.02 * A[:, 2]**2)))
    return A, rng.random(n) < p


def test_the_windows_come_from_the_outcomes_and_their_edge_from_the_residuals():
    rng = np.random.default_rng(4)
    A, held = _outcomes(600, rng)
    small = rng.normal(0, 1.0, (50, 3))
    w = fit_windows(A, held, small)
    assert w.n_trials == 600 and w.n_held == held.sum()
    lo, hi = w.lo_deg[0], w.hi_deg[0]
    assert lo < 0 < hi and abs(lo + hi) < 0.3 * (hi - lo)  # about symmetric
    # a correction leaving 1 deg RMS: leaving the reach alone is as good only
    # within about that (a quadratic logit's level falls off as e^2 does)
    assert 0.5 < hi < 2.5
    assert not w.has_window(1)  # nothing falls off along pitch
    # P(held) at the window's edge is the level a correction leaves
    edge = np.zeros(3)
    edge[0] = hi
    assert w.p_held(edge)[0] == pytest.approx(w.level[0], abs=0.02)
    # a sloppier correction (wider residuals) leaves a lower level: a wider window
    wide = fit_windows(A, held, 4 * small)
    assert wide.level[0] < w.level[0] and 2 * hi < wide.hi_deg[0] < 9
    assert w.contains(0, lo / 2, hi / 2) and w.outside(0, hi + 0.1, hi + 3)
    assert w.contains(1, -50, 50) and not w.outside(1, 40, 50)  # no window: never corrected
    again = AcceptanceWindows.from_arrays(w.to_arrays())
    np.testing.assert_array_equal(again.lo_deg, w.lo_deg)


def test_outcomes_that_all_held_show_no_window():
    rng = np.random.default_rng(5)
    A, _ = _outcomes(40, rng)
    with pytest.raises(WindowError, match="all 40 teaching grasps held"):
        fit_windows(A, np.ones(40, bool), rng.normal(0, 1, (40, 3)))
    with pytest.raises(WindowError, match="failed"):
        fit_windows(A, np.zeros(40, bool), rng.normal(0, 1, (40, 3)))


def _windows(lo=-4.0, hi=4.0):
    """P(held) = sigmoid(3 - 0.2 roll^2 - 3 yaw^2 / 9): windows +/-4 in roll
    and +/-3 in yaw at the level P takes at their edges; none in pitch."""
    w = np.array([lo, np.nan, -3.0]), np.array([hi, np.nan, 3.0])
    coef = np.array([0.0, 0.0, 0.0, -0.2, 0.0, -3.0 / 9])
    level = 1 / (1 + np.exp(-(3 - 0.2 * 16.0)))
    return AcceptanceWindows(mean=np.zeros(6), scale=np.ones(6), coef=coef, intercept=3.0,
                             lo_deg=w[0], hi_deg=w[1], level=np.array([level, 0.5, level]),
                             n_trials=10, n_held=5)


def test_fusion_weighs_each_approach_by_its_interval_and_subtracts_the_corrections():
    # one approach: itself
    f, h = fuse([[5.0, 1.0, 0.0]], [[2.0, 2.0, 2.0]], [[0.0, 0.0, 0.0]])
    np.testing.assert_allclose(f, [5.0, 1.0, 0.0]) and np.testing.assert_allclose(h, 2.0)
    # first reach +10, corrected by -10; the re-approach sees what is left
    f, h = fuse([[10.0, 0, 0], [0.4, 0, 0]], [[2.0, 1, 1], [2.0, 1, 1]],
                [[0, 0, 0], [-10.0, 0, 0]])
    assert f[0] == pytest.approx(0.2) and h[0] == pytest.approx(2 / np.sqrt(2))
    # a wild estimate with a wide interval hardly moves three narrow ones
    E = [[-8.0, 0, 0], [-0.6, 0, 0], [11.9 - 8.0, 0, 0]]  # the third flipped sign
    H = [[2.0, 1, 1], [2.0, 1, 1], [12.0, 1, 1]]
    C = [[0, 0, 0], [7.4, 0, 0], [13.0 - 8.0, 0, 0]]
    f, _ = fuse(E, H, C)
    first_reach = f[0] - C[-1][0]
    assert -8.5 < first_reach < -7.0
    with pytest.raises(ValueError, match=r"\(k, 3\)"):
        fuse([[1.0, 2.0]], [[1.0, 1.0]], [[0.0, 0.0]])


def test_the_verdict_leaves_aligned_alone_corrects_misaligned_and_says_uncertain_across_the_edge():
    w, judged = _windows(), (True, False, True)
    v = decide([[1.0, 5.0, 0.5]], [[1.5, 0.5, 1.0]], [[0, 0, 0]], windows=w, judged=judged)
    assert v.label == ALIGNED and v.axes == (ALIGNED, NOT_JUDGED, ALIGNED)
    np.testing.assert_array_equal(v.correction_deg, 0.0)  # pitch 5 deg: not judged, not corrected
    v = decide([[9.0, 0, 0]], [[2.0, 1, 1]], [[0, 0, 0]], windows=w, judged=judged)
    assert v.label == MISALIGNED and v.correction_deg[0] == -9.0
    # across the edge: corrected where a correction is expected to hold at
    # least MIN_GAIN more often (4.8 +/- 2: P(held) 0.27 as it is, 0.93 after)
    v = decide([[4.8, 0, 0]], [[2.0, 1, 1]], [[0, 0, 0]], windows=w, judged=judged)
    assert v.label == UNCERTAIN and v.correction_deg[0] == -4.8
    v = decide([[3.0, 0, 0]], [[2.0, 1, 1]], [[0, 0, 0]], windows=w, judged=judged)
    assert v.label == UNCERTAIN and v.correction_deg[0] == -3.0  # 0.68 -> 0.93
    # a wide interval about a small estimate: likely to fail as it is, but a
    # correction by it changes the odds by a point (0.534 -> 0.535): left alone
    wide = dict(windows=w, judged=judged, floor_deg=(0.1, 0.1, 0.1))
    assert MIN_GAIN > held_as_it_is(w, 0, 0.0, 8.0) - held_as_it_is(w, 0, 1.0, 8.0)
    assert decide([[1.0, 0, 0]], [[8.0, 1, 1]], [[0, 0, 0]], **wide).correction_deg[0] == 0.0
    assert decide([[3.5, 0, 0]], [[8.0, 1, 1]], [[0, 0, 0]], **wide).correction_deg[0] == -3.5
    # an estimate outside the window is corrected however wide its interval
    # (6 +/- 40: the odds barely move, but the best guess is a misaligned reach)
    assert MIN_GAIN > held_as_it_is(w, 0, 0.0, 40.0) - held_as_it_is(w, 0, 6.0, 40.0)
    assert decide([[6.0, 0, 0]], [[40.0, 1, 1]], [[0, 0, 0]], **wide).correction_deg[0] == -6.0
    # and one below the estimate's own noise is never made
    noisy = dict(windows=w, judged=judged, floor_deg=(4.0, 1.0, 1.0))
    assert decide([[3.5, 0, 0]], [[8.0, 1, 1]], [[0, 0, 0]], **noisy).correction_deg[0] == 0.0
    v = decide([[0.0, 0, 4.5]], [[1.0, 1, 0.5]], [[0, 0, 0]], windows=w, judged=judged)
    assert v.label == MISALIGNED and v.axes[2] == MISALIGNED and v.correction_deg[2] == -4.5
    v = decide([[0.0, 0, 4.5]], [[1.0, 1, 0.5]], [[0, 0, 0]], windows=w, judged=(True, True, False))
    assert v.label == ALIGNED and v.axes[2] == NOT_JUDGED and v.correction_deg[2] == 0.0


def test_a_turn_whose_interval_spans_the_symmetry_is_never_corrected():
    """A tube's turn wraps every 90 deg: an interval as wide as that holds
    every turn, and its centre, outside the window, says nothing. The same
    estimate with a narrower interval, or an axis that does not wrap, is
    corrected as before."""
    w, judged = _windows(), (True, False, True)
    tube = dict(windows=w, judged=judged, period_deg=(0.0, 0.0, 90.0))
    v = decide([[0.0, 0, 43.0]], [[1.0, 1, 120.0]], [[0, 0, 0]], **tube)
    assert v.axes[2] == UNCERTAIN and v.correction_deg[2] == 0.0
    assert decide([[0.0, 0, 43.0]], [[1.0, 1, 44.0]], [[0, 0, 0]],
                  **tube).correction_deg[2] == -43.0
    assert decide([[0.0, 0, 43.0]], [[1.0, 1, 120.0]], [[0, 0, 0]], windows=w,
                  judged=judged).correction_deg[2] == -43.0  # no period: the rule as before


def test_an_axis_is_judged_only_where_the_outcomes_show_a_window_and_the_estimate_helps(fitted):
    est, _ = fitted
    # roll and pitch carried, yaw not: its correction would add more than it removes
    np.testing.assert_array_equal(est.informative, [True, True, False])
    w = _windows()  # windows along roll and yaw, none along pitch
    assert observable(est, w) == (True, False, False)


def test_the_windows_learn_from_uncorrected_autonomous_outcomes_too(smc_model, no_reflex_trial,
                                                                    reflex_trial, tmp_path):
    from isac_drake.smc.model import LearningError, with_outcomes
    from isac_drake.smc.model_file import load_model, save_model

    assert smc_model.teaching_outcomes is not None
    assert smc_model.teaching_outcomes.sum() == sum(
        bool(t) for t in smc_model.teaching_outcomes)  # bools, one per teaching trial
    more = with_outcomes(smc_model, [no_reflex_trial])
    assert more.outcome_trials == 1 and more.windows is not None
    assert more.windows.n_trials == len(smc_model.teaching_outcomes) + 1
    assert more.windows.n_held == int(smc_model.teaching_outcomes.sum()) + int(
        no_reflex_trial.outcome.success)
    again = load_model(save_model(more, tmp_path / "m.h5"))
    assert again.outcome_trials == 1
    np.testing.assert_array_equal(again.teaching_outcomes, smc_model.teaching_outcomes)
    np.testing.assert_array_equal(again.windows.lo_deg, more.windows.lo_deg)
    with pytest.raises(LearningError, match="corrected by the reflex .*--no-reflex"):
        with_outcomes(smc_model, [reflex_trial])


def test_the_estimates_verdict_beside_the_tables_reads_the_nearest_category():
    from isac_drake.smc import evaluation
    from isac_drake.smc.reflex.estimator import nearest_category

    np.testing.assert_array_equal(nearest_category([-12.0, -4.9, 5.0, 11.0, 0.2], (-10, 0, 10)),
                                  [-10, 0, 0, 10, 0])  # a tie goes to the smaller roll
    rng = np.random.default_rng(7)
    y = np.repeat([-10, 0, 10], 15)
    rolls = y + rng.normal(0, 2.0, len(y))
    A = np.column_stack([rolls, np.zeros_like(rolls), np.zeros_like(rolls)])
    X = _episodes(A, rng)

    class Split:  # what fit_splits gives: raw features and a set's columns
        raw = X

        @staticmethod
        def columns(name):
            return [0, 1, 2, 3]

    splits = evaluation.random_splits(y, 10, 5, n_splits=4, seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cells = evaluation.estimate_table([Split] * 4, y, rolls, splits=splits,
                                          signal_sets=["s"])
    cell = cells["s"]
    assert cell.n_splits == 4 and cell.mean > 0.85 and np.sum(cell.confusion) == 4 * 15
    # labels that carry nothing: about chance
    noise = evaluation.estimate_table([Split] * 4, y, rng.permutation(rolls), splits=splits,
                                      signal_sets=["s"])["s"]
    assert noise.mean < 0.7


def test_practice_adds_the_robots_own_uncorrected_reaches_to_the_estimate_and_windows(
        smc_model, teaching_trials, no_reflex_trial, reflex_trial, tmp_path):
    from isac_drake.smc.model import LearningError
    from isac_drake.smc.model_file import load_model, save_model
    from isac_drake.smc.practice import with_practice

    n = smc_model.misalignment.n_trials
    practised = with_practice(smc_model, teaching_trials, [no_reflex_trial])
    assert practised.misalignment.n_trials == n + 1 and practised.outcome_trials == 1
    assert len(practised.teaching_outcomes) == n + 1
    assert practised.teaching_outcomes[-1] == bool(no_reflex_trial.outcome.success)
    # the practice trial's label is S1 at its pre-grasp pose (an upright pole: its roll, ~+10)
    assert practised.misalignment.angles_deg[-1, 0] == pytest.approx(10.0, abs=2.5)
    # the teaching's rows are unchanged, and what the classifiers learned stays
    np.testing.assert_allclose(practised.misalignment.angles_deg[:n],
                               smc_model.misalignment.angles_deg)
    assert practised.classifiers is smc_model.classifiers
    # the supervisor's online features are those the estimate learned from
    again = load_model(save_model(practised, tmp_path / "p.h5"))
    np.testing.assert_allclose(again.misalignment.X_train, practised.misalignment.X_train)
    with pytest.raises(LearningError, match="corrected by the reflex"):
        with_practice(smc_model, teaching_trials, [reflex_trial])
    assert with_practice(smc_model, teaching_trials, []) is smc_model

"""The 95 % intervals of success rates and of accuracies over resplits."""

from __future__ import annotations

import numpy as np
import pytest

from isac_drake.smc.intervals import (
    NADEAU_BENGIO,
    WILSON_ONE_SPLIT,
    nadeau_bengio,
    resplit_interval,
    wilson,
)


def test_nadeau_bengio_by_hand():
    # J = 4: mean 0.85, s^2 = (0.05^2 + 0.05^2 + 0.15^2 + 0.15^2) / 3 = 0.05 / 3
    # factor 1/4 + 15/30 = 0.75; t_{0.975, 3} = 3.182446305284263
    mean, (lo, hi) = nadeau_bengio([0.8, 0.9, 1.0, 0.7], n_train=30, n_test=15)
    half = 3.182446305284263 * np.sqrt(0.75 * 0.05 / 3)
    assert mean == pytest.approx(0.85)
    assert (lo, hi) == pytest.approx((0.85 - half, min(1.0, 0.85 + half)))
    assert hi == 1.0 and lo == pytest.approx(0.4942, abs=1e-4)  # clipped above


def test_nadeau_bengio_widens_with_the_test_share_and_does_not_vanish_with_more_splits():
    rng = np.random.default_rng(0)
    accs = rng.choice([0.6, 0.6667, 0.7333, 0.8], size=200)
    widths = [np.diff(nadeau_bengio(accs, n_train=n_tr, n_test=15)[1])[0]
              for n_tr in (60, 30, 15)]
    assert widths[0] < widths[1] < widths[2]
    # the plain t-interval would shrink like 1/sqrt(J); the corrected one tends to
    # 2 t sqrt(n_test/n_train) s
    few, many = (np.diff(nadeau_bengio(accs[:J], n_train=30, n_test=15)[1])[0] for J in (20, 200))
    s = accs.std(ddof=1)
    assert many > 0.9 * 2 * 1.96 * np.sqrt(0.5) * s
    assert many > 0.8 * few
    with pytest.raises(ValueError, match="2 splits"):
        nadeau_bengio([0.8], n_train=30, n_test=15)


def test_resplits_that_all_score_100_percent_are_not_a_zero_width_interval():
    mean, (lo, hi), how = resplit_interval([1.0] * 50, n_train=30, n_test=15)
    assert (mean, how) == (1.0, WILSON_ONE_SPLIT)
    assert hi == pytest.approx(1.0) and lo == pytest.approx(0.7961, abs=1e-4)  # 15/15
    mean, (lo, hi), how = resplit_interval([0.8] * 3, n_train=30, n_test=15)
    assert how == WILSON_ONE_SPLIT and lo < 0.8 < hi  # 12/15
    mean, ci, how = resplit_interval([0.8, 1.0], n_train=30, n_test=15)
    assert how == NADEAU_BENGIO and ci[1] - ci[0] > 0


@pytest.mark.parametrize("k, n", [(0, 30), (30, 30), (0, 1), (1, 1)])
def test_wilson_at_the_bounds_is_not_degenerate(k, n):
    lo, hi = wilson(k, n)
    assert 0.0 <= lo <= k / n <= hi <= 1.0 + 1e-12
    assert hi - lo > 0.05
    if k == n == 30:
        assert lo == pytest.approx(0.8865, abs=1e-4)  # "100 %, 95 % CI 88.6-100 %"


def test_wilson_by_hand_and_without_trials():
    z = 1.959963984540054
    n, p = 20, 0.7
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    assert wilson(14, 20) == pytest.approx([centre - half, centre + half])
    assert wilson(0, 0) is None


def test_mcnemar_on_paired_draws_by_hand():
    """12 draws: both held 6, only the second 4, only the first 1, neither 1:
    the exact test on 5 discordant pairs (4 vs 1) and the difference 3/12."""
    from scipy import stats

    from isac_drake.smc.intervals import mcnemar

    first = [1] * 6 + [0] * 4 + [1] + [0]
    second = [1] * 6 + [1] * 4 + [0] + [0]
    m = mcnemar(first, second)
    assert (m["n"], m["only_first"], m["only_second"]) == (12, 1, 4)
    assert m["difference"] == pytest.approx(3 / 12)
    assert m["p_mcnemar"] == pytest.approx(stats.binomtest(1, 5).pvalue)
    lo, hi = m["ci95"]
    assert lo <= 3 / 12 <= hi and lo < hi
    same = mcnemar(first, first)
    assert same["p_mcnemar"] == 1.0 and same["ci95"] == [0.0, 0.0]
    with pytest.raises(ValueError, match="same, non-empty draws"):
        mcnemar([1, 0], [1])

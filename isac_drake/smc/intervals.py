"""95 % intervals that hold for the numbers we report (docs/design.md,
"Numbers that mean what they say").

* `wilson`: a success rate k/n, the Wilson score interval. Never [1, 1]
  for a finite n: 30/30 gives 88.6-100 %.
* `nadeau_bengio`: the mean accuracy over J random train/test resplits of
  the same trials, the corrected resampled t interval of Nadeau and Bengio
  (2003, "Inference for the generalization error", Machine Learning 52):
  the splits share trials, so their accuracies are correlated and the plain
  t-interval (variance / J) shrinks to zero as splits are added while the
  data stay the same. The correction replaces 1/J by 1/J + n_test/n_train,
  which does not vanish as J grows.
* `mcnemar`: two arms on the same draws: the exact paired test and the
  difference with a paired bootstrap interval.
* `resplit_interval`: what the tables use: Nadeau-Bengio, and where it has
  nothing to say (one split, or every split scoring the same, so zero
  variance) the Wilson interval of one split's test decisions at the mean
  accuracy, e.g. 15/15 -> 79.6-100 %: the uncertainty of a single split is
  a floor that identical resplits cannot remove.

Pure scipy: no pydrake.
"""

from __future__ import annotations

import numpy as np
from scipy import stats

__all__ = ["NADEAU_BENGIO", "WILSON_ONE_SPLIT", "mcnemar", "nadeau_bengio", "resplit_interval",
           "wilson"]

NADEAU_BENGIO = "nadeau-bengio"
WILSON_ONE_SPLIT = "wilson-one-split"


def wilson(successes: int, n: int, level: float = 0.95) -> list[float] | None:
    """The Wilson score interval [lo, hi] of the rate successes/n (None: no
    trials)."""
    if n == 0:
        return None
    ci = stats.binomtest(int(successes), int(n)).proportion_ci(level, method="wilson")
    return [float(ci.low), float(ci.high)]


def nadeau_bengio(values, *, n_train: int, n_test: int,
                  level: float = 0.95) -> tuple[float, list[float]]:
    """(mean, [lo, hi]) of per-split scores `values` (J >= 2 resplits, each
    fitted on n_train cases and tested on n_test): mean +- t_{J-1} * sqrt(
    (1/J + n_test/n_train) * s^2), s^2 the sample variance over the splits;
    clipped to [0, 1] (the scores are fractions)."""
    v = np.asarray(values, dtype=float)
    J = len(v)
    if J < 2:
        raise ValueError(f"the Nadeau-Bengio interval needs at least 2 splits, not {J}")
    if n_train < 1 or n_test < 1:
        raise ValueError(f"n_train and n_test must be positive, not {n_train} and {n_test}")
    mean = float(v.mean())
    var = (1.0 / J + n_test / n_train) * float(v.var(ddof=1))
    half = float(stats.t.ppf(0.5 + level / 2, J - 1) * np.sqrt(var))
    return mean, [max(0.0, mean - half), min(1.0, mean + half)]


def resplit_interval(values, *, n_train: int, n_test: int,
                     level: float = 0.95) -> tuple[float, list[float], str]:
    """(mean, [lo, hi], method) of per-split accuracies: `nadeau_bengio`,
    or, with one split or zero variance, `wilson` of round(mean * n_test)
    correct out of one split's n_test decisions (method says which)."""
    v = np.asarray(values, dtype=float)
    if len(v) >= 2 and np.ptp(v) > 0:
        mean, ci = nadeau_bengio(v, n_train=n_train, n_test=n_test, level=level)
        return mean, ci, NADEAU_BENGIO
    mean = float(v.mean())
    return mean, wilson(round(mean * n_test), n_test, level), WILSON_ONE_SPLIT


def mcnemar(first, second) -> dict:
    """Paired successes of two arms on the same draws (booleans, one per
    draw): McNemar's exact test on the discordant pairs (scipy's binomial
    test), and the difference in success rate second - first with its 95 %
    interval from the paired bootstrap (2000 resamples of the draws, seeded)."""
    a, b = (np.asarray(v, dtype=bool) for v in (first, second))
    if a.shape != b.shape or a.size == 0:
        raise ValueError("paired arms need the same, non-empty draws")
    only_a, only_b = int(np.sum(a & ~b)), int(np.sum(~a & b))
    p = (stats.binomtest(only_a, only_a + only_b).pvalue if only_a + only_b else 1.0)
    rng = np.random.default_rng(0xC0FFEE)
    idx = rng.integers(0, a.size, (2000, a.size))
    diffs = b[idx].mean(axis=1) - a[idx].mean(axis=1)
    return {"n": int(a.size), "only_first": only_a, "only_second": only_b,
            "difference": float(b.mean() - a.mean()),
            "ci95": [float(np.percentile(diffs, 2.5)), float(np.percentile(diffs, 97.5))],
            "p_mcnemar": float(p)}

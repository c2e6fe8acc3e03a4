"""The grasp's acceptance window per axis, learned from the teaching trials'
outcomes (held or not, decided by the contact physics).

A logistic regression (scikit-learn, its penalty chosen by cross-validation)
of "held" on each axis's error and its square gives P(held | roll, pitch,
yaw). Leaving a reach alone at error v is as good as correcting it when
P(held | v) is at least what a correction would leave: the mean of
P(held | e) over the estimator's leave-one-out residuals e (the error a
correction by the estimate leaves, `estimator.py`). The window of an axis is
the interval around the fitted peak where that holds, the other axes at 0.
Nothing in it is a number written in: the outcomes and the estimator's own
residuals set it.

An axis shows a window only if the outcomes show that the grasp depends on
it: a likelihood-ratio test of the unpenalized fit with and without the
axis's two terms (chi-squared, 2 degrees of freedom, at the 5 % level), and
a negative square term. Without one (NaN), or where P(held) does not fall
below the level within the teaching trials' span, the outcomes give no
reason to correct the axis.

Where P(held) falls off smoothly (a quadratic logit), the window's edge lies
about one RMS residual of the correction from the peak: leaving a reach
alone is as good as correcting it only while its error is no larger than
what a correction would leave.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import expit
from scipy.stats import chi2
from sklearn.linear_model import LogisticRegression, LogisticRegressionCV

from isac_drake.smc.reflex.estimator import AXES

GRID_STEP_DEG = 0.05
SIGNIFICANCE = 0.05  # an axis's fall-off must be a likelihood-ratio test's at this level


def _design(angles_deg) -> np.ndarray:
    A = np.atleast_2d(np.asarray(angles_deg, dtype=float))
    return np.column_stack([A, A**2])


@dataclass(frozen=True)
class AcceptanceWindows:
    """P(held) = sigmoid(intercept + coef . [angles, angles^2]) (angles in
    deg, standardized by mean/scale); lo_deg, hi_deg: (3,) each axis's
    window (NaN: none shown; an infinite side: still inside at the teaching
    span's end); level: (3,) the P(held) a correction leaves,
    the window's edge; n_trials, n_held: of the teaching trials."""

    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: float
    lo_deg: np.ndarray
    hi_deg: np.ndarray
    level: np.ndarray
    n_trials: int
    n_held: int

    def p_held(self, angles_deg) -> np.ndarray:
        """P(held) at (n, 3) or (3,) errors [deg]."""
        Z = (_design(angles_deg) - self.mean) / self.scale
        return expit(self.intercept + Z @ self.coef)

    def has_window(self, axis: int) -> bool:
        return not (np.isnan(self.lo_deg[axis]) or np.isnan(self.hi_deg[axis]))

    def contains(self, axis: int, lo: float, hi: float) -> bool:
        """[lo, hi] lies inside the window of `axis` (always, without one)."""
        return not self.has_window(axis) or (self.lo_deg[axis] <= lo and hi <= self.hi_deg[axis])

    def outside(self, axis: int, lo: float, hi: float) -> bool:
        """[lo, hi] does not meet the window of `axis` (never, without one)."""
        return self.has_window(axis) and (hi < self.lo_deg[axis] or lo > self.hi_deg[axis])

    def to_arrays(self) -> dict:
        return {"mean": self.mean, "scale": self.scale, "coef": self.coef,
                "intercept": float(self.intercept), "lo_deg": self.lo_deg,
                "hi_deg": self.hi_deg, "level": self.level, "n_trials": int(self.n_trials),
                "n_held": int(self.n_held)}

    @classmethod
    def from_arrays(cls, arrays: dict) -> AcceptanceWindows:
        kw = {k: np.asarray(arrays[k], dtype=float)
              for k in ("mean", "scale", "coef", "lo_deg", "hi_deg", "level")}
        return cls(**kw, intercept=float(arrays["intercept"]),
                   n_trials=int(arrays["n_trials"]), n_held=int(arrays["n_held"]))


class WindowError(ValueError):
    """Outcomes that cannot show a window (all held, or none)."""


def _log_likelihood(Z, y) -> float:
    p = LogisticRegression(C=1e6, max_iter=1000).fit(Z, y).predict_proba(Z)[:, 1]
    p = np.clip(p, 1e-12, 1 - 1e-12)
    return float(np.sum(np.where(y, np.log(p), np.log(1 - p))))


def _depends(Z, y) -> list[bool]:
    """Per axis: the likelihood-ratio test says the outcomes depend on it."""
    full = _log_likelihood(Z, y)
    out = []
    for j in range(len(AXES)):
        keep = [k for k in range(Z.shape[1]) if k not in (j, len(AXES) + j)]
        stat = 2.0 * (full - _log_likelihood(Z[:, keep], y))
        out.append(bool(chi2.sf(max(stat, 0.0), 2) < SIGNIFICANCE))
    return out


def fit_windows(angles_deg, held, residuals_deg) -> AcceptanceWindows:
    """angles_deg (n, 3): the teaching trials' actual errors; held (n,): their
    outcomes; residuals_deg (m, 3): the estimator's leave-one-out residuals."""
    A = np.asarray(angles_deg, dtype=float)
    y = np.asarray(held, dtype=bool)
    if A.ndim != 2 or A.shape[1] != len(AXES) or len(y) != len(A):
        raise WindowError(f"need (n, 3) errors and n outcomes, got {A.shape} and {y.shape}")
    if y.all() or not y.any():
        raise WindowError(f"all {len(y)} teaching grasps {'held' if y.all() else 'failed'}: "
                          "the outcomes show no acceptance window; teach misaligned reaches "
                          "too (isac-smc teleop --categories)")
    D = _design(A)
    mean, scale = D.mean(axis=0), D.std(axis=0)
    scale[scale < 1e-12] = 1.0
    cv = max(2, min(5, int(y.sum()), int((~y).sum())))
    fit = LogisticRegressionCV(Cs=np.logspace(-3, 3, 13), cv=cv, l1_ratios=(0.0,), scoring="neg_log_loss",
                               use_legacy_attributes=False).fit((D - mean) / scale, y)
    windows = AcceptanceWindows(mean=mean, scale=scale, coef=fit.coef_[0].copy(),
                                intercept=float(fit.intercept_[0]), lo_deg=np.full(3, np.nan),
                                hi_deg=np.full(3, np.nan), level=np.zeros(3),
                                n_trials=len(y), n_held=int(y.sum()))
    depends = _depends((D - mean) / scale, y)
    R = np.asarray(residuals_deg, dtype=float)
    lo, hi, level = np.full(3, np.nan), np.full(3, np.nan), np.zeros(3)
    for j in range(len(AXES)):
        span = (A[:, j].min(), A[:, j].max())
        grid = np.arange(span[0], span[1] + GRID_STEP_DEG / 2, GRID_STEP_DEG)
        probe = np.zeros((len(grid), 3))
        probe[:, j] = grid
        p = windows.p_held(probe)
        e = np.zeros((len(R), 3))
        e[:, j] = R[:, j]
        level[j] = float(np.mean(windows.p_held(e)))
        peak = int(np.argmax(p))
        inside = p >= level[j]
        if (not depends[j] or fit.coef_[0][len(AXES) + j] >= 0 or inside.all()
                or not inside[peak]):
            continue  # P(held) does not fall off along this axis, or not within the span
        i = k = peak
        while i > 0 and inside[i - 1]:
            i -= 1
        while k < len(grid) - 1 and inside[k + 1]:
            k += 1
        # A side still inside at the span's end is open: the data bound it no further.
        lo[j] = grid[i] if i > 0 else -np.inf
        hi[j] = grid[k] if k < len(grid) - 1 else np.inf
    return AcceptanceWindows(mean=mean, scale=scale, coef=windows.coef, intercept=windows.intercept,
                             lo_deg=lo, hi_deg=hi, level=level, n_trials=len(y),
                             n_held=int(y.sum()))

"""Beyond three categories: the wrist roll of an observed episode, estimated
by interpolating between the characteristic signals of the learned rolls.

The characteristic signal at roll theta is the piecewise-linear blend of the
two learned categories around it (linear extrapolation beyond the outermost
ones, up to `extrapolate` times the outer spacing), energy-normalized per
channel (Eq. 4 as printed, like the classifiers: the model's templates and
observations are centred already); the estimate is the theta whose blend correlates best (lag 0, the
mean over channels, as `Lag0Correlation`) with the observation.

Pure numpy: no pydrake.
"""

from __future__ import annotations

import numpy as np

from isac_drake.smc.normalization import energy_normalize

STEP_DEG = 0.25


def blended_characteristic(classes, characteristic, thetas) -> np.ndarray:
    """(len(thetas), N, K): the characteristic signals interpolated at thetas."""
    classes = np.asarray(classes, dtype=float)
    order = np.argsort(classes)
    c, chi = classes[order], np.asarray(characteristic, dtype=float)[order]
    thetas = np.atleast_1d(np.asarray(thetas, dtype=float))
    # Segment of each theta (the outer segments extend beyond the ends).
    i = np.clip(np.searchsorted(c, thetas) - 1, 0, len(c) - 2)
    w = ((thetas - c[i]) / (c[i + 1] - c[i]))[:, None, None]
    return energy_normalize((1 - w) * chi[i] + w * chi[i + 1], center=False)


class RollEstimator:
    """The blended characteristic signals on a grid of rolls, made once."""

    def __init__(self, classes, characteristic, *, extrapolate: float = 0.5,
                 step: float = STEP_DEG):
        c = np.sort(np.asarray(classes, dtype=float))
        if len(c) < 2:
            raise ValueError("need at least two learned categories to interpolate between")
        lo = c[0] - extrapolate * (c[1] - c[0])
        hi = c[-1] + extrapolate * (c[-1] - c[-2])
        self.thetas = np.arange(lo, hi + step / 2, step)
        self.templates = blended_characteristic(classes, characteristic, self.thetas)

    def __call__(self, observation) -> tuple[float, float]:
        """(roll estimate, its correlation) for one observation (N, K) or
        (1, N, K), normalized as the classifiers see it."""
        S = energy_normalize(np.asarray(observation, dtype=float).reshape(
            self.templates.shape[1:]), center=False)
        scores = np.einsum("ik,tik->t", S, self.templates)
        best = int(np.argmax(scores))
        return float(self.thetas[best]), float(scores[best] / S.shape[0])


def estimate_roll(observation, classes, characteristic, *, extrapolate: float = 0.5,
                  step: float = STEP_DEG) -> tuple[float, float]:
    """`RollEstimator(classes, characteristic, ...)(observation)`."""
    return RollEstimator(classes, characteristic, extrapolate=extrapolate, step=step)(observation)

"""Amplitude normalization (the paper's Eq. 4): one function for every user,
the caller says whether the signal is centred first.

The paper's Eq. 4 divides a signal by its energy (L2) norm, chi_j / ||chi_j||,
and does not centre: `center=False` is Eq. 4 as printed. We centre once,
where bus signals enter the learning (`center=True`):

* the model's observations, `standardize` below (the online
  supervisor, `learn`'s training cases and the evaluation report all go
  through it);
* the salience score (centred unit vectors: a dot product is Pearson's r);
* the per-episode characteristic signals that `learn` keeps in the model.

Why centre there: the F/T sensor is untared (at rest it reads the hand's
weight) and the arm position is an absolute world coordinate (~0.5 m) that
moves by centimetres. Uncentred, such a channel normalizes to almost the same
constant vector in every category, and the lag-0 correlation of Eq. 9
between any two of them is ~1, whatever the category. Centred, the
correlation of two normalized channels is their Pearson correlation (shape
only). What is lost is an offset that differs between categories, but
energy normalization discards amplitude anyway, so uncentred it would
survive only as a slight change of shape.

The classifiers (characteristic signals, observed cases, the MLP's
features) and the roll estimate apply Eq. 4 as printed (`center=False`) to
what they are given: as scikit-learn estimators they are the paper's
equations, whatever the input. In the model they are given centred,
normalized cases (`standardize`), so their class means are centred too (up
to rounding) and centring again would change only the last bits.
"""

from __future__ import annotations

import numpy as np

__all__ = ["energy_normalize", "standardize"]


def energy_normalize(x: np.ndarray, axis: int = -1, *, center: bool,
                     rtol: float = 1e-10) -> np.ndarray:
    """Divides every signal by its energy (L2) norm over `axis` (time), so each
    becomes a unit vector (Eq. 4).

    center: subtract each signal's mean over `axis` first (see the module
    docstring for who centres and why; False is the paper's Eq. 4).

    The norm is taken after scaling by the largest magnitude, so neither tiny
    nor huge amplitudes underflow/overflow, and a positive gain on the input
    changes the output only by rounding. A signal with no energy (all zero;
    or, centred, constant up to round-off: its deviation from the mean is at
    most `rtol` times its largest value) comes out all zero, never NaN (a NaN
    in the input stays NaN).
    """
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return x.copy()
    ref = np.max(np.abs(x), axis=axis, keepdims=True)
    if center:
        x = x - np.mean(x, axis=axis, keepdims=True)
        scale = np.max(np.abs(x), axis=axis, keepdims=True)
    else:
        scale = ref
    zero = scale <= rtol * ref  # (NaN in, NaN out: never silently zeroed)
    safe = np.where(zero, 1.0, scale)
    y = x / safe
    norm = np.sqrt(np.sum(y * y, axis=axis, keepdims=True))
    norm = np.where(zero, 1.0, norm)
    return np.where(zero, 0.0, y / norm)


def standardize(X: np.ndarray) -> np.ndarray:
    """Per channel: remove the mean over time, unit energy (Eq. 4 on the
    centred signal; the module docstring says why centred)."""
    return energy_normalize(X, axis=-1, center=True)

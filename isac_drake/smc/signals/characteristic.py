"""The characteristic signals of the categories (the paper's Eqs. 3-5).

Pure numpy: no pydrake.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from isac_drake.smc.signals.normalization import energy_normalize

__all__ = ["categories_in_order", "characteristic_signals"]


def categories_in_order(y: np.ndarray) -> list:
    """The distinct categories of y, in order of first appearance."""
    seen: dict = {}
    for c in np.asarray(y).tolist():
        seen.setdefault(c, None)
    return list(seen)


def characteristic_signals(X: np.ndarray, y: Sequence, *, center: bool) -> dict:
    """Eqs. 3-5: for each category theta, the time-wise mean of X over the
    trials of theta (Eq. 3), each channel then divided by its energy norm
    (Eq. 4, `energy_normalize`; center=False is the paper's Eq. 4, see
    `isac_drake.smc.signals.normalization` for who centres); the channels side by
    side are the characteristic vector signal (Eq. 5).

    X: (n_cases, n_channels, n_timepoints), duration normalized.
    Returns {category: (n_channels, n_timepoints)}, categories in order of
    first appearance in y. Transpose a value to get the paper's K_p x N
    matrix chi^theta(p) of Eq. 7.
    """
    X = np.asarray(X, dtype=float)
    y = np.asarray(y)
    if X.ndim != 3 or X.shape[0] != y.shape[0]:
        raise ValueError(f"expected X (n_cases, n_channels, n_timepoints) and y (n_cases,), "
                         f"not {X.shape} and {y.shape}")
    return {c: energy_normalize(X[y == c].mean(axis=0), axis=-1, center=center)
            for c in categories_in_order(y)}

"""Input checks shared by the classifiers: the episodes X and labels y given
to fit/predict, and the arrays given to `from_arrays`.

Pure numpy + scikit-learn: no pydrake.
"""

from __future__ import annotations

import numpy as np
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import column_or_1d

__all__ = ["validate_X", "validate_Xy", "as_scalar", "require_arrays"]


def validate_X(X, *, n_channels=None, n_timepoints=None, what="X") -> np.ndarray:
    """X as a float64 array of shape (n_cases, n_channels, n_timepoints),
    finite, non-empty, and (at predict) with the fitted N and K."""
    try:
        arr = np.asarray(X)
    except Exception as exc:  # ragged nested lists and the like
        raise ValueError(f"{what} must be an array of shape (n_cases, n_channels, "
                         f"n_timepoints): {exc}") from exc
    if arr.ndim != 3:
        hint = (" (for a single episode of shape (n_channels, n_timepoints) pass X[None])"
                if arr.ndim == 2 else "")
        raise ValueError(f"{what} must be 3-D (n_cases, n_channels, n_timepoints); got an "
                         f"array with {arr.ndim} dimension(s), shape {arr.shape}{hint}")
    if np.iscomplexobj(arr):
        raise ValueError(f"{what} must be real-valued; got complex dtype {arr.dtype}")
    try:
        arr = arr.astype(np.float64, copy=False)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be numeric (float-convertible); got dtype "
                         f"{arr.dtype}: {exc}") from exc
    if 0 in arr.shape:
        raise ValueError(f"{what} is empty: shape {arr.shape} (need at least one case, "
                         f"one channel and one time point)")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} contains NaN or infinity")
    if n_channels is not None and arr.shape[1] != n_channels:
        raise ValueError(f"{what} has {arr.shape[1]} channels; the estimator was fitted with "
                         f"{n_channels}")
    if n_timepoints is not None and arr.shape[2] != n_timepoints:
        raise ValueError(f"{what} has {arr.shape[2]} time points; the estimator was fitted "
                         f"with {n_timepoints} (resample the episode first)")
    return arr


def validate_Xy(X, y):
    """X validated (`validate_X`), the sorted classes and each case's class
    index; y must be 1-D class labels, one per case, of at least 2 classes."""
    X = validate_X(X)
    y = column_or_1d(np.asarray(y), warn=True)
    if len(y) != X.shape[0]:
        raise ValueError(f"X has {X.shape[0]} cases but y has {len(y)} labels")
    check_classification_targets(y)
    classes, y_index = np.unique(y, return_inverse=True)
    if len(classes) < 2:
        raise ValueError(f"need at least 2 classes to classify; y has only class "
                         f"{classes[0]!r}")
    return X, classes, y_index.reshape(-1)


def as_scalar(value, kind):
    """A Python scalar from a value that may have come back from a file as a
    0-d array or numpy scalar."""
    return kind(np.asarray(value).item())


def require_arrays(arrays, keys, cls):
    """Raises ValueError naming the `keys` missing from `arrays` (for
    `cls.from_arrays`)."""
    missing = [k for k in keys if k not in arrays]
    if missing:
        raise ValueError(f"{cls.__name__}.from_arrays: missing array(s) {missing}")

"""The template classifiers' common part: fit the per-category characteristic
signals (the paper's Eqs. 3-5), normalize an observed episode the same way,
score it against them, export the fitted state without pickle. The methods
are in `isac_drake.smc.classifiers.correlation` (Eqs. 9-12) and
`isac_drake.smc.classifiers.subspace` (Eq. 13); the data layout and the estimator
conventions are in `isac_drake.smc.classifiers.methods`.

Matrix orientation (and two slips in the paper)
-----------------------------------------------
The paper writes an episode as the K x N matrix ``S(p) = [S_1 ... S_N]``
(Eq. 6, columns are channels) and likewise ``chi^theta(p)`` (Eq. 7). Here an
episode is stored the other way round, as the N x K matrix whose *rows* are
channels (``X[i]``, ``characteristic_[c]``). With that orientation:

* Eq. 9 is implemented as the N x N matrix ``C = S chi^T``, so that
  ``C_ij = <S_i, chi_j>`` is the lag-0 cross-correlation of observed channel
  i with characteristic channel j, as the text below Eq. 9 says. Eq. 9 as
  printed, ``chi S^T``, is K x K in the paper's own K x N notation (its
  N x N form there would be ``S^T chi``).
* Eq. 11 likewise is ``R = chi chi^T`` (N x N) in our orientation.
* Eq. 12 sums i and j from 1 to K; R and C are N x N, so the sums run to N.

Characteristic signals (Eqs. 3-5)
---------------------------------
Per class theta,

    chi_j^theta = (1/R) sum_r S_j^theta(r)          (Eq. 3, time-wise mean)
    chi_j^theta <- chi_j^theta / ||chi_j^theta||     (Eq. 4, energy (L2) norm)

stacked as ``characteristic_[c] = [chi_1; ...; chi_N]`` (Eq. 5), shape
``(n_classes, N, K)``. A channel with zero energy stays zero. An observed
episode is amplitude-normalized the same way, channel by channel, before it
is compared (section 4: "resampled and amplitude normalized"), so every
template method is invariant to a positive scaling of any observed channel.
Eq. 4 is applied as printed (not centred; see `isac_drake.smc.signals.normalization`
for where the model centres its cases before they get here).

Pure numpy + scikit-learn: no pydrake.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils.validation import check_is_fitted

from isac_drake.smc.classifiers.input_validation import require_arrays, validate_X, validate_Xy
from isac_drake.smc.signals.characteristic import characteristic_signals
from isac_drake.smc.signals.normalization import energy_normalize

__all__ = ["TemplateClassifier"]


class TemplateClassifier(ClassifierMixin, BaseEstimator):
    """Shared fit/predict for the methods that compare an observed episode with
    the characteristic signals (Eqs. 3-5). Subclasses implement ``_scores``
    (normalized observations ``(n, N, K)`` -> ``(n, n_classes)``) and, if they
    need derived state, ``_derive``."""

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        tags.input_tags.three_d_array = True
        return tags

    # -- fitting -----------------------------------------------------------
    def fit(self, X, y):
        """Characteristic signals per class (Eqs. 3-5) from the training cases."""
        self._check_params()
        X, classes, y_index = validate_Xy(X, y)
        self.classes_ = classes
        self.n_channels_ = X.shape[1]
        self.n_timepoints_ = X.shape[2]
        chi = characteristic_signals(X, y_index, center=False)
        self._set_state(np.stack([chi[c] for c in range(len(classes))]))
        return self

    def _check_params(self):
        pass

    def _set_state(self, characteristic):
        self.characteristic_ = np.ascontiguousarray(characteristic, dtype=float)
        self._derive()

    def _derive(self):
        """Derived fitted state (from characteristic_ and the params)."""

    def set_characteristic(self, characteristic, normalize=True):
        """Replace the characteristic signals of a fitted estimator (e.g. with
        noisy ones, as in the paper's Figure 6) and recompute what derives from
        them. ``characteristic`` has shape ``(n_classes, n_channels,
        n_timepoints)`` in ``classes_`` order; with ``normalize`` (default)
        each channel is energy-normalized again (Eq. 4). Returns self."""
        check_is_fitted(self)
        chi = np.asarray(characteristic, dtype=float)
        expected = (len(self.classes_), self.n_channels_, self.n_timepoints_)
        if chi.shape != expected:
            raise ValueError(f"characteristic must have shape {expected}; got {chi.shape}")
        if not np.all(np.isfinite(chi)):
            raise ValueError("characteristic contains NaN or infinity")
        self._set_state(energy_normalize(chi, center=False) if normalize else chi)
        return self

    # -- prediction --------------------------------------------------------
    def _observed(self, X):
        check_is_fitted(self)
        X = validate_X(X, n_channels=self.n_channels_, n_timepoints=self.n_timepoints_)
        return energy_normalize(X, center=False)

    def decision_function(self, X):
        """Similarity to each class, shape ``(n_cases, n_classes)`` in
        ``classes_`` order; larger is more similar."""
        return self._scores(self._observed(X))

    def predict(self, X):
        """The class with the largest ``decision_function``."""
        scores = self.decision_function(X)  # checks fitted before classes_ is read
        return self.classes_[np.argmax(scores, axis=1)]

    # -- export ------------------------------------------------------------
    def to_arrays(self) -> dict:
        """Fitted state as numpy arrays / scalars (no pickle); the inverse of
        ``from_arrays(self.get_params(), arrays)``."""
        check_is_fitted(self)
        return {"classes": np.asarray(self.classes_).copy(),
                "characteristic": self.characteristic_.copy()}

    @classmethod
    def from_arrays(cls, params: dict, arrays: dict):
        """Rebuild a fitted estimator from ``get_params()`` and ``to_arrays()``."""
        require_arrays(arrays, ("classes", "characteristic"), cls)
        est = cls(**dict(params))
        est._check_params()
        chi = np.asarray(arrays["characteristic"], dtype=float)
        classes = np.asarray(arrays["classes"])
        if chi.ndim != 3 or classes.ndim != 1 or chi.shape[0] != len(classes):
            raise ValueError(f"{cls.__name__}.from_arrays: characteristic must be "
                             f"(n_classes, n_channels, n_timepoints) with one entry per "
                             f"class; got {chi.shape} for {len(classes)} classes")
        est.classes_ = classes.copy()
        est.n_channels_ = chi.shape[1]
        est.n_timepoints_ = chi.shape[2]
        est._restore(arrays)
        est._set_state(chi.copy())
        return est

    def _restore(self, arrays):
        """Subclass hook: fitted scalars that cannot be derived from params."""

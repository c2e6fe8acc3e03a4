"""The correlation classifiers (the paper's Eqs. 9-12, Tables 2-4): lag-0
cross-correlation, cross-correlation over time lags, and correlation less
auto-correlation. Common part (and the matrix orientation): `templates`.

Pure numpy + scikit-learn: no pydrake.
"""

from __future__ import annotations

import numbers

import numpy as np

from isac_drake.smc.classifiers.input_validation import as_scalar, require_arrays
from isac_drake.smc.classifiers.templates import TemplateClassifier

__all__ = ["Lag0Correlation", "MaxLagCorrelation", "CorrLessAutoCorrelation"]


class Lag0Correlation(TemplateClassifier):
    """Cross-correlation at time lag 0 (Eqs. 9-10).

    With S (observed) and chi^theta (characteristic) as N x K matrices whose
    rows are the energy-normalized channels,

        C(theta) = S chi^theta^T              (Eq. 9, N x N: C_ij = <S_i, chi_j>)
        E^theta  = trace(C(theta)) / N        (Eq. 10)

    i.e. the mean over channels of the correlation of each observed channel
    with its own characteristic channel. This is the consistent N x N form;
    Eq. 9 as printed (``chi S^T``) is K x K in the paper's K x N notation.
    ``decision_function`` returns E^theta; ``predict`` the argmax over theta.
    Every value lies in [-1, 1].
    """

    def __init__(self):
        pass

    def _scores(self, S):
        return np.einsum("nik,cik->nc", S, self.characteristic_) / self.n_channels_


class MaxLagCorrelation(TemplateClassifier):
    """Cross-correlation with non-zero time lags (the paper's Table 3).

    Each diagonal element C_ii of Eq. 9 is replaced by the largest
    cross-correlation of the (energy-normalized) observed channel S_i with the
    characteristic channel chi_i over lags l = -L..L,

        C_ii = max_l sum_k S_i[k + l] chi_i[k]      (no wrap-around: samples
                                                     outside 0..K-1 are zero)

    and the decision is their mean over the N channels, as Eq. 10. Both
    signals have unit energy, so each C_ii is in [-1, 1] (Cauchy-Schwarz); at
    l = 0 it is the lag-0 value, so with ``max_lag=0`` this equals
    ``Lag0Correlation``. A positive l matches an observation that lags the
    characteristic signal by l samples.

    Parameters
    ----------
    max_lag : int or float, default 0.1
        L. An int is a number of samples; a float in [0, 1] is a fraction of
        the episode length K (rounded). Clipped to K - 1. The resolved value
        is ``max_lag_`` after fit.
    """

    def __init__(self, max_lag=0.1):
        self.max_lag = max_lag

    def _check_params(self):
        m = self.max_lag
        if isinstance(m, (bool, np.bool_)) or not isinstance(m, numbers.Real):
            raise ValueError(f"max_lag must be an int (samples) or a float in [0, 1] "
                             f"(fraction of the episode); got {m!r}")
        if isinstance(m, numbers.Integral):
            if m < 0:
                raise ValueError(f"max_lag must be >= 0 samples; got {m}")
        elif not 0.0 <= float(m) <= 1.0:
            raise ValueError(f"a float max_lag is a fraction of the episode length and "
                             f"must be in [0, 1]; got {m!r}")

    def _resolve_max_lag(self, n_timepoints):
        m = self.max_lag
        lag = int(m) if isinstance(m, numbers.Integral) else int(round(float(m) * n_timepoints))
        return max(0, min(lag, n_timepoints - 1))

    def fit(self, X, y):
        super().fit(X, y)
        self.max_lag_ = self._resolve_max_lag(self.n_timepoints_)
        return self

    def _restore(self, arrays):
        require_arrays(arrays, ("max_lag",), type(self))
        self.max_lag_ = as_scalar(arrays["max_lag"], int)
        if not 0 <= self.max_lag_ < max(self.n_timepoints_, 1):
            raise ValueError(f"max_lag {self.max_lag_} out of range for "
                             f"{self.n_timepoints_} time points")

    def to_arrays(self) -> dict:
        out = super().to_arrays()
        out["max_lag"] = int(self.max_lag_)
        return out

    def lag_correlations(self, X):
        """Per-channel maxima C_ii, shape ``(n_cases, n_classes, n_channels)``."""
        S = self._observed(X)
        return self._channel_maxima(S)

    def _channel_maxima(self, S):
        chi = self.characteristic_
        K = self.n_timepoints_
        best = np.einsum("nik,cik->nci", S, chi)  # lag 0
        for lag in range(1, self.max_lag_ + 1):
            # observation delayed: S_i[k + lag] against chi_i[k]
            r = np.einsum("nik,cik->nci", S[:, :, lag:], chi[:, :, :K - lag])
            np.maximum(best, r, out=best)
            # observation ahead: S_i[k - lag] against chi_i[k]
            r = np.einsum("nik,cik->nci", S[:, :, :K - lag], chi[:, :, lag:])
            np.maximum(best, r, out=best)
        return best

    def _scores(self, S):
        return self._channel_maxima(S).mean(axis=2)


class CorrLessAutoCorrelation(TemplateClassifier):
    """Correlation less auto-correlation (Eqs. 11-12).

    Uses every element of the cross-correlation matrix C(theta) = S chi^T
    (Eq. 9, N x N), not only its diagonal, and compares it with the
    characteristic signals' auto-correlation matrix

        R(theta) = chi^theta chi^theta^T                      (Eq. 11, N x N)
        Q^theta  = sum_{i=1..N} sum_{j=1..N} |R_ij - C_ij|^2   (Eq. 12)

    Q is smallest for the category whose characteristic signal correlates with
    the observation most like it correlates with itself. The paper prints the
    sums of Eq. 12 as running to K; R and C are N x N, so they run to N.
    ``decision_function`` returns -Q (larger is better). ``autocorrelation_``
    holds R, shape ``(n_classes, N, N)``.
    """

    def __init__(self):
        pass

    def _derive(self):
        chi = self.characteristic_
        self.autocorrelation_ = np.einsum("cik,cjk->cij", chi, chi)

    def cross_correlation(self, X):
        """C(theta) of Eq. 9 for each case and class: ``(n, n_classes, N, N)``."""
        return np.einsum("nik,cjk->ncij", self._observed(X), self.characteristic_)

    def _scores(self, S):
        C = np.einsum("nik,cjk->ncij", S, self.characteristic_)
        D = C - self.autocorrelation_[None]
        return -np.einsum("ncij,ncij->nc", D, D)

"""Category estimation (section 4 of the paper): five scikit-learn classifiers
that compare an observed episode with per-category characteristic signals.

Pure numpy/scipy + scikit-learn: this module never imports pydrake.

Data layout
-----------
``X`` has shape ``(n_cases, n_channels, n_timepoints)`` = ``(n, N, K)``: one
episode per case, already duration-normalized (every case of an episode has
the same K samples). Labels ``y`` are any sortable hashable class labels
(ours: the wrist roll in degrees, 0, 10, -10); ``classes_`` is
``np.unique(y)`` and every ``decision_function`` column follows that order.
``decision_function`` always returns ``(n_cases, n_classes)``, also for two
classes (unlike scikit-learn's binary convention), and larger means "more like
this class": ``predict`` is the argmax (ties go to the first class).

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
The template methods (``Lag0Correlation``, ``MaxLagCorrelation``,
``CorrLessAutoCorrelation``, ``SvdSubspace``) fit, per class theta,

    chi_j^theta = (1/R) sum_r S_j^theta(r)          (Eq. 3, time-wise mean)
    chi_j^theta <- chi_j^theta / ||chi_j^theta||     (Eq. 4, energy (L2) norm)

stacked as ``characteristic_[c] = [chi_1; ...; chi_N]`` (Eq. 5), shape
``(n_classes, N, K)``. A channel with zero energy stays zero. An observed
episode is amplitude-normalized the same way, channel by channel, before it
is compared (section 4: "resampled and amplitude normalized"), so every
template method is invariant to a positive scaling of any observed channel.

Export without pickle
---------------------
Every estimator has ``to_arrays()`` (fitted state as a flat dict of numpy
arrays and Python scalars, e.g. for HDF5 datasets/attributes) and the
classmethod ``from_arrays(params, arrays)``, where ``params`` is
``get_params()``; the rebuilt estimator gives bit-identical decisions::

    arrays = model.to_arrays(); params = model.get_params()
    same = type(model).from_arrays(params, arrays)
"""

from __future__ import annotations

import numbers

import numpy as np
from scipy.special import expit
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.neural_network import MLPClassifier as _SkMLPClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, column_or_1d

__all__ = [
    "METHODS",
    "CorrLessAutoCorrelation",
    "Lag0Correlation",
    "MaxLagCorrelation",
    "MlpClassifier",
    "SvdSubspace",
    "characteristic_signals",
    "energy_normalize",
]


# --------------------------------------------------------------------------
# helpers


def energy_normalize(a) -> np.ndarray:
    """Each signal along the last axis divided by its energy (L2) norm
    (Eq. 4); an all-zero signal stays zero.

    The norm is taken after scaling by the largest magnitude, so neither tiny
    nor huge amplitudes underflow/overflow, and ``energy_normalize(s * a)``
    equals ``energy_normalize(a)`` for any s > 0 up to rounding."""
    a = np.asarray(a, dtype=float)
    if a.shape[-1] == 0:
        return a.copy()
    peak = np.max(np.abs(a), axis=-1, keepdims=True)
    safe_peak = np.where(peak > 0, peak, 1.0)
    scaled = a / safe_peak
    norm = np.sqrt(np.sum(scaled * scaled, axis=-1, keepdims=True))
    return np.where(peak > 0, scaled / np.where(norm > 0, norm, 1.0), 0.0)


def characteristic_signals(X, y_index, n_classes: int) -> np.ndarray:
    """Eqs. 3-5: per class c the time-wise mean of the cases with
    ``y_index == c``, each channel then energy-normalized.
    Returns ``(n_classes, n_channels, n_timepoints)``."""
    X = np.asarray(X, dtype=float)
    chi = np.stack([X[y_index == c].mean(axis=0) for c in range(n_classes)])
    return energy_normalize(chi)


def _validate_X(X, *, n_channels=None, n_timepoints=None, what="X") -> np.ndarray:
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


def _validate_Xy(X, y):
    X = _validate_X(X)
    y = column_or_1d(np.asarray(y), warn=True)
    if len(y) != X.shape[0]:
        raise ValueError(f"X has {X.shape[0]} cases but y has {len(y)} labels")
    check_classification_targets(y)
    classes, y_index = np.unique(y, return_inverse=True)
    if len(classes) < 2:
        raise ValueError(f"need at least 2 classes to classify; y has only class "
                         f"{classes[0]!r}")
    return X, classes, y_index.reshape(-1)


def _scalar(value, kind):
    """A Python scalar from a value that may have come back from a file as a
    0-d array or numpy scalar."""
    return kind(np.asarray(value).item())


def _require(arrays, keys, cls):
    missing = [k for k in keys if k not in arrays]
    if missing:
        raise ValueError(f"{cls.__name__}.from_arrays: missing array(s) {missing}")


# --------------------------------------------------------------------------
# template methods


class _TemplateClassifier(ClassifierMixin, BaseEstimator):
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
        X, classes, y_index = _validate_Xy(X, y)
        self.classes_ = classes
        self.n_channels_ = X.shape[1]
        self.n_timepoints_ = X.shape[2]
        self._set_state(characteristic_signals(X, y_index, len(classes)))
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
        self._set_state(energy_normalize(chi) if normalize else chi)
        return self

    # -- prediction --------------------------------------------------------
    def _observed(self, X):
        check_is_fitted(self)
        X = _validate_X(X, n_channels=self.n_channels_, n_timepoints=self.n_timepoints_)
        return energy_normalize(X)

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
        _require(arrays, ("classes", "characteristic"), cls)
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


class Lag0Correlation(_TemplateClassifier):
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


class MaxLagCorrelation(_TemplateClassifier):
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
        _require(arrays, ("max_lag",), type(self))
        self.max_lag_ = _scalar(arrays["max_lag"], int)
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


class CorrLessAutoCorrelation(_TemplateClassifier):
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


class SvdSubspace(_TemplateClassifier):
    """Projection onto each category's characteristic subspace (Eq. 13).

    The N characteristic channels of class theta span a subspace of R^K of
    dimension <= N. The SVD chi^theta = U Sigma V^T (chi as N x K) gives an
    orthonormal basis of it: the rows v_1..v_r of V^T whose singular values
    exceed ``tol`` times the largest (at most ``rank`` of them). Each
    energy-normalized observed channel S_i is projected onto that basis,

        W_theta(i, j) = <S_i, v_j>              (W = S V_r^T, N x r)
        Psi_theta     = sum_i sum_j W_theta(i, j)^2      (Eq. 13)

    Psi_theta is the observed energy that lies in the subspace (the paper does
    not spell W out; this is its Figure 4). ``decision_function`` returns
    Psi_theta / N, the mean fraction of each channel's energy inside the
    subspace, in [0, 1].

    Fitted ``basis_`` has shape ``(n_classes, min(N, K), K)`` with unused rows
    zero (so the projections of a rank-deficient class are simply fewer);
    ``ranks_`` and ``singular_values_`` hold r and Sigma per class.

    Parameters
    ----------
    rank : int or None, default None
        Keep at most this many basis vectors per class (the largest singular
        values); None keeps all above the tolerance.
    tol : float, default 1e-10
        Relative singular value tolerance: v_j is kept if
        sigma_j > tol * sigma_max.
    """

    def __init__(self, rank=None, tol=1e-10):
        self.rank = rank
        self.tol = tol

    def _check_params(self):
        r = self.rank
        if r is not None and (isinstance(r, (bool, np.bool_))
                              or not isinstance(r, numbers.Integral) or r < 1):
            raise ValueError(f"rank must be None or an int >= 1; got {r!r}")
        t = self.tol
        if (isinstance(t, (bool, np.bool_)) or not isinstance(t, numbers.Real)
                or not np.isfinite(t) or t < 0):
            raise ValueError(f"tol must be a finite float >= 0; got {t!r}")

    def _derive(self):
        chi = self.characteristic_
        n_classes, N, K = chi.shape
        m = min(N, K)
        basis = np.zeros((n_classes, m, K))
        sv = np.zeros((n_classes, m))
        ranks = np.zeros(n_classes, dtype=int)
        for c in range(n_classes):
            _, s, vt = np.linalg.svd(chi[c], full_matrices=False)
            sv[c] = s
            r = int(np.sum(s > self.tol * s[0])) if s[0] > 0 else 0
            if self.rank is not None:
                r = min(r, int(self.rank))
            basis[c, :r] = vt[:r]
            ranks[c] = r
        self.basis_ = basis
        self.singular_values_ = sv
        self.ranks_ = ranks

    def projections(self, X):
        """W_theta of Eq. 13 per case and class: ``(n, n_classes, N, min(N, K))``
        (columns beyond ``ranks_[c]`` are zero)."""
        return np.einsum("nik,cjk->ncij", self._observed(X), self.basis_)

    def _scores(self, S):
        W = np.einsum("nik,cjk->ncij", S, self.basis_)
        return np.einsum("ncij,ncij->nc", W, W) / self.n_channels_


# --------------------------------------------------------------------------
# neural network


def _hidden_activation(name, a):
    """In place, as scikit-learn's MLP does (sklearn.neural_network._base)."""
    if name == "relu":
        np.maximum(a, 0, out=a)
    elif name == "tanh":
        np.tanh(a, out=a)
    elif name == "logistic":
        expit(a, out=a)
    elif name != "identity":
        raise ValueError(f"unknown activation {name!r}")


class MlpClassifier(ClassifierMixin, BaseEstimator):
    """Multi-layer perceptron trained by back-propagation (the paper's Table 6).

    Each case is energy-normalized per channel (Eq. 4, as the observed
    signals of the template methods), flattened to N * K features,
    standardized, and fed to ``sklearn.neural_network.MLPClassifier`` (a
    ``Pipeline(StandardScaler, MLPClassifier)``, kept as ``pipeline_`` on an
    estimator fitted in this process). The paper's network maps the signals to
    the categories by partitioning the signal space (its Figure 5).

    Prediction runs a numpy forward pass over the fitted arrays (``scaler_mean_``,
    ``scaler_scale_``, ``coefs_``, ``intercepts_``, the same operations as
    scikit-learn's), so an estimator rebuilt by ``from_arrays`` predicts
    bit-identically and needs no scikit-learn private state.
    ``decision_function`` is ``predict_proba``: class probabilities
    ``(n_cases, n_classes)`` in ``classes_`` order. Deterministic for an int
    ``random_state``.

    Parameters (passed to MLPClassifier)
    ------------------------------------
    hidden_layer_sizes : tuple of int, default (32,)
    activation : {"relu", "tanh", "logistic", "identity"}, default "relu"
    solver : {"lbfgs", "adam", "sgd"}, default "lbfgs" (the best choice for
        the few dozen training trials of a grasp experiment; every solver
        uses back-propagated gradients)
    alpha : float, default 1e-3 (L2 penalty)
    max_iter : int, default 2000
    random_state : int, RandomState or None, default 0
    """

    def __init__(self, hidden_layer_sizes=(32,), activation="relu", solver="lbfgs",
                 alpha=1e-3, max_iter=2000, random_state=0):
        self.hidden_layer_sizes = hidden_layer_sizes
        self.activation = activation
        self.solver = solver
        self.alpha = alpha
        self.max_iter = max_iter
        self.random_state = random_state

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.input_tags.two_d_array = False
        tags.input_tags.three_d_array = True
        return tags

    @staticmethod
    def _features(X):
        X = energy_normalize(X)
        return X.reshape(X.shape[0], -1)

    def fit(self, X, y):
        """Back-propagation training on the normalized, flattened cases."""
        X, classes, y_index = _validate_Xy(X, y)
        mlp = _SkMLPClassifier(hidden_layer_sizes=self.hidden_layer_sizes,
                               activation=self.activation, solver=self.solver,
                               alpha=self.alpha, max_iter=self.max_iter,
                               random_state=self.random_state)
        pipeline = Pipeline([("scale", StandardScaler()), ("mlp", mlp)])
        # Train on class indices 0..C-1 so the network's outputs are in
        # classes_ order whatever the label type.
        pipeline.fit(self._features(X), y_index)
        self.pipeline_ = pipeline
        self.classes_ = classes
        self.n_channels_ = X.shape[1]
        self.n_timepoints_ = X.shape[2]
        scaler = pipeline.named_steps["scale"]
        self.scaler_mean_ = np.array(scaler.mean_, dtype=float)
        self.scaler_scale_ = np.array(scaler.scale_, dtype=float)
        self.coefs_ = [np.array(w, dtype=float) for w in mlp.coefs_]
        self.intercepts_ = [np.array(b, dtype=float) for b in mlp.intercepts_]
        self.n_iter_ = int(mlp.n_iter_)
        return self

    def _forward(self, X):
        check_is_fitted(self)
        X = _validate_X(X, n_channels=self.n_channels_, n_timepoints=self.n_timepoints_)
        a = self._features(X)
        a -= self.scaler_mean_
        a /= self.scaler_scale_
        last = len(self.coefs_) - 1
        for i, (w, b) in enumerate(zip(self.coefs_, self.intercepts_)):
            a = a @ w
            a += b
            if i != last:
                _hidden_activation(self.activation, a)
        if a.shape[1] == 1:  # two classes: one logistic output, P(classes_[1])
            p = expit(a[:, 0])
            return np.column_stack([1.0 - p, p])
        a -= a.max(axis=1, keepdims=True)  # softmax
        np.exp(a, out=a)
        a /= a.sum(axis=1, keepdims=True)
        return a

    def predict_proba(self, X):
        """Class probabilities ``(n_cases, n_classes)`` in ``classes_`` order."""
        return self._forward(X)

    def predict_log_proba(self, X):
        with np.errstate(divide="ignore"):
            return np.log(self.predict_proba(X))

    def decision_function(self, X):
        """``predict_proba(X)``: ``(n_cases, n_classes)``, larger is more likely."""
        return self.predict_proba(X)

    def predict(self, X):
        proba = self.predict_proba(X)  # checks fitted before classes_ is read
        return self.classes_[np.argmax(proba, axis=1)]

    def to_arrays(self) -> dict:
        """Fitted state: classes, n_channels, n_timepoints, n_layers (weight
        matrices), scaler_mean, scaler_scale, coef_<i>, intercept_<i>."""
        check_is_fitted(self)
        out = {"classes": np.asarray(self.classes_).copy(),
               "n_channels": int(self.n_channels_),
               "n_timepoints": int(self.n_timepoints_),
               "n_layers": len(self.coefs_),
               "scaler_mean": self.scaler_mean_.copy(),
               "scaler_scale": self.scaler_scale_.copy()}
        for i, (w, b) in enumerate(zip(self.coefs_, self.intercepts_)):
            out[f"coef_{i}"] = w.copy()
            out[f"intercept_{i}"] = b.copy()
        return out

    @classmethod
    def from_arrays(cls, params: dict, arrays: dict):
        """Rebuild a fitted estimator from ``get_params()`` and ``to_arrays()``
        (``pipeline_`` is not rebuilt: it exists only after ``fit``)."""
        params = dict(params)
        h = params.get("hidden_layer_sizes")
        if isinstance(h, (list, np.ndarray)):  # e.g. after a JSON round trip
            params["hidden_layer_sizes"] = tuple(int(v) for v in np.ravel(h))
        _require(arrays, ("classes", "n_channels", "n_timepoints", "n_layers",
                          "scaler_mean", "scaler_scale"), cls)
        est = cls(**params)
        n_layers = _scalar(arrays["n_layers"], int)
        _require(arrays, [f"{k}_{i}" for i in range(n_layers) for k in ("coef", "intercept")],
                 cls)
        est.classes_ = np.asarray(arrays["classes"]).copy()
        est.n_channels_ = _scalar(arrays["n_channels"], int)
        est.n_timepoints_ = _scalar(arrays["n_timepoints"], int)
        est.scaler_mean_ = np.array(arrays["scaler_mean"], dtype=float)
        est.scaler_scale_ = np.array(arrays["scaler_scale"], dtype=float)
        est.coefs_ = [np.array(arrays[f"coef_{i}"], dtype=float) for i in range(n_layers)]
        est.intercepts_ = [np.array(arrays[f"intercept_{i}"], dtype=float)
                           for i in range(n_layers)]
        n_in = est.n_channels_ * est.n_timepoints_
        n_out = 1 if len(est.classes_) == 2 else len(est.classes_)
        shapes_ok = (est.scaler_mean_.shape == (n_in,) and est.scaler_scale_.shape == (n_in,)
                     and n_layers >= 1 and est.coefs_[0].shape[0] == n_in
                     and est.coefs_[-1].shape[1] == n_out
                     and all(w.shape[1] == b.shape[0] for w, b in zip(est.coefs_, est.intercepts_))
                     and all(a.shape[1] == b.shape[0]
                             for a, b in zip(est.coefs_[:-1], est.coefs_[1:])))
        if not shapes_ok:
            raise ValueError(f"{cls.__name__}.from_arrays: inconsistent array shapes")
        return est


METHODS = {
    "lag0": Lag0Correlation,
    "maxlag": MaxLagCorrelation,
    "corr_less_auto": CorrLessAutoCorrelation,
    "svd": SvdSubspace,
    "mlp": MlpClassifier,
}
"""The paper's five category estimators (Tables 2-6), by short name."""

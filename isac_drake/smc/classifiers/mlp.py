"""The neural-network classifier (the paper's Table 6): a multi-layer
perceptron trained by back-propagation, with a numpy forward pass so that a
model rebuilt from its arrays predicts bit-identically. Data layout and
conventions: `isac_drake.smc.classifiers.methods`.

Pure numpy/scipy + scikit-learn: no pydrake.
"""

from __future__ import annotations

import numpy as np
from scipy.special import expit
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.neural_network import MLPClassifier as _SkMLPClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.utils.validation import check_is_fitted

from isac_drake.smc.classifiers.input_validation import as_scalar, require_arrays, validate_X, validate_Xy
from isac_drake.smc.signals.normalization import energy_normalize

__all__ = ["MlpClassifier"]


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
                 *, alpha=1e-3, max_iter=2000, random_state=0):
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
        X = energy_normalize(X, center=False)
        return X.reshape(X.shape[0], -1)

    def fit(self, X, y):
        """Back-propagation training on the normalized, flattened cases."""
        X, classes, y_index = validate_Xy(X, y)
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
        X = validate_X(X, n_channels=self.n_channels_, n_timepoints=self.n_timepoints_)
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
        require_arrays(arrays, ("classes", "n_channels", "n_timepoints", "n_layers",
                          "scaler_mean", "scaler_scale"), cls)
        est = cls(**params)
        n_layers = as_scalar(arrays["n_layers"], int)
        require_arrays(arrays, [f"{k}_{i}" for i in range(n_layers) for k in ("coef", "intercept")],
                 cls)
        est.classes_ = np.asarray(arrays["classes"]).copy()
        est.n_channels_ = as_scalar(arrays["n_channels"], int)
        est.n_timepoints_ = as_scalar(arrays["n_timepoints"], int)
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

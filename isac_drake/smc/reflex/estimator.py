"""The reach's misalignment (roll, pitch, yaw) of an observed pre-grasp
episode, with a calibrated 90 % interval.

Every teleoperated trial is labelled with what its teaching set-up measures
(smc/reflex/labels.py: S1's hand at the pre-grasp pose relative to the pole
the set-up knows, upright or the jig's lean; never the operator's draws),
so a regression learns it from what the hand felt resting against the pole.

Features (`summarize`): per channel of `ESTIMATE_CHANNELS` (wrist force and
torque, the hand's position relative to the fixation target, the palm's two
proximity sensors: what contact and nearness show; not S1's orientation,
which knows the commanded wrist but not the pole's axis), the episode's
duration-normalized, smoothed samples in their units reduced to their mean
and their end (the hand at rest against the pole). A linear map of the whole
time series leaves the roll's sign right but its size off by 6 deg RMS
(leave-one-out on the 126 default teaching trials): the contact saturates
once the pole lands on the post tops, so the map is not linear. Measured out
of fold on those trials, the mean and end of each channel did better than
adding the start and spread (roll: median error 1.5 against 2.2 deg).

Model: per axis, scikit-learn's `GaussianProcessRegressor` (a scaled ARD RBF
kernel plus white noise, its hyperparameters fitted by marginal likelihood
on the training trials). Its predictive spread is local: small where the
taught reaches were alike, wide where they were not. The interval is
normalized conformal (cross-conformal, 5 folds): each training trial's
out-of-fold residual over its out-of-fold predictive spread, with the
kernel's hyperparameters fitted again inside each fold (fitted once on all
trials, a pure-noise axis scored a leave-one-out R^2 of 0.3 and -0.2 on
held-out data); the ceil(0.9 (n + 1))-th smallest of their absolute values,
times the spread at the observation. Mondrian (Vovk et al. 2005): the
quantile is taken within terciles of the estimate's size, as small and
large reaches err differently (on the default teaching trials the
normalized residual's 90th percentile was 1.3 inside the acceptance window
and 2.2 outside; a few rolled reaches felt aligned, 4 of 126 at more than
8 deg were estimated under 5 deg, and they widen the small estimates'
intervals). The same residuals give each axis's R^2 (`r2`) and RMS error.
The study reports the coverage on held-out trials.

An object with a symmetry about its axis (a square tube: 90 deg) has a yaw
label wrapped to it ([-45, 45)): +44 and -45 deg are nearly the same reach.
A regression on the wrapped angle would average them to 0, so the yaw is
fitted as sin(k yaw) and cos(k yaw), k = 360 / symmetry (two GPs), and
read back as atan2(sin, cos) / k; its spread by the delta method, its
residuals wrapped. Without a symmetry (the pole) the yaw is fitted as it is.

Valid on re-approaches: the features are the current episode's alone (what
the hand feels with its current orientation), not the history of
corrections; the residual drift of the tared F/T sensor over a longer trial
is the one history-dependent part, and the study reports the estimate's
error on re-approaches beside the first reach's.

Fitted with scikit-learn, kept and evaluated as plain arrays (the model file
has no pickle; a test checks the arrays predict what scikit-learn does).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_triangular
from sklearn.exceptions import ConvergenceWarning
from sklearn.model_selection import KFold
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

AXES = ("roll", "pitch", "yaw")
ESTIMATE_CHANNELS = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z",
                     "arm_x", "arm_y", "arm_z", "proximity_1", "proximity_2")
COVERAGE = 0.9  # the interval's nominal coverage
EDGE_SAMPLES = 3  # the episode's end: the mean of this many samples
FOLDS = 5  # the out-of-fold residuals' folds
BINS = 3  # Mondrian bins of the estimate's size for the interval (terciles)
MIN_PER_BIN = 20


def summarize(features) -> np.ndarray:
    """(n, 2 n_channels): per channel of (n, n_channels, K_p) episode
    features, their mean and their end (the mean of the last EDGE_SAMPLES)."""
    X = np.asarray(features, dtype=float)
    if X.ndim == 2:
        X = X[None]
    k = min(EDGE_SAMPLES, X.shape[-1])
    return np.concatenate([X.mean(-1), X[..., -k:].mean(-1)], axis=1)


def conformal_half_width(abs_residuals, coverage: float = COVERAGE) -> float:
    """The ceil(coverage (n + 1))-th smallest of n absolute residuals (the
    largest when n is too small for that rank)."""
    r = np.sort(np.asarray(abs_residuals, dtype=float))
    k = min(len(r), int(np.ceil(coverage * (len(r) + 1))))
    return float(r[k - 1])


_ARRAYS = ("x_mean", "x_scale", "X_train", "constant", "length_scale", "noise", "alpha",
           "cholesky", "y_mean", "y_std", "z_edges", "z_quantile", "cv_residuals_deg",
           "cv_spread_deg", "r2", "y_rms_deg", "range_deg", "angles_deg")
# constant ... y_std hold one row per fitted output: AXES', or with a
# symmetry roll, pitch, sin(k yaw), cos(k yaw) (`rows`).


@dataclass(frozen=True)
class MisalignmentEstimator:
    """Per axis j of AXES, a GP on standardized summaries Z = (summarize(f) -
    x_mean) / x_scale of the training trials X_train (n, F): kernel
    constant[j] exp(-|(z - z') / length_scale[j]|^2 / 2) + noise[j];
    alpha[j] = K^-1 y and cholesky[j] = chol(K) on y normalized by y_mean[j],
    y_std[j]. z_quantile[j, b]: the conformal quantile of |out-of-fold
    residual| / its spread over the trials whose out-of-fold |estimate| falls
    in bin b of z_edges[j] (Mondrian conformal: the estimate's own size
    picks the bin at prediction); cv_residuals_deg, cv_spread_deg: (n, 3) the
    out-of-fold residuals (estimate - truth) and spreads of FOLDS-fold
    cross-validation (each trial estimated by the fit on the other folds);
    r2: (3,) out-of-fold R^2; range_deg: (3, 2) the training trials' span.
    symmetry_deg: the object's symmetry about its axis (0: none): with one,
    the GP rows are roll, pitch, sin(k yaw), cos(k yaw) (module docstring).
    """

    x_mean: np.ndarray
    x_scale: np.ndarray
    X_train: np.ndarray
    constant: np.ndarray
    length_scale: np.ndarray
    noise: np.ndarray
    alpha: np.ndarray
    cholesky: np.ndarray
    y_mean: np.ndarray
    y_std: np.ndarray
    z_edges: np.ndarray
    z_quantile: np.ndarray
    cv_residuals_deg: np.ndarray
    cv_spread_deg: np.ndarray
    r2: np.ndarray
    y_rms_deg: np.ndarray
    range_deg: np.ndarray
    angles_deg: np.ndarray
    coverage: float = COVERAGE
    symmetry_deg: float = 0.0

    @property
    def n_trials(self) -> int:
        return int(self.X_train.shape[0])

    @property
    def cv_rms_deg(self) -> np.ndarray:
        """(3,) the RMS of the cross-validation residuals [deg]."""
        return np.sqrt(np.mean(self.cv_residuals_deg**2, axis=0))

    @property
    def informative(self) -> np.ndarray:
        """(3,) bool: correcting by the estimate leaves less than it removes
        (the out-of-fold residuals' RMS below the errors' own about 0)."""
        return self.cv_rms_deg < self.y_rms_deg


    def predict(self, features) -> tuple[np.ndarray, np.ndarray]:
        """(estimate, spread), each (n, 3) [deg], of (n, n_channels, K_p)
        episode features (ESTIMATE_CHANNELS); spread: the predictive
        standard deviation."""
        Z = (summarize(features) - self.x_mean) / self.x_scale
        R = len(self.constant)
        est, spread = np.empty((len(Z), R)), np.empty((len(Z), R))
        for j in range(R):
            A, B = Z / self.length_scale[j], self.X_train / self.length_scale[j]
            d2 = (A**2).sum(1)[:, None] + (B**2).sum(1)[None] - 2.0 * A @ B.T
            k = self.constant[j] * np.exp(-0.5 * np.maximum(d2, 0.0))
            v = solve_triangular(self.cholesky[j], k.T, lower=True)
            var = np.maximum(self.constant[j] + self.noise[j] - (v**2).sum(0), 1e-12)
            est[:, j] = self.y_mean[j] + self.y_std[j] * (k @ self.alpha[j])
            spread[:, j] = self.y_std[j] * np.sqrt(var)
        return as_angles(est, spread, self.symmetry_deg)

    def __call__(self, features) -> tuple[np.ndarray, np.ndarray]:
        """(estimate, half-width of its interval), each (3,) [deg], of one
        episode's features (n_channels, K_p) or (1, n_channels, K_p)."""
        est, spread = self.predict(features)
        return est[0], self.half_widths(est, spread)[0]

    def half_widths(self, estimate, spread) -> np.ndarray:
        """(n, 3) the intervals' half-widths [deg] at (n, 3) estimates and
        their predictive spreads."""
        E, S = np.atleast_2d(estimate), np.atleast_2d(spread)
        z = np.empty_like(S)
        for j in range(len(AXES)):
            z[:, j] = self.z_quantile[j][np.searchsorted(self.z_edges[j], np.abs(E[:, j]))]
        return z * S

    def training_half_widths(self) -> np.ndarray:
        """(n, 3) the training trials' out-of-fold half-widths [deg]."""
        return self.half_widths(self.angles_deg + self.cv_residuals_deg, self.cv_spread_deg)

    def to_arrays(self) -> dict:
        return {k: np.asarray(getattr(self, k), dtype=float) for k in _ARRAYS} | {
            "coverage": float(self.coverage), "symmetry_deg": float(self.symmetry_deg)}

    @classmethod
    def from_arrays(cls, arrays: dict) -> MisalignmentEstimator:
        missing = [k for k in _ARRAYS if k not in arrays]
        if missing:
            raise KeyError(f"misalignment estimator arrays lack {', '.join(missing)}")
        return cls(**{k: np.asarray(arrays[k], dtype=float) for k in _ARRAYS},
                   coverage=float(arrays.get("coverage", COVERAGE)),
                   symmetry_deg=float(arrays.get("symmetry_deg", 0.0)))


def rows(angles_deg, symmetry_deg: float) -> np.ndarray:
    """(n, R) what the GPs fit of (n, 3) labels: roll, pitch, yaw; with a
    symmetry, roll, pitch, sin(k yaw), cos(k yaw), k = 360 / symmetry."""
    Y = np.asarray(angles_deg, dtype=float)
    if not symmetry_deg:
        return Y
    a = np.radians(Y[:, 2]) * (360.0 / symmetry_deg)
    return np.column_stack([Y[:, :2], np.sin(a), np.cos(a)])


def as_angles(est, spread, symmetry_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """(estimate, spread), each (n, 3) [deg], of the GP rows' (n, R) means
    and spreads (`rows`): the yaw atan2(sin, cos) / k, wrapped to the
    symmetry, its spread by the delta method (wide where sin and cos are
    both near 0: the rows then say no turn)."""
    if not symmetry_deg:
        return est, spread
    k = 360.0 / symmetry_deg
    s, c, ss, sc = est[:, 2], est[:, 3], spread[:, 2], spread[:, 3]
    r2 = np.maximum(s**2 + c**2, 1e-12)
    yaw = np.degrees(np.arctan2(s, c)) / k
    yaw_sd = np.degrees(np.sqrt(c**2 * ss**2 + s**2 * sc**2) / r2) / k
    return (np.column_stack([est[:, :2], wrap(yaw, symmetry_deg)]),
            np.column_stack([spread[:, :2], yaw_sd]))


def wrap(yaw_deg, symmetry_deg: float):
    """yaw wrapped to [-symmetry/2, symmetry/2) (symmetry 0: as it is)."""
    if not symmetry_deg:
        return yaw_deg
    return (np.asarray(yaw_deg, dtype=float) + symmetry_deg / 2) % symmetry_deg - symmetry_deg / 2


def fit_axis(Z, y) -> GaussianProcessRegressor:
    """One axis's GP on standardized summaries Z (n, F): a scaled ARD RBF
    kernel plus white noise, hyperparameters by marginal likelihood."""
    kernel = (ConstantKernel(1.0, (1e-3, 1e3)) * RBF(np.full(Z.shape[1], 5.0), (1e-2, 1e4))
              + WhiteKernel(0.1, (1e-5, 1e1)))
    with warnings.catch_warnings():  # a length scale at its bound: that feature is unused
        warnings.simplefilter("ignore", ConvergenceWarning)
        return GaussianProcessRegressor(kernel, normalize_y=True).fit(Z, y)


def nearest_category(estimates_deg, categories) -> np.ndarray:
    """The category nearest each roll estimate (ties: the smaller roll)."""
    c = np.sort(np.asarray(categories, dtype=float))
    E = np.asarray(estimates_deg, dtype=float)
    return c[np.argmin(np.abs(E[:, None] - c[None]) + 1e-9 * np.abs(c)[None], axis=1)]


def roll_estimates(train_features, train_rolls, test_features) -> np.ndarray:
    """The roll estimates [deg] of `test_features` by the estimator's model
    fitted on the training episodes alone (no interval: the tables' verdict)."""
    S, St = summarize(train_features), summarize(test_features)
    mean, scale = S.mean(axis=0), S.std(axis=0)
    scale[scale < 1e-12] = 1.0
    return fit_axis((S - mean) / scale, np.asarray(train_rolls, dtype=float)).predict(
        (St - mean) / scale)


def _mondrian(size, z, coverage: float) -> tuple[np.ndarray, np.ndarray]:
    """(edges (BINS - 1,), quantiles (BINS,)): the conformal quantile of z in
    each of BINS bins of `size` (its quantiles), each with at least
    MIN_PER_BIN trials (fewer trials: fewer bins)."""
    bins = max(1, min(BINS, len(z) // MIN_PER_BIN))
    edges = np.quantile(size, np.arange(1, bins) / bins) if bins > 1 else np.zeros(0)
    which = np.searchsorted(edges, size)
    pooled = conformal_half_width(z, coverage)
    q = [conformal_half_width(z[which == b], coverage) if np.any(which == b) else pooled
         for b in range(bins)]
    # A fixed-size record: the last bin repeated (its edges at infinity).
    q += [q[-1]] * (BINS - bins)
    edges = np.concatenate([edges, np.full(BINS - bins, np.inf)])
    return edges, np.array(q)


def fit_misalignment(features, angles_deg, *, coverage: float = COVERAGE,
                     symmetry_deg: float = 0.0) -> MisalignmentEstimator:
    """Fits the estimator: `features` (n, len(ESTIMATE_CHANNELS), K_p),
    `angles_deg` (n, 3) the trials' labelled roll, pitch and yaw [deg]
    (smc/reflex/labels.py); symmetry_deg: the object's about its axis (0:
    none), the labels' yaw wrapped to it."""
    S = summarize(features)
    Y = np.asarray(angles_deg, dtype=float)
    if Y.ndim != 2 or S.shape[0] != Y.shape[0] or S.shape[0] < 5 or Y.shape[1] != len(AXES):
        raise ValueError(f"need at least 5 trials with a roll, pitch and yaw each, got "
                         f"{S.shape[0]} feature rows and angles of shape {Y.shape}")
    if not np.all(np.isfinite(S)) or not np.all(np.isfinite(Y)):
        raise ValueError("the misalignment estimator's features and angles must be finite")
    x_mean, x_scale = S.mean(axis=0), S.std(axis=0)
    x_scale[x_scale < 1e-12] = 1.0  # a constant feature: no information, no division by 0
    Z = (S - x_mean) / x_scale
    parts, cv_mu, cv_sd = _fit_rows(Z, rows(Y, symmetry_deg))
    cv_est, cv_spread = as_angles(cv_mu, cv_sd, symmetry_deg)
    cv_res = cv_est - Y
    if symmetry_deg:
        cv_res[:, 2] = wrap(cv_res[:, 2], symmetry_deg)
    r2 = np.zeros(3)
    edges_q = []
    for j in range(len(AXES)):
        var = Y[:, j].var()
        r2[j] = 1.0 - np.mean(cv_res[:, j]**2) / var if var > 0 else 0.0
        edges_q.append(_mondrian(np.abs(cv_res[:, j] + Y[:, j]),
                                 np.abs(cv_res[:, j]) / cv_spread[:, j], coverage))
    return MisalignmentEstimator(
        x_mean=x_mean, x_scale=x_scale, X_train=Z,
        **{k: np.array(v, dtype=float) for k, v in parts.items()},
        z_edges=np.array([e for e, _ in edges_q]), z_quantile=np.array([q for _, q in edges_q]),
        cv_residuals_deg=cv_res, cv_spread_deg=cv_spread, r2=r2,
        y_rms_deg=np.sqrt(np.mean(Y**2, axis=0)),
        range_deg=np.column_stack([Y.min(axis=0), Y.max(axis=0)]), angles_deg=Y.copy(),
        coverage=coverage, symmetry_deg=float(symmetry_deg))


def _fit_rows(Z, Y) -> tuple[dict, np.ndarray, np.ndarray]:
    """Each column of Y (n, R) fitted by its own GP on Z (n, F): (the GPs'
    arrays by name, each a list of R rows; the out-of-fold means and
    spreads (n, R), FOLDS folds, the hyperparameters fitted again in each
    fold from the same start: fitted on all trials, or started from that
    fit, the left-out trials' residuals are optimistic)."""
    n, F = Z.shape
    parts = {k: [] for k in ("constant", "length_scale", "noise", "alpha", "cholesky",
                             "y_mean", "y_std")}
    cv_mu, cv_sd = np.zeros((n, Y.shape[1])), np.zeros((n, Y.shape[1]))
    for j in range(Y.shape[1]):
        gp = fit_axis(Z, Y[:, j])
        k = gp.kernel_
        for train, test in KFold(FOLDS, shuffle=True, random_state=0).split(Z):
            fold = fit_axis(Z[train], Y[train, j])
            mu, sd = fold.predict(Z[test], return_std=True)
            cv_mu[test, j] = mu
            cv_sd[test, j] = np.maximum(sd, 1e-9)
        parts["constant"].append(k.k1.k1.constant_value)
        parts["length_scale"].append(np.broadcast_to(k.k1.k2.length_scale, (F,)))
        parts["noise"].append(k.k2.noise_level)
        parts["alpha"].append(gp.alpha_.ravel())
        parts["cholesky"].append(gp.L_)
        parts["y_mean"].append(float(gp._y_train_mean))
        parts["y_std"].append(float(gp._y_train_std))
    return parts, cv_mu, cv_sd

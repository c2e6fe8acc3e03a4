"""Today's time-series classifiers beside the paper's: MiniRocket and 1-NN
DTW from `aeon` (the optional extra `isac_drake[peers]`), evaluated on the
very splits and per-split features of Tables 2-6.

* MiniRocket (Dempster, Schmidt and Webb, KDD 2021): 10,000 random
  convolution kernels, their proportion-of-positive-values features, a
  ridge classifier (`aeon`'s `MiniRocketClassifier`), with a fixed
  random_state so a seed gives the same result.
* 1-NN DTW: the nearest training trial under dynamic time warping, full
  window, multivariate as dependent DTW (`aeon`'s
  `KNeighborsTimeSeriesClassifier(distance="dtw", n_neighbors=1)`), the
  long-standing baseline of time-series classification benchmarks.

Both see what the paper's methods see: each split's `SplitFeatures` X
(resampled to the split's K_p, smoothed, standardized) restricted to a
signal set's columns, fitted on its training trials, scored on its test
trials, with the interval of `intervals.resplit_interval`. Fit and predict
are timed per split with `time.perf_counter`, after one untimed fit and
predict per cell (numba compiles, or loads its cache, on first use).

aeon is imported only inside the functions: without it this module
imports, and `unavailable_reason` says why the peers cannot run. Pure
numpy: no pydrake.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import metadata

import numpy as np

from isac_drake.smc.intervals import resplit_interval

__all__ = ["NOT_INSTALLED", "PEERS", "PeerCell", "available", "library_version", "make_peer",
           "peer_table", "unavailable_reason"]

NOT_INSTALLED = "aeon not installed: pip install 'isac_drake[peers]'"
PEERS = {"minirocket": "MiniRocket", "dtw_1nn": "1-NN DTW"}
"""Peer key -> its name in the report."""
MIN_LENGTH = {"minirocket": 9}  # MiniRocket's kernels span 9 samples
MINIROCKET_KERNELS = 10_000  # aeon's default, the paper's (Dempster et al.)


def unavailable_reason() -> str | None:
    """None if aeon imports; else one line saying why the peers cannot run."""
    try:
        import aeon  # noqa: F401
        from aeon.classification.convolution_based import MiniRocketClassifier  # noqa: F401
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.split(".")[0] == "aeon":
            return NOT_INSTALLED
        return f"aeon unusable: {exc} (pip install 'isac_drake[peers]')"
    except ImportError as exc:  # e.g. numba refusing this numpy
        return f"aeon unusable: {exc}"
    return None


def available() -> bool:
    """Whether the peers can run (aeon imports)."""
    return unavailable_reason() is None


def library_version() -> str:
    """E.g. 'aeon 1.6.0'."""
    return f"aeon {metadata.version('aeon')}"


def make_peer(key: str, *, seed: int = 0):
    """A fresh, unfitted aeon classifier for peer `key` (`PEERS`)."""
    if key == "minirocket":
        from aeon.classification.convolution_based import MiniRocketClassifier

        return MiniRocketClassifier(n_kernels=MINIROCKET_KERNELS, random_state=seed, n_jobs=1)
    if key == "dtw_1nn":
        from aeon.classification.distance_based import KNeighborsTimeSeriesClassifier

        return KNeighborsTimeSeriesClassifier(distance="dtw", n_neighbors=1, n_jobs=1)
    raise ValueError(f"unknown peer {key!r}; the peers are {', '.join(PEERS)}")


def peer_params(key: str) -> dict:
    """What the report states about peer `key`'s settings."""
    return {"minirocket": {"n_kernels": MINIROCKET_KERNELS, "estimator": "RidgeClassifierCV",
                           "random_state": "the evaluation seed"},
            "dtw_1nn": {"distance": "dtw (dependent, full window)", "n_neighbors": 1}}[key]


@dataclass
class PeerCell:
    """One peer on one signal set over the splits: `evaluation.TableCell`'s
    fields plus the mean wall time of a split's fit and predict [s]; or
    `skipped` (why it did not run)."""

    mean: float | None = None
    ci95: list[float] | None = None
    n_splits: int = 0
    confusion: list[list[int]] = field(default_factory=list)
    interval: str = ""
    accuracies: list[float] = field(default_factory=list)
    fit_s: float | None = None
    predict_s: float | None = None
    warm_up_s: float = 0.0  # the untimed first fit and predict
    skipped: str = ""

    def as_dict(self) -> dict:
        d = {"mean": self.mean, "ci95": self.ci95, "interval": self.interval,
             "n_splits": self.n_splits, "confusion": self.confusion,
             "split_accuracies": self.accuracies, "fit_s": self.fit_s,
             "predict_s": self.predict_s, "warm_up_s": round(self.warm_up_s, 3)}
        return d | ({"skipped": self.skipped} if self.skipped else {})


def peer_table(features: Sequence, y, *, splits, signal_sets, seed: int = 0,
               peers: Sequence[str] = tuple(PEERS)) -> dict:
    """tables[peer][set] = PeerCell over `splits`, on `features` (a
    `split_features.SplitFeatures` per split, as `evaluation.accuracy_table`
    takes). Runs in this process, one split after the other, so the times
    are one core's and not shared with another cell. Needs aeon."""
    if len(features) != len(splits):
        raise ValueError(f"{len(features)} split features for {len(splits)} splits")
    y = np.asarray(y)
    out = {}
    with warnings.catch_warnings():
        _quiet_numba()
        for key in peers:
            out[key] = {s: _peer_cell(key, [(f.X, f.columns(s)) for f in features], y,
                                      splits=splits, seed=seed)
                        for s in signal_sets}
    return out


def _quiet_numba() -> None:
    """numba's compile-time type-safety notes (aeon's DTW) are not ours to act on."""
    try:
        from numba.core.errors import NumbaWarning
    except ImportError:
        return
    warnings.simplefilter("ignore", NumbaWarning)


def _peer_cell(key: str, views, y, *, splits, seed: int) -> PeerCell:
    """views: per split, (X, the set's columns)."""
    short = min(X.shape[-1] for X, _ in views)
    if short < MIN_LENGTH.get(key, 1):
        return PeerCell(skipped=f"episodes of {short} samples: {PEERS[key]} needs at least "
                                f"{MIN_LENGTH[key]}")
    classes = np.unique(y)
    (X0, cols0), first = views[0], splits[0]
    warm_up = _timed_run(key, X0[:, cols0], y, first, seed=seed)
    accs, fits, predicts = [], [], []
    confusion = np.zeros((len(classes), len(classes)), dtype=int)
    for (X, cols), split in zip(views, splits):
        pred, fit_s, predict_s = _timed_run(key, X[:, cols], y, split, seed=seed)
        truth = y[split.test]
        accs.append(float(np.mean(pred == truth)))
        np.add.at(confusion, (np.searchsorted(classes, truth), np.searchsorted(classes, pred)), 1)
        fits.append(fit_s)
        predicts.append(predict_s)
    mean, ci, how = resplit_interval(accs, n_train=len(first.train), n_test=len(first.test))
    return PeerCell(mean, ci, len(splits), confusion.tolist(), how, accs,
                    fit_s=float(np.mean(fits)), predict_s=float(np.mean(predicts)),
                    warm_up_s=warm_up[1] + warm_up[2])


def _timed_run(key: str, X, y, split, *, seed: int):
    """(predictions on split.test, fit seconds, predict seconds)."""
    model = make_peer(key, seed=seed)
    t0 = time.perf_counter()
    model.fit(X[split.train], y[split.train])
    t1 = time.perf_counter()
    pred = np.asarray(model.predict(X[split.test]))
    t2 = time.perf_counter()
    return pred, t1 - t0, t2 - t1

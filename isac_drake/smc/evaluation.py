"""The paper's evaluation: Tables 2-6 (accuracy per method and signal set),
Figure 6 (noise) and Figure 7 (number of exemplars). Pure numpy/sklearn.

Protocol (section 4): characteristic signals (or the MLP) from R training
trials per category, tested on n_test held-out trials per category (the
paper: 5 each, 15 in all), repeated over many random splits. Everything
fitted (K_p, the salient channels, the classifiers) is fitted on each
split's training trials (`split_features`). We report the mean accuracy
with the corrected resampled t interval of Nadeau and Bengio over the splits
(`intervals.resplit_interval`; a plain t-interval over resplits of the same
trials shrinks as splits are added).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np
from joblib import Parallel, delayed

from isac_drake.errors import IsacError
from isac_drake.smc.classifiers.methods import METHODS
from isac_drake.smc.intervals import resplit_interval
from isac_drake.smc.reflex.estimator import nearest_category, roll_estimates

PAPER = {
    "lag0": {"ft6": 0.80, "ft6+z": 0.80, "ft6+xyz": 0.8667},
    "maxlag": {"ft6": 0.80, "ft6+z": 0.80, "ft6+xyz": 0.8667},
    "corr_less_auto": {"ft6": 0.80, "ft6+z": 0.80, "ft6+xyz": 0.8667},
    "svd": {"ft6": 0.7333, "ft6+z": 0.7333, "ft6+xyz": 0.7333},
    "mlp": {"ft6": 0.875, "ft6+z": 0.9375, "ft6+xyz": 0.875},
}
"""The paper's Tables 2-6 (fraction correct)."""
PAPER_TABLE = {"lag0": 2, "maxlag": 3, "corr_less_auto": 4, "svd": 5, "mlp": 6}


class ProtocolError(IsacError, ValueError):
    """Trials too few for the evaluation protocol asked for."""


@dataclass
class Split:
    train: np.ndarray
    test: np.ndarray


def random_splits(y, n_train: int, n_test: int, *, n_splits: int, seed: int) -> list[Split]:
    """Per category, n_train training and n_test test cases drawn without
    overlap, n_splits times."""
    y = np.asarray(y)
    rng = np.random.default_rng(seed)
    classes = np.unique(y)
    for c in classes:
        have = int(np.sum(y == c))
        if have < n_train + n_test:
            raise ProtocolError(f"category {c} has {have} trials; the protocol needs "
                                f"{n_train} training + {n_test} test trials per category "
                                "(record more, or ask for fewer with --train)")
    splits = []
    for _ in range(n_splits):
        train, test = [], []
        for c in classes:
            idx = rng.permutation(np.flatnonzero(y == c))
            train.append(idx[:n_train])
            test.append(idx[n_train:n_train + n_test])
        splits.append(Split(np.concatenate(train), np.concatenate(test)))
    return splits


@dataclass
class TableCell:
    mean: float
    ci95: list[float]
    n_splits: int
    confusion: list[list[int]] = field(default_factory=list)  # rows: true, cols: predicted
    interval: str = ""  # which interval ci95 is (`intervals.resplit_interval`)
    accuracies: list[float] = field(default_factory=list)  # per split, for other analyses

    def as_dict(self) -> dict:
        return {"mean": self.mean, "ci95": self.ci95, "interval": self.interval,
                "n_splits": self.n_splits, "confusion": self.confusion,
                "split_accuracies": self.accuracies}


def accuracy_table(features, y, *, splits, signal_sets, methods=None, n_jobs: int = 1) -> dict:
    """tables[method][set] = TableCell over the splits. `features` holds a
    `split_features.SplitFeatures` per split (its X and its channel sets);
    `signal_sets` names the sets. n_jobs > 1 spreads the cells over
    processes (joblib); the result does not depend on it."""
    methods = methods or METHODS
    if len(features) != len(splits):
        raise ValueError(f"{len(features)} split features for {len(splits)} splits")
    cells = [(key, s) for key in methods for s in signal_sets]
    views = {s: [(f.X, f.columns(s)) for f in features] for s in signal_sets}
    jobs = [delayed(_table_cell)(views[s], y, cls=methods[key], splits=splits)
            for key, s in cells]
    results = (Parallel(n_jobs=n_jobs)(jobs) if n_jobs != 1
               else [f(*args, **kw) for f, args, kw in jobs])
    out = {key: {} for key in methods}
    for (key, set_name), cell in zip(cells, results):
        out[key][set_name] = cell
    return out


ESTIMATE = "estimate"  # the estimate-based verdict's row beside Tables 2-6


def estimate_table(features, y, rolls_deg, *, splits, signal_sets, n_jobs: int = 1) -> dict:
    """{set: TableCell}: the estimate-based verdict on the tables' splits
    and signal sets: the misalignment estimate's roll model
    (`reflex.estimator.roll_estimates`) fitted on each split's training
    trials against their actual rolls, its estimate of each test trial
    read as the nearest category."""
    rolls = np.asarray(rolls_deg, dtype=float)
    jobs = [delayed(_estimate_cell)([(f.raw, f.columns(s)) for f in features], y, rolls,
                                    splits=splits) for s in signal_sets]
    cells = (Parallel(n_jobs=n_jobs)(jobs) if n_jobs != 1
             else [f(*args, **kw) for f, args, kw in jobs])
    return dict(zip(signal_sets, cells))


def _estimate_cell(views, y, rolls, *, splits) -> TableCell:
    classes = np.unique(y)

    def predict(X, cols, split):
        est = roll_estimates(X[split.train][:, cols], rolls[split.train], X[split.test][:, cols])
        return nearest_category(est, classes).astype(y.dtype)

    return _scored(views, y, splits, predict)


def _table_cell(views, y, *, cls, splits) -> TableCell:
    """views: per split, (X, the set's columns)."""
    return _scored(views, y, splits, lambda X, cols, split: cls().fit(
        X[split.train][:, cols], y[split.train]).predict(X[split.test][:, cols]))


def _scored(views, y, splits, predict) -> TableCell:
    """The cell of `predict(X, cols, split)`'s test predictions over the splits."""
    classes = np.unique(y)
    accs, confusion = [], np.zeros((len(classes), len(classes)), dtype=int)
    for (X, cols), split in zip(views, splits):
        pred = predict(X, cols, split)
        truth = y[split.test]
        accs.append(float(np.mean(pred == truth)))
        for t, p in zip(truth, pred):
            confusion[np.searchsorted(classes, t), np.searchsorted(classes, p)] += 1
    mean, ci, how = resplit_interval(accs, n_train=len(splits[0].train),
                                     n_test=len(splits[0].test))
    return TableCell(mean, ci, len(splits), confusion.tolist(), how, accs)


def _per_split(X, n_splits: int) -> list:
    """X for every split: one (n, N, K) array for all, or a list of one per
    split (each split's own K_p)."""
    if isinstance(X, np.ndarray):
        return [X] * n_splits
    if len(X) != n_splits:
        raise ValueError(f"{len(X)} feature arrays for {n_splits} splits")
    return list(X)


def _noisy(x, fraction, rng, *, axis=-1):
    """x plus white gaussian noise whose energy is `fraction` of x's energy,
    per channel (along `axis`)."""
    energy = np.sum(x * x, axis=axis, keepdims=True)
    k = x.shape[axis]
    return x + rng.standard_normal(x.shape) * np.sqrt(fraction * energy / k)


def noise_curves(X, y, splits, *, fractions, methods=None, seed=0) -> dict:
    """noise[method][mode] = [[fraction, accuracy], ...]. Mode
    'characteristic': noise added to the characteristic signals after fitting
    (the paper's Figure 6; for the MLP, which has no characteristic signals,
    to its training cases); mode 'observed': noise added to the test cases.
    X: one array for every split, or one per split (`_per_split`)."""
    methods = methods or METHODS
    rng = np.random.default_rng(seed)
    Xs = _per_split(X, len(splits))
    out = {}
    for key, cls in methods.items():
        out[key] = {"characteristic": [], "observed": []}
        for f in fractions:
            acc_c, acc_o = [], []
            for Xi, split in zip(Xs, splits):
                Xtr, ytr, Xte, yte = Xi[split.train], y[split.train], Xi[split.test], y[split.test]
                model = cls().fit(Xtr, ytr)
                acc_o.append(np.mean(model.predict(_noisy(Xte, f, rng)) == yte))
                if hasattr(model, "characteristic_"):
                    noisy = copy.deepcopy(model)
                    noisy.set_characteristic(_noisy(noisy.characteristic_, f, rng))
                else:
                    noisy = cls().fit(_noisy(Xtr, f, rng), ytr)
                acc_c.append(np.mean(noisy.predict(Xte) == yte))
            out[key]["characteristic"].append([float(f), float(np.mean(acc_c))])
            out[key]["observed"].append([float(f), float(np.mean(acc_o))])
    return out


def exemplar_curves(X, y, splits, *, method="lag0", n_random=10, seed=0) -> dict:
    """exemplars[curve] = [[n, accuracy], ...] for n = 1..R exemplars per
    category: 'best' uses the n training cases that correlate most with
    their category's characteristic signal (from all R), 'worst' the least,
    'random' the mean over random choices (the paper took all combinations;
    we sample n_random of them). X: one array for every split, or one per
    split (`_per_split`)."""
    rng = np.random.default_rng(seed)
    Xs = _per_split(X, len(splits))
    cls = METHODS[method]
    classes = np.unique(y)
    R = int(min(np.sum(y[splits[0].train] == c) for c in classes))
    curves = {"best": [], "random": [], "worst": []}
    for n in range(1, R + 1):
        acc = {k: [] for k in curves}
        for Xi, split in zip(Xs, splits):
            Xtr, ytr, Xte, yte = Xi[split.train], y[split.train], Xi[split.test], y[split.test]
            full = cls().fit(Xtr, ytr)
            score = full.decision_function(Xtr)[np.arange(len(ytr)), np.searchsorted(full.classes_, ytr)]
            picks = {"best": [], "worst": []}
            for c in classes:
                idx = np.flatnonzero(ytr == c)
                order = idx[np.argsort(-score[idx])]
                picks["best"].append(order[:n])
                picks["worst"].append(order[::-1][:n])
            for k in ("best", "worst"):
                sel = np.concatenate(picks[k])
                acc[k].append(np.mean(cls().fit(Xtr[sel], ytr[sel]).predict(Xte) == yte))
            for _ in range(n_random):
                sel = np.concatenate([rng.choice(np.flatnonzero(ytr == c), n, replace=False)
                                      for c in classes])
                acc["random"].append(np.mean(cls().fit(Xtr[sel], ytr[sel]).predict(Xte) == yte))
        for k in curves:
            curves[k].append([n, float(np.mean(acc[k]))])
    return curves


def svd_diagnostics(X, y, splits, **params) -> dict:
    """Why the SVD method scores as it does, over the splits (X: one array or
    one per split): per class, the mean share of the characteristic energy
    in each singular direction, the kept rank (min, max), and the mean score
    (Psi / N) of the test cases of that class for their own class and for
    the best other class."""
    from isac_drake.smc.classifiers.subspace import SvdSubspace  # the one method this is about

    Xs = _per_split(X, len(splits))
    classes = np.unique(y)
    share, ranks, own, other = [], [], [], []
    for Xi, split in zip(Xs, splits):
        m = SvdSubspace(**params).fit(Xi[split.train], y[split.train])
        s2 = m.singular_values_ ** 2
        share.append(s2 / s2.sum(axis=1, keepdims=True))
        ranks.append(m.ranks_)
        scores = m.decision_function(Xi[split.test])
        idx = np.searchsorted(classes, y[split.test])
        rows = np.arange(len(idx))
        own.append([scores[rows, idx][idx == c].mean() for c in range(len(classes))])
        rest = scores.copy()
        rest[rows, idx] = -np.inf
        other.append([rest.max(axis=1)[idx == c].mean() for c in range(len(classes))])
    share, ranks = np.mean(share, axis=0), np.array(ranks)
    return {str(int(c)): {"energy_share": [round(float(v), 4) for v in share[k]],
                          "rank": [int(ranks[:, k].min()), int(ranks[:, k].max())],
                          "score_own": float(np.mean(own, axis=0)[k]),
                          "score_best_other": float(np.mean(other, axis=0)[k])}
            for k, c in enumerate(classes)}

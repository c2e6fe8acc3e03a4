"""The features' statistics (LeRobot's stats.json and the episodes' stats
columns) and their arrow columns."""

from __future__ import annotations

import numpy as np

from isac_drake.data.lerobot_export.common import QUANTILES


def feature_stats(values: np.ndarray) -> dict[str, np.ndarray]:
    """LeRobot's stats of one feature over frames (axis 0): min, max (in the
    feature's dtype), mean, std (population), count, q01..q99. Exact, from
    numpy: LeRobot's own writer estimates the quantiles from histograms and
    averages them over episodes."""
    v = np.asarray(values)
    x = v.reshape(len(v), -1).astype(np.float64)
    stats = {"min": v.min(axis=0).reshape(-1), "max": v.max(axis=0).reshape(-1),
             "mean": x.mean(axis=0), "std": x.std(axis=0),
             "count": np.array([len(v)], dtype=np.int64)}
    for q in QUANTILES:
        stats[f"q{round(q * 100):02d}"] = np.quantile(x, q, axis=0)
    return stats


def _stats_json(stats: dict[str, dict[str, np.ndarray]]) -> dict:
    return {f: {k: a.tolist() for k, a in s.items()} for f, s in stats.items()}


# ---------------------------------------------------------------- video ----


def _histogram_stats(hist: np.ndarray, frames: int) -> dict[str, np.ndarray]:
    """LeRobot's per-channel image stats, shape (C, 1, 1), values in [0, 1],
    from each channel's 256-bin histogram of its uint8 pixels (hist (C, 256)):
    exact, np.quantile's linear interpolation included."""
    values = np.arange(256) / 255.0
    n = hist.sum(axis=1)
    mean = hist @ values / n
    std = np.sqrt((hist * (values - mean[:, None]) ** 2).sum(axis=1) / n)
    cum = np.cumsum(hist, axis=1)

    def order_stat(c, k):  # the k-th smallest (from 0) of channel c
        return values[np.searchsorted(cum[c], k, side="right")]

    def quantile(q):
        out = []
        for c in range(len(hist)):
            p = q * (n[c] - 1)
            lo, hi = int(np.floor(p)), int(np.ceil(p))
            a, b = order_stat(c, lo), order_stat(c, hi)
            out.append(a + (b - a) * (p - lo))
        return np.array(out)

    col = lambda a: np.asarray(a, dtype=np.float64).reshape(-1, 1, 1)  # noqa: E731
    stats = {"min": col([values[np.flatnonzero(h)[0]] for h in hist]),
             "max": col([values[np.flatnonzero(h)[-1]] for h in hist]),
             "mean": col(mean), "std": col(std),
             "count": np.array([frames], dtype=np.int64)}
    for q in QUANTILES:
        stats[f"q{round(q * 100):02d}"] = col(quantile(q))
    return stats


def _arrow_column(pa, values: np.ndarray, dtype: str):
    kind = {"float32": pa.float32(), "int64": pa.int64(), "bool": pa.bool_()}[dtype]
    if values.ndim == 1:
        return pa.array(values, type=kind)
    return pa.FixedSizeListArray.from_arrays(pa.array(values.reshape(-1), type=kind),
                                             values.shape[1])


def _stats_column(pa, rows: list[np.ndarray]):
    a = rows[0]
    kind = pa.bool_() if a.dtype == bool else (
        pa.int64() if np.issubdtype(a.dtype, np.integer) else pa.float64())
    for _ in range(max(a.ndim, 1)):  # an image's stats are (C, 1, 1): lists of lists
        kind = pa.list_(kind)
    return pa.array([r.tolist() for r in rows], type=kind)



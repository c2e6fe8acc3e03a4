"""What is wrong with a Trial or a channel table, in plain words.

Each check returns the first problem as a sentence (None: nothing wrong), so
the writer can refuse a trial and the readers can name the bad file.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from isac_drake.data.trial import Channel, Trial

__all__ = ["channel_problem", "trial_problem"]


def _nonfinite(a: np.ndarray) -> tuple[tuple[int, ...], str] | None:
    """Index and word ("NaN", "inf", "-inf") of the first non-finite value."""
    bad = ~np.isfinite(a)
    if not bad.any():
        return None
    idx = tuple(int(i) for i in np.argwhere(bad)[0])
    v = a[idx]
    return idx, "NaN" if np.isnan(v) else ("inf" if v > 0 else "-inf")


def _increasing_problem(t: np.ndarray, name: str, strict: bool = True) -> str | None:
    bad = _nonfinite(t)
    if bad:
        return f"{bad[1]} in {name} at sample {bad[0][0]}"
    d = np.diff(t)
    wrong = np.flatnonzero(d <= 0 if strict else d < 0)
    if wrong.size:
        i = int(wrong[0]) + 1
        kind = "strictly increasing" if strict else "non-decreasing"
        a, b = float(t[i]), float(t[i - 1])
        return f"{name} not {kind}: sample {i} is {a!r} after {b!r}"
    return None


def trial_problem(trial: Trial) -> str | None:
    """The first thing wrong with `trial`'s arrays (shapes, order, NaN/inf,
    duplicate channels), or None."""
    t, s, names = trial.times, trial.signals, trial.channel_names
    if t.ndim != 1:
        return f"shape mismatch: times has shape {t.shape}, expected (K,)"
    if s.shape != (t.shape[0], len(names)):
        return (
            f"shape mismatch: signals has shape {s.shape}, expected "
            f"({t.shape[0]}, {len(names)}) = (len(times), number of channels)"
        )
    dup = [n for n, c in Counter(names).items() if c > 1]
    if dup:
        return f"duplicate channel name(s) {', '.join(dup)}"
    problem = _increasing_problem(t, "times")
    if problem:
        return problem
    bad = _nonfinite(s)
    if bad:
        (i, j), word = bad
        return f"{word} in signals, channel {names[j]!r}, sample {i} (t={float(t[i])!r})"
    jt, jq = trial.joint_times, trial.joint_positions
    if jt.ndim != 1 or jq.shape != (jt.shape[0], len(trial.joint_names)):
        return (
            f"shape mismatch: joint_positions has shape {jq.shape}, expected "
            f"({jt.shape[0]}, {len(trial.joint_names)}) = "
            "(len(joint_times), number of joint names)"
        )
    problem = _increasing_problem(jt, "joint_times")
    if problem:
        return problem
    bad = _nonfinite(jq)
    if bad:
        (i, j), word = bad
        return (
            f"{word} in joint_positions, joint {trial.joint_names[j]!r}, sample {i}"
        )
    et = np.array([e.time for e in trial.motor_events], dtype=np.float64)
    return _increasing_problem(et, "motor_events/time", strict=False)


def channel_problem(
    have: tuple[Channel, ...], want: tuple[Channel, ...], against: str
) -> str | None:
    """How channel table `have` differs from the reference `want` (named
    `against` in the sentence, e.g. "manifest.json"), or None."""
    if have == want:
        return None
    have_names = [c.name for c in have]
    want_names = [c.name for c in want]
    missing = [n for n in want_names if n not in have_names]
    if missing:
        return f"missing channel(s) {', '.join(missing)} (compared to {against})"
    extra = [n for n in have_names if n not in want_names]
    if extra:
        return f"extra channel(s) {', '.join(extra)} not in {against}"
    return f"channel order, units or sensors differ from {against}"

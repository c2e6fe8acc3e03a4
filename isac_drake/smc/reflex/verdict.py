"""The reflex's verdict: fuse the estimates of every approach so far, then
compare each axis's interval with the grasp's acceptance window.

Each approach k estimates what is left of the reach's error after the
corrections made before it (`applied_deg`); minus those, each is an estimate
of the first reach's error, and they are fused by inverse variance (the
half-widths share one conformal quantile, so they weigh as spreads do). One
bad episode among several then moves the fused estimate by its weight, not
all the way. (The approaches of one trial share the pole and the camera's
error, so their errors are not independent: the fused interval is a little
optimistic, and the study reports its coverage.)

Per axis, with the fused interval [f - h, f + h]:
    inside the window      "aligned": left alone;
    outside it             "misaligned": corrected by -f;
    across its edge        "uncertain": corrected by -f when f itself lies
                           outside the window (the best single guess is a
                           misaligned reach), or when a correction is
                           expected to hold at least MIN_GAIN more often
                           than the reach as it is: P(held) from the
                           windows' fit averaged over the error read as a
                           normal with the interval's spread (90 % =
                           +/-1.645 sigma), about f as it is and about 0
                           after turning by -f (the correction moves the
                           error, not its uncertainty); never when |f| is
                           below the estimate's own typical error at
                           aligned reaches (`noise_floor`): a correction
                           that small is noise, and the re-approach would
                           see the same; never when the axis wraps (a
                           tube's turn, its symmetry `period_deg`) and the
                           interval is as wide as the period: it holds
                           every turn there is, and its centre says
                           nothing.
(Measured in the lean world, on the study's own draws, which is why the
rule is what it is: correcting whenever P(held) as it is fell below the
window's level corrected a wide interval about a small estimate by a
degree, 0.55 corrections per aligned reach; the expected gain alone left
correct estimates of 8 deg with +/-20-35 deg intervals uncorrected, 6 of
60 failed grasps aiming upright. The intervals are too wide: their
coverage is 97-100 % for a nominal 90 %.)
An axis is judged only if it is `observable`: the outcomes show a window
along it and correcting by its estimate is expected to help (the
estimate's out-of-fold residuals are smaller, in RMS, than the errors
themselves); the others are estimated and reported, never corrected.
`aligned_fit` says how often an aligned reach's interval fits inside the
window at all (the training trials inside it): where it rarely does, most
verdicts on aligned reaches are "uncertain", honestly. The trial's verdict is the
worst of its axes' (misaligned, then uncertain, then aligned).

Pure numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from isac_drake.smc.reflex.estimator import AXES, MisalignmentEstimator
from isac_drake.smc.reflex.window import AcceptanceWindows

ALIGNED, MISALIGNED, UNCERTAIN = "aligned", "misaligned", "uncertain"
NOT_JUDGED = "not observable"
VERDICTS = (ALIGNED, MISALIGNED, UNCERTAIN)


def observable(estimator: MisalignmentEstimator, windows: AcceptanceWindows) -> tuple[bool, ...]:
    """Per axis: the outcomes show a window along it and the estimate is
    `informative` there (a correction by it leaves less than it removes)."""
    return tuple(bool(windows.has_window(j) and estimator.informative[j])
                 for j in range(len(AXES)))


Z90 = 1.6448536269514722  # a normal's 95th percentile: 90 % two-sided
MIN_GAIN = 0.05
"""A correction must be expected to hold at least 1 grasp in 20 more than
leaving the reach alone: a re-approach costs about 3 s and another contact."""


def held_as_it_is(windows: AcceptanceWindows, axis: int, estimate: float, half: float) -> float:
    """P(held) averaged over the error's interval read as a normal one."""
    sigma = max(half / Z90, 1e-9)
    z = np.linspace(-4.0, 4.0, 81)
    w = np.exp(-0.5 * z**2)
    probe = np.zeros((len(z), len(AXES)))
    probe[:, axis] = estimate + sigma * z
    return float(np.sum(w * windows.p_held(probe)) / np.sum(w))


def noise_floor(estimator: MisalignmentEstimator, windows: AcceptanceWindows) -> np.ndarray:
    """(3,) per axis, the median |out-of-fold error| of the estimate over the
    training trials inside the window (all of them without one)."""
    out = np.zeros(len(AXES))
    for j in range(len(AXES)):
        truth = estimator.angles_deg[:, j]
        inside = ((truth >= windows.lo_deg[j]) & (truth <= windows.hi_deg[j])
                  if windows.has_window(j) else np.ones(len(truth), bool))
        res = estimator.cv_residuals_deg[inside if inside.any() else slice(None), j]
        out[j] = float(np.median(np.abs(res)))
    return out


def aligned_fit(estimator: MisalignmentEstimator, windows: AcceptanceWindows) -> np.ndarray:
    """(3,) per axis, the fraction of the training trials inside its window
    whose out-of-fold interval lies inside it too (NaN: no window, or no
    trial inside)."""
    half = estimator.training_half_widths()
    out = np.full(len(AXES), np.nan)
    for j in range(len(AXES)):
        if not windows.has_window(j):
            continue
        truth = estimator.angles_deg[:, j]
        est = truth + estimator.cv_residuals_deg[:, j]
        inside = (truth >= windows.lo_deg[j]) & (truth <= windows.hi_deg[j])
        if inside.any():
            out[j] = float(np.mean([windows.contains(j, e - h, e + h) for e, h in
                                    zip(est[inside], half[inside, j])]))
    return out


@dataclass(frozen=True)
class Verdict:
    """label: the trial's verdict (VERDICTS); axes: each axis's (VERDICTS or
    NOT_JUDGED); fused_deg, half_width_deg: (3,) the fused estimate of what
    is left now and its interval's half-width; correction_deg: (3,) the
    commanded correction (0 where none)."""

    label: str
    axes: tuple[str, ...]
    fused_deg: np.ndarray
    half_width_deg: np.ndarray
    correction_deg: np.ndarray


def fuse(estimates_deg, half_widths_deg, applied_deg) -> tuple[np.ndarray, np.ndarray]:
    """(what is left now, its half-width), each (3,), from per-approach
    estimates (k, 3), their half-widths (k, 3) and the corrections applied
    before each approach (k, 3) (cumulative; the last row: before this one)."""
    E = np.atleast_2d(np.asarray(estimates_deg, dtype=float))
    H = np.atleast_2d(np.asarray(half_widths_deg, dtype=float))
    C = np.atleast_2d(np.asarray(applied_deg, dtype=float))
    if not (E.shape == H.shape == C.shape) or E.shape[1] != len(AXES):
        raise ValueError(f"estimates, half-widths and corrections must be (k, 3) each, got "
                         f"{E.shape}, {H.shape}, {C.shape}")
    w = 1.0 / np.maximum(H, 1e-9)**2
    first = np.sum(w * (E - C), axis=0) / np.sum(w, axis=0)
    return first + C[-1], 1.0 / np.sqrt(np.sum(w, axis=0))


def decide(estimates_deg, half_widths_deg, applied_deg, *, windows: AcceptanceWindows,
           judged: tuple[bool, ...], floor_deg=(0.0, 0.0, 0.0),
           period_deg=(0.0, 0.0, 0.0)) -> Verdict:
    """The verdict of the latest approach (the last rows; see `fuse`);
    floor_deg: the smallest correction worth a re-approach per axis
    (`noise_floor`); period_deg: per axis the period it wraps with (0:
    none; the object's symmetry for the yaw)."""
    fused, half = fuse(estimates_deg, half_widths_deg, applied_deg)
    labels, correction = [], np.zeros(len(AXES))
    for j in range(len(AXES)):
        if not judged[j]:
            labels.append(NOT_JUDGED)
            continue
        lo, hi = fused[j] - half[j], fused[j] + half[j]
        if windows.contains(j, lo, hi):
            labels.append(ALIGNED)
        elif windows.outside(j, lo, hi):
            labels.append(MISALIGNED)
            correction[j] = -fused[j]
        else:
            labels.append(UNCERTAIN)
            gain = (held_as_it_is(windows, j, 0.0, half[j])
                    - held_as_it_is(windows, j, fused[j], half[j]))
            guess_outside = windows.outside(j, fused[j], fused[j])
            knows = not period_deg[j] or 2.0 * half[j] < period_deg[j]
            if knows and abs(fused[j]) >= floor_deg[j] and (guess_outside or gain >= MIN_GAIN):
                correction[j] = -fused[j]
    label = next((v for v in (MISALIGNED, UNCERTAIN) if v in labels), ALIGNED)
    return Verdict(label, tuple(labels), fused, half, correction)

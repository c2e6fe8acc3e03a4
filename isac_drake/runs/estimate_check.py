"""How the supervisor's misalignment estimates fared against the truth the
trial files record: on the first reach and on each re-approach (the truth
then is the first reach's actual error plus the corrections made before),
with the coverage of each episode's 90 % interval and of the fused one.

Pure numpy over trials: the study's report and the command line's table
read it.
"""

from __future__ import annotations

import numpy as np

from isac_drake.data.trial import Trial
from isac_drake.smc.reflex.estimator import AXES
from isac_drake.smc.reflex.labels import wrapped


def approaches(trial: Trial) -> list[dict]:
    """One row per verdict of `trial` that carries the estimate's fields:
    k (0: the first reach), truth, estimate, half-width, fused, fused
    half-width (each (3,) [deg]) and the object's symmetry [deg] (0: none)."""
    op = trial.draws
    first = np.array([op.get(f"actual_{a}_deg", op.get(f"{a}_deg", 0.0)) for a in AXES])
    acting = bool(op.get("reflex", 1.0))
    symmetry = trial.pole.symmetry_deg if trial.pole is not None else 0.0
    made, rows = np.zeros(3), []
    for k, d in enumerate(trial.decisions):
        if not d.estimate_deg:
            break
        rows.append({"k": k, "truth": first + made, "estimate": np.array(d.estimate_deg),
                     "half": np.array(d.half_width_deg), "fused": np.array(d.fused_deg),
                     "fused_half": np.array(d.fused_half_width_deg), "symmetry": symmetry})
        if acting:
            made = made + [d.correction_deg, d.pitch_correction_deg, d.yaw_correction_deg]
    return rows


def _stats(rows: list[dict], est: str, half: str) -> dict | None:
    if not rows:
        return None
    err = np.array([r[est] - r["truth"] for r in rows])
    # a turn's error wrapped to the object's symmetry (+44 for -45 is 1 deg off)
    err[:, 2] = [wrapped(e, r["symmetry"]) for e, r in zip(err[:, 2], rows)]
    h = np.array([r[half] for r in rows])
    return {"n": len(rows),
            **{axis: {"median_abs": float(np.median(np.abs(err[:, j]))),
                      "p95_abs": float(np.percentile(np.abs(err[:, j]), 95)),
                      "rms": float(np.sqrt(np.mean(err[:, j] ** 2))),
                      "coverage90": float(np.mean(np.abs(err[:, j]) <= h[:, j]))}
               for j, axis in enumerate(AXES)}}


def estimate_calibration(trials, *, taught_deg: float | None = None) -> dict:
    """{"first", "reapproach", "reapproach_fused"}: error and coverage
    statistics per axis; "first_taught": the first reaches whose actual roll
    is within +/-`taught_deg` (the taught range); "points": [truth, estimate,
    half-width, k] of the roll, for the calibration figure."""
    rows = [r for t in trials for r in approaches(t)]
    first = [r for r in rows if r["k"] == 0]
    later = [r for r in rows if r["k"] > 0]
    out = {"first": _stats(first, "estimate", "half"),
           "reapproach": _stats(later, "estimate", "half"),
           "reapproach_fused": _stats(later, "fused", "fused_half"),
           "points": [[float(r["truth"][0]), float(r["estimate"][0]), float(r["half"][0]),
                       int(r["k"])] for r in rows]}
    if taught_deg is not None:
        out["taught_deg"] = float(taught_deg)
        out["first_taught"] = _stats([r for r in first if abs(r["truth"][0]) <= taught_deg],
                                     "estimate", "half")
    return out

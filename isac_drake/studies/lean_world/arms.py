"""The lean world's arms: how each aims the hand and whether the reflex acts,
and what is measured of each on its trials (pure over trial files but for
the scenario each arm runs).

    upright_no_reflex     aim at the pole taken as upright (the paper's fixation)
    upright_paper_reflex  the same, lag0's category verdict corrected by the category
    upright_reflex        the same, our estimate's verdict (the learned reflex)
    camera_no_reflex      aim along the head camera's fit of the pole's axis
    camera_reflex         the same, with our reflex
    camera_roll_half, camera_roll_double   the camera's fit alone, its rotation about
                          the optical axis (0.2 deg, cited in vision/head_camera.py) x0.5, x2
                          (BOUND_ARMS: run only with --bound-arms)
    oracle                aim along the true lean (only the simulator knows it): a bound
"""

from __future__ import annotations

import copy
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from isac_drake.runs.estimate_check import estimate_calibration
from isac_drake.sim.configs import (
    AimCameraLean, AimOracle, AimUpright, DecideByClassifier, DecideByEstimate)
from isac_drake.runs.summary import corrections, reflex_status, time_to_hold
from isac_drake.smc.intervals import mcnemar, wilson
from isac_drake.smc.reflex.estimator import AXES, ESTIMATE_CHANNELS, fit_misalignment
from isac_drake.smc.reflex.labels import symmetry_of
from isac_drake.smc.reflex.pre_contact import aim_misalignment, pre_contact_r2
from isac_drake.smc.signals.episodes import episodes
from isac_drake.smc.signals.features import prepare


@dataclass(frozen=True)
class Arm:
    label: str
    aim: object  # autonomy.aim: a configs.AimUpright, AimCameraLean or AimOracle
    reflex: bool
    # autonomy.method: a configs.DecideByEstimate, DecideByS1Rule or DecideByClassifier
    method: object = field(default_factory=DecideByEstimate)
    optical_roll_scale: float = 1.0  # camera.optical_roll_scale

    def scenario(self, base):
        """(the arm's scenario over the lean world's autonomous one, reflex)."""
        s = copy.deepcopy(base)
        s.autonomy.aim, s.autonomy.method = copy.deepcopy(self.aim), copy.deepcopy(self.method)
        s.camera.optical_roll_scale = self.optical_roll_scale
        return s, self.reflex


ARMS = {
    "upright_no_reflex": Arm("aim upright, no reflex", AimUpright(), False),
    "upright_paper_reflex": Arm("aim upright, the paper's reflex (lag0, by its category)",
                                AimUpright(), True,
                                method=DecideByClassifier(name="lag0", correction="category")),
    "upright_reflex": Arm("aim upright, our reflex", AimUpright(), True),
    "camera_no_reflex": Arm("the camera's lean fit, no reflex", AimCameraLean(), False),
    "camera_reflex": Arm("the camera's lean fit, our reflex", AimCameraLean(), True),
    "camera_roll_half": Arm("the camera's lean fit, no reflex, its optical-axis error x0.5",
                            AimCameraLean(), False, optical_roll_scale=0.5),
    "camera_roll_double": Arm("the camera's lean fit, no reflex, its optical-axis error x2",
                              AimCameraLean(), False, optical_roll_scale=2.0),
    "oracle": Arm("the true lean, no reflex (the oracle: a bound, never a default)",
                  AimOracle(), False),
}
# Arms that only confirm a bound the study already states: the camera's fit
# held 60/60 at 0.5x and at 2x its optical-axis error (2026-12-18, 2026-12-22),
# so they run only on request (--bound-arms).
BOUND_ARMS = ("camera_roll_half", "camera_roll_double")
DEFAULT_CANDIDATES = ("camera_reflex", "upright_reflex", "camera_no_reflex")
# The learned reflex's own margins: aiming upright with it against aiming
# upright without it, with the paper's reflex, and the camera's fit alone.
OUR_UPRIGHT_REFLEX = "upright_reflex"
REFLEX_AGAINST = ("upright_no_reflex", "upright_paper_reflex", "camera_no_reflex")


def arm_names(*, bound_arms: bool) -> tuple[str, ...]:
    """The arms a lean world runs, in ARMS' order: all of them with
    bound_arms, else all but BOUND_ARMS."""
    return tuple(n for n in ARMS if bound_arms or n not in BOUND_ARMS)


def first_misalignment(trial) -> np.ndarray:
    """The first reach's misalignment with the pole [deg] (the simulator's truth)."""
    return np.array([trial.draws.get(f"actual_{a}_deg", np.nan) for a in AXES])


def arm_summary(trials, model) -> dict:
    """What one arm's trials show: held (Wilson), why not, time and corrections,
    the last verdicts, the first reach's misalignment, the estimate's errors
    against the truth, and what S1 and the F/T said before contact."""
    n = len(trials)
    held = [bool(t.outcome.success) for t in trials]
    times = [time_to_hold(t) for t in trials if t.outcome.success]
    first = np.array([first_misalignment(t) for t in trials]).reshape(-1, 3)
    reached = np.array([t.draws.get("reached", True) for t in trials], dtype=bool)
    w = model.windows
    outside = None
    if w is not None and w.has_window(0) and reached.any():
        roll = first[reached, 0]
        outside = float(np.mean((roll < w.lo_deg[0]) | (roll > w.hi_deg[0])))
    return {
        "n": n,
        "held": {"successes": int(sum(held)), "rate": sum(held) / n if n else None,
                 "ci95": wilson(sum(held), n)},
        "pole_not_found": sum(not t.pole_found for t in trials),
        "servo_lost": sum(bool(t.servo_lost) for t in trials),
        "time_to_hold_s": {"median": float(np.median([x for x in times if x is not None]))}
        if times else None,
        "corrections_per_trial": float(np.mean([corrections(t) for t in trials])) if n else 0.0,
        "last_verdicts": dict(Counter(reflex_status(t) for t in trials)),
        "first_misalignment_deg": {
            axis: {"median_abs": float(np.median(np.abs(first[reached, k]))),
                   "p95_abs": float(np.percentile(np.abs(first[reached, k]), 95))}
            for k, axis in enumerate(AXES[:2])} if reached.any() else None,
        "outside_roll_window": outside,
        "estimate": estimate_calibration(trials),
        "pre_contact": pre_contact_r2([t for t, ok in zip(trials, reached) if ok],
                                      first[reached], symmetry_deg=symmetry_of(trials)),
        "pre_contact_aim": pre_contact_r2(
            [t for t, ok in zip(trials, reached) if ok],
            [aim_misalignment(t) for t, ok in zip(trials, reached) if ok],
            symmetry_deg=symmetry_of(trials)),
    }


# What each channel group carries of the misalignment in the pre-grasp
# episode (the estimator's own model and folds, on the teaching trials).
ABLATION = {
    "the estimate's (F/T, position, proximity)": ESTIMATE_CHANNELS,
    "F/T": ESTIMATE_CHANNELS[:6],
    "proximity": ("proximity_1", "proximity_2"),
    "S1 position": ("arm_x", "arm_y", "arm_z"),
    "S1 orientation": ("arm_roll", "arm_pitch", "arm_yaw"),
    "all of S1, S3-S5 (S2, S6-S7 left out: the fingers open, no touch yet)":
        ESTIMATE_CHANNELS + ("arm_roll", "arm_pitch", "arm_yaw"),
}


def ablation(trials, labels_deg, episode: str) -> dict:
    """{group: {"roll", "pitch": out-of-fold R^2, "roll_rms_deg"}} of the
    misalignment estimate (`fit_misalignment`) learned from each channel
    group of ABLATION alone, on `episode` of the teaching trials."""
    data = prepare(trials, episode)
    rows = {t.trial_id: k for k, t in enumerate(trials)}
    Y = np.asarray(labels_deg, dtype=float)[[rows[i] for i in data.trial_ids]]
    names = data.channel_names
    out = {}
    for group, channels in ABLATION.items():
        est = fit_misalignment(data.X[:, [names.index(c) for c in channels]], Y,
                               symmetry_deg=symmetry_of(trials))
        out[group] = {"roll": float(est.r2[0]), "pitch": float(est.r2[1]),
                      "yaw": float(est.r2[2]), "roll_rms_deg": float(est.cv_rms_deg[0])}
    return out


def paired(default_trials, other_trials) -> dict:
    """The default arm against another on the draws they share: the default's
    held rate minus the other's, McNemar's test and the paired bootstrap."""
    by_id = {t.trial_id: bool(t.outcome.success) for t in default_trials}
    shared = [t for t in other_trials if t.trial_id in by_id]
    if not shared:
        return {"n": 0}
    return mcnemar([bool(t.outcome.success) for t in shared],
                   [by_id[t.trial_id] for t in shared])


def offline_first_estimates(trials, model) -> np.ndarray:
    """(n, 3) [deg] `model`'s estimate of each trial's first classifier
    episode minus the truth (the supervisor's own functions, offline), over
    the trials that reached."""
    rows = []
    for t in trials:
        ep = next((e for e in episodes(t) if e.state == model.classifier_episode), None)
        if ep is None or not t.pole_found or len(ep.times) < 2:
            continue
        est, _ = model.estimate(model.estimate_features(ep.signals, t.fixation_target))
        rows.append(est - first_misalignment(t))
    return np.array(rows).reshape(-1, 3)


def practice_gain(trials, teaching_model, practice_model) -> dict:
    """The first reach's roll estimate error of the teaching's model and of
    the practised one on the same recorded episodes: median and 95th
    percentile |error|, RMS [deg], n."""
    out = {}
    for name, model in (("teaching", teaching_model), ("practice", practice_model)):
        err = np.abs(offline_first_estimates(trials, model)[:, 0])
        out[name] = ({"median_abs": float(np.median(err)), "p95_abs": float(np.percentile(err, 95)),
                      "rms": float(np.sqrt(np.mean(err**2))), "n": int(len(err))}
                     if len(err) else None)
    return out

"""What the robot's own state says of the misalignment before any contact:
the check that a learned reflex is not a rule on what the robot already
knows (its commands, its kinematics, gravity on its hand).

Two windows of a trial's first reach, both before the hand touches anything:
the last third of the servo episode (the hand coming to rest at the pre-grasp
pose, in free air) and the approach up to the first contact. The first
contact is the simulator's truth (Outcome.first_contact_s: any contact of
the robot with the object, however light); a trial file without it ends
the window at the first force change instead (the wrist F/T's force leaves
its baseline by FORCE_CHANGE_N for 3 samples in a row: `first_force_change`;
the hand's own acceleration at the approach's start moves it by about 1 N
for a sample or two, and is not a contact), which misses a touch lighter
than that: a finger brushing a tube's face, which tells its turn. In
each, per channel of S1 (the hand's pose, its position relative to the
fixation target; its position in the servo's window only, see
`pre_contact_features`) and S3 (the wrist F/T), the estimator's own
summaries (`estimator.summarize`: the mean and the end). The palm's
proximity beams (S4, S5) may see the pole before contact: that is sensing,
not what the robot knew, and it is reported on its own.
A ridge regression (scikit-learn's RidgeCV on standardized features) is fit
out of fold (5 folds) to the misalignment labels; its R^2 per axis says how
much of the misalignment those channels carry before contact. At an upright
pole with a wrist the operator rolls (the paper's set-up), S1 reads the roll
and the F/T sees the hand's weight turn: R^2 near 1. At a pole on a jig with
the hand aimed upright, nothing before contact can know the lean: R^2 near 0.

Which misalignment: the labels (the hand as S1 measured it, relative to the
object) hold the hand's own error from its aim too: the operator's pitch
error on the jig, the arm's tracking error in an autonomous reach. S1 and
gravity on the hand see that part, so their R^2 is not 0 even where the
object's lean is hidden. The misalignment relative to the aim
(`jig_misalignment` on the jig, `aim_misalignment` in an autonomous trial)
leaves it out: its R^2 says whether anything before contact tells the
object's pose itself.

Pure numpy + scikit-learn.
"""

from __future__ import annotations

import numpy as np
from sklearn.linear_model import RidgeCV
from sklearn.metrics import r2_score
from sklearn.model_selection import KFold, cross_val_predict
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

from isac_drake.smc.reflex.estimator import AXES, summarize
from isac_drake.smc.reflex.labels import known_setting, relative_misalignment
from isac_drake.smc.signals.episodes import episodes
from isac_drake.smc.signals.frames import relative_to_target

FORCE_CHANGE_N = 0.5  # below the 1 N a person notices (operator.contact_threshold_n)
BASELINE_SAMPLES = 10  # the approach's first 0.1 s at the bus's 100 Hz
SUSTAINED_SAMPLES = 3
S1 = ("arm_x", "arm_y", "arm_z", "arm_roll", "arm_pitch", "arm_yaw")
S3 = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")
PROXIMITY = ("proximity_1", "proximity_2")  # S4/S5: sensing the pole, reported on its own
GROUPS = {"S1": S1, "S3": S3, "S1+S3": S1 + S3, "S4-S5": PROXIMITY}
FOLDS = 5


def first_force_change(force) -> int:
    """The first sample of the (k, 3) wrist force where it leaves its
    baseline (the median of its first BASELINE_SAMPLES) by FORCE_CHANGE_N
    for SUSTAINED_SAMPLES in a row: a contact. The hand's own start (about
    1 N for a sample or two as the approach accelerates it) is not one.
    k when it never does."""
    dev = np.linalg.norm(force - np.median(force[:BASELINE_SAMPLES], axis=0), axis=1)
    moved = dev > FORCE_CHANGE_N
    run = np.convolve(moved, np.ones(SUSTAINED_SAMPLES), mode="valid") == SUSTAINED_SAMPLES
    return int(np.argmax(run)) if run.any() else len(force)


def pre_contact_windows(trial) -> tuple[np.ndarray, np.ndarray] | None:
    """(servo's last third, approach to the first contact): each a (k, N)
    block of the trial's bus samples; None without both episodes, or when
    the hand touched the object before the approach."""
    eps = {}
    for ep in episodes(trial):
        eps.setdefault(ep.state, ep)  # the first reach's
    if "servo" not in eps or "approach" not in eps:
        return None
    servo, approach = eps["servo"].signals, eps["approach"].signals
    names = trial.channel_names
    contact = trial.outcome.first_contact_s
    if contact is None:
        end = first_force_change(approach[:, [names.index(c) for c in S3[:3]]])
    elif eps["servo"].times[-1] >= contact:  # touched during the reach: no window
        return None
    else:
        end = int(np.searchsorted(eps["approach"].times, contact))
    if end < 2 or len(servo) < 3:
        return None
    # S1's position relative to the fixation target (the estimator's frame)
    servo, approach = (relative_to_target(w, names, trial.fixation_target)
                       for w in (servo[-(len(servo) // 3):], approach[:end]))
    return servo, approach


def pre_contact_features(trial, channels) -> np.ndarray | None:
    """The summaries (mean, end) of `channels` in both windows, one row; in
    the approach's window S1's position is left out: that window ends at
    the first force change, so where the hand was then is where it touched
    (touch, which the estimate may use; not what the robot knew before)."""
    windows = pre_contact_windows(trial)
    if windows is None:
        return None
    names = trial.channel_names
    servo_cols = [names.index(c) for c in channels]
    approach_cols = [names.index(c) for c in channels if c not in S1[:3]]
    parts = [summarize(windows[0][:, servo_cols].T[None])[0]]
    if approach_cols:
        parts.append(summarize(windows[1][:, approach_cols].T[None])[0])
    return np.concatenate(parts)


def jig_misalignment(trial) -> np.ndarray:
    """What an aim upright and unturned meets on the jig [deg]: the jig's
    lean and turn as the hand's roll, pitch, yaw relative to the object
    (the teacher's settings; the operator's own errors left out, which S1
    sees and the labels hold)."""
    lean, turn, symmetry = known_setting(trial)
    return relative_misalignment(np.zeros(3), lean, turn, symmetry)


def aim_misalignment(trial) -> np.ndarray:
    """The first reach's misalignment relative to the aim [deg]: the hand
    as it was sent (the last command of the first reach) relative to the
    object as it stood (the simulator's truth: an evaluation's, never the
    robot's), the yaw wrapped to its symmetry. What S1 adds to it (the
    hand's tracking error) is what the robot knows. NaN without a reach."""
    ends = [ev.time for prev, ev in zip(trial.motor_events, trial.motor_events[1:])
            if prev.state == "servo"]
    if not ends or not len(trial.command_times):
        return np.full(3, np.nan)
    k = max(int(np.searchsorted(trial.command_times, ends[0])) - 1, 0)
    rpy = trial.commands[k, 3:6]
    lean, turn, symmetry = known_setting(trial)
    return relative_misalignment(rpy, lean, turn, symmetry)


def pre_contact_r2(trials, labels_deg, *, seed: int = 0, symmetry_deg: float = 0.0) -> dict:
    """Out-of-fold R^2 per channel group (GROUPS) and axis of the labels
    (n, 3) [deg] from the pre-contact features: {"n": trials used,
    group: {axis: R^2}}: the roll and the pitch (what a lean has) and, for
    an object with a symmetry about its axis (a tube's turn), the yaw
    (`turn_r2`). Trials without both windows are left out."""
    labels = np.asarray(labels_deg, dtype=float).reshape(-1, 3)
    axes = AXES if symmetry_deg else AXES[:2]
    out = {}
    for group, channels in GROUPS.items():
        rows = [(pre_contact_features(t, channels), y) for t, y in zip(trials, labels)]
        rows = [(x, y) for x, y in rows if x is not None and np.all(np.isfinite(y))]
        out["n"] = len(rows)
        if len(rows) < 2 * FOLDS:
            out[group] = {axis: None for axis in axes}
            continue
        X = np.array([x for x, _ in rows])
        Y = np.array([y for _, y in rows])
        folds = KFold(FOLDS, shuffle=True, random_state=seed)
        out[group] = {}
        for k, axis in enumerate(AXES[:2]):
            y = Y[:, k]
            predicted = cross_val_predict(_ridge(), X, y, cv=folds)
            out[group][axis] = float(r2_score(y, predicted)) if np.ptp(y) > 0 else None
        if symmetry_deg:
            out[group]["yaw"] = turn_r2(X, Y[:, 2], symmetry_deg, folds)
    return out


def _ridge():
    return make_pipeline(StandardScaler(), RidgeCV(alphas=np.logspace(-3, 3, 13)))


def turn_r2(X, yaw_deg, symmetry_deg: float, folds) -> float | None:
    """Out-of-fold R^2 of a turn wrapped to its symmetry: sin and cos of k
    yaw (k = 360 / symmetry) each predicted out of fold, read back as
    atan2 / k; the residual wrapped (a turn near the wrap is not 2 x 45 deg
    off)."""
    if np.ptp(yaw_deg) == 0:
        return None
    k = 360.0 / symmetry_deg
    a = np.radians(yaw_deg) * k
    s, c = (cross_val_predict(_ridge(), X, v, cv=folds) for v in (np.sin(a), np.cos(a)))
    residual = (np.degrees(np.arctan2(s, c)) / k - yaw_deg + symmetry_deg / 2) % symmetry_deg
    residual -= symmetry_deg / 2
    return float(1.0 - np.mean(residual**2) / np.var(yaw_deg))

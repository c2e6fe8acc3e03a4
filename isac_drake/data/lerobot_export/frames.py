"""A trial's frames: the bus samples, and the joints, commands and motor
state at each; the features' table; the trials' check that they share it."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from isac_drake.data.lerobot_export.common import (
    MOTOR_STATE_NAMES,
    RATE_TOLERANCE,
    SAME_TIME_S,
    TOLERANCE_S,
    ExportError,
)
from isac_drake.data.trial import COMMAND_NAMES, Trial

# --------------------------------------------------------------- frames ----


def latest_at_or_before(sample_times: np.ndarray, times: np.ndarray) -> np.ndarray:
    """For each of `times`, the index of the latest of `sample_times`
    (increasing) at or before it; the first sample for a time before them all."""
    idx = np.searchsorted(np.asarray(sample_times, float), np.asarray(times, float) + SAME_TIME_S,
                          side="right") - 1
    return np.maximum(idx, 0)


def frame_rate(trial: Trial) -> int:
    """The trial's bus rate in frames per second, an integer: its samples
    must lie on one 1/fps grid (to TOLERANCE_S) with a whole fps."""
    t = np.asarray(trial.times, float)
    if t.size < 2:
        raise ExportError(f"trial {trial.trial_id}: {t.size} bus sample(s), no rate to export at")
    dt = float(np.median(np.diff(t)))
    rate = 1.0 / dt
    fps = int(round(rate))
    if fps < 1 or abs(rate - fps) > RATE_TOLERANCE * rate:
        raise ExportError(
            f"trial {trial.trial_id}: its bus rate, {rate:.6g} Hz (one sample every {dt:.6g} s), "
            "is no whole number of frames per second, which a LeRobot dataset's fps must be")
    off = np.abs(t - (t[0] + np.arange(t.size) / fps))
    if off.max() > TOLERANCE_S:
        k = int(np.argmax(off))
        raise ExportError(
            f"trial {trial.trial_id}: bus sample {k} (t={t[k]:.6g} s) lies {off[k]:.3g} s off "
            f"the {fps} fps grid (tolerance {TOLERANCE_S} s): its samples are not evenly spaced")
    return fps


def _motor_state_index(trial: Trial) -> np.ndarray:
    labels = [e.state for e in trial.motor_events]
    unknown = sorted(set(labels) - set(MOTOR_STATE_NAMES))
    if unknown:
        raise ExportError(f"trial {trial.trial_id}: unknown motor state(s) {', '.join(unknown)} "
                          f"(known: {', '.join(MOTOR_STATE_NAMES)})")
    if not labels:
        raise ExportError(f"trial {trial.trial_id}: no motor events")
    codes = np.array([MOTOR_STATE_NAMES.index(s) for s in labels], dtype=np.int64)
    event_times = np.array([e.time for e in trial.motor_events], dtype=float)
    return codes[latest_at_or_before(event_times, trial.times)]


def episode_frames(trial: Trial, fps: int) -> dict[str, np.ndarray]:
    """The per-frame feature arrays of one trial (without the dataset's
    episode_index, index and task_index), as the export writes them."""
    k = len(trial.times)
    if len(trial.command_times) == 0:
        raise ExportError(f"trial {trial.trial_id}: no motor commands recorded (a file from "
                          "before /commands), so no action to export")
    frame_index = np.arange(k, dtype=np.int64)
    done = np.zeros(k, dtype=bool)
    done[-1] = True
    success = np.zeros(k, dtype=bool)
    success[-1] = bool(trial.outcome.success)
    joints = np.asarray(trial.joint_positions)[latest_at_or_before(trial.joint_times, trial.times)]
    actions = np.asarray(trial.commands)[latest_at_or_before(trial.command_times, trial.times)]
    return {
        "observation.state": np.asarray(trial.signals, dtype=np.float32),
        "observation.joint_positions": joints.astype(np.float32),
        "action": actions.astype(np.float32),
        "motor_state": _motor_state_index(trial),
        "next.done": done,
        "next.success": success,
        "timestamp": (frame_index / fps).astype(np.float32),
        "frame_index": frame_index,
    }


def _features(channel_names, joint_names) -> dict[str, dict]:
    """info.json's features, in the data files' column order."""
    def vector(names):
        return {"dtype": "float32", "shape": [len(names)], "names": list(names)}

    def scalar(dtype, names=None):
        return {"dtype": dtype, "shape": [1], "names": names}

    return {
        "observation.state": vector(channel_names),
        "observation.joint_positions": vector(joint_names),
        "action": vector(COMMAND_NAMES),
        "motor_state": scalar("int64", list(MOTOR_STATE_NAMES)),
        "next.done": scalar("bool"),
        "next.success": scalar("bool"),
        # LeRobot's DEFAULT_FEATURES, last as its writer puts them
        "timestamp": scalar("float32"),
        "frame_index": scalar("int64"),
        "episode_index": scalar("int64"),
        "index": scalar("int64"),
        "task_index": scalar("int64"),
    }


# ---------------------------------------------------------------- stats ----


def _check_alike(trials: Sequence[Trial]) -> tuple[int, tuple[str, ...], tuple[str, ...]]:
    """(fps, channel names, joint names) every trial shares, or ExportError."""
    first = trials[0]
    for t in trials[1:]:
        if t.channels != first.channels:
            raise ExportError(
                f"trials {first.trial_id} and {t.trial_id} have different channel tables "
                f"({len(first.channels)} and {len(t.channels)} channels): one LeRobot dataset "
                "has one observation.state")
        if tuple(t.joint_names) != tuple(first.joint_names):
            raise ExportError(f"trials {first.trial_id} and {t.trial_id} have different joints: "
                              f"{', '.join(first.joint_names)} and {', '.join(t.joint_names)}")
    rates = {}
    for t in trials:
        rates.setdefault(frame_rate(t), t.trial_id)
    if len(rates) > 1:
        said = ", ".join(f"{fps} fps ({tid})" for fps, tid in sorted(rates.items()))
        raise ExportError(f"the trials' buses run at different rates: {said}; one LeRobot "
                          "dataset has one fps")
    return next(iter(rates)), first.channel_names, tuple(first.joint_names)



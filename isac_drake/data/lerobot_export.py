"""Trials as a LeRobotDataset: LeRobot's on-disk format, codebase version
v3.0, written with pyarrow alone (LeRobot itself is not needed to write it,
only to read it). numpy + pyarrow (no pydrake, no lerobot).

One episode per trial, in the order of the trial ids; one frame per bus
sample, at the bus's rate. What `LeRobotDataset(repo_id, root=DIR)` reads:

    DIR/meta/info.json                         codebase_version, fps, features, totals
    DIR/meta/stats.json                        per feature: min max mean std count q01..q99
    DIR/meta/tasks.parquet                     the task strings (a pandas frame indexed by task)
    DIR/meta/episodes/chunk-000/file-000.parquet   one row per episode: its frames'
                                               range, its data file, its stats/<feature>/<stat>
    DIR/data/chunk-CCC/file-FFF.parquet        the frames, whole episodes per file
    DIR/meta/isac_trials.json                  each episode's trial (LeRobot ignores it)
    DIR/videos/observation.images.head/chunk-CCC/file-FFF.mp4
                                               with `video`: the head camera, whole
                                               episodes per file (PyAV; see below)

The layout follows LeRobot's own writer (lerobot/datasets/lerobot_dataset.py
and utils.py of lerobot 0.4.4: DEFAULT_DATA_PATH, DEFAULT_EPISODES_PATH,
create_empty_dataset_info; compute_stats.py for the stats' keys).

Per frame (the bus sample at time t of a trial):

    observation.state            float32 (19,)  the bus channels, names = channel names
    observation.joint_positions  float32 (9,)   the latest joint sample at or before t
    action                       float32 (7,)   the latest command at or before t (x y z
                                                roll pitch yaw fingers: held between commands)
    motor_state                  int64          the motor state at t, an index into
                                                MOTOR_STATE_NAMES (info.json's names)
    next.done                    bool           True on the episode's last frame only
    next.success                 bool           the physics' outcome on the last frame,
                                                False on every other
    timestamp                    float32        frame_index / fps: time since the trial's
                                                first bus sample
    frame_index, episode_index, index, task_index   int64

observation.images.head (with `video` only): the head camera's colour image
at the frame's bus time, (H, W, 3) uint8, as LeRobot's videos: info.json's
feature has dtype "video" and its stream's info, the frames are encoded
with PyAV at the dataset's fps (LeRobot's codec, libsvtav1 with its
settings, where this PyAV has it; else libx264, else mpeg4), yuv420p; the
episodes table says each episode's video file and its span in it
(videos/<key>/from_timestamp, to_timestamp). Its stats are per colour
channel in [0, 1], shape (3, 1, 1), as LeRobot's; exact, from the pixels'
histograms. Where the frames come from is the caller's: `video(trial)`
gives a trial's frames (the sim layer renders them; this module has no
pydrake).

next.success: LeRobot's simulated datasets (PushT) set it on every frame
after which the task counts as done. A trial's grasp is judged once, by the
pull test at its end, so only the last frame can say it held.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from isac_drake.data.errors import DatasetError
from isac_drake.data.motor import MotorState
from isac_drake.data.trial import COMMAND_NAMES, PAPER_POLE_SIZE, Trial, object_label

__all__ = ["CODEBASE_VERSION", "MOTOR_STATE_NAMES", "VIDEO_KEY", "ExportError", "LeRobotExport",
           "episode_frames", "export_lerobot", "feature_stats", "frame_rate",
           "latest_at_or_before", "task_text", "video_codec"]

CODEBASE_VERSION = "v3.0"
ROBOT_TYPE = "isac"
SIDECAR_PATH = "meta/isac_trials.json"
SIDECAR_FORMAT = "isac_drake.lerobot_trials"
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
TASKS_PATH = "meta/tasks.parquet"
CHUNKS_SIZE = 1000  # files per chunk folder, LeRobot's default
DATA_FILES_SIZE_IN_MB = 100  # LeRobot's default: a data file holds whole episodes up to this
VIDEO_FILES_SIZE_IN_MB = 200  # LeRobot's default: a video file holds whole episodes up to this
VIDEO_KEY = "observation.images.head"
VIDEO_PATH = "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4"
PIX_FMT = "yuv420p"
# The encoders in order of preference with their options. LeRobot encodes
# with libsvtav1 by default, g=2 (a key frame every 2 frames: its loader
# seeks to one before each frame it reads), crf 30, preset 12; the others
# are the fallbacks its decoders also read, at the same GOP.
ENCODERS = (("libsvtav1", {"g": "2", "crf": "30", "preset": "12"}),
            ("libx264", {"g": "2", "crf": "30"}),
            ("mpeg4", {"g": "2", "qscale": "3"}))
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)  # LeRobot's DEFAULT_QUANTILES: keys q01..q99
# LeRobotDataset's default tolerance_s: how far a frame may sit off its 1/fps grid.
TOLERANCE_S = 1e-4
RATE_TOLERANCE = 1e-6  # relative: a rate this close to a whole number is that number
# Loggers of one simulator clock sample "at" the same instant up to float
# rounding; a sample this close after a bus time counts as at it.
SAME_TIME_S = 1e-9
MOTOR_STATE_NAMES = tuple(m.label for m in MotorState)
EXTRA_NAME = "export"  # pip install 'isac_drake[export]'


class ExportError(DatasetError):
    """Trials that cannot be exported as asked (the command line reports it
    as a user error, and nothing is written)."""


@dataclass(frozen=True)
class LeRobotExport:
    """What `export_lerobot` wrote: the folder, its counts and its task."""

    out: Path
    episodes: int
    frames: int
    fps: int
    task: str
    data_files: int
    video_files: int = 0
    video_codec: str | None = None  # the encoder, e.g. libsvtav1


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ExportError(f"the LeRobot export needs pyarrow, which is not installed: "
                          f"pip install 'isac_drake[{EXTRA_NAME}]'") from None
    return pa, pq


def _av():
    try:
        import av
    except ImportError:
        raise ExportError(f"--video needs PyAV (av), which is not installed: "
                          f"pip install 'isac_drake[{EXTRA_NAME}]'") from None
    return av


def video_codec() -> str:
    """The encoder the video is written with: the first of ENCODERS this
    PyAV has (ExportError without PyAV, or with none of them)."""
    av = _av()
    for name, _ in ENCODERS:
        if name in av.codecs_available:
            return name
    raise ExportError(f"PyAV {av.__version__} has none of the encoders "
                      f"{', '.join(n for n, _ in ENCODERS)}")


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


class _VideoWriter:
    """Encodes episodes' frames, one after the other, into
    videos/VIDEO_KEY/chunk-CCC/file-FFF.mp4 under `root`: whole episodes per
    file, a new file once one has reached `limit_bytes` (its encoded
    packets' sizes: what is on disk lags behind the muxer's buffer), as
    LeRobot's writer does. Frame n of a file has pts n in a 1/fps time
    base, so an episode's frames sit at from_timestamp + frame_index / fps."""

    def __init__(self, root: Path, fps: int, limit_bytes: float):
        self.av = _av()
        self.codec = video_codec()
        self.options = dict(ENCODERS)[self.codec]
        # SVT-AV1 prints its whole configuration on stderr at every file
        # opened unless told its log level (1: errors) by its environment.
        os.environ.setdefault("SVT_LOG", "1")
        self.root, self.fps, self.limit = root, fps, limit_bytes
        self.files, self.shape = 0, None
        self._container = self._stream = self._path = None
        self._frames = self._bytes = 0  # in the open file

    def _open(self) -> None:
        chunk, file = _location(self.files)
        self._path = self.root / VIDEO_PATH.format(video_key=VIDEO_KEY, chunk_index=chunk,
                                                   file_index=file)
        self._path.parent.mkdir(parents=True, exist_ok=True)
        self._container = self.av.open(str(self._path), "w")
        stream = self._container.add_stream(self.codec, rate=self.fps, options=self.options)
        stream.width, stream.height = self.shape[1], self.shape[0]
        stream.pix_fmt = PIX_FMT
        stream.time_base = Fraction(1, self.fps)
        self._stream, self._frames, self._bytes = stream, 0, 0
        self.files += 1

    def _close(self) -> None:
        if self._container is not None:
            self._mux(None)  # flush the encoder
            self._container.close()
            self._container = None

    def _mux(self, frame) -> None:
        packets = self._stream.encode(frame)
        self._bytes += sum(p.size for p in packets)
        self._container.mux(packets)

    def episode(self, trial: Trial, frames: Iterable[np.ndarray], length: int) -> dict:
        """Encodes one episode's `length` frames ((H, W, 3) uint8 each);
        returns its episodes-table video columns and its stats."""
        if self._container is not None and self._bytes >= self.limit:
            self._close()
        hist, k, start = None, 0, None
        for frame in frames:
            frame = np.asarray(frame)
            if self.shape is None:
                if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
                    raise ExportError(f"trial {trial.trial_id}: a video frame must be "
                                      f"(H, W, 3) uint8, not {frame.shape} {frame.dtype}")
                self.shape = frame.shape
            if frame.shape != self.shape or frame.dtype != np.uint8:
                raise ExportError(f"trial {trial.trial_id}: frame {k} is {frame.shape} "
                                  f"{frame.dtype}, the video's frames {self.shape} uint8")
            if k >= length:
                raise ExportError(f"trial {trial.trial_id}: more video frames than its "
                                  f"{length} bus samples")
            if self._container is None:
                self._open()
            if start is None:
                start = self._frames
            vf = self.av.VideoFrame.from_ndarray(np.ascontiguousarray(frame), format="rgb24")
            vf.pts = self._frames
            self._mux(vf)
            self._frames += 1
            h = np.stack([np.bincount(frame[..., c].ravel(), minlength=256) for c in range(3)])
            hist = h if hist is None else hist + h
            k += 1
        if k != length:
            raise ExportError(f"trial {trial.trial_id}: {k} video frames for its "
                              f"{length} bus samples")
        chunk, file = _location(self.files - 1)
        prefix = f"videos/{VIDEO_KEY}"
        return {f"{prefix}/chunk_index": chunk, f"{prefix}/file_index": file,
                f"{prefix}/from_timestamp": start / self.fps,
                f"{prefix}/to_timestamp": (start + k) / self.fps,
                "hist": hist, "stats": _histogram_stats(hist, k)}

    def finish(self) -> dict:
        """Closes the last file; returns the video's info (LeRobot's
        get_video_info, read back from the first file)."""
        self._close()
        with self.av.open(str(self.root / VIDEO_PATH.format(
                video_key=VIDEO_KEY, chunk_index=0, file_index=0))) as f:
            v = f.streams.video[0]
            return {"video.height": v.height, "video.width": v.width,
                    "video.codec": v.codec_context.codec.canonical_name,
                    "video.pix_fmt": v.codec_context.pix_fmt, "video.is_depth_map": False,
                    "video.fps": int(v.base_rate), "video.channels": 3, "has_audio": False}

    def abort(self) -> None:
        try:
            self._close()
        except Exception:  # the export is failing already; its folder goes
            pass


def _video_feature(shape, info: dict) -> dict:
    return {"dtype": "video", "shape": list(shape), "names": ["height", "width", "channels"],
            "info": info}


# --------------------------------------------------------------- export ----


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


def _object(trial: Trial) -> dict:
    pole = trial.pole
    kind, size = (pole.kind, pole.size) if pole is not None else ("pole", PAPER_POLE_SIZE)
    return {"kind": kind, "size": size, "label": object_label(kind, size)}


def task_text(trials: Sequence[Trial]) -> str:
    """The one task of the dataset, naming the object when every trial has the same kind."""
    kinds = {_object(t)["kind"] for t in trials}
    return f"reach for the {kinds.pop() if len(kinds) == 1 else 'object'} and grasp it"


def _episode_record(i: int, trial: Trial, frames: int) -> dict:
    pole, out = trial.pole, trial.outcome
    known = pole is not None and pole.lean_known
    return {
        "episode_index": i,
        "trial_id": trial.trial_id,
        "frames": frames,
        "first_bus_time_s": float(trial.times[0]),
        "category": int(trial.category),
        "seed": int(trial.seed),
        "autonomous": trial.autonomous,
        "object": _object(trial),
        "lean_deg": [float(a) for a in pole.lean_deg] if known else None,
        "turn_deg": float(pole.turn_deg) if pole is not None else None,
        "pole_found": trial.pole_found,
        "servo_lost": trial.servo_lost,
        "outcome": {"success": bool(out.success), "slip_m": float(out.slip_m),
                    "grip_force_n": float(out.grip_force_n),
                    "pull_force_n": float(out.pull_force_n),
                    "pad_forces_n": [float(f) for f in out.pad_forces_n],
                    "pad_names": list(out.pad_names)},
        "draws": {k: (v if isinstance(v, bool) else float(v)) for k, v in trial.draws.items()},
    }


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


def _tasks_table(pa, tasks: list[str]):
    """meta/tasks.parquet as pandas writes LeRobot's frame (task strings as
    its index, a task_index column): pandas' schema metadata says which
    column is the index, so pd.read_parquet gives the frame back."""
    index = "__index_level_0__"
    pandas_meta = {
        "index_columns": [index],
        "column_indexes": [{"name": None, "field_name": None, "pandas_type": "unicode",
                            "numpy_type": "object", "metadata": {"encoding": "UTF-8"}}],
        "columns": [{"name": "task_index", "field_name": "task_index", "pandas_type": "int64",
                     "numpy_type": "int64", "metadata": None},
                    {"name": None, "field_name": index, "pandas_type": "unicode",
                     "numpy_type": "object", "metadata": None}],
        "creator": {"library": "pyarrow", "version": pa.__version__},
        "pandas_version": "2.2.3",
    }
    table = pa.table({"task_index": pa.array(range(len(tasks)), type=pa.int64()),
                      index: pa.array(tasks, type=pa.string())})
    return table.replace_schema_metadata({"pandas": json.dumps(pandas_meta)})


def _write_json(path: Path, data) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=4, ensure_ascii=False, allow_nan=False) + "\n",
                    encoding="utf-8")


def export_lerobot(trials: Sequence[Trial], out: str | os.PathLike, *,
                   data_files_size_in_mb: float = DATA_FILES_SIZE_IN_MB,
                   video: Callable[[Trial], Iterable[np.ndarray]] | None = None,
                   video_files_size_in_mb: float = VIDEO_FILES_SIZE_IN_MB) -> LeRobotExport:
    """Write `trials` (e.g. a `load_dataset` Dataset) as a LeRobotDataset
    (format v3.0) into the new folder `out`.

    One episode per trial, sorted by trial id. Raises ExportError, having
    written nothing, when `out` exists, there is no trial, the trials'
    channel tables, joints or bus rates differ, a rate is no whole number of
    frames per second, a trial has no commands, or pyarrow is missing. The
    folder appears whole under its name or not at all (it is written
    beside it, then renamed). A data file holds whole episodes up to about
    `data_files_size_in_mb` (uncompressed), then the next file begins.

    video: a trial's head-camera frames, one (H, W, 3) uint8 image per bus
    sample (apps.trial_video.head_camera_frames renders them), read as they
    are encoded: adds the feature VIDEO_KEY, its mp4 files (a file holds
    whole episodes up to about `video_files_size_in_mb` on disk). An
    ExportError from it (a trial that cannot give its frames), too few or
    too many frames, or PyAV missing: nothing written.
    """
    out = Path(out)
    if out.exists() or out.is_symlink():
        raise ExportError(f"{out} already exists; the export writes a new folder (remove it, "
                          "or give another --out)")
    trials = sorted(trials, key=lambda t: t.trial_id)
    if not trials:
        raise ExportError("no trials to export")
    pa, pq = _pyarrow()
    codec = video_codec() if video is not None else None  # refuses before any work without av
    fps, channel_names, joint_names = _check_alike(trials)
    features = _features(channel_names, joint_names)
    task = task_text(trials)
    episodes = _numbered_episodes(trials, fps)
    tables = [pa.table({f: _arrow_column(pa, e[f], features[f]["dtype"]) for f in features})
              for e in episodes]
    files, file_of = _pack_files(tables, data_files_size_in_mb * 1024 ** 2)
    total = sum(len(e["index"]) for e in episodes)
    stats = {f: feature_stats(np.concatenate([e[f] for e in episodes])) for f in features}
    sidecar = _sidecar(trials, episodes, task=task, fps=fps, joint_names=joint_names)
    video_files = []

    def write(tmp: Path) -> None:
        info_features, videos = dict(features), None
        if video is not None:  # encoded first: the tables say where each episode's frames are
            videos, info = _encode_videos(tmp, trials, episodes, video, fps=fps,
                                          limit_bytes=video_files_size_in_mb * 1024 ** 2)
            video_files.append(info.pop("files"))
            info_features = _with_video(features, _video_feature(info.pop("shape"), info))
            stats[VIDEO_KEY] = _histogram_stats(sum(v.pop("hist") for v in videos), total)
            sidecar["video"] = {"key": VIDEO_KEY, "source": "the head camera's colour image at "
                                "each bus time, rendered from the trial simulated again",
                                "encoder": codec}
        jsons = {"meta/info.json": _info(info_features, fps=fps, episodes=len(episodes),
                                         frames=total,
                                         data_files_size_in_mb=data_files_size_in_mb,
                                         video_files_size_in_mb=video_files_size_in_mb,
                                         videos=video is not None),
                 "meta/stats.json": _stats_json(stats), SIDECAR_PATH: sidecar}
        meta = _episodes_table(pa, episodes, file_of, features=features, task=task,
                               videos=videos)
        _write_files(tmp, pa, pq, files=files, tables=tables, meta=meta, task=task, jsons=jsons)

    _write_atomically(out, write)
    return LeRobotExport(out=out, episodes=len(episodes), frames=total, fps=fps, task=task,
                         data_files=len(files), video_files=video_files[0] if video_files else 0,
                         video_codec=codec)


def _encode_videos(root: Path, trials, episodes, video, *, fps: int,
                   limit_bytes: float) -> tuple[list[dict], dict]:
    """Each episode's frames (video(trial)) encoded under `root`: (each
    episode's video columns, stats and histogram; the video's info, with
    its frame shape and number of files)."""
    writer = _VideoWriter(root, fps, limit_bytes)
    try:
        rows = [writer.episode(t, video(t), len(e["index"])) for t, e in zip(trials, episodes)]
        info = writer.finish()
    except BaseException:
        writer.abort()
        raise
    return rows, {**info, "shape": writer.shape, "files": writer.files}


def _with_video(features: dict, feature: dict) -> dict:
    """info.json's features with the video after the observations (the
    data files' columns keep their order: a video is no column)."""
    out = {}
    for name, ft in features.items():
        out[name] = ft
        if name == "observation.joint_positions":
            out[VIDEO_KEY] = feature
    return out


def _numbered_episodes(trials, fps: int) -> list[dict]:
    """Each trial's frames (episode_frames) with their episode, global and
    task indices."""
    episodes, start = [], 0
    for i, trial in enumerate(trials):
        frames = episode_frames(trial, fps)
        k = len(frames["frame_index"])
        frames["episode_index"] = np.full(k, i, dtype=np.int64)
        frames["index"] = np.arange(start, start + k, dtype=np.int64)
        frames["task_index"] = np.zeros(k, dtype=np.int64)
        episodes.append(frames)
        start += k
    return episodes


def _pack_files(tables, limit_bytes: float) -> tuple[list[list[int]], list[int]]:
    """Whole episodes per data file, up to the size limit: (each file's
    episodes, each episode's file)."""
    file_of, files, size = [], [[]], 0
    for i, table in enumerate(tables):
        if files[-1] and size + table.nbytes > limit_bytes:
            files.append([])
            size = 0
        files[-1].append(i)
        size += table.nbytes
        file_of.append(len(files) - 1)
    return files, file_of


def _location(n: int) -> tuple[int, int]:
    """(chunk, file) of the n-th file: chunks of CHUNKS_SIZE files."""
    return divmod(n, CHUNKS_SIZE)


def _episodes_table(pa, episodes, file_of, *, features: dict, task: str, videos=None):
    """meta/episodes' table: one row per episode, its frames' range, its
    data file and its stats/<feature>/<stat>."""
    columns = {"episode_index": [], "tasks": [], "length": [], "data/chunk_index": [],
               "data/file_index": [], "dataset_from_index": [], "dataset_to_index": []}
    ep_stats = {f"stats/{f}/{s}": [] for f in features
                for s in ("min", "max", "mean", "std", "count", *(
                    f"q{round(q * 100):02d}" for q in QUANTILES))}
    for i, e in enumerate(episodes):
        chunk, file = _location(file_of[i])
        columns["episode_index"].append(i)
        columns["tasks"].append([task])
        columns["length"].append(len(e["index"]))
        columns["data/chunk_index"].append(chunk)
        columns["data/file_index"].append(file)
        columns["dataset_from_index"].append(int(e["index"][0]))
        columns["dataset_to_index"].append(int(e["index"][-1]) + 1)
        for f in features:
            for s, a in feature_stats(e[f]).items():
                ep_stats[f"stats/{f}/{s}"].append(a)
    video_columns = {}
    if videos is not None:
        prefix = f"videos/{VIDEO_KEY}"
        for c, kind in (("chunk_index", pa.int64()), ("file_index", pa.int64()),
                        ("from_timestamp", pa.float64()), ("to_timestamp", pa.float64())):
            video_columns[f"{prefix}/{c}"] = pa.array([v[f"{prefix}/{c}"] for v in videos],
                                                      type=kind)
        for s in videos[0]["stats"]:
            video_columns[f"stats/{VIDEO_KEY}/{s}"] = _stats_column(
                pa, [v["stats"][s] for v in videos])
    return pa.table({
        "episode_index": pa.array(columns["episode_index"], type=pa.int64()),
        "tasks": pa.array(columns["tasks"], type=pa.list_(pa.string())),
        **{c: pa.array(columns[c], type=pa.int64()) for c in list(columns)[2:]},
        **video_columns,
        **{c: _stats_column(pa, rows) for c, rows in ep_stats.items()},
        # every episode's row lies in the one episodes file
        "meta/episodes/chunk_index": pa.array([0] * len(episodes), type=pa.int64()),
        "meta/episodes/file_index": pa.array([0] * len(episodes), type=pa.int64()),
    })


def _info(features: dict, *, fps: int, episodes: int, frames: int,
          data_files_size_in_mb: float, video_files_size_in_mb: float = VIDEO_FILES_SIZE_IN_MB,
          videos: bool = False) -> dict:
    """meta/info.json (LeRobot's create_empty_dataset_info keys)."""
    return {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": ROBOT_TYPE,
        "total_episodes": episodes,
        "total_frames": int(frames),
        "total_tasks": 1,
        "chunks_size": CHUNKS_SIZE,
        "data_files_size_in_mb": data_files_size_in_mb,
        "video_files_size_in_mb": video_files_size_in_mb,
        "fps": fps,
        "splits": {"train": f"0:{episodes}"},
        "data_path": DATA_PATH,
        "video_path": VIDEO_PATH if videos else None,
        "features": features,
    }


def _sidecar(trials, episodes, *, task: str, fps: int, joint_names) -> dict:
    """meta/isac_trials.json: each episode's trial, and the tables' units."""
    return {
        "format": SIDECAR_FORMAT,
        "format_version": 1,
        "task": task,
        "fps": fps,
        "channels": [{"name": c.name, "unit": c.unit, "sensor": c.sensor}
                     for c in trials[0].channels],
        "joint_names": list(joint_names),
        "command_names": list(COMMAND_NAMES),
        "motor_states": list(MOTOR_STATE_NAMES),
        "alignment": "each frame is a bus sample; observation.joint_positions, action and "
                     "motor_state are the latest joint sample, command and motor event at "
                     "or before its time",
        "episodes": [_episode_record(i, t, len(e["index"]))
                     for i, (t, e) in enumerate(zip(trials, episodes))],
    }


def _write_files(tmp: Path, pa, pq, *, files, tables, meta, task: str, jsons: dict) -> None:
    """Every file of the export into the folder `tmp`."""
    for n, members in enumerate(files):
        chunk, file = _location(n)
        path = tmp / DATA_PATH.format(chunk_index=chunk, file_index=file)
        path.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(pa.concat_tables([tables[i] for i in members]), path)
    path = tmp / EPISODES_PATH.format(chunk_index=0, file_index=0)
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(meta, path)
    pq.write_table(_tasks_table(pa, [task]), tmp / TASKS_PATH)
    for name, value in jsons.items():
        _write_json(tmp / name, value)


def _write_atomically(out: Path, write) -> None:
    """write(tmp) into a folder beside `out`, then renamed to it: `out`
    appears whole or not at all."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.", suffix=".tmp"))
    try:
        write(tmp)
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp's 0700 -> what mkdir would give
        if out.exists() or out.is_symlink():
            raise ExportError(f"{out} appeared while the export was written; it is left as it is")
        os.rename(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask

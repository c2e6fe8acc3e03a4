"""`export_lerobot`: the episodes, the data files, meta/ and the sidecar,
written beside the folder and renamed into place."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

import numpy as np

from isac_drake.data.lerobot_export.common import (
    CHUNKS_SIZE,
    CODEBASE_VERSION,
    DATA_FILES_SIZE_IN_MB,
    DATA_PATH,
    EPISODES_PATH,
    MOTOR_STATE_NAMES,
    QUANTILES,
    ROBOT_TYPE,
    SIDECAR_FORMAT,
    SIDECAR_PATH,
    TASKS_PATH,
    VIDEO_FILES_SIZE_IN_MB,
    VIDEO_KEY,
    VIDEO_PATH,
    ExportError,
    LeRobotExport,
    _location,
    _pyarrow,
)
from isac_drake.data.lerobot_export.frames import (
    _check_alike,
    _features,
    episode_frames,
)
from isac_drake.data.lerobot_export.stats import (
    _arrow_column,
    _histogram_stats,
    _stats_column,
    _stats_json,
    feature_stats,
)
from isac_drake.data.lerobot_export.video import (
    _encode_videos,
    _video_feature,
    _with_video,
    video_codec,
)
from isac_drake.data.trial import COMMAND_NAMES, PAPER_POLE_SIZE, Trial, object_label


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

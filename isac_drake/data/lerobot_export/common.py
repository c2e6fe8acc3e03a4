"""The export's layout constants, its error and what it returns."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from isac_drake.data.errors import DatasetError
from isac_drake.data.motor import MotorState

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

def _location(n: int) -> tuple[int, int]:
    """(chunk, file) of the n-th file: chunks of CHUNKS_SIZE files."""
    return divmod(n, CHUNKS_SIZE)

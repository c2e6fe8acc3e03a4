"""The head camera's video: the encoder (PyAV), whole episodes per mp4, the
feature's info and stats. The frames come from the caller."""

from __future__ import annotations

import os
from collections.abc import Iterable
from fractions import Fraction
from pathlib import Path

import numpy as np

from isac_drake.data.lerobot_export.common import (
    ENCODERS,
    EXTRA_NAME,
    PIX_FMT,
    VIDEO_KEY,
    VIDEO_PATH,
    ExportError,
    _location,
)
from isac_drake.data.lerobot_export.stats import _histogram_stats
from isac_drake.data.trial import Trial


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



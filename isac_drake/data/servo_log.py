"""The reach's servo in a trial file: its /servo group (layout in
`trial_file`'s docstring). A file holds no NaN: what a frame without the
marker did not measure, and the placement of a reach that never ended, are
written as 0 beside their flag and read back as NaN."""

from __future__ import annotations

import h5py
import numpy as np

from isac_drake.data.hdf5_fields import Problem, array, attr, floats, get
from isac_drake.data.trial import ServoFrame, ServoRecord

_WIDTHS = {"time": 1, "marker_xyz": 3, "marker_fk_xyz": 3, "uv": 2, "pixels": 1,
           "correction_xy": 2, "residual_m": 1}
_MEASURED = ("marker_xyz", "uv", "residual_m")  # NaN without the marker


def write_servo(g: h5py.Group, record: ServoRecord) -> None:
    g.attrs["mode"] = record.mode
    g.attrs["lost"] = bool(record.lost)
    g.attrs["taught_offset_m"] = np.array(record.taught_offset_m, dtype=np.float64)
    placed = np.array(record.placed_offset_m, dtype=np.float64)
    g.attrs["reach_ended"] = bool(np.all(np.isfinite(placed)))
    g.attrs["placed_offset_m"] = np.nan_to_num(placed, nan=0.0)
    frames = record.frames
    array(g, "found", [int(f.found) for f in frames], dtype=np.int64)
    for name, width in _WIDTHS.items():
        rows = np.array([getattr(f, name) for f in frames], dtype=np.float64).reshape(
            len(frames), width)
        array(g, name, np.nan_to_num(rows, nan=0.0) if name in _MEASURED else rows)


def read_servo(g: h5py.Group) -> ServoRecord:
    found = np.asarray(get(g, "found")[()], dtype=bool)
    n = len(found)
    cols = {}
    for name, width in _WIDTHS.items():
        a = floats(g, name)
        if a.size != n * width:
            raise Problem(f"shape mismatch: servo/{name} has {a.size} values for {n} frames "
                          f"({width} each)")
        a = a.reshape(n, width)
        if name in _MEASURED:
            a[~found] = np.nan
        cols[name] = a
    frames = tuple(
        ServoFrame(time=float(cols["time"][i, 0]), found=bool(found[i]),
                   marker_xyz=tuple(map(float, cols["marker_xyz"][i])),
                   marker_fk_xyz=tuple(map(float, cols["marker_fk_xyz"][i])),
                   uv=tuple(map(float, cols["uv"][i])), pixels=int(cols["pixels"][i, 0]),
                   correction_xy=tuple(map(float, cols["correction_xy"][i])),
                   residual_m=float(cols["residual_m"][i, 0]))
        for i in range(n))
    vectors = {}
    for name in ("taught_offset_m", "placed_offset_m"):
        v = np.asarray(attr(g, name), dtype=float)
        if v.shape != (3,):
            raise Problem(f"servo/{name} must be 3 numbers, got shape {v.shape}")
        vectors[name] = v
    if not bool(attr(g, "reach_ended")):
        vectors["placed_offset_m"] = np.full(3, np.nan)
    return ServoRecord(mode=str(attr(g, "mode")), lost=bool(attr(g, "lost")),
                       taught_offset_m=tuple(map(float, vectors["taught_offset_m"])),
                       placed_offset_m=tuple(map(float, vectors["placed_offset_m"])),
                       frames=frames)


def servo_scalars(record: ServoRecord):
    """(trial-file field, value) of the servo's floats that must be finite."""
    for i, v in enumerate(record.taught_offset_m):
        yield f"servo/taught_offset_m, element {i}", v
    for k, f in enumerate(record.frames):
        names = ("time", "marker_fk_xyz", "correction_xy") + (_MEASURED if f.found else ())
        for name in names:
            for j, v in enumerate(np.atleast_1d(getattr(f, name))):
                yield f"servo/{name}, frame {k}, column {j}", v

"""The trial file: one HDF5 file per trial, written atomically, read back
validated. numpy + h5py only, so the files can be read from any language
with an HDF5 library.

A trial file appears under its final name only once it is complete
(`isac_drake.data.atomic`). A trial_id is 1-128 characters from
``A-Z a-z 0-9 _ . + -`` and starts with a letter or digit (e.g.
``cat+10_0003``); the file is ``<folder>/<trial_id>.h5``.

Trial file (``<trial_id>.h5``, FORMAT_VERSION = 1)
---------------------------------------------------
Strings are variable-length UTF-8; floats are float64 little-endian; integers
are int64. Arrays with at least one element are gzip-compressed (with
shuffle). K = bus samples, N = channels, M = motor events, K_q = joint
samples, n_q = joints.

    /  attrs: format = "isac_drake.trial"      (str)
              format_version = 1               (int)
              trial_id                         (str, equals the file stem)
              category                         (int, commanded wrist roll, deg)
              seed                             (int)
    /scenario_text        scalar string
    /times                (K,)       float64, strictly increasing [s]
    /signals              (K, N)     float64, column j is channel j
    /channel_names        (N,)       string
    /channel_units        (N,)       string
    /channel_sensors      (N,)       string ("S1".."S7")
    /motor_events/time    (M,)       float64 [s], non-decreasing
    /motor_events/state   (M,)       string
    /joint_times          (K_q,)     float64, strictly increasing [s]
    /joint_positions      (K_q, n_q) float64
    /joint_names          (n_q,)     string
    /outcome  group, attrs: success (bool, HDF5 enum FALSE/TRUE), slip_m,
              grip_force_n, pull_force_n (float64), pad_forces_n (float64
              array), pad_names (string array), first_contact_s (float64;
              absent: none): one attr per `Outcome` field
    /operator group, attrs: the trial's draws (`Trial.draws`: the operator
              model's, or the autonomous trial's parameters), one float64
              each, a flag (`trial.DRAW_FLAGS`) bool (HDF5 enum FALSE/TRUE;
              a float64 0/1 flag is read as the flag)
    /commands (optional: a trial file without it has no commands)
        times  (K_c,)     float64 [s]
        values (K_c, 7)   float64, columns `trial.COMMAND_NAMES`
        names  (7,)       string
    /supervisor (optional: autonomous trials), D = decisions, C = categories
        time, episode_end, roll_estimate_deg, correction_deg, latency_ms
                          (D,) float64
        category          (D,) int64
        low_confidence    (D,) int64 (0/1)
        categories        (C,) int64
        scores            (D, C) float64
        cpu_ms            (D,) float64, the decision's thread CPU time (optional, likewise)
        verdict           (D,) string (optional)
        axis_verdicts     (D * 3,) string, roll pitch yaw of each decision (optional)
        estimate_deg, half_width_deg, fused_deg, fused_half_width_deg
                          (D, 3) float64, roll pitch yaw (optional, likewise)
        pitch_correction_deg, yaw_correction_deg (D,) float64 (optional)
    /pole (optional) group, attrs:
              true_xy, estimate_xy (2,) float64 [m], found (bool),
              radius_m, grasp_height (float64), source (str),
              lean_deg, estimate_lean_deg (2,) float64 [deg], lean_known
              (bool) (these three optional: a file without them reads
              as upright, lean_known False), kind (str: pole, tube),
              turn_deg (float64 [deg]), size (str), estimate_turn_deg,
              symmetry_deg (float64 [deg], 0: every turn alike)
              (optional: a file without them holds the paper's pole)
    /servo (optional: autonomous trials), F = the visual servo's frames
        attrs: mode (str: visual, open_loop), lost (bool), reach_ended
              (bool), taught_offset_m, placed_offset_m (3,) float64 [m]
              (placed: 0 when the reach never ended)
        found             (F,) int64 (0/1)
        time, pixels, residual_m (F,) float64 (residual: 0 without the marker)
        marker_xyz, marker_fk_xyz (F, 3) float64 [m] (marker_xyz: 0 without it)
        uv                (F, 2) float64 [px] (0 without the marker)
        correction_xy     (F, 2) float64 [m]

No NaN or inf is allowed in any float of the file (the arrays, the operator,
outcome, pole and servo attributes, commands, supervisor, servo, motor event
times).
"""

from __future__ import annotations

import dataclasses
import os
import re
import typing
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np

from isac_drake.data.atomic import atomic_write
from isac_drake.data.errors import TrialFileError
from isac_drake.data.hdf5_fields import STR as _STR
from isac_drake.data.hdf5_fields import Problem as _Problem
from isac_drake.data.hdf5_fields import array as _array
from isac_drake.data.hdf5_fields import attr as _attr
from isac_drake.data.hdf5_fields import floats as _floats
from isac_drake.data.hdf5_fields import get as _get
from isac_drake.data.hdf5_fields import strings as _strings
from isac_drake.data.hdf5_fields import strs as _strs
from isac_drake.data.servo_log import read_servo, write_servo
from isac_drake.data.supervisor_log import read_decisions, write_decisions
from isac_drake.data.trial import (
    COMMAND_NAMES, DRAW_FLAGS, Channel, MotorEvent, Outcome, PoleRecord, Trial)
from isac_drake.data.validation import trial_problem

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "check_trial_id",
    "load_trial",
    "read_trial_summary",
    "save_trial",
    "trial_path",
]

FORMAT = "isac_drake.trial"
FORMAT_VERSION = 1
"""Version of the trial-file layout (and of the dataset manifest); bump on any change."""
# The group of `Trial.draws`: its name is part of the layout every reader of
# this version knows, so it stays "operator" for autonomous trials too.
DRAWS_GROUP = "operator"

_SAFE_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+\-]{0,127}")
_WINDOWS_RESERVED = re.compile(r"(CON|PRN|AUX|NUL|COM[0-9]|LPT[0-9])(\..*)?", re.I)
_OUTCOME_TYPES = typing.get_type_hints(Outcome)
_POLE_TYPES = typing.get_type_hints(PoleRecord)


# ---------------------------------------------------------------- names ----


def check_trial_id(trial_id: str) -> str:
    """Return `trial_id` if it is a safe file name, else raise ValueError."""
    if not isinstance(trial_id, str) or not _SAFE_ID.fullmatch(trial_id):
        raise ValueError(
            f"trial_id {trial_id!r} is not a safe file name: use 1-128 "
            "characters from A-Z a-z 0-9 _ . + -, starting with a letter or digit"
        )
    if _WINDOWS_RESERVED.fullmatch(trial_id):
        raise ValueError(f"trial_id {trial_id!r} is a reserved file name on Windows")
    return trial_id


def trial_path(folder: str | os.PathLike, trial_id: str) -> Path:
    """The file a trial with this id is stored in: ``<folder>/<trial_id>.h5``."""
    return Path(folder) / f"{check_trial_id(trial_id)}.h5"


# -------------------------------------------------------------- writing ----


def _int64(value, name: str) -> np.int64:
    if not -(2**63) <= int(value) < 2**63:
        raise ValueError(f"{name} {value} does not fit in a 64-bit integer")
    return np.int64(value)


def _write_trial(f: h5py.File, trial: Trial) -> None:
    f.attrs["format"] = FORMAT
    f.attrs["format_version"] = np.int64(FORMAT_VERSION)
    f.attrs["trial_id"] = trial.trial_id
    f.attrs["category"] = _int64(trial.category, "category")
    f.attrs["seed"] = _int64(trial.seed, "seed")
    f.create_dataset("scenario_text", data=trial.scenario_text, dtype=_STR)
    _array(f, "times", trial.times)
    _array(f, "signals", trial.signals)
    _strings(f, "channel_names", (c.name for c in trial.channels))
    _strings(f, "channel_units", (c.unit for c in trial.channels))
    _strings(f, "channel_sensors", (c.sensor for c in trial.channels))
    ev = f.create_group("motor_events")
    _array(ev, "time", [e.time for e in trial.motor_events])
    _strings(ev, "state", (e.state for e in trial.motor_events))
    _array(f, "joint_times", trial.joint_times)
    _array(f, "joint_positions", trial.joint_positions)
    _strings(f, "joint_names", trial.joint_names)
    out = f.create_group("outcome")
    for fld in dataclasses.fields(Outcome):
        value, typ = getattr(trial.outcome, fld.name), _OUTCOME_TYPES[fld.name]
        if value is None:  # an optional field the trial has no value of: left out
            continue
        if typing.get_origin(typ) is tuple:
            elem = typing.get_args(typ)[0]
            dtype = _STR if elem is str else elem
            out.attrs.create(fld.name, np.array(list(value), dtype=dtype), dtype=dtype)
        else:
            out.attrs[fld.name] = _scalar(typ)(value)
    draws = f.create_group(DRAWS_GROUP, track_order=True)
    for name, value in trial.draws.items():
        draws.attrs[str(name)] = np.bool_(value) if name in DRAW_FLAGS else np.float64(value)
    if len(trial.command_times):
        cmd = f.create_group("commands")
        _array(cmd, "times", trial.command_times)
        _array(cmd, "values", trial.commands)
        _strings(cmd, "names", COMMAND_NAMES)
    if trial.decisions:
        write_decisions(f.create_group("supervisor"), trial.decisions)
    if trial.pole is not None:  # one attr per PoleRecord field
        g = f.create_group("pole")
        for name, value in dataclasses.asdict(trial.pole).items():
            g.attrs[name] = np.array(value, dtype=np.float64) if isinstance(value, tuple) else value
    if trial.servo is not None:
        write_servo(f.create_group("servo"), trial.servo)


def save_trial(trial: Trial, folder: str | os.PathLike) -> Path:
    """Write `trial` atomically to ``<folder>/<trial_id>.h5`` and return the path.

    The folder is created if needed. Raises FileExistsError if the trial file
    already exists (completed trials are never rewritten), ValueError for an
    unsafe trial_id or an invalid trial (NaN, shape mismatch, ...). Does not
    update the manifest: call `write_manifest` after a batch.
    """
    path = trial_path(folder, trial.trial_id)
    if path.exists():
        raise FileExistsError(f"{path} already exists; it is not rewritten")
    trial = trial.replace(
        times=np.asarray(trial.times, dtype=np.float64),
        signals=np.asarray(trial.signals, dtype=np.float64),
        joint_times=np.asarray(trial.joint_times, dtype=np.float64),
        joint_positions=np.asarray(trial.joint_positions, dtype=np.float64),
    )
    problem = trial_problem(trial)
    if problem:
        raise ValueError(f"trial {trial.trial_id} not saved: {problem}")

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as f:
            _write_trial(f, trial)

    atomic_write(path, write, overwrite=False)
    return path


# -------------------------------------------------------------- reading ----


def _check_format(f: h5py.File) -> None:
    if "format" not in f.attrs:
        raise _Problem("not an isac_drake trial file (no 'format' attribute)")
    fmt = f.attrs["format"]
    if isinstance(fmt, bytes):  # fixed-length string written by another tool
        fmt = fmt.decode("utf-8", "replace")
    if fmt != FORMAT:
        raise _Problem(f"not an isac_drake trial file (format is {fmt!r})")
    version = f.attrs.get("format_version")
    if version is None or int(version) != FORMAT_VERSION:
        raise _Problem(
            f"wrong format version: the file has version {version}, "
            f"this code reads version {FORMAT_VERSION}"
        )


def _read_channels(f: h5py.File) -> tuple[Channel, ...]:
    names, units = _strs(f, "channel_names"), _strs(f, "channel_units")
    sensors = _strs(f, "channel_sensors")
    if not len(names) == len(units) == len(sensors):
        raise _Problem(
            "shape mismatch: channel_names, channel_units and channel_sensors "
            "have different lengths"
        )
    return tuple(Channel(*c) for c in zip(names, units, sensors))


def _read_outcome(g: h5py.Group) -> Outcome:
    values = {}
    for fld in dataclasses.fields(Outcome):
        if fld.name not in g.attrs and fld.default is not dataclasses.MISSING:
            continue  # a field added since the file was written: its default
        raw, typ = _attr(g, fld.name), _OUTCOME_TYPES[fld.name]
        if typing.get_origin(typ) is tuple:
            elem = typing.get_args(typ)[0]
            values[fld.name] = tuple(elem(x) for x in np.atleast_1d(raw))
        else:
            values[fld.name] = _scalar(typ)(raw)
    return Outcome(**values)


def _scalar(typ):
    """The type a scalar field's value is written and read as (an optional
    field's `float | None`: float)."""
    args = [a for a in typing.get_args(typ) if a is not type(None)]
    return args[0] if args else typ


def _read_trial(f: h5py.File) -> Trial:
    _check_format(f)
    ev = _get(f, "motor_events")
    ev_t, ev_s = _floats(ev, "time"), _strs(ev, "state")
    if ev_t.shape != (len(ev_s),):
        raise _Problem("shape mismatch: motor_events/time and motor_events/state")
    return Trial(
        trial_id=str(_attr(f, "trial_id")),
        times=_floats(f, "times"),
        signals=_floats(f, "signals"),
        channels=_read_channels(f),
        motor_events=tuple(MotorEvent(float(t), s) for t, s in zip(ev_t, ev_s)),
        category=int(_attr(f, "category")),
        outcome=_read_outcome(_get(f, "outcome")),
        joint_times=_floats(f, "joint_times"),
        joint_positions=_floats(f, "joint_positions"),
        joint_names=_strs(f, "joint_names"),
        seed=int(_attr(f, "seed")),
        scenario_text=str(_get(f, "scenario_text").asstr()[()]),
        draws={k: bool(v) if k in DRAW_FLAGS else float(v)
               for k, v in _get(f, DRAWS_GROUP).attrs.items()},
        **_read_commands(f),
        decisions=read_decisions(f["supervisor"]) if "supervisor" in f else (),
        pole=_read_pole(f),
        servo=read_servo(f["servo"]) if "servo" in f else None,
    )


def _read_pole(f: h5py.File) -> PoleRecord | None:
    if "pole" not in f:
        return None
    values = {}
    for fld in dataclasses.fields(PoleRecord):
        if fld.name not in f["pole"].attrs and fld.default is not dataclasses.MISSING:
            if fld.name == "lean_known":  # a file without the lean: upright
                values["lean_known"] = "lean_deg" in f["pole"].attrs
            continue  # an optional field the file lacks: its default
        raw, typ = _attr(f["pole"], fld.name), _POLE_TYPES[fld.name]
        if typing.get_origin(typ) is tuple:  # NaN/inf: trial_problem names the element
            raw = np.asarray(raw, dtype=float)
            if raw.shape != (2,):
                raise _Problem(f"pole/{fld.name} must be 2 numbers, got shape {raw.shape}")
            values[fld.name] = (float(raw[0]), float(raw[1]))
        else:
            values[fld.name] = bool(raw) if typ is bool else typ(raw)
    return PoleRecord(**values)


def _read_commands(f: h5py.File) -> dict:
    if "commands" not in f:
        return {}
    g = f["commands"]
    times, values = _floats(g, "times"), _floats(g, "values")
    if _strs(g, "names") != COMMAND_NAMES or values.shape != (len(times), len(COMMAND_NAMES)):
        raise _Problem(f"commands: expected columns {', '.join(COMMAND_NAMES)} "
                       f"for {len(times)} times, got shape {values.shape}")
    return {"command_times": times, "commands": values}


def _open_and(path: Path, read: Callable[[h5py.File], object]):
    """Open trial file `path` and apply `read`; every failure -> TrialFileError."""
    try:
        with h5py.File(path, "r") as f:
            return read(f)
    except _Problem as e:
        raise TrialFileError(path, str(e)) from None
    except FileNotFoundError:
        raise TrialFileError(path, "file does not exist") from None
    except OSError as e:  # h5py's error for truncated / corrupt / non-HDF5 files
        raise TrialFileError(
            path, f"not a readable HDF5 file (truncated or corrupt): {e}"
        ) from None
    except (KeyError, ValueError, TypeError, AttributeError) as e:
        raise TrialFileError(path, f"malformed field: {e}") from None


def load_trial(path: str | os.PathLike) -> Trial:
    """Read and validate one trial file; raises TrialFileError if it is bad.

    The channel table is not compared to a dataset's here; `load_dataset`
    does that.
    """
    path = Path(path)
    trial = _open_and(path, _read_trial)
    problem = trial_problem(trial)
    if problem:
        raise TrialFileError(path, problem)
    if path.suffix == ".h5" and trial.trial_id != path.stem:
        raise TrialFileError(
            path, f"trial_id {trial.trial_id!r} does not match the file name"
        )
    return trial


def read_trial_summary(path: str | os.PathLike) -> tuple[str, int, bool, tuple[Channel, ...]]:
    """(trial_id, category, success, channels) of a trial file, without reading
    its big arrays (what the manifest needs); raises TrialFileError if it is bad."""
    return _open_and(Path(path), _read_summary)


def _read_summary(f: h5py.File) -> tuple[str, int, bool, tuple[Channel, ...]]:
    _check_format(f)
    success = bool(_attr(_get(f, "outcome"), "success"))
    return str(_attr(f, "trial_id")), int(_attr(f, "category")), success, _read_channels(f)

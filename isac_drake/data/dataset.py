"""Trial files and datasets: one HDF5 file per trial, plus a JSON manifest.

Pure numpy + h5py (no pydrake, no pickle), so the files can be read from any
language with an HDF5 library.

Dataset folder
--------------
    <folder>/manifest.json      summary, rebuilt by `write_manifest`
    <folder>/<trial_id>.h5      one file per trial, never rewritten
    <folder>/.<name>.*.tmp      a write in progress (or one killed mid-write);
                                ignored by every reader

A trial file appears under its final name only once it is complete: it is
written to a temp file in the same folder, fsync'ed, then renamed with
`os.replace`. A trial_id is 1-128 characters from ``A-Z a-z 0-9 _ . + -``
and starts with a letter or digit (e.g. ``cat+10_0003``).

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
              array), pad_names (string array): one attr per `Outcome` field
    /operator group, attrs: one float64 per operator parameter
    /commands (optional: trials recorded before the commands were)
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

No NaN or inf is allowed in times, signals, joint_times or joint_positions.

manifest.json
-------------
    {"format": "isac_drake.dataset", "format_version": 1,
     "channels": [{"name": ..., "unit": ..., "sensor": ...}, ...],
     "n_trials": int, "n_successes": int,
     "category_counts": {"<category>": int, ...},
     "success_counts": {"<category>": int, ...},
     "trials": ["<trial_id>.h5", ...]}

Save trials with `save_trial`, then call `write_manifest` once a batch is done
(`save_trial` does not touch the manifest). `load_dataset` loads every trial
file present; the manifest's channel table is the reference every trial must
match exactly (without a manifest, the table most trials share).
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import tempfile
import typing
import warnings
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path

import h5py
import numpy as np

from isac_drake.data.trial import COMMAND_NAMES, Channel, Decision, MotorEvent, Outcome, Trial

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "MANIFEST_NAME",
    "Dataset",
    "DatasetError",
    "TrialFileError",
    "check_trial_id",
    "load_dataset",
    "load_trial",
    "save_trial",
    "trial_path",
    "write_manifest",
]

FORMAT = "isac_drake.trial"
MANIFEST_FORMAT = "isac_drake.dataset"
FORMAT_VERSION = 1
"""Version of the trial-file layout and of the manifest; bump on any change."""
MANIFEST_NAME = "manifest.json"

_STR = h5py.string_dtype("utf-8")
_COMPRESS = dict(compression="gzip", compression_opts=4, shuffle=True)
_SAFE_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+\-]{0,127}")
_WINDOWS_RESERVED = re.compile(r"(CON|PRN|AUX|NUL|COM[0-9]|LPT[0-9])(\..*)?", re.I)
_OUTCOME_TYPES = typing.get_type_hints(Outcome)
_ON_ERROR = ("warn", "raise", "skip")


class DatasetError(Exception):
    """A dataset folder or its manifest cannot be used."""


class TrialFileError(DatasetError):
    """One trial file is unreadable or invalid; `path` and `problem` say why."""

    def __init__(self, path: str | os.PathLike, problem: str):
        super().__init__(Path(path), problem)
        self.path = Path(path)
        self.problem = problem

    def __str__(self) -> str:
        return f"trial file {self.path}: {self.problem}"


class _Problem(Exception):
    """Internal: a problem found while reading, wrapped into TrialFileError."""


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


def _trial_files(folder: Path) -> list[Path]:
    """Trial files in `folder`, sorted; temp and hidden files are ignored."""
    return sorted(
        p for p in folder.glob("*.h5") if not p.name.startswith(".") and p.is_file()
    )


# ----------------------------------------------------------- validation ----


def _nonfinite(a: np.ndarray) -> tuple[tuple[int, ...], str] | None:
    """Index and word ("NaN", "inf", "-inf") of the first non-finite value."""
    bad = ~np.isfinite(a)
    if not bad.any():
        return None
    idx = tuple(int(i) for i in np.argwhere(bad)[0])
    v = a[idx]
    return idx, "NaN" if np.isnan(v) else ("inf" if v > 0 else "-inf")


def _increasing_problem(t: np.ndarray, name: str, strict: bool = True) -> str | None:
    bad = _nonfinite(t)
    if bad:
        return f"{bad[1]} in {name} at sample {bad[0][0]}"
    d = np.diff(t)
    wrong = np.flatnonzero(d <= 0 if strict else d < 0)
    if wrong.size:
        i = int(wrong[0]) + 1
        kind = "strictly increasing" if strict else "non-decreasing"
        a, b = float(t[i]), float(t[i - 1])
        return f"{name} not {kind}: sample {i} is {a!r} after {b!r}"
    return None


def _trial_problem(trial: Trial) -> str | None:
    """The first thing wrong with `trial` in plain words, or None."""
    t, s, names = trial.times, trial.signals, trial.channel_names
    if t.ndim != 1:
        return f"shape mismatch: times has shape {t.shape}, expected (K,)"
    if s.shape != (t.shape[0], len(names)):
        return (
            f"shape mismatch: signals has shape {s.shape}, expected "
            f"({t.shape[0]}, {len(names)}) = (len(times), number of channels)"
        )
    dup = [n for n, c in Counter(names).items() if c > 1]
    if dup:
        return f"duplicate channel name(s) {', '.join(dup)}"
    problem = _increasing_problem(t, "times")
    if problem:
        return problem
    bad = _nonfinite(s)
    if bad:
        (i, j), word = bad
        return f"{word} in signals, channel {names[j]!r}, sample {i} (t={float(t[i])!r})"
    jt, jq = trial.joint_times, trial.joint_positions
    if jt.ndim != 1 or jq.shape != (jt.shape[0], len(trial.joint_names)):
        return (
            f"shape mismatch: joint_positions has shape {jq.shape}, expected "
            f"({jt.shape[0]}, {len(trial.joint_names)}) = "
            "(len(joint_times), number of joint names)"
        )
    problem = _increasing_problem(jt, "joint_times")
    if problem:
        return problem
    bad = _nonfinite(jq)
    if bad:
        (i, j), word = bad
        return (
            f"{word} in joint_positions, joint {trial.joint_names[j]!r}, sample {i}"
        )
    et = np.array([e.time for e in trial.motor_events], dtype=np.float64)
    return _increasing_problem(et, "motor_events/time", strict=False)


def _channel_problem(
    have: tuple[Channel, ...], want: tuple[Channel, ...], against: str
) -> str | None:
    """How channel table `have` differs from the reference `want`, or None."""
    if have == want:
        return None
    have_names = [c.name for c in have]
    want_names = [c.name for c in want]
    missing = [n for n in want_names if n not in have_names]
    if missing:
        return f"missing channel(s) {', '.join(missing)} (compared to {against})"
    extra = [n for n in have_names if n not in want_names]
    if extra:
        return f"extra channel(s) {', '.join(extra)} not in {against}"
    return f"channel order, units or sensors differ from {against}"


# -------------------------------------------------------------- writing ----


def _array(g: h5py.Group, name: str, data, dtype=np.float64) -> None:
    a = np.ascontiguousarray(data, dtype=dtype)
    g.create_dataset(name, data=a, **(_COMPRESS if a.size else {}))


def _strings(g: h5py.Group, name: str, items) -> None:
    g.create_dataset(name, data=np.array(list(items), dtype=_STR), dtype=_STR)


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
        if typing.get_origin(typ) is tuple:
            elem = typing.get_args(typ)[0]
            dtype = _STR if elem is str else elem
            out.attrs.create(fld.name, np.array(list(value), dtype=dtype), dtype=dtype)
        else:
            out.attrs[fld.name] = typ(value)
    op = f.create_group("operator", track_order=True)
    for name, value in trial.operator.items():
        op.attrs[str(name)] = np.float64(value)
    if len(trial.command_times):
        cmd = f.create_group("commands")
        _array(cmd, "times", trial.command_times)
        _array(cmd, "values", trial.commands)
        _strings(cmd, "names", COMMAND_NAMES)
    if trial.decisions:
        sup = f.create_group("supervisor")
        d = trial.decisions
        for name in ("time", "episode_end", "roll_estimate_deg", "correction_deg",
                     "latency_ms"):
            _array(sup, name, [getattr(x, name) for x in d])
        _array(sup, "category", [x.category for x in d], dtype=np.int64)
        _array(sup, "low_confidence", [int(x.low_confidence) for x in d], dtype=np.int64)
        _array(sup, "categories", d[0].categories, dtype=np.int64)
        _array(sup, "scores", [x.scores for x in d])


def _fsync_dir(folder: Path) -> None:
    try:  # make the rename durable; not possible on every OS
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _atomic_write(final: Path, write: Callable[[Path], None], overwrite: bool) -> None:
    """Write `final` via a temp file in its folder, fsync, then os.replace.

    On any exception (KeyboardInterrupt included) the temp file is removed and
    nothing appears under the final name.
    """
    fd, tmp_name = tempfile.mkstemp(
        dir=final.parent, prefix=f".{final.name}.", suffix=".tmp"
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        write(tmp)
        with open(tmp, "r+b") as fh:
            os.fsync(fh.fileno())
        if not overwrite and final.exists():
            raise FileExistsError(f"{final} already exists; it is not rewritten")
        os.replace(tmp, final)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(final.parent)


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
    problem = _trial_problem(trial)
    if problem:
        raise ValueError(f"trial {trial.trial_id} not saved: {problem}")
    path.parent.mkdir(parents=True, exist_ok=True)

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as f:
            _write_trial(f, trial)

    _atomic_write(path, write, overwrite=False)
    return path


# -------------------------------------------------------------- reading ----


def _get(g: h5py.Group, name: str):
    if name not in g:
        raise _Problem(f"missing field {name!r}")
    return g[name]


def _attr(obj, name: str):
    if name not in obj.attrs:
        where = obj.name.strip("/")
        raise _Problem(f"missing field {(where + '/' if where else '') + name!r}")
    return obj.attrs[name]


def _floats(g: h5py.Group, name: str) -> np.ndarray:
    return np.asarray(_get(g, name)[()], dtype=np.float64)


def _strs(g: h5py.Group, name: str) -> tuple[str, ...]:
    return tuple(str(s) for s in np.atleast_1d(_get(g, name).asstr()[()]))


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
        raw, typ = _attr(g, fld.name), _OUTCOME_TYPES[fld.name]
        if typing.get_origin(typ) is tuple:
            elem = typing.get_args(typ)[0]
            values[fld.name] = tuple(elem(x) for x in np.atleast_1d(raw))
        else:
            values[fld.name] = typ(raw)
    return Outcome(**values)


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
        operator={k: float(v) for k, v in _get(f, "operator").attrs.items()},
        **_read_commands(f),
        decisions=_read_decisions(f),
    )


def _read_commands(f: h5py.File) -> dict:
    if "commands" not in f:
        return {}
    g = f["commands"]
    times, values = _floats(g, "times"), _floats(g, "values")
    if _strs(g, "names") != COMMAND_NAMES or values.shape != (len(times), len(COMMAND_NAMES)):
        raise _Problem(f"commands: expected columns {', '.join(COMMAND_NAMES)} "
                       f"for {len(times)} times, got shape {values.shape}")
    return {"command_times": times, "commands": values}


def _read_decisions(f: h5py.File) -> tuple[Decision, ...]:
    if "supervisor" not in f:
        return ()
    g = f["supervisor"]
    cols = {n: _floats(g, n) for n in ("time", "episode_end", "roll_estimate_deg",
                                       "correction_deg", "latency_ms")}
    category = np.asarray(_get(g, "category")[()], dtype=np.int64)
    low = np.asarray(_get(g, "low_confidence")[()], dtype=np.int64)
    categories = tuple(int(c) for c in np.atleast_1d(_get(g, "categories")[()]))
    scores = _floats(g, "scores").reshape(len(category), len(categories))
    return tuple(
        Decision(time=float(cols["time"][i]), episode_end=float(cols["episode_end"][i]),
                 category=int(category[i]), categories=categories,
                 scores=tuple(float(v) for v in scores[i]),
                 roll_estimate_deg=float(cols["roll_estimate_deg"][i]),
                 low_confidence=bool(low[i]), correction_deg=float(cols["correction_deg"][i]),
                 latency_ms=float(cols["latency_ms"][i]))
        for i in range(len(category)))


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
    problem = _trial_problem(trial)
    if problem:
        raise TrialFileError(path, problem)
    if path.suffix == ".h5" and trial.trial_id != path.stem:
        raise TrialFileError(
            path, f"trial_id {trial.trial_id!r} does not match the file name"
        )
    return trial


def _read_summary(f: h5py.File) -> tuple[str, int, bool, tuple[Channel, ...]]:
    """What the manifest needs from a trial file, without the big arrays."""
    _check_format(f)
    success = bool(_attr(_get(f, "outcome"), "success"))
    return str(_attr(f, "trial_id")), int(_attr(f, "category")), success, _read_channels(f)


def _most_common(tables: list[tuple[Channel, ...]]) -> tuple[Channel, ...]:
    """The channel table most trials share (ties: the first in file order)."""
    counts = Counter(tables)
    return max(counts, key=lambda t: (counts[t], -tables.index(t))) if tables else ()


# ------------------------------------------------------------- manifest ----


def write_manifest(folder: str | os.PathLike) -> Path:
    """Rebuild ``<folder>/manifest.json`` atomically from the trial files present.

    Unreadable files, and files whose channel table differs from the one most
    trials share, are left out with a warning. Returns the manifest path.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise DatasetError(f"dataset folder {folder} does not exist")
    entries = []
    for path in _trial_files(folder):
        try:
            entries.append((path, *_open_and(path, _read_summary)))
        except TrialFileError as e:
            warnings.warn(f"{e}; left out of the manifest", stacklevel=2)
    channels = _most_common([e[4] for e in entries])
    kept = []
    for entry in entries:
        problem = _channel_problem(entry[4], channels, "the other trials")
        if problem:
            warnings.warn(
                f"{TrialFileError(entry[0], problem)}; left out of the manifest",
                stacklevel=2,
            )
        else:
            kept.append(entry)
    cats = sorted({e[2] for e in kept})
    manifest = {
        "format": MANIFEST_FORMAT,
        "format_version": FORMAT_VERSION,
        "channels": [dataclasses.asdict(c) for c in channels],
        "n_trials": len(kept),
        "n_successes": sum(e[3] for e in kept),
        "category_counts": {str(c): sum(e[2] == c for e in kept) for c in cats},
        "success_counts": {str(c): sum(e[2] == c and e[3] for e in kept) for c in cats},
        "trials": [e[0].name for e in kept],
    }
    text = json.dumps(manifest, indent=1, ensure_ascii=False) + "\n"
    path = folder / MANIFEST_NAME
    _atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"), True)
    return path


def _read_manifest(folder: Path) -> dict | None:
    """The parsed manifest with `channels` as a Channel tuple, or None if absent."""
    path = folder / MANIFEST_NAME
    if not path.exists():
        return None
    try:
        m = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise DatasetError(f"manifest {path} is unreadable: {e}") from None
    if not isinstance(m, dict) or m.get("format") != MANIFEST_FORMAT:
        raise DatasetError(f"{path} is not an isac_drake dataset manifest")
    if m.get("format_version") != FORMAT_VERSION:
        raise DatasetError(
            f"manifest {path} has format version {m.get('format_version')!r}, "
            f"this code reads version {FORMAT_VERSION}"
        )
    try:
        m["channels"] = tuple(Channel(**c) for c in m["channels"])
        m["trials"] = [str(t) for t in m["trials"]]
    except (KeyError, TypeError) as e:
        raise DatasetError(f"manifest {path} is malformed: {e!r}") from None
    return m


# -------------------------------------------------------------- dataset ----


class Dataset(Sequence):
    """The valid trials of a dataset folder, sorted by trial_id.

    folder: the dataset folder. channels: the channel table every trial has.
    problems: a TrialFileError for every trial file that was left out.
    """

    def __init__(
        self,
        folder: Path,
        trials: list[Trial],
        channels: tuple[Channel, ...],
        problems: list[TrialFileError],
    ):
        self.folder = folder
        self.channels = channels
        self.problems = problems
        self._trials = sorted(trials, key=lambda t: t.trial_id)

    def __len__(self) -> int:
        return len(self._trials)

    def __getitem__(self, i):
        return self._trials[i]

    def __repr__(self) -> str:
        return (
            f"Dataset({str(self.folder)!r}, {len(self)} trials, "
            f"{len(self.channels)} channels, {len(self.problems)} problems)"
        )

    def by_category(self) -> dict[int, list[Trial]]:
        """Trials grouped by category, categories in ascending order."""
        groups: dict[int, list[Trial]] = {}
        for t in self._trials:
            groups.setdefault(t.category, []).append(t)
        return dict(sorted(groups.items()))

    def completed_ids(self) -> set[str]:
        """The trial_ids of the valid trials (bad files are not included)."""
        return {t.trial_id for t in self._trials}


def load_dataset(folder: str | os.PathLike, on_error: str = "warn") -> Dataset:
    """Load every trial file of `folder`, validated, into a Dataset.

    on_error says what happens with a bad trial file (and a file the manifest
    lists that is gone): "warn" skips it with a warning, "skip" skips it
    silently, "raise" raises its TrialFileError. Skipped files are listed in
    `Dataset.problems`. Raises DatasetError if the folder does not exist, has
    no trial files or no valid one, or its manifest is unreadable or of
    another format version.
    """
    if on_error not in _ON_ERROR:
        raise ValueError(f"on_error must be one of {_ON_ERROR}, not {on_error!r}")
    folder = Path(folder)
    if not folder.is_dir():
        raise DatasetError(f"dataset folder {folder} does not exist")
    manifest = _read_manifest(folder)
    paths = _trial_files(folder)
    if not paths:
        raise DatasetError(f"dataset folder {folder} has no trial files (*.h5)")
    problems: list[TrialFileError] = []

    def fail(err: TrialFileError) -> None:
        if on_error == "raise":
            raise err
        if on_error == "warn":
            warnings.warn(f"skipped {err}", stacklevel=3)
        problems.append(err)

    if manifest is not None:
        present = {p.name for p in paths}
        for name in manifest["trials"]:
            if name not in present:
                fail(TrialFileError(folder / name, "listed in manifest.json but missing"))
    loaded: list[tuple[Path, Trial]] = []
    for path in paths:
        try:
            loaded.append((path, load_trial(path)))
        except TrialFileError as e:
            fail(e)
    if manifest is not None:
        channels, against = manifest["channels"], "manifest.json"
    else:
        channels = _most_common([t.channels for _, t in loaded])
        against = "the other trials"
    trials = []
    for path, trial in loaded:
        problem = _channel_problem(trial.channels, channels, against)
        if problem:
            fail(TrialFileError(path, problem))
        else:
            trials.append(trial)
    if not trials:
        raise DatasetError(
            f"dataset folder {folder} has no valid trial: "
            + "; ".join(str(p) for p in problems)
        )
    problems.sort(key=lambda e: e.path.name)
    return Dataset(folder, trials, channels, problems)

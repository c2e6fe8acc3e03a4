"""Datasets: a folder of trial files (`isac_drake.data.trial_file`) plus a
JSON manifest. numpy + h5py only (no pydrake).

Dataset folder
--------------
    <folder>/manifest.json      summary, rebuilt by `write_manifest`
    <folder>/<trial_id>.h5      one file per trial, never rewritten
    <folder>/.<name>.*.tmp      a write in progress (or one killed mid-write);
                                ignored by every reader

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
import warnings
from collections import Counter
from collections.abc import Sequence
from pathlib import Path

from isac_drake.data.atomic import write_text_atomic
from isac_drake.data.errors import DatasetError, TrialFileError
from isac_drake.data.trial import Channel, Trial
from isac_drake.data.trial_file import FORMAT_VERSION, load_trial, read_trial_summary
from isac_drake.data.validation import channel_problem

__all__ = ["MANIFEST_NAME", "Dataset", "load_dataset", "write_manifest"]

MANIFEST_FORMAT = "isac_drake.dataset"
MANIFEST_NAME = "manifest.json"

_ON_ERROR = ("warn", "raise", "skip")


def _trial_files(folder: Path) -> list[Path]:
    """Trial files in `folder`, sorted; temp and hidden files are ignored."""
    return sorted(
        p for p in folder.glob("*.h5") if not p.name.startswith(".") and p.is_file()
    )


def _most_common(tables: list[tuple[Channel, ...]]) -> tuple[Channel, ...]:
    """The channel table most trials share (ties: the first in file order)."""
    counts = Counter(tables)
    return max(counts, key=lambda t: (counts[t], -tables.index(t))) if tables else ()


# ------------------------------------------------------------- manifest ----


def _require_folder(folder: Path) -> None:
    if folder.is_file():
        raise DatasetError(f"{folder} is a file, not a dataset folder (give the folder that "
                           "holds the trial files)")
    if not folder.is_dir():
        raise DatasetError(f"dataset folder {folder} does not exist")


def write_manifest(folder: str | os.PathLike) -> Path:
    """Rebuild ``<folder>/manifest.json`` atomically from the trial files present.

    Unreadable files, and files whose channel table differs from the one most
    trials share, are left out with a warning. Returns the manifest path.
    """
    folder = Path(folder)
    _require_folder(folder)
    entries = []
    for path in _trial_files(folder):
        try:
            entries.append((path, *read_trial_summary(path)))
        except TrialFileError as e:
            warnings.warn(f"{e}; left out of the manifest", stacklevel=2)
    channels = _most_common([e[4] for e in entries])
    kept = []
    for entry in entries:
        problem = channel_problem(entry[4], channels, "the other trials")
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
    return write_text_atomic(folder / MANIFEST_NAME, text)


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
        *,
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
    _require_folder(folder)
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
        problem = channel_problem(trial.channels, channels, against)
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
    return Dataset(folder, trials, channels, problems=problems)

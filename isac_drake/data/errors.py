"""The data layer's errors: a dataset that cannot be used, and (a kind of
it) one trial file that cannot be read. Their own module because both the
trial-file and the dataset modules raise them."""

from __future__ import annotations

import os
from pathlib import Path

from isac_drake.errors import IsacError

__all__ = ["DatasetError", "TrialFileError"]


class DatasetError(IsacError):
    """A dataset folder or its manifest cannot be used (the command line
    reports it as a user error)."""


class TrialFileError(DatasetError):
    """One trial file is unreadable or invalid; `path` and `problem` say why."""

    def __init__(self, path: str | os.PathLike, problem: str):
        super().__init__(Path(path), problem)
        self.path = Path(path)
        self.problem = problem

    def __str__(self) -> str:
        return f"trial file {self.path}: {self.problem}"

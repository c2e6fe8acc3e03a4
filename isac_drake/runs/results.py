"""What a batch did: saved, skipped, failed and corrupt trials; Ctrl-C."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from isac_drake.data.errors import TrialFileError

@dataclass(frozen=True)
class TrialFailure:
    """A trial that did not produce a saved file: `error` is one line."""

    trial_id: str
    error: str
    traceback: str = ""


@dataclass
class BatchResult:
    """What a batch did.

    skipped: ids already complete in the folder (not run, not touched).
    saved: ids saved by this run, in the order they finished.
    failures: trials whose simulation raised or whose result was not saved.
    corrupt: existing files of planned trials that are unreadable or
        invalid; they are left as they are (delete one to record it again).
    interrupted: the batch was stopped by Ctrl-C.
    manifest: the manifest path, or None if the folder has no trial file.
    """

    out_dir: Path
    planned: int
    skipped: list[str] = field(default_factory=list)
    saved: list[str] = field(default_factory=list)
    failures: list[TrialFailure] = field(default_factory=list)
    corrupt: list[TrialFileError] = field(default_factory=list)
    interrupted: bool = False
    manifest: Path | None = None

    @property
    def n_complete(self) -> int:
        """Planned trials now in the folder (skipped + saved)."""
        return len(self.skipped) + len(self.saved)

    @property
    def n_simulated(self) -> int:
        """Trials this run simulated (saved or failed: a failure took its time too)."""
        return len(self.saved) + len(self.failures)

    @property
    def ok(self) -> bool:
        """Every planned trial is in the folder."""
        return self.n_complete == self.planned and not self.interrupted


class BatchInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped a batch; `result` says what was saved before."""

    def __init__(self, result: BatchResult):
        super().__init__(result)
        self.result = result

    @property
    def progress(self) -> str:
        """What was saved, without the advice."""
        r = self.result
        return (f"interrupted: {len(r.saved)} new trial(s) saved, {r.n_complete} of "
                f"{r.planned} planned trials are in {r.out_dir}")

    def __str__(self) -> str:
        return f"{self.progress}; run the same batch again to resume"

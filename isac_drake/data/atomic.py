"""Atomic file writes: a file appears under its final name only once it is
complete, so a crash or Ctrl-C never leaves a half-written file behind.

The content goes to a temp file ``.<name>.<random>.tmp`` in the same folder
(readers of a dataset ignore those), is fsync'ed, then renamed over the
final name with `os.replace` and the folder is fsync'ed so the rename
survives a power cut.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["atomic_write", "write_json_atomic", "write_text_atomic"]


def atomic_write(
    final: str | os.PathLike, write: Callable[[Path], None], *, overwrite: bool = True
) -> Path:
    """Create `final` atomically: `write(tmp)` writes the content to the temp
    path `tmp` (by name, e.g. with h5py), then tmp replaces `final`.

    The parent folder is created if needed. With overwrite=False an existing
    `final` is left as it is and FileExistsError is raised. On any exception
    (KeyboardInterrupt included) the temp file is removed and nothing appears
    under the final name. Returns `final` as a Path.
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(
        dir=final.parent, prefix=f".{final.name}.", suffix=".tmp"
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        # mkstemp makes the file owner-only (0600); a file users share gets the
        # permissions open() would have given it (0666 less the umask).
        os.chmod(tmp, 0o666 & ~_umask())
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
    return final


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write `text` (UTF-8) to `path` atomically, replacing any old file."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def write_json_atomic(path: str | os.PathLike, data) -> Path:
    """Write `data` as JSON (indent 1) to `path` atomically. NaN and inf
    floats (in dicts and lists alike) become null: strict JSON has no such
    numbers."""
    return write_text_atomic(path, json.dumps(_json_ready(data), indent=1, allow_nan=False) + "\n")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _json_ready(value):
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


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

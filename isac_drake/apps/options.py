"""What the subcommands share: argument types, the shared options as argparse
parent parsers, the checks of output options, and one-line messages."""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import sys
from pathlib import Path

from isac_drake.errors import IsacError

PROG = "isac-smc"
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
VISUALIZERS = ("none", "meshcat", "meldis")  # isac_drake.runs.runner checks the same names


class UsageError(IsacError):
    """A mistake on the command line: printed as one line, exit code 2."""


def one_line(message: object) -> str:
    lines = [ln.strip() for ln in str(message).splitlines() if ln.strip()]
    return "; ".join(lines) or "unknown error"


def int_at_least(low: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be at least {low}, got {value}")
        return value

    parse.__name__ = f"integer >= {low}"
    return parse


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0 or not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def default_jobs() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def output_folder(path, option: str) -> Path:
    """The folder an option names, checked before any work: a UsageError if
    it is a file or cannot be created or written there."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UsageError(f"{option} {path} is a file, not a folder")
    _check_writable(path if path.is_dir() else path.parent, path, option)
    return path


def output_file(path, option: str) -> Path:
    """The file an option names, checked before any work: a UsageError if it
    is a folder, or its folder cannot be created or written."""
    path = Path(path)
    if path.is_dir():
        raise UsageError(f"{option} {path} is a folder, not a file")
    _check_writable(path.parent, path, option)
    return path


def _check_writable(folder: Path, path: Path, option: str) -> None:
    """`folder` (which will hold `path`) exists and is writable, or can be
    created: its nearest existing ancestor is a writable folder."""
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise UsageError(f"{option} {path}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {path}: no permission to write in {existing}")


ROLL_LIMIT_DEG = 45  # as the scenario's autonomy.reach_error.roll_deg


def rolls(text: str) -> tuple[int, ...]:
    """Whole-degree wrist rolls separated by commas, within +/-ROLL_LIMIT_DEG."""
    try:
        values = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected whole degrees separated by commas, e.g. -10,0,10; got {text!r}") from None
    if not values:
        raise argparse.ArgumentTypeError("no roll given")
    if any(abs(r) > ROLL_LIMIT_DEG for r in values):
        raise argparse.ArgumentTypeError(
            f"rolls must lie within +/-{ROLL_LIMIT_DEG} deg, got {text!r}")
    return tuple(sorted(set(values)))


def degrees(values) -> str:
    """Rolls as the help shows them: 0, +10, -10."""
    return ", ".join(f"{r:+d}" if r else "0" for r in values)


def roll(text: str) -> int:
    """One whole-degree wrist roll, as `rolls` takes each."""
    values = rolls(text)
    if len(values) != 1:
        raise argparse.ArgumentTypeError(f"expected one roll in whole degrees, got {text!r}")
    return values[0]


def scenario_text(path: str | None, default: str) -> str:
    """The canonical YAML text of the scenario file (None: the built-in one)."""
    from isac_drake.sim.scenario import ScenarioError, load_scenario, scenario_to_yaml

    if path is not None and not Path(path).is_file():
        raise UsageError(f"scenario file {path} does not exist")
    try:
        return scenario_to_yaml(load_scenario(path, default=default))
    except ScenarioError as e:
        where = "the built-in scenario" if path is None else f"scenario file {path}"
        raise UsageError(e if path is not None and str(path) in str(e) else f"{where}: {e}")


# --------------------------------------------------- shared options ----
# Parent parsers (argparse's `parents=`): one definition of each option that
# several subcommands take.


def _parent() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(add_help=False)


def dask_address(text: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a scheduler address (tcp://host:8786) or "
                                         "'local'")
    return text.strip()


def batch_options(seed_help: str = "batch seed; each trial's seed derives from it"):
    """--seed, --jobs, --dask, --no-progress: every command that runs a batch."""
    p = _parent()
    p.add_argument("--seed", type=int_at_least(0), default=0, metavar="S",
                   help=f"{seed_help} (default: %(default)s)")
    p.add_argument("--jobs", "-j", type=int_at_least(1), default=default_jobs(), metavar="J",
                   help="parallel worker processes (default: %(default)s); with --dask "
                        "local, the cluster's workers")
    p.add_argument("--dask", type=dask_address, metavar="ADDRESS",
                   help="run the trials on a Dask cluster: its scheduler's address "
                        "(tcp://host:8786), or 'local' for a cluster of --jobs worker "
                        "processes on this machine (needs pip install 'isac_drake[cluster]')")
    p.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bar")
    return p


def batch_executor(args, *, shared: bool = False):
    """A context manager yielding the executor the batch options name:
    without --dask, None (each batch's own process pool of --jobs) or, for
    a study of many batches (`shared`), one process pool of --jobs for all
    of them; with --dask, a Dask cluster's (connected here; a ClusterError
    if it cannot be)."""
    if args.dask is None:
        from isac_drake.runs.executors import study_pool

        return (study_pool(args.jobs) if shared and args.jobs > 1
                else contextlib.nullcontext(None))
    if getattr(args, "visualize", "none") != "none":
        raise UsageError("--visualize runs the trials in this process: not with --dask")
    from isac_drake.runs.executors import dask_executor

    return dask_executor(args.dask, workers=args.jobs)


def scenario_option(default_file: str):
    """--scenario FILE, layered over the built-in scenario `default_file`
    (itself over teleop_trial.yaml) as `load_scenario` layers it."""
    layers = " over ".join(f"diagrams/{f}" for f in dict.fromkeys(
        (default_file, "teleop_trial.yaml")))
    p = _parent()
    p.add_argument("--scenario", metavar="FILE",
                   help=f"a scenario YAML of yours that names only the keys it changes, "
                        f"layered over the built-in {layers} (docs/scenario.md); "
                        "default: the built-in scenario alone")
    return p


def visualize_option(help_text: str):
    p = _parent()
    p.add_argument("--visualize", choices=VISUALIZERS, default="none", help=help_text)
    return p


def json_option(help_text: str):
    p = _parent()
    p.add_argument("--json", metavar="FILE", help=help_text)
    return p


def port_option():
    p = _parent()
    p.add_argument("--port", type=int_at_least(1), metavar="P",
                   help="Meshcat port (default: the first free one from 7000)")
    return p


def start_meshcat(port: int | None):
    """A localhost Meshcat server; a taken port is a UsageError naming --port."""
    from pydrake.geometry import Meshcat, MeshcatParams

    params = MeshcatParams()
    params.host = "localhost"
    if port is not None:
        params.port = port
    try:
        return Meshcat(params)
    except RuntimeError as e:
        if port is not None:
            raise UsageError(f"cannot serve Meshcat on port {port} ({one_line(e)}): is it in use? "
                             "choose another with --port")
        raise UsageError(f"cannot start Meshcat: {one_line(e)}")


def say(message: str) -> None:
    """One line to the user on stderr, named by the program."""
    print(f"{PROG}: {message}", file=sys.stderr)

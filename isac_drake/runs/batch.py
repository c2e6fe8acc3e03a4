"""Batches of trials: plan, run through an Executor, save, resume, summarize.

A batch is a list of `TrialSpec`s made by `plan_batch`: every trial has an id
(``roll+10_0003``) and a seed that depend only on the batch seed, its
category and its index, never on the number of workers or on which trials
already exist. So a batch that was interrupted, or one run again with more
trials per category, records exactly the trials a single uninterrupted run
would have recorded.

`run_batch` runs the specs that are not yet in the output folder through a
`concurrent.futures.Executor` (a local process pool by default; any executor
that can pickle a top-level function and its arguments works). Workers only
simulate and return the `Trial`; the parent process saves every trial as it
arrives, so only one process writes the folder, and rebuilds the manifest.

    specs = plan_batch(5, batch_seed=0)
    result = run_batch(specs, scenario_text, "isac_dataset", jobs=8)
    print(format_table(summarize(load_dataset("isac_dataset"))))

Ctrl-C stops the batch cleanly: pending trials are cancelled, workers are
terminated, finished trials are kept, the manifest is written, and
`BatchInterrupted` (a KeyboardInterrupt) carries the `BatchResult`. Running
the same batch again resumes it.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import multiprocessing
import os
import signal
import sys
import tempfile
import threading
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from isac_drake.data.dataset import DatasetError, TrialFileError, load_trial, save_trial, trial_path, write_manifest
from isac_drake.data.trial import CATEGORIES, Trial

__all__ = [
    "VISUALIZERS",
    "BatchInterrupted",
    "BatchResult",
    "TrialFailure",
    "TrialSpec",
    "format_table",
    "plan_batch",
    "run_batch",
    "simulate_trial",
    "summarize",
    "trial_id",
    "trial_seed",
]

VISUALIZERS = ("none", "meshcat", "meldis")

_MANIFEST_EVERY_S = 30.0
"""While a batch runs, the manifest is rebuilt at most this often (and always
at the end): rebuilding reads every trial file, so not after every save."""

_KILL_TIMEOUT_S = 5.0


# ------------------------------------------------------------- planning ----


@dataclass(frozen=True)
class TrialSpec:
    """One planned trial: its id, commanded wrist roll [deg], index, seed."""

    trial_id: str
    category: int
    index: int
    seed: int


def trial_seed(batch_seed: int, category: int, index: int) -> int:
    """The seed of trial `index` of `category` in the batch `batch_seed`.

    A 32-bit integer from `numpy.random.SeedSequence`, so seeds of different
    trials are statistically independent; it depends on nothing else (not on
    the number of workers, nor on which trials already exist).
    """
    if int(batch_seed) < 0 or int(index) < 0:
        raise ValueError(
            f"batch seed and trial index must be >= 0, got {batch_seed} and {index}"
        )
    ss = np.random.SeedSequence([int(batch_seed), int(category) % 360, int(index)])
    return int(ss.generate_state(1)[0])


def trial_id(category: int, index: int) -> str:
    """The id of trial `index` of `category`: ``roll+00_0003``, ``roll-10_0003``."""
    return f"roll{int(category):+03d}_{int(index):04d}"


def plan_batch(
    trials_per_category: int,
    batch_seed: int,
    categories: Sequence[int] = CATEGORIES,
) -> list[TrialSpec]:
    """`trials_per_category` trials of every category, interleaved by index.

    The order is index 0 of every category, then index 1, ...: a batch cut
    short is still balanced across categories.
    """
    if isinstance(trials_per_category, bool) or int(trials_per_category) < 1:
        raise ValueError(f"trials per category must be >= 1, got {trials_per_category}")
    cats = [int(c) for c in categories]
    if not cats:
        raise ValueError("no categories to plan trials for")
    if len(set(c % 360 for c in cats)) != len(cats):
        raise ValueError(f"categories {cats} repeat a wrist roll")
    return [
        TrialSpec(trial_id(c, i), c, i, trial_seed(batch_seed, c, i))
        for i in range(int(trials_per_category))
        for c in cats
    ]


# --------------------------------------------------------------- worker ----


def _load_scenario_text(scenario_text: str):
    """The scenario of a YAML text (`scenario.scenario_from_yaml`, or
    `scenario.load_scenario` of a temp file if the module has no text loader)."""
    scenario_mod = importlib.import_module("isac_drake.sim.scenario")
    from_text = getattr(scenario_mod, "scenario_from_yaml", None)
    if from_text is not None:
        return from_text(scenario_text, origin="<batch scenario text>")
    with tempfile.TemporaryDirectory(prefix="isac_scenario_") as d:
        path = Path(d) / "scenario.yaml"
        path.write_text(scenario_text, encoding="utf-8")
        return scenario_mod.load_scenario(path)


def simulate_trial(scenario_text: str, spec: TrialSpec, visualize: str = "none") -> Trial:
    """Run one teleoperated trial: the default `trial_fn` of `run_batch`.

    The scenario is loaded again from its text in every trial, so the same
    text and spec give the same trial in any process.
    """
    simulate = importlib.import_module("isac_drake.sim.trial_diagrams")
    scenario = _load_scenario_text(scenario_text)
    return simulate.run_trial(
        scenario, spec.category, spec.seed, spec.trial_id, visualize=visualize
    )


def _ignore_sigint() -> None:
    """Pool worker initializer: Ctrl-C is the parent's business."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _sigint_ignored(active: bool):
    """Ignore Ctrl-C for a moment, so processes started now inherit that.

    A spawned worker then ignores Ctrl-C from its very start, not only once
    its initializer has run (no KeyboardInterrupt tracebacks from workers
    that were still importing).
    """
    if not active or threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


# --------------------------------------------------------------- result ----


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
    def ok(self) -> bool:
        """Every planned trial is in the folder."""
        return self.n_complete == self.planned and not self.interrupted


class BatchInterrupted(KeyboardInterrupt):
    """Ctrl-C stopped a batch; `result` says what was saved before."""

    def __init__(self, result: BatchResult):
        super().__init__(result)
        self.result = result

    def __str__(self) -> str:
        r = self.result
        return (
            f"interrupted: {len(r.saved)} new trial(s) saved, {r.n_complete} of "
            f"{r.planned} planned trials are in {r.out_dir}; "
            "run the same batch again to resume"
        )


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _format_tb(exc: BaseException) -> str:
    return "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))


class _Collector:
    """Saves arriving trials, records failures, ticks the bar (parent only)."""

    def __init__(self, out: Path, result: BatchResult, bar, progress: bool):
        self.out = out
        self.result = result
        self.bar = bar
        self.progress = progress
        self.handled: set[str] = set()
        self._manifest_at = time.monotonic()

    def _tick(self) -> None:
        self.bar.update(1)
        if self.result.failures:
            self.bar.set_postfix(failed=len(self.result.failures), refresh=False)

    def fail(self, spec: TrialSpec, exc: BaseException) -> None:
        """Record that the trial of `spec` raised `exc` (or was not saved)."""
        self.handled.add(spec.trial_id)
        error = _one_line(exc)
        self.result.failures.append(TrialFailure(spec.trial_id, error, _format_tb(exc)))
        if self.progress:
            self.bar.write(f"trial {spec.trial_id} failed: {error}", file=sys.stderr)
        self._tick()

    def take(self, spec: TrialSpec, trial) -> None:
        """Save the trial that `spec` produced (or record why not)."""
        try:
            problem = _result_problem(spec, trial)
            if problem:
                raise ValueError(problem)
            save_trial(trial, self.out)
        except (ValueError, OSError) as e:  # invalid trial, disk full, ...
            self.fail(spec, e)
            return
        self.handled.add(spec.trial_id)
        self.result.saved.append(spec.trial_id)
        self._tick()
        if time.monotonic() - self._manifest_at > _MANIFEST_EVERY_S:
            _write_manifest(self.out, self.result)
            self._manifest_at = time.monotonic()

    def take_future(self, spec: TrialSpec, fut: Future) -> None:
        """Like `take` for a finished future; a KeyboardInterrupt is re-raised."""
        exc = fut.exception()
        if exc is None:
            self.take(spec, fut.result())
        elif isinstance(exc, KeyboardInterrupt):
            raise exc
        else:
            self.fail(spec, exc)


def _result_problem(spec: TrialSpec, trial) -> str | None:
    if not isinstance(trial, Trial):
        return f"the trial function returned {type(trial).__name__}, not a Trial"
    for name in ("trial_id", "category", "seed"):
        got, want = getattr(trial, name), getattr(spec, name)
        if got != want:
            return f"the trial function returned {name} {got!r} for {want!r}"
    return None


# ------------------------------------------------------------------ run ----


def _existing(
    specs: Sequence[TrialSpec], out: Path, scenario_text: str
) -> tuple[list[str], list[TrialFileError]]:
    """Planned ids already complete in `out`, and corrupt files of planned ids.

    Raises DatasetError if a complete trial was recorded with another seed,
    category or scenario: resuming would mix two batches in one dataset.
    """
    done, corrupt, conflicts = [], [], []
    for spec in specs:
        path = trial_path(out, spec.trial_id)
        if not path.exists():
            continue
        try:
            t = load_trial(path)
        except TrialFileError as e:
            corrupt.append(e)
            continue
        if t.category != spec.category or t.seed != spec.seed:
            conflicts.append(
                f"{spec.trial_id} has category {t.category}, seed {t.seed} "
                f"(this batch: category {spec.category}, seed {spec.seed})"
            )
        elif t.scenario_text != scenario_text:
            conflicts.append(f"{spec.trial_id} was recorded with another scenario")
        else:
            done.append(spec.trial_id)
    if conflicts:
        more = f" and {len(conflicts) - 3} more" if len(conflicts) > 3 else ""
        raise DatasetError(
            f"{out} already holds trials of another batch: "
            + "; ".join(conflicts[:3])
            + more
            + ". Use the same batch seed and scenario to resume it, or another "
            "output folder"
        )
    return done, corrupt


def _write_manifest(out: Path, result: BatchResult) -> None:
    """Rebuild the manifest, unless the folder has no trial file at all."""
    if not any(p.is_file() and not p.name.startswith(".") for p in out.glob("*.h5")):
        return
    with warnings.catch_warnings():  # bad files are reported in result.corrupt
        warnings.simplefilter("ignore")
        result.manifest = write_manifest(out)


def _stop_pool(executor: ProcessPoolExecutor) -> None:
    """Cancel what is pending and end the workers now, without waiting."""
    if hasattr(executor, "terminate_workers"):  # Python >= 3.14
        executor.terminate_workers()
        return
    procs = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    deadline = time.monotonic() + _KILL_TIMEOUT_S
    for p in procs:
        p.join(max(0.0, deadline - time.monotonic()))
        if p.is_alive():
            p.kill()
            p.join(1.0)


def _run_in_process(todo, trial_fn, scenario_text, visualize, collect: _Collector) -> None:
    for spec in todo:
        try:
            trial = trial_fn(scenario_text, spec, visualize)
        except Exception as e:
            collect.fail(spec, e)
            continue
        collect.take(spec, trial)


def _run_executor(
    todo, trial_fn, scenario_text, visualize, executor: Executor, own: bool,
    collect: _Collector,
) -> None:
    futures: dict[Future, TrialSpec] = {}
    try:
        with _sigint_ignored(own):  # our pool starts its workers in submit
            for spec in todo:
                futures[executor.submit(trial_fn, scenario_text, spec, visualize)] = spec
        for fut in as_completed(futures):
            collect.take_future(futures[fut], fut)
    except BaseException:
        for fut in futures:
            fut.cancel()
        if own:
            _stop_pool(executor)
        # keep the trials that finished but were not saved yet
        for fut, spec in futures.items():
            if (
                spec.trial_id not in collect.handled
                and fut.done()
                and not fut.cancelled()
                and fut.exception() is None
            ):
                collect.take(spec, fut.result())
        raise
    finally:
        if own:
            executor.shutdown(wait=True, cancel_futures=True)


def run_batch(
    specs: Sequence[TrialSpec],
    scenario_text: str,
    out_dir: str | os.PathLike,
    jobs: int,
    progress: bool = True,
    visualize: str = "none",
    executor: Executor | None = None,
    trial_fn: Callable[[str, TrialSpec, str], Trial] | None = None,
) -> BatchResult:
    """Run the planned trials that `out_dir` does not have yet, and save them.

    Trials already complete in `out_dir` are skipped and never touched; an
    unreadable or invalid file of a planned trial is reported in
    `BatchResult.corrupt` and left as it is. The others run through
    `executor` if given (it is not shut down), else through a process pool
    of `jobs` workers; with jobs == 1, or with a visualizer (which needs the
    main process), they run one after the other in this process. Every
    finished trial is saved by this process as it arrives; the manifest is
    rebuilt at the end (also after failures and Ctrl-C).

    trial_fn(scenario_text, spec, visualize) -> Trial runs one trial; it
    defaults to `simulate_trial` and must be a picklable top-level function
    for a process pool. A trial that raises is recorded in
    `BatchResult.failures`; the others go on.

    Raises BatchInterrupted (a KeyboardInterrupt, with the result) on Ctrl-C,
    DatasetError if `out_dir` is not a folder or holds trials of another
    batch (other seed or scenario), ValueError for bad arguments.
    """
    if isinstance(jobs, bool) or int(jobs) < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    if visualize not in VISUALIZERS:
        raise ValueError(f"visualize must be one of {VISUALIZERS}, not {visualize!r}")
    if visualize != "none" and executor is not None:
        raise ValueError("a visualized batch runs in this process: pass no executor")
    ids = [s.trial_id for s in specs]
    if len(set(ids)) != len(ids):
        raise ValueError("the batch plans the same trial_id twice")
    if trial_fn is None:
        _load_scenario_text(scenario_text)  # a bad scenario fails here, not N times
        trial_fn = simulate_trial
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise DatasetError(f"output folder {out} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise DatasetError(f"cannot create output folder {out}: {e.strerror or e}") from None

    result = BatchResult(out_dir=out, planned=len(specs))
    result.skipped, result.corrupt = _existing(specs, out, scenario_text)
    blocked = set(result.skipped) | {e.path.stem for e in result.corrupt}
    todo = [s for s in specs if s.trial_id not in blocked]

    from tqdm.auto import tqdm

    bar = tqdm(
        total=len(specs),
        initial=len(blocked),
        unit="trial",
        desc="trials",
        disable=not progress,
        file=sys.stderr,
        dynamic_ncols=True,
    )
    collect = _Collector(out, result, bar, progress)
    try:
        if not todo:
            pass
        elif visualize != "none" or (executor is None and (jobs == 1 or len(todo) == 1)):
            _run_in_process(todo, trial_fn, scenario_text, visualize, collect)
        elif executor is not None:
            _run_executor(todo, trial_fn, scenario_text, visualize, executor, False, collect)
        else:
            pool = ProcessPoolExecutor(
                max_workers=min(int(jobs), len(todo)),
                # fork after pydrake / meshcat threads is unsafe: spawn fresh workers
                mp_context=multiprocessing.get_context("spawn"),
                initializer=_ignore_sigint,
            )
            _run_executor(todo, trial_fn, scenario_text, visualize, pool, True, collect)
    except KeyboardInterrupt:
        result.interrupted = True
        bar.close()
        _write_manifest(out, result)
        raise BatchInterrupted(result) from None
    finally:
        bar.close()
        if not result.interrupted:
            _write_manifest(out, result)
    return result


# ------------------------------------------------------------- summary ----


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _stats(trials: list[Trial]) -> dict:
    n = len(trials)
    ok = sum(bool(t.outcome.success) for t in trials)
    return {
        "trials": n,
        "successes": ok,
        "success_rate": ok / n if n else None,
        "mean_slip_m": _mean([float(t.outcome.slip_m) for t in trials]),
        "mean_grip_force_n": _mean([float(t.outcome.grip_force_n) for t in trials]),
    }


def summarize(trials: Iterable[Trial], categories: Iterable[int] = ()) -> dict:
    """Outcome statistics of a Dataset (or any trials), per category and total.

    {"categories": {category: stats, ...}, "total": stats}, categories in
    ascending order; stats = trials, successes, success_rate, mean_slip_m,
    mean_grip_force_n (rates and means are None without trials). Categories
    listed in `categories` appear even without trials.
    """
    trials = list(trials)
    cats = sorted({int(t.category) for t in trials} | {int(c) for c in categories})
    return {
        "categories": {c: _stats([t for t in trials if t.category == c]) for c in cats},
        "total": _stats(trials),
    }


def _fmt(value: float | None, scale: float = 1.0, spec: str = ".2f") -> str:
    if value is None or not math.isfinite(value):
        return "-"
    return format(value * scale, spec)


def format_table(summary: dict) -> str:
    """A per-category outcome table of a `summarize` result, as text."""
    head = ("wrist roll", "trials", "successes", "success rate", "mean slip [mm]",
            "mean grip force [N]")
    rows = []
    for label, s in [(f"{c:+d} deg" if c else "0 deg", s) for c, s in summary["categories"].items()] + [
        ("total", summary["total"])
    ]:
        rows.append((
            label,
            str(s["trials"]),
            str(s["successes"]),
            _fmt(s["success_rate"], 100.0, ".0f") + ("%" if s["success_rate"] is not None else ""),
            _fmt(s["mean_slip_m"], 1e3),
            _fmt(s["mean_grip_force_n"]),
        ))
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]

    def line(cells) -> str:
        first = cells[0].ljust(widths[0])
        rest = [c.rjust(w) for c, w in zip(cells[1:], widths[1:])]
        return "  ".join([first, *rest]).rstrip()

    rule = "-" * len(line(head))
    body = [line(r) for r in rows]
    return "\n".join([line(head), rule, *body[:-1], rule, body[-1]])

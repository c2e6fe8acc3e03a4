"""Running a batch through an Executor: save, resume, Ctrl-C.

`run_batch` runs the specs that are not yet in the output folder through a
`concurrent.futures.Executor` (a local process pool by default; any executor
that can pickle a top-level function and its arguments works, e.g. a Dask
cluster's: `isac_drake.runs.executors`). Workers only simulate and return
the `Trial`; the parent process saves every trial as it arrives, so only one
process writes the folder, and rebuilds the manifest.

    specs = plan_batch(5, batch_seed=0)
    result = run_batch(specs, scenario_text, "isac_dataset", trial_fn=simulate_trial, jobs=8)
    print(format_table(summarize(load_dataset("isac_dataset"))))

Ctrl-C stops the batch cleanly: pending trials are cancelled, the workers of
our own pool are terminated (an executor passed in is left to its owner),
finished trials are kept, the manifest is written, and
`BatchInterrupted` (a KeyboardInterrupt) carries the `BatchResult`. Running
the same batch again resumes it.
"""

from __future__ import annotations

import os
import sys
import time
import traceback
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import CancelledError, Executor, Future, ProcessPoolExecutor, as_completed
from pathlib import Path

from isac_drake.data.dataset import write_manifest
from isac_drake.data.errors import DatasetError, TrialFileError
from isac_drake.data.trial import Trial
from isac_drake.data.trial_file import load_trial, save_trial, trial_path
from isac_drake.runs.executors import failure_text, process_pool, sigint_ignored, stop_pool
from isac_drake.runs.planning import TrialSpec
from isac_drake.runs.results import BatchInterrupted, BatchResult, TrialFailure

VISUALIZERS = ("none", "meshcat", "meldis")

_MANIFEST_EVERY_S = 30.0
"""While a batch runs, the manifest is rebuilt at most this often (and always
at the end): rebuilding reads every trial file, so not after every save."""


def _one_line(exc: BaseException) -> str:
    known = failure_text(exc)
    if known:
        return known
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _format_tb(exc: BaseException) -> str:
    return "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))


class _Collector:
    """Saves arriving trials, records failures, ticks the bar (parent only)."""

    def __init__(self, out: Path, result: BatchResult, *, bar, progress: bool):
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
        # Handled from the start: a Ctrl-C during the save must not make the
        # interrupt path save it again (the file may already be there).
        self.handled.add(spec.trial_id)
        try:
            problem = _result_problem(spec, trial)
            if problem:
                raise ValueError(problem)
            save_trial(trial, self.out)
        except (ValueError, OSError) as e:  # invalid trial, disk full, ...
            self.fail(spec, e)
            return
        self.result.saved.append(spec.trial_id)
        self._tick()
        if time.monotonic() - self._manifest_at > _MANIFEST_EVERY_S:
            _write_manifest(self.out, self.result)
            self._manifest_at = time.monotonic()

    def take_future(self, spec: TrialSpec, fut: Future) -> None:
        """Like `take` for a finished future; a KeyboardInterrupt is re-raised."""
        if fut.cancelled():  # not by us: e.g. a Dask client that lost its scheduler
            self.fail(spec, CancelledError("the executor cancelled it (did the Dask "
                                           "scheduler go away?)"))
            return
        exc = fut.exception()
        if exc is None:
            self.take(spec, fut.result())
        elif isinstance(exc, KeyboardInterrupt):
            raise exc
        else:
            self.fail(spec, exc)


def _planned_category(spec: TrialSpec) -> bool:
    """Whether the plan fixes the trial's category (a drawn roll's is its draw)."""
    return spec.reach is None or spec.reach.roll_deg is not None


def _result_problem(spec: TrialSpec, trial) -> str | None:
    if not isinstance(trial, Trial):
        return f"the trial function returned {type(trial).__name__}, not a Trial"
    for name in ("trial_id", "category", "seed") if _planned_category(spec) else ("trial_id",
                                                                                 "seed"):
        got, want = getattr(trial, name), getattr(spec, name)
        if got != want:
            return f"the trial function returned {name} {got!r} for {want!r}"
    return None


# ------------------------------------------------------------------ run ----


def _recorded_scenario(scenario_text: str, spec: TrialSpec, trial) -> str:
    """The scenario a trial of `spec` records: the batch's, with the pole
    where the spec puts it (a batch over pole positions records each),
    leaning as the trial drew it from its seed and category (the autonomy's
    or the teaching jig's misalignment: lean) and turned as its seed drew
    it (object.turn_drawn)."""
    pole = trial.pole
    lean = (tuple(pole.lean_deg) if pole is not None and pole.lean_known
            and tuple(pole.lean_deg) != (0.0, 0.0) else None)
    turned = pole is not None and pole.turn_deg != 0.0
    if spec.pole_xy is None and lean is None and not turned:
        return scenario_text
    from isac_drake.runs.trial_functions import recorded_scenario_text  # the simulation's

    return recorded_scenario_text(
        scenario_text, None if spec.pole_xy is None else tuple(spec.pole_xy), lean,
        seed=spec.seed if turned else None)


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
        if (_planned_category(spec) and t.category != spec.category) or t.seed != spec.seed:
            conflicts.append(
                f"{spec.trial_id} has category {t.category}, seed {t.seed} "
                f"(this batch: category {spec.category}, seed {spec.seed})"
            )
        elif t.scenario_text != _recorded_scenario(scenario_text, spec, t):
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


def _run_in_process(todo, trial_fn, scenario_text, *, visualize, collect: _Collector) -> None:
    for spec in todo:
        try:
            trial = trial_fn(scenario_text, spec, visualize)
        except Exception as e:
            collect.fail(spec, e)
            continue
        collect.take(spec, trial)


def _run_executor(
    todo, trial_fn, scenario_text, *, visualize, executor: Executor, own: bool,
    collect: _Collector,
) -> None:
    futures: dict[Future, TrialSpec] = {}
    try:
        # a process pool starts its workers in submit: they inherit Ctrl-C ignored
        with sigint_ignored(own or isinstance(executor, ProcessPoolExecutor)):
            for spec in todo:
                futures[executor.submit(trial_fn, scenario_text, spec, visualize)] = spec
        for fut in as_completed(futures):
            collect.take_future(futures[fut], fut)
            del futures[fut]  # free the result (a Dask cluster then forgets the task)
    except BaseException:
        for fut in futures:
            fut.cancel()
        if own:
            stop_pool(executor)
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
    *,
    trial_fn: Callable[[str, TrialSpec, str], Trial],
    jobs: int = 1,
    progress: bool = True,
    visualize: str = "none",
    executor: Executor | None = None,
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

    trial_fn(scenario_text, spec, visualize) -> Trial runs one trial (see
    `isac_drake.runs.trial_functions`); for a process pool it must pickle
    (a top-level function or a partial of one). A trial that raises is
    recorded in `BatchResult.failures`; the others go on.

    Raises BatchInterrupted (a KeyboardInterrupt, with the result) on Ctrl-C,
    DatasetError if `out_dir` is not a folder or holds trials of another
    batch (other seed or scenario), ValueError for bad arguments.
    """
    _check_arguments(specs, jobs, visualize=visualize, executor=executor)
    out = _output_folder(out_dir)
    result = BatchResult(out_dir=out, planned=len(specs))
    result.skipped, result.corrupt = _existing(specs, out, scenario_text)
    blocked = set(result.skipped) | {e.path.stem for e in result.corrupt}
    todo = [s for s in specs if s.trial_id not in blocked]

    from tqdm.auto import tqdm

    bar = tqdm(total=len(specs), initial=len(blocked), unit="trial", desc="trials",
               disable=not progress, file=sys.stderr, dynamic_ncols=True)
    collect = _Collector(out, result, bar=bar, progress=progress)
    try:
        if not todo:
            pass
        elif visualize != "none" or (executor is None and (jobs == 1 or len(todo) == 1)):
            _run_in_process(todo, trial_fn, scenario_text, visualize=visualize, collect=collect)
        elif executor is not None:
            _run_executor(todo, trial_fn, scenario_text, visualize=visualize, executor=executor,
                          own=False, collect=collect)
        else:
            pool = process_pool(min(int(jobs), len(todo)))
            _run_executor(todo, trial_fn, scenario_text, visualize=visualize, executor=pool,
                          own=True, collect=collect)
    except KeyboardInterrupt:
        result.interrupted = True
        bar.close()
        _account_for_saved_files(specs, out, result)
        _write_manifest(out, result)
        raise BatchInterrupted(result) from None
    finally:
        bar.close()
        if not result.interrupted:
            _write_manifest(out, result)
    return result


def _account_for_saved_files(specs, out: Path, result: BatchResult) -> None:
    """A Ctrl-C between a trial file's atomic rename and its bookkeeping
    leaves a complete file the result does not list: list it as saved, so
    the result says what the folder holds."""
    listed = set(result.skipped) | set(result.saved) | {e.path.stem for e in result.corrupt}
    result.saved += [s.trial_id for s in specs
                     if s.trial_id not in listed and trial_path(out, s.trial_id).is_file()]


def _check_arguments(specs, jobs, *, visualize, executor) -> None:
    if isinstance(jobs, bool) or int(jobs) < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    if visualize not in VISUALIZERS:
        raise ValueError(f"visualize must be one of {VISUALIZERS}, not {visualize!r}")
    if visualize != "none" and executor is not None:
        raise ValueError("a visualized batch runs in this process: pass no executor")
    ids = [s.trial_id for s in specs]
    if len(set(ids)) != len(ids):
        raise ValueError("the batch plans the same trial_id twice")


def _output_folder(out_dir) -> Path:
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise DatasetError(f"output folder {out} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise DatasetError(f"cannot create output folder {out}: {e.strerror or e}") from None
    return out

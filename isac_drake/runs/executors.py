"""Where a batch's trials run: a local process pool, or a Dask cluster.

`run_batch` runs trials through any `concurrent.futures.Executor`. This
module makes the two that the command line offers:

- `process_pool(workers)`: spawned worker processes that ignore Ctrl-C (the
  parent handles it) and `stop_pool`, which ends them at once;
- `dask_executor(address, workers=J)`: a context manager yielding the
  executor of a `dask.distributed` client, either of a running scheduler
  (``tcp://host:8786``) or, for ``"local"``, of a `LocalCluster` of J
  single-threaded worker processes on this machine (closed on exit).

    with dask_executor("tcp://scheduler-host:8786") as executor:
        run_batch(specs, scenario_text, "isac_dataset", trial_fn=simulate_trial,
                  executor=executor)

Dask is optional (``pip install 'isac_drake[cluster]'``) and imported only
here, only when asked for. A task whose worker dies is rescheduled by Dask;
once Dask gives up (`KilledWorker`, after ``distributed.scheduler.
allowed-failures`` retries) the future holds that error and the batch
reports the trial as failed, like any other.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor

from isac_drake.errors import IsacError

CLUSTER_EXTRA = "pip install 'isac_drake[cluster]'"
CONNECT_TIMEOUT_S = 5.0
"""How long to try to reach a scheduler before giving up: a typo in the
address should not look like a hang."""

_KILL_TIMEOUT_S = 5.0
_WORKER_LOG_LEVEL = "DASK_LOGGING__DISTRIBUTED"


class ClusterError(IsacError):
    """Dask is not installed, or its scheduler cannot be reached or used."""


# --------------------------------------------------------- process pool ----


def _ignore_sigint() -> None:
    """Pool worker initializer: Ctrl-C is the parent's business."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def sigint_ignored(active: bool = True):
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


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of `workers` spawned processes (start them in `sigint_ignored`)."""
    return ProcessPoolExecutor(
        max_workers=int(workers),
        # fork after pydrake / meshcat threads is unsafe: spawn fresh workers
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_ignore_sigint,
    )


@contextlib.contextmanager
def study_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """One process pool for every batch of a study. Its workers start once,
    not once per stage: a spawned worker costs seconds before its first
    trial (Python, pydrake, the render scene), and a study runs up to 21
    batches. Their per-process caches hold nothing of a scenario, so a trial
    is the same in a fresh worker or a reused one. An exception (Ctrl-C among
    them) ends the workers at once."""
    pool = process_pool(workers)
    try:
        yield pool
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown(wait=True)


def stop_pool(executor: ProcessPoolExecutor) -> None:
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


# ------------------------------------------------------------------ Dask ----


def _distributed():
    try:
        import distributed
    except ImportError as e:
        raise ClusterError(f"running trials on a Dask cluster needs dask.distributed "
                           f"({e}): {CLUSTER_EXTRA}") from None
    return distributed


@contextlib.contextmanager
def dask_executor(address: str, *, workers: int = 1) -> Iterator[Executor]:
    """The executor of a Dask client, for `run_batch(..., executor=)`.

    address: a running scheduler's (``tcp://host:8786``; its workers need
    the same isac_drake), or ``"local"`` for a LocalCluster of `workers`
    processes with one thread each, started here and closed on exit.
    Raises ClusterError if Dask is missing or the scheduler is unreachable.
    """
    distributed = _distributed()
    with contextlib.ExitStack() as stack:
        if address == "local":
            cluster = stack.enter_context(local_cluster(workers))
            client = stack.enter_context(distributed.Client(cluster))
        else:
            client = stack.enter_context(_connect(distributed, address))
            _check_workers(client, address)
        yield executor_of(client)


def executor_of(client) -> Executor:
    """A Dask client's concurrent.futures executor. pure=False: every submit
    is its own task (no key shared between two calls with equal arguments)."""
    return client.get_executor(pure=False)


@contextlib.contextmanager
def local_cluster(workers: int):
    """A LocalCluster of `workers` single-threaded processes on loopback
    (what ``--dask local`` runs on), closed on exit."""
    distributed = _distributed()
    import dask

    config = {
        # A worker holds only the trial it runs (none queued behind it), so
        # a worker that dies costs a retry to that trial alone.
        "distributed.scheduler.worker-saturation": 1.0,
        # The workers' statistical profiler walks the task thread's stack
        # every 10 ms: measured to double the time of deep pure-Python calls.
        "distributed.worker.profile.enabled": False,
        # Housekeeping that competes with the simulations for the cores:
        # an idle cluster of 2 workers took 8.6 % of a core, with these 2 %.
        "distributed.admin.tick.interval": "1s",
        "distributed.admin.system-monitor.interval": "2s",
        "distributed.worker.memory.monitor-interval": "1s",
        # What a Nanny puts into *this* process's environment before it
        # spawns a worker: no thread limits (the workers get our environment,
        # as the process pool's do), only quiet logs in the workers, restarted
        # ones too (the batch reports failures itself, under its bar).
        "distributed.nanny.pre-spawn-environ": {_WORKER_LOG_LEVEL: "critical"},
    }
    saved = {k: os.environ.get(k) for k in (_WORKER_LOG_LEVEL, "PYTHONHASHSEED")}
    try:
        with contextlib.ExitStack() as stack:
            with dask.config.set(config), _sigint_blocked_in_new_threads():
                # HTTP server (Dask's dashboard) on a free loopback port: no clash with 8787
                cluster = stack.enter_context(distributed.LocalCluster(
                    n_workers=int(workers), threads_per_worker=1, processes=True,
                    dashboard_address="127.0.0.1:0", silence_logs=logging.CRITICAL))
            yield cluster
    finally:  # the Nanny's writes (it also sets PYTHONHASHSEED for its workers)
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@contextlib.contextmanager
def _sigint_blocked_in_new_threads():
    """Block Ctrl-C in this thread for a moment: the threads started now
    (Dask's event loop) keep it blocked, and so do the worker processes they
    spawn, restarted ones included (a signal mask is inherited). Ctrl-C then
    reaches this process's main thread only; the workers end with the
    cluster."""
    if not hasattr(signal, "pthread_sigmask"):  # not POSIX: only the first workers
        with sigint_ignored():
            yield
        return
    # Started later from Dask's thread, multiprocessing's resource tracker
    # would unblock SIGINT there (its launch does, unconditionally).
    from multiprocessing import resource_tracker

    resource_tracker.ensure_running()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _connect(distributed, address: str):
    try:
        return distributed.Client(address, timeout=CONNECT_TIMEOUT_S)
    except (OSError, ValueError, TypeError) as e:  # timed out, refused, not an address
        text = " ".join(str(e).split()) or type(e).__name__
        raise ClusterError(f"cannot reach the Dask scheduler at {address}: {text}") from None


def _isac_drake_version() -> str:
    """Run on every worker: it unpickles only where isac_drake imports."""
    import isac_drake

    return isac_drake.__version__


def _check_workers(client, address: str) -> None:
    """A ClusterError if a connected worker lacks this isac_drake (its
    trials would all fail); workers that join later are not checked."""
    import isac_drake

    found = client.run(_isac_drake_version, on_error="return")
    bad = sorted(w for w, v in found.items() if v != isac_drake.__version__)
    if bad:
        shown = ", ".join(bad[:3]) + (f" and {len(bad) - 3} more" if len(bad) > 3 else "")
        raise ClusterError(
            f"the Dask workers {shown} of {address} cannot run isac_drake "
            f"{isac_drake.__version__} ({found[bad[0]]!r}): install the same isac_drake on "
            f"every machine ({CLUSTER_EXTRA})")


def failure_text(exc: BaseException) -> str | None:
    """A one-line reason for the executors' own failures (None: not one)."""
    if type(exc).__name__ == "KilledWorker":
        tries = getattr(exc, "allowed_failures", None)
        times = f" ({tries + 1} tries)" if isinstance(tries, int) else ""
        return f"KilledWorker: every Dask worker that ran it died{times}"
    return None

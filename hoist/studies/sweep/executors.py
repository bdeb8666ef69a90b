"""Where the cases of a sweep run: in this process, on local worker processes, or on Dask.

Each executor has ``slots`` (cases at once), ``submit(fn, *args)`` returning a
:class:`concurrent.futures.Future`, ``abandon()`` (kill what runs and start afresh, where
the executor can) and ``close(kill)``. The local pool is
:class:`concurrent.futures.ProcessPoolExecutor` (standard library only) with a way to
kill a hung worker, which neither it nor Dask's ``LocalCluster`` offers: a case stuck in
compiled code past its time limit is stopped that way (tests/studies/test_sweep.py).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import threading
import time
from collections.abc import Iterator
from concurrent.futures import Future
from concurrent.futures.process import ProcessPoolExecutor

from hoist.core import interrupt
from hoist.core.errors import HoistError


class _InProcess:
    """Runs each case in this process as it is submitted (``workers=0``, for debugging:
    the time limit is then only the one checked at the solver's progress reports)."""

    slots = 1

    def submit(self, fn, /, *args, **kwargs):
        future: Future = Future()
        future.set_result(fn(*args, **kwargs))  # run_case returns every failure as a row
        return future

    def abandon(self) -> bool:
        return False

    def close(self, kill: bool) -> None:
        pass


#: prctl option that has the kernel signal a process when its parent dies (Linux)
_PR_SET_PDEATHSIG = 1


def _exit_with_parent(parent: int) -> None:
    """End this worker when the sweep's process dies, even by ``kill -9`` (which no
    handler of the parent sees): the kernel's parent-death signal on Linux, else a
    thread watching the parent's id."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        watched = libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        watched = False
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)
    if not watched:

        def watch() -> None:
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, daemon=True).start()


def _worker_setup(parent: int) -> None:
    # Ctrl-C and a hang-up reach the whole process group: the parent handles them and
    # stops the workers, so a worker must neither turn them into a failed case nor die
    # of them with a traceback (it inherited the parent's handlers with the fork);
    # SIGTERM ends a worker, as the pool's own clean-up expects
    for signum in interrupt.STOP_SIGNALS:
        signal.signal(signum, signal.SIG_DFL if signum == signal.SIGTERM else signal.SIG_IGN)
    _exit_with_parent(parent)


class _LocalPool:
    """Worker processes on this machine; a hung worker is killed and replaced."""

    def __init__(self, workers: int):
        self.slots = workers
        self._pool = self._new()

    def _new(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(self.slots, initializer=_worker_setup, initargs=(os.getpid(),))

    def submit(self, fn, /, *args):
        # a worker may be forked here: a stop signal raising inside the fork's callbacks
        # is dropped by the interpreter with a traceback (and the run went on), and the
        # child must not get a raising handler before _worker_setup; the stop is only
        # recorded meanwhile, and raised once the pool is consistent
        with interrupt.deferred():
            future = self._pool.submit(fn, *args)
        interrupt.check()
        return future

    def abandon(self) -> bool:
        """Kill every worker (their running cases are lost) and start fresh ones."""
        self.close(kill=True)
        self._pool = self._new()
        return True

    def close(self, kill: bool) -> None:
        # a second Ctrl-C must not stop the shutdown half-way (workers left as zombies)
        with interrupt.deferred():
            if kill:
                # the pool's own process table: ProcessPoolExecutor (before Python 3.14)
                # has no public way to stop a worker in the middle of a task
                for process in dict(getattr(self._pool, "_processes", None) or {}).values():
                    with contextlib.suppress(OSError):
                        process.kill()
            self._pool.shutdown(wait=True, cancel_futures=True)


class _DaskPool:
    """A dask.distributed cluster (imported only here)."""

    def __init__(self, address: str):
        try:
            from dask.distributed import Client
        except ImportError:
            raise HoistError(
                "--scheduler needs dask.distributed: pip install 'hoist-xval[sweep]'"
            ) from None
        try:
            self._client = Client(address, timeout=30)
        except (OSError, TimeoutError, ValueError) as exc:
            raise HoistError(f"--scheduler '{address}': cannot connect ({exc})") from None
        self.slots = max(1, sum(self._client.nthreads().values()))
        self._executor = self._client.get_executor(pure=False)

    def submit(self, fn, /, *args):
        return self._executor.submit(fn, *args)

    def abandon(self) -> bool:
        # a task cannot be stopped inside a Dask worker: its future is given up and the
        # worker's thread stays busy until the case returns
        return False

    def close(self, kill: bool) -> None:
        # closing the client releases its futures: the scheduler drops the queued cases
        self._executor.shutdown(wait=False)
        self._client.close()


def cores() -> int:
    """The processors this process may run on (its CPU affinity where the system has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def local_workers(requested: int | None, runs: int, scheduler: str | None = None) -> int:
    """The local worker processes for ``runs`` runs: ``requested`` (None: one per core;
    0: none, the runs go in this process), at most one per core and one per run (more
    would only wait, each a process with its own memory); 0 with a Dask ``scheduler``,
    whose cluster has workers of its own.

    Raises
    ------
    HoistError
        For a negative ``requested``, or one given with a ``scheduler``.
    """
    if requested is not None and requested < 0:
        raise HoistError(f"--workers: must be 0 or more (got {requested})")
    if scheduler and requested is not None:
        raise HoistError(
            f"--workers {requested} and --scheduler {scheduler}: the Dask cluster's own "
            "workers run the cases; give one of them"
        )
    if requested == 0 or scheduler:
        return 0
    bound = min(cores(), runs)
    return max(1, bound if requested is None else min(requested, bound))


@contextlib.contextmanager
def executor(workers: int, scheduler: str | None) -> Iterator:
    if scheduler:
        pool = _DaskPool(scheduler)
    else:
        pool = _LocalPool(workers) if workers else _InProcess()
    try:
        yield pool
    except BaseException:
        pool.close(kill=True)
        # a stop that broke the pool (its workers got the signal too) is the stop
        interrupt.check()
        raise
    pool.close(kill=False)
    interrupt.check()

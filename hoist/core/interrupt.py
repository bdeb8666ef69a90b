"""Stop requests from the terminal or the system: SIGINT (Ctrl-C), SIGTERM, SIGHUP.

A stopped run keeps what it computed, marked partial, and no verdict is given: the
command exits with the shell's code for the signal (128 + its number: 130, 143, 129).
:func:`stop_requests` turns each of the three signals into :class:`Interrupted` (a
``KeyboardInterrupt``, so code that keeps a partial result on Ctrl-C does the same for
the others); :func:`deferred` only records the request, for a loop in compiled code that
polls :func:`requested` between steps and stops cleanly.
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

STOP_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)

_received: list[int] = []
#: set by :func:`settle`: the verdict is being written, later stop signals are ignored
_settled: list[bool] = []


class Interrupted(KeyboardInterrupt):
    """The run was asked to stop by a signal.

    Parameters
    ----------
    signum : int
        The signal received.
    """

    def __init__(self, signum: int):
        self.signum = signum
        #: what the interrupted model run computed (set by whoever catches it first)
        self.partial = None
        #: results finished before the stop, by model name
        self.histories: dict = {}
        super().__init__(f"interrupted by {self.signal_name}")

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> int:
        """The shell's convention: 128 + the signal number."""
        return 128 + self.signum


def requested() -> int | None:
    """The first stop signal received since :func:`reset`, or None."""
    return _received[0] if _received else None


def reset() -> None:
    """Forget earlier requests and :func:`settle` (a new command starts)."""
    _received.clear()
    _settled.clear()


def settle() -> None:
    """From now on the command only writes its verdict: a stop signal arriving later is
    ignored, so that the verdict files, the printed verdict and the exit code agree
    (an interrupt used to exit 130 after a JSON saying ``as_expected: true``).

    Raises
    ------
    Interrupted
        If a stop was requested before (no verdict is written then).
    """
    check()
    _settled.append(True)


def check() -> None:
    """Raise :class:`Interrupted` if a stop was requested; call it between runs."""
    signum = requested()
    if signum is not None:
        raise Interrupted(signum)


@contextmanager
def _handling(handler, through_exit: bool = False) -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers can only be installed from the main thread
        return
    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, signal.SIG_IGN if through_exit and _settled else h)


@contextmanager
def stop_requests(through_exit: bool = False) -> Iterator[None]:
    """Within the block, SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted`.

    Where the interpreter cannot raise (a signal handled inside a finalizer or a fork
    callback: "Exception ignored ..." and a traceback, and the run went on), the raise
    is dropped without a word: the request stays recorded and the next :func:`check`
    stops the run.

    Parameters
    ----------
    through_exit : bool
        The block is the whole program (``hoist`` on the command line): once the
        verdict is settled (:func:`settle`), the stop signals stay ignored after the
        block, through the interpreter's exit, so that a signal then cannot turn an exit
        code that agrees with the verdict files into 130, 143 or 129.
    """

    def handler(signum, frame):
        if _settled:
            return
        if signum not in _received:
            _received.append(signum)
        raise Interrupted(signum)

    report = sys.unraisablehook

    def unraisable(info) -> None:
        if not isinstance(info.exc_value, Interrupted):
            report(info)

    sys.unraisablehook = unraisable
    try:
        with _handling(handler, through_exit):
            yield
    finally:
        sys.unraisablehook = report


class StopFlag:
    """Whether the running solve should stop: a signal arrived, or :meth:`set` was called."""

    def __init__(self):
        self._set = False
        self._before = len(_received)

    def set(self) -> None:
        self._set = True

    @property
    def is_set(self) -> bool:
        # only signals that arrived during this solve: one that came earlier is for
        # whoever polls between runs (check)
        return self._set or len(_received) > self._before


@contextmanager
def deferred() -> Iterator[StopFlag]:
    """Within the block a stop signal is only recorded, in the flag the block polls.

    For solvers whose step loop runs in compiled code (an exception raised by a signal
    handler inside a callback would abort the solve and lose its samples): the step
    callback checks ``flag.is_set`` and ends the solve cleanly.
    """

    def handler(signum, frame):
        if signum not in _received:
            _received.append(signum)

    with _handling(handler):
        yield StopFlag()

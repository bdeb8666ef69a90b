"""Running a sweep: one case's run and row, the scheduler, and :func:`run_sweep`.

Each case runs through :func:`hoist.simulate` and becomes one row of ``sweep.csv``
(:data:`~hoist.studies.sweep.table.RESULT_COLUMNS`); a case that fails or exceeds its
time limit becomes a row with ``status = "error"`` and the one-line reason. Cases run on
one of :mod:`hoist.studies.sweep.executors`. The heat map is drawn by the caller
(:func:`hoist.studies.sweep.heatmap.write_heat_map`).
"""

from __future__ import annotations

import importlib
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import hoist
from hoist.core.errors import HoistError, SimulationError
from hoist.core.files import check_writable_folder
from hoist.core.interrupt import stop_requests
from hoist.core.models import MODEL_INFO
from hoist.core.results import TimeHistory
from hoist.core.scenario import Scenario
from hoist.studies.sweep.executors import executor, local_workers
from hoist.studies.sweep.identity import case_id, spec_identity
from hoist.studies.sweep.spec import Case, SweepSpec, load_sweep
from hoist.studies.sweep.table import SweepTable, error_row

TENSION_CHANNELS = ("T1", "T2", "Ttop1", "Ttop2")
#: seconds a local case may run past its time limit before its worker is killed: the
#: limit itself is enforced inside the case at each progress report of the solver
KILL_GRACE_S = 10.0


class CaseTimedOut(SimulationError):
    """A case ran longer than its time limit."""


def one_line(exc: BaseException) -> str:
    """The error message of ``exc`` on one line (project errors carry their own text)."""
    text = str(exc) if isinstance(exc, HoistError) else f"{type(exc).__name__}: {exc}"
    return " ".join(text.split())


def _number(value: float) -> str:
    return repr(float(value))


def summarize(history: TimeHistory) -> dict[str, str]:
    """The result columns of a completed run (peaks, minimum tension, warnings), as text.

    ``status`` is "ok", or "warning" when the run left the models' validity (its
    ``meta["warnings"]``, joined in the ``warnings`` column).
    """
    t = history.t
    row = {"status": "ok", "error": ""}
    for channel in ("u1", "u2"):
        k = int(np.argmax(np.abs(history[channel])))
        row[f"peak_{channel}"] = _number(abs(history[channel][k]))
        row[f"peak_{channel}_time"] = _number(t[k])
    present = [c for c in TENSION_CHANNELS if c in history.channels]
    lows = [(float(np.min(history[c])), c, int(np.argmin(history[c]))) for c in present]
    low, channel, k = min(lows)
    row.update(min_tension=_number(low), min_tension_channel=channel)
    row["min_tension_time"] = _number(t[k])
    row["warnings"] = "; ".join(" ".join(str(w).split()) for w in history.meta.get("warnings", []))
    if row["warnings"]:
        # outside the models' validity (a slack rope, ...): not a result to read as "ok"
        row["status"] = "warning"
    return row


def run_case(
    scenario: Scenario,
    model: str,
    time_limit: float | None,
    extra: Callable[[TimeHistory, Scenario], dict] | None = None,
) -> dict[str, str]:
    """Run one case through :func:`hoist.simulate` and summarise it as a row.

    Never raises for a failing case: the row then has ``status = "error"`` and the
    one-line message. ``time_limit`` (s, None for none) is checked at each progress
    report of the solver. ``extra(history, scenario)`` (a module-level function, so that
    it reaches a worker process) adds entries to the row of a completed run.
    """
    started = time.perf_counter()

    def watchdog(t: float) -> None:
        elapsed = time.perf_counter() - started
        if time_limit is not None and elapsed > time_limit:
            raise CaseTimedOut(
                f"timed out after {elapsed:.1f} s (limit {time_limit:g} s) at "
                f"t = {t:.3f} s of {scenario.t_end:g} s"
            )

    try:
        history = hoist.simulate(scenario, model=model, progress=watchdog)
        if history.partial:
            raise SimulationError(
                f"run {history.meta.get('stop_reason', 'stopped early')} at t = "
                f"{history.t[-1]:.3f} s"
            )
        row = summarize(history)
        if extra is not None:
            row.update(extra(history, scenario))
    except Exception as exc:  # any failure of one case is that case's row, never the sweep's
        row = error_row(one_line(exc))
    row["wall_time_s"] = f"{time.perf_counter() - started:.4f}"
    return row


def _schedule(
    pool,
    cases: list[Case],
    model: str,
    time_limit: float | None,
    record: Callable,
    task: Callable = run_case,
) -> None:
    """Run ``cases`` on ``pool``, at most ``pool.slots`` at a time, calling
    ``record(case, row)`` as each finishes. ``task(scenario, model, time_limit)`` runs
    one case (:func:`run_case`, or a partial of it with ``extra``).

    A case still running ``KILL_GRACE_S`` past its limit (stuck in compiled code that
    never reports progress) is recorded as timed out; on a local pool its worker is
    killed and the other cases that were running start again. When a worker process
    dies, the cases that were running are run again one at a time, so that the one that
    kills its worker is found and recorded as an error and the others complete.
    """
    pending = deque(cases)
    suspects: deque[Case] = deque()
    # future -> (case, deadline on time.monotonic(), running alone)
    running: dict[Future, tuple[Case, float, bool]] = {}
    hard_limit = np.inf if time_limit is None else time_limit + KILL_GRACE_S

    def start(case: Case, alone: bool) -> None:
        future = pool.submit(task, case.scenario, model, time_limit)
        running[future] = (case, time.monotonic() + hard_limit, alone)

    while pending or suspects or running:
        if suspects and not running:
            start(suspects.popleft(), alone=True)
        while pending and not suspects and len(running) < pool.slots:
            start(pending.popleft(), alone=False)
        nearest = min(deadline for _, deadline, _ in running.values())
        timeout = None if nearest == np.inf else max(nearest - time.monotonic(), 0.0)
        done, _ = wait(list(running), timeout=timeout, return_when=FIRST_COMPLETED)
        broken = False
        for future in done:
            case, _, alone = running.pop(future)
            try:
                row = future.result()
            except BrokenProcessPool:
                broken = True
                if not alone:
                    suspects.append(case)
                    continue
                row = error_row("its worker process died (killed, or crashed in compiled code)")
            except Exception as exc:  # lost on the way back (a Dask worker died, ...)
                row = error_row(one_line(exc))
            record(case, row)
        if broken:
            suspects.extend(case for case, _, _ in running.values())
            running.clear()
            pool.abandon()
            continue
        now = time.monotonic()
        expired = [f for f, (_, deadline, _) in running.items() if deadline <= now]
        for future in expired:
            case, _, _ = running.pop(future)
            future.cancel()
            record(case, error_row(f"timed out: no answer {hard_limit:g} s after it started"))
        if expired and pool.abandon():
            pending.extendleft(reversed([case for case, _, _ in running.values()]))
            running.clear()


@dataclass(frozen=True)
class SweepSummary:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    path : Path
        The ``sweep.csv`` written.
    rows : list of dict
        Every row now in it (earlier ones of a resumed sweep included), as text, in the
        spec's case order (the file has them in the order they finished).
    ran, skipped : int
        Cases run by this call, and cases skipped because their row was already there.
    wall_time_s : float
        Wall time of this call, s.
    """

    path: Path
    rows: list[dict[str, str]]
    ran: int
    skipped: int
    wall_time_s: float

    @property
    def failed(self) -> list[dict[str, str]]:
        """The rows whose case failed (status "error")."""
        return [r for r in self.rows if r["status"] == "error"]

    @property
    def warned(self) -> list[dict[str, str]]:
        """The rows whose case ran outside the models' validity (status "warning")."""
        return [r for r in self.rows if r["status"] == "warning"]


def _cases_bar(total: int, done: int, desc: str):
    from tqdm import tqdm

    # disable=None: drawn on a terminal, silent when stderr is a file or a pipe
    return tqdm(total=total, initial=done, unit="case", desc=desc, disable=None, leave=False)


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    time_limit: float | None = 600.0,
) -> SweepSummary:
    """Run every case of a sweep into ``out/sweep.csv``.

    Parameters
    ----------
    spec : SweepSpec, str or Path
        The sweep, or its spec file (see :func:`load_sweep`).
    out : str or Path
        Output folder, created if needed.
    workers : int, optional
        Local worker processes (default: one per core; at most one per core and one per
        case); 0 runs the cases in this process, one after the other.
    scheduler : str, optional
        Address of a dask.distributed scheduler (``tcp://host:8786``) to run the cases
        on instead; every worker needs this package installed.
    resume : bool
        Continue the sweep in ``out``: cases that already have a row are not run again.
        Without it an existing ``sweep.csv`` is refused.
    time_limit : float or None
        Wall time allowed to one case, s (None: no limit).

    Raises
    ------
    HoistError
        For bad options, an output folder that cannot be written, or a ``sweep.csv``
        that another spec wrote (``resume``).
    hoist.core.interrupt.Interrupted
        On SIGINT, SIGTERM or SIGHUP; the finished rows stay in ``sweep.csv``.
    """
    spec = spec if isinstance(spec, SweepSpec) else load_sweep(spec)
    out = check_writable_folder(out, "--out")
    table = SweepTable(out / "sweep.csv", spec.columns, spec_identity(spec))
    started = time.perf_counter()
    rows, ran = run_cases(
        list(spec.cases),
        table,
        spec.swept_keys,
        spec.model,
        workers=workers,
        scheduler=scheduler,
        resume=resume,
        time_limit=time_limit,
    )
    return SweepSummary(
        table.path,
        rows,
        ran=ran,
        skipped=len(spec.cases) - ran,
        wall_time_s=time.perf_counter() - started,
    )


def run_cases(
    cases: list[Case],
    table: SweepTable,
    keys: tuple[str, ...],
    model: str,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    time_limit: float | None = 600.0,
    task: Callable = run_case,
    keep: Callable[[Case, dict], None] | None = None,
    desc: str = "sweep",
    case_name: Callable[[Case], str] = lambda case: case_id(case.cells),
) -> tuple[list[dict[str, str]], int]:
    """Run ``cases`` into ``table`` (one row each: ``case``, ``keys``, then the result),
    skipping, with ``resume``, the cases that already have a row.

    ``task`` runs one case (see :func:`_schedule`); ``keep(case, result)``, when given,
    is called with each result before its row is written (to store what the row does
    not hold, and pop it from ``result``); ``case_name(case)`` is the row's ``case``
    (default: :func:`case_id` of its values). Returns every row now in the table, in the
    order of ``cases``, and the number of cases run. Raises as :func:`run_sweep`.
    """
    workers = local_workers(workers, len(cases), scheduler)
    if time_limit is not None and not time_limit > 0.0:
        raise HoistError(f"--timeout: must be positive (got {time_limit:g})")
    with stop_requests():
        try:
            rows = table.open(resume)
            by_cells = {case.cells: case for case in cases}
            for row in rows:
                cells = tuple(row[key] for key in keys)
                if cells not in by_cells:
                    raise HoistError(
                        f"--resume: {table.path} has a row for case {row['case']} "
                        f"({', '.join(cells)}), which is not a case of this run"
                    )
            finished = {tuple(row[key] for key in keys) for row in rows}
            todo = [case for case in cases if case.cells not in finished]
            with _cases_bar(len(cases), len(cases) - len(todo), desc) as bar:

                def record(case: Case, result: dict[str, str]) -> None:
                    if keep is not None:
                        keep(case, result)
                    row = {"case": case_name(case), **dict(zip(keys, case.cells, strict=True))}
                    row.update(result)
                    table.append(row)
                    rows.append(row)
                    bar.update(1)
                    if result["status"] == "error":
                        bar.set_postfix_str(f"{sum(r['status'] == 'error' for r in rows)} failed")

                # imported before the workers fork, so that they do not each import it
                importlib.import_module(MODEL_INFO[model].module)
                if todo:
                    with executor(min(workers, len(todo)), scheduler) as pool:
                        _schedule(pool, todo, model, time_limit, record, task)
        finally:
            table.close()
    order = {case_name(case): case.index for case in cases}
    return sorted(rows, key=lambda row: order[row["case"]]), len(todo)

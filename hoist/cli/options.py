"""The option groups several ``hoist`` commands share, each declared once.

Every command module adds its own options and these groups through the functions
below, so one spelling and one help text serve every command.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

from hoist.core.errors import HoistError, ScenarioError
from hoist.core.results import TimeHistory
from hoist.core.scenario import Scenario, preset_names


def scenario_argument(parser: argparse.ArgumentParser, many: bool = False) -> None:
    """The positional ``SCENARIO`` (one or, ``many``, several)."""
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        nargs="+" if many else None,
        help=f"preset name ({', '.join(preset_names())}) or path to a scenario TOML file",
    )


def output_options(parser: argparse.ArgumentParser) -> None:
    """``--t-end`` and ``--dt``: the scenario's ``[output]`` for this run."""
    parser.add_argument(
        "--t-end", type=float, metavar="T", help="end time, s (default: end of motion)"
    )
    parser.add_argument("--dt", type=float, metavar="DT", help="output sample interval, s")


def table_format_option(parser: argparse.ArgumentParser) -> None:
    """``--format``: the text format of exported tables."""
    parser.add_argument(
        "--format", choices=("csv", "tsv"), default="csv", help="format of the exported tables"
    )


def ci_options(parser: argparse.ArgumentParser) -> None:
    """``--junit`` and ``--json``: the machine-readable verdict files for CI."""
    parser.add_argument(
        "--junit",
        type=Path,
        metavar="FILE",
        help="also write JUnit XML for CI: a testsuite per case, a testcase per gate",
    )
    parser.add_argument(
        "--json",
        type=Path,
        metavar="FILE",
        help="also write a JSON summary: verdicts, metrics, tolerances, settings, run times",
    )


def executor_options(parser: argparse.ArgumentParser) -> None:
    """``--scheduler`` and ``--workers``: where many runs go."""
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on this dask.distributed scheduler (tcp://host:8786) instead of locally",
    )
    parser.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker processes (default: one per core; at most one per core and one "
        "per run; 0: in this process)",
    )


def executor_line(args: argparse.Namespace, runs: int) -> str:
    """Where the ``runs`` of a command with :func:`executor_options` go, for its first
    line; a ``--workers`` above the cores or the runs says what it was bounded to."""
    from hoist.studies.sweep.executors import cores, local_workers

    workers = local_workers(args.workers, runs, args.scheduler)
    if args.scheduler:
        return f"the Dask scheduler {args.scheduler}"
    if not workers:
        return "this process, one run at a time"
    line = f"{workers} local worker process" + ("es" if workers > 1 else "")
    if args.workers is not None and workers < args.workers:
        line += f" (--workers {args.workers}: at most one per core, {cores()}, and per run, {runs})"
    return line


def resume_options(parser: argparse.ArgumentParser, run: str) -> None:
    """``--resume`` and ``--timeout``: continuing a folder of rows, one per ``run`` (a
    "case", a "sample"), and the wall time one may take."""
    parser.add_argument(
        "--resume",
        action="store_true",
        help=f"continue in DIR: {run}s that already have a row are not run again",
    )
    parser.add_argument(
        "--timeout",
        type=float,
        default=600.0,
        metavar="S",
        help=f"wall time allowed to one {run}, s (default 600; 0: no limit)",
    )


def uncertainty_option(parser: argparse.ArgumentParser, effect: str) -> None:
    """``--uncertainty FILE``: an ``[uncertainty]`` table in place of the scenario's."""
    parser.add_argument(
        "--uncertainty",
        type=Path,
        metavar="FILE",
        help=f"TOML file with an [uncertainty] table, used instead of the scenario's; {effect}",
    )


def option_keys(section: str, names: Iterable[str]) -> dict[str, str]:
    """Dotted scenario key -> the option ``--NAME`` that sets it, for ``names`` of
    ``section`` (``"output", ["t_end"]`` gives ``{"output.t_end": "--t-end"}``)."""
    return {f"{section}.{name}": f"--{name.replace('_', '-')}" for name in names}


@contextmanager
def named_by_options(options: Mapping[str, str]) -> Iterator[None]:
    """Report a :class:`~hoist.core.errors.ScenarioError` about a key that an option
    set as an error of that option (``--t-end: must be positive``): the value is the
    command line's, not a file's.

    Parameters
    ----------
    options : mapping of str to str
        Dotted scenario key -> the option that set it, for the options given.
    """
    try:
        yield
    except ScenarioError as exc:
        option = options.get(exc.key) if exc.file is None else None
        if option is None:
            raise
        raise HoistError(f"{option}: {exc.reason}") from None


def apply(scenario: Scenario, section: str, **changes) -> Scenario:
    """Apply the options the user gave (None means not given) to one section; a value
    the section refuses is named by its option."""
    given = {k: v for k, v in changes.items() if v is not None}
    if not given:
        return scenario
    with named_by_options(option_keys(section, given)):
        return scenario.replace(section, **given)


def with_output(scenario: Scenario, args: argparse.Namespace) -> Scenario:
    """``scenario`` with the :func:`output_options` the user gave."""
    return apply(scenario, "output", t_end=args.t_end, dt=args.dt)


def print_lines(lines) -> None:
    """``lines`` on standard output at once, flushed (progress of long commands)."""
    print("\n".join(lines), flush=True)


def print_warnings(history: TimeHistory, who: str) -> None:
    """The validity findings of a result, one ``warning:`` line each on stderr."""
    for line in history.meta.get("warnings", []):
        print(f"warning: {who}: {line}", file=sys.stderr)

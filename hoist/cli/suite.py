"""``hoist suite``: run every case of a suite file and compare each verdict with its expectation.

The handler returns 0 when every case gives its expected verdict, else 1, and raises
:class:`~hoist.core.errors.HoistError` for bad input (exit code 2).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from hoist.cli.options import ci_options
from hoist.core import interrupt
from hoist.core.errors import HoistError
from hoist.core.files import (
    check_replaceable_folder,
    check_writable_folder,
    hold_folder,
    refuse_overwriting_inputs,
    run_inputs,
)
from hoist.core.results import partial_path
from hoist.core.scenario import load_scenario


def suite_command(args) -> int:
    """Handler of ``hoist suite``."""
    from hoist.validate.outputs.ci import CIFiles
    from hoist.validate.suite import load_suite, suite_path

    if args.file is not None and args.tier is not None:
        raise HoistError(
            f"--tier {args.tier} and --file '{args.file}' both name the suite to run; give one"
        )
    ci = CIFiles.from_args(args)
    suite = load_suite(args.file or suite_path(args.tier or "ci"))
    check_writable_folder(args.out, "--out")
    for case in suite.cases:  # each replaced as a whole when its case ends
        check_replaceable_folder(args.out / case.name, "--out")
    inputs = [
        suite.path,
        *(p for c in suite.cases for p in run_inputs(load_scenario(c.scenario), c.scenario)),
    ]
    refuse_overwriting_inputs([f for f in (ci.junit, ci.json) if f is not None], inputs, "output")
    summary = args.out / f"suite-{suite.path.stem}.csv"
    with hold_folder(args.out, "--out"):
        # the verdicts of an earlier run go now: a stopped run leaves none of them
        ci.clear()
        summary.unlink(missing_ok=True)
        return _run_suite(suite, args, ci, summary)


def _run_suite(suite, args, ci, summary: Path) -> int:
    """Run the cases of ``suite`` into ``args.out``, then write the verdict files."""
    from hoist.validate.suite import run_case, write_summary

    print(f"suite {suite.path} ({len(suite.cases)} cases): {suite.description}", flush=True)
    outcomes = []
    started = time.perf_counter()
    for case in suite.cases:
        try:
            outcome = run_case(case, args.out, report=not args.no_report)
        except interrupt.Interrupted:
            if outcomes:
                kept = write_summary(outcomes, partial_path(summary))
                print(f"hoist: kept the summary of the finished cases in {kept}", file=sys.stderr)
            print(
                f"interrupted in case {case.name} after {len(outcomes)} of "
                f"{len(suite.cases)} cases; no verdict",
                file=sys.stderr,
            )
            raise
        outcomes.append(outcome)
        if outcome.validation is None:
            print(f"hoist: case {case.name}: {outcome.summary}", file=sys.stderr)
        verdict = outcome.verdict.upper()
        mark = "ok" if outcome.as_expected else "UNEXPECTED"
        print(
            f"{case.name:<28} {verdict} (expected {case.expect}) {mark:<10} "
            f"{outcome.wall_time_s:7.1f} s  {outcome.summary}",
            flush=True,
        )
    # the verdict files last; from here a signal changes nothing
    interrupt.settle()
    print(f"summary: {write_summary(outcomes, summary)}", flush=True)
    wall = time.perf_counter() - started
    for path in ci.write(outcomes, "suite", str(suite.path), wall):
        print(f"wrote {path}", flush=True)
    bad = [o.case.name for o in outcomes if not o.as_expected]
    print(
        f"{len(outcomes) - len(bad)} of {len(outcomes)} cases as expected in "
        f"{time.perf_counter() - started:.1f} s"
        + (f"; unexpected: {', '.join(bad)}" if bad else ""),
        flush=True,
    )
    return 1 if bad else 0


def register(commands) -> None:
    """Add ``suite`` to the ``hoist`` subparsers."""
    s = commands.add_parser(
        "suite",
        help="run a list of validation cases (ci or full tier)",
        description=(
            "Run every case of a suite file and print one line per case. Exit 0 when every "
            "case gives its expected verdict (negative controls must fail; a crashed run "
            "is an ERROR, never as expected), else 1."
        ),
    )
    s.add_argument("--tier", choices=("ci", "full"), help="shipped suite to run (default ci)")
    s.add_argument("--file", type=Path, help="run this suite file instead of a tier")
    s.add_argument("--out", type=Path, default=Path("reports"), help="folder for all reports")
    s.add_argument("--no-report", action="store_true", help="skip PDFs (CSV files still written)")
    ci_options(s)
    s.set_defaults(func=suite_command)

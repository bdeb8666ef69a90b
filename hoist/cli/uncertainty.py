"""``hoist uncertainty``: propagate a scenario's input uncertainty through one model.

The handler returns 0 when every sample ran, 1 when one failed (its row says why), 128 +
the signal number when interrupted (the finished rows kept for ``--resume``), and raises
:class:`~hoist.core.errors.HoistError` for bad input, which :func:`hoist.cli.main` prints
as one line with exit code 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hoist.cli.options import (
    executor_line,
    executor_options,
    output_options,
    resume_options,
    scenario_argument,
    uncertainty_option,
    with_output,
)
from hoist.core.errors import EXIT_FAILED, EXIT_OK
from hoist.core.files import hold_folder
from hoist.core.interrupt import Interrupted
from hoist.core.models import MODELS

#: failed samples listed at the end (all of them are in samples.csv)
SHOWN_FAILURES = 10


def register(commands) -> None:
    """Add ``uncertainty`` to the ``hoist`` subparsers."""
    p = commands.add_parser(
        "uncertainty",
        help="propagate the scenario's [uncertainty] through one model: bands, Sobol indices",
        description=(
            "Sample the inputs of the scenario's [uncertainty] table (or of --uncertainty "
            "FILE), run one model on every sample (local worker processes or Dask) and "
            "write DIR/samples.csv (one row per sample as it finishes), DIR/bands.csv and "
            "DIR/bands.png (mean, std and 2.5-97.5 % band of each channel over time, "
            "around the nominal run), DIR/summary.json (statistics of the peak |u_i|, peak "
            "sheave tension, dynamic and safety factors; first-order and total Sobol "
            'indices with method = "saltelli") and DIR/sensitivity.png. The model runs '
            "with the scenario's own [galerkin] or [lumped] settings. Exit 0 when every "
            "sample ran, 1 when one failed, 2 for bad input (found before any run)."
        ),
    )
    scenario_argument(p)
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    p.add_argument("--model", choices=MODELS, default="galerkin", help="model to run")
    uncertainty_option(p, "the samples and Sobol indices of that table")
    executor_options(p)
    resume_options(p, "sample")
    p.add_argument("--no-plots", action="store_true", help="do not draw bands.png, sensitivity.png")
    output_options(p)
    p.set_defaults(func=uncertainty_command)


def uncertainty_command(args: argparse.Namespace) -> int:
    """Handler of ``hoist uncertainty``."""
    from hoist.core.scenario import load_scenario, with_uncertainty
    from hoist.studies.sweep.table import SweepTable
    from hoist.studies.uncertainty.design import uncertainty_of
    from hoist.studies.uncertainty.run import (
        run_uncertainty,
        sensitivity_table,
        statistics_table,
    )

    scenario = with_output(load_scenario(args.scenario), args)
    if args.uncertainty is not None:
        scenario = with_uncertainty(scenario, args.uncertainty)
    where = executor_line(args, uncertainty_of(scenario).runs)
    print(f"uncertainty {scenario.name}: {args.model} on {where}", flush=True)
    try:
        with hold_folder(args.out, "--out"):
            result = run_uncertainty(
                scenario,
                args.out,
                model=args.model,
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                time_limit=args.timeout or None,
                plots=not args.no_plots,
                report=lambda line: print(f"cost estimate: {line}", flush=True),
            )
    except Interrupted as exc:
        path = args.out / "samples.csv"
        kept = len(SweepTable(path, _header(path)).read()) if path.is_file() else 0
        print(
            f"hoist: uncertainty interrupted by {exc.signal_name}: {kept} rows kept in "
            f"{path}; --resume runs the rest",
            flush=True,
        )
        return exc.exit_code
    found = result.summary
    print(
        f"{found['completed']} ok, {found['failed']} failed of {found['runs']} runs "
        f"({result.ran} run, {result.skipped} already done) in {result.wall_time_s:.1f} s "
        f"-> {result.out}",
        flush=True,
    )
    print(statistics_table(found))
    table = sensitivity_table(found)
    print(table or found["sobol_note"])
    for row in sorted(result.failed, key=lambda r: int(r["case"]))[:SHOWN_FAILURES]:
        print(f"  sample {row['case']}: {row['error']}", flush=True)
    return EXIT_FAILED if result.failed else EXIT_OK


def _header(path: Path) -> tuple[str, ...]:
    """The column names of ``samples.csv`` (after the study's identity line)."""
    from hoist.studies.sweep.identity import HEADER_PREFIX

    with path.open(encoding="utf-8") as fh:
        for line in fh:
            if not line.startswith(HEADER_PREFIX):
                return tuple(line.rstrip("\n").split(","))
    return ()

"""``hoist sweep``: run one model over the cases of a sweep spec and draw their heat map.

The handler returns 0 when every
case ran, 1 when a case failed, 128 + the signal number when the sweep was interrupted
(its finished rows kept), and raises :class:`~hoist.core.errors.HoistError` for bad
input, which :func:`hoist.cli.main` prints as one line with exit code 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hoist.cli.options import executor_line, executor_options, resume_options
from hoist.core.files import hold_folder
from hoist.core.interrupt import Interrupted

#: failed cases listed at the end of a sweep (all of them are in sweep.csv)
SHOWN_FAILURES = 10


def register(commands) -> None:
    """Add ``sweep`` to the ``hoist`` subparsers."""
    p = commands.add_parser(
        "sweep",
        help="run one model over a grid or Latin-hypercube samples of scenario values",
        description=(
            "Run every case of a sweep spec (a base scenario, a model, [grid] and "
            "[latin_hypercube] over dotted scenario keys, as in --perturb) and write "
            "DIR/sweep.csv, one row per case as it finishes, and DIR/heatmap.png over two "
            "swept keys. Exit 0 when every case ran, 1 when one failed (its row says why), "
            "2 for a bad spec (found before any case runs)."
        ),
    )
    p.add_argument("spec", type=Path, metavar="SPEC", help="sweep spec TOML file")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    executor_options(p)
    resume_options(p, "case")
    p.add_argument("--no-heat-map", action="store_true", help="do not draw DIR/heatmap.png")
    p.set_defaults(func=sweep_command)


def sweep_command(args: argparse.Namespace) -> int:
    """Handler of ``hoist sweep``."""
    from hoist.studies.sweep import SweepTable, load_sweep, run_sweep, toml_value
    from hoist.studies.sweep.identity import case_id

    spec = load_sweep(args.spec)
    where = executor_line(args, len(spec.cases))
    print(f"sweep {args.spec}: {len(spec.cases)} {spec.model} cases on {where}", flush=True)
    with hold_folder(args.out, "--out"):
        try:
            summary = run_sweep(
                spec,
                args.out,
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                time_limit=args.timeout or None,
            )
        except Interrupted as exc:
            kept = len(SweepTable(args.out / "sweep.csv", spec.columns).read())
            print(
                f"hoist: sweep interrupted by {exc.signal_name}: {kept} of {len(spec.cases)} "
                f"rows kept in {args.out / 'sweep.csv'}; --resume runs the rest",
                flush=True,
            )
            return exc.exit_code
        picture = None
        if spec.heat_map is not None and not args.no_heat_map:
            from hoist.studies.sweep.heatmap import write_heat_map

            picture = write_heat_map(spec, summary.rows, args.out / "heatmap.png")
    rate = summary.ran / summary.wall_time_s if summary.wall_time_s > 0 else float("nan")
    failed, warned = summary.failed, summary.warned
    ok = len(summary.rows) - len(failed) - len(warned)
    print(
        f"{ok} ok, {len(warned)} warning (outside the models' validity), "
        f"{len(failed)} failed of {len(spec.cases)} "
        f"cases ({summary.ran} run, {summary.skipped} already done) in "
        f"{summary.wall_time_s:.1f} s, {rate:.2f} cases/s -> {summary.path}"
        + (f", {picture}" if picture else ""),
        flush=True,
    )
    by_id = {case_id(case.cells): case for case in spec.cases}
    for listed, text in ((failed, "error"), (warned, "warnings")):
        for row in sorted(listed, key=lambda r: by_id[r["case"]].index)[:SHOWN_FAILURES]:
            values = by_id[row["case"]].values
            where = ", ".join(f"{k} = {toml_value(v)}" for k, v in values.items())
            print(f"  case {row['case']} ({where}): {row[text]}", flush=True)
        if len(listed) > SHOWN_FAILURES:
            print(f"  ... {len(listed) - SHOWN_FAILURES} more in {summary.path}", flush=True)
    return 1 if failed else 0

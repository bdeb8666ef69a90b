"""``hoist validate``: run both models on one scenario and check their agreement.

The handler returns 0 when every gate is within tolerance, 1 when a check failed (or a
run stopped early), and raises :class:`~hoist.core.errors.HoistError` for bad input,
which :func:`hoist.cli.main` prints as one line with exit code 2.
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import sys
import time
from pathlib import Path

from hoist.cli.options import (
    ci_options,
    named_by_options,
    option_keys,
    print_lines,
    table_format_option,
    uncertainty_option,
)
from hoist.core import interrupt
from hoist.core.errors import HoistError, SimulationError
from hoist.core.files import (
    check_replaceable_folder,
    check_writable_file,
    check_writable_folder,
    hold_folder,
    record_outputs,
    refuse_overwriting_inputs,
    run_inputs,
    safe_name,
    same_file,
    staged_folder,
    staged_path,
)
from hoist.core.models import BACKENDS, MODEL_INFO, MODELS
from hoist.core.results import TimeHistory
from hoist.core.scenario import REFERENCE, SIDES, load_scenario, with_uncertainty
from hoist.reference.mapping import load_mapping


def refuse_inputs_in(folder: Path, inputs, option: str) -> None:
    """Refuse an output folder that holds one of the run's inputs (exports would land
    beside it under fixed names and could replace it)."""
    for path in inputs:
        if Path(folder).resolve() in Path(path).resolve().parents:
            raise HoistError(
                f"{option} '{folder}': holds an input of this run ({path}); choose another folder"
            )


def validate_command(args) -> int:
    """Handler of ``hoist validate``."""
    with contextlib.ExitStack() as held:
        return _validate(args, held)


def _validate(args, held: contextlib.ExitStack) -> int:
    """``hoist validate``: the checks, then (holding the output folder on ``held``, until
    the command returns) the runs and the outputs."""
    from hoist.validate.outputs.ci import CIFiles, validation_outcome
    from hoist.validate.outputs.exports import keep_interrupted, write_results
    from hoist.validate.outputs.terminal import terminal_lines
    from hoist.validate.runner import validate_scenario
    from hoist.validate.settings import compared_scenario
    from hoist.validate.suite import SuiteCase

    if args.no_report and args.report is not None:
        raise HoistError(f"--no-report and --report '{args.report}' contradict each other")
    ci = CIFiles.from_args(args)
    if args.report is not None and args.report.suffix.lower() != ".pdf":
        raise HoistError(f"--report '{args.report}': must end in .pdf (PNG pages go beside it)")
    original = load_scenario(args.scenario)
    if args.uncertainty is not None:
        original = with_uncertainty(original, args.uncertainty)
    flags = option_keys("galerkin", ["modes"]) if args.modes is not None else {}
    with named_by_options(flags):
        scenario = compared_scenario(original, modes=args.modes, backend=args.backend)
    if args.thorough:
        scenario = scenario.replace("validate", convergence_thorough=True)
    stored = {model: getattr(args, model) for model in MODELS if getattr(args, model) is not None}
    given = {**stored, REFERENCE: args.reference} if args.reference else stored
    for (first, a), (second, b) in itertools.combinations(given.items(), 2):
        if same_file(a, b):
            raise HoistError(
                f"--{first} and --{second} both name '{a}': a result compared with "
                "itself always agrees"
            )
    # every output is checked now: minutes of runs must not be lost to a bad path
    name = safe_name(scenario.name, "name")
    out = check_writable_folder(args.out or Path("reports") / name, "--out")
    report = (
        None
        if args.no_report
        else check_writable_file(args.report or out / f"{name}.pdf", "--report")
    )
    inputs = [*run_inputs(original, args.scenario), *map(Path, given.values())]
    if args.reference is not None and args.reference.suffix.lower() == ".toml":
        inputs.append(load_mapping(args.reference).reference.file)
    if args.uncertainty is not None:
        inputs.append(args.uncertainty)
    refuse_inputs_in(out, inputs, "--out")
    check_replaceable_folder(out, "--out")
    written_files = [report, ci.junit, ci.json]
    refuse_overwriting_inputs([f for f in written_files if f is not None], inputs, "output")
    histories = {model: TimeHistory.load(path) for model, path in stored.items()}
    reference = None
    if args.reference is not None:
        from hoist.reference import as_reference

        reference = as_reference(args.reference, scenario)
    case = SuiteCase(
        scenario.name,
        args.scenario,
        "pass",
        args.convergence,
        tuple(args.perturb),
        args.reference,
    )
    held.enter_context(hold_folder(out, "--out"))
    ci.clear()

    def write_verdict(outcome) -> None:
        written = ci.write([outcome], "validate", args.scenario, outcome.wall_time_s)
        record_outputs(out, written)  # named inside the folder: a later run may replace it
        for path in written:
            print(f"wrote {path}", flush=True)

    started = time.perf_counter()
    try:
        v = validate_scenario(
            scenario,
            histories=histories,
            perturb=args.perturb,
            convergence=args.convergence,
            as_specified=original,
            sources={model: str(path) for model, path in given.items()},
            allow_different=args.allow_different,
            reference=reference,
            models=args.models,
        )
    except SimulationError as exc:
        print(f"ERROR: a model run failed: {exc}", file=sys.stderr)
        wall = time.perf_counter() - started
        interrupt.settle()
        write_verdict(validation_outcome(case, None, wall, f"run failed: {exc}"))
        return 1
    except interrupt.Interrupted as stop:
        for path in keep_interrupted(stop, out, f".{args.format}"):
            print(
                f"hoist: kept what the interrupted validation finished in {path}", file=sys.stderr
            )
        raise
    for line in v.validity_warnings:
        print(f"warning: {line}", file=sys.stderr)
    print_lines(terminal_lines(v))
    # the folder changes as a whole: a stop while the report is drawn leaves the
    # earlier run's files, not new exports beside old pages
    with staged_folder(out) as stage:
        written = write_results(v, stage, f".{args.format}")
        if report is not None:
            from hoist.validate.outputs.report import write_report

            written += write_report(v, staged_path(report, out, stage))
    print_lines(
        [
            "",
            f"run times: {v.run_times()}; total {time.perf_counter() - started:.1f} s",
            f"wrote {len(written)} files: CSV exports in {out}"
            + ("" if report is None else f", report {report} (PNG pages beside it)"),
        ]
    )
    # the verdict files last, after everything else; from here a signal changes nothing
    interrupt.settle()
    write_verdict(validation_outcome(case, v, time.perf_counter() - started))
    if v.partial:
        print("FAIL: a result is partial (the run stopped early)", file=sys.stderr)
        return 1
    if v.validity_warnings and not scenario.validate.expect_warnings:
        print(
            "FAIL: a model left its validity (see the warnings; [validate] "
            "expect_warnings = true if the case means to)",
            file=sys.stderr,
        )
    if not v.criteria_passed:
        # unsafe ropes, whether or not the models agree
        print(f"FAIL: rope criteria violated ({'; '.join(v.criteria_violations)})", file=sys.stderr)
    print("PASS" if v.passed else "FAIL", flush=True)
    return 0 if v.passed else 1


def _sides(text: str) -> tuple[str, ...]:
    """``--models`` as a tuple (checked by the runner, which names the option)."""
    return tuple(m.strip() for m in text.split(",") if m.strip())


def register(commands) -> None:
    """Add ``validate`` to the ``hoist`` subparsers."""
    p = commands.add_parser(
        "validate",
        help="run the Galerkin and the lumped model on one scenario and check their agreement",
        description=(
            "Run both models (or reuse stored results), print the agreement metrics and the "
            "gate verdicts, export CSV files and write the PDF report. Exit 0 when every "
            "[[validate.gate]] of the scenario holds, 1 when one fails."
        ),
    )
    p.add_argument("scenario", help="preset name (e.g. paper-fig6) or scenario TOML file")
    p.add_argument("--backend", choices=BACKENDS, help="lumped-model engine")
    p.add_argument("--modes", type=int, help="Galerkin trial functions per rope")
    p.add_argument("--report", type=Path, help="PDF report path (default OUT/NAME.pdf)")
    p.add_argument(
        "--out", type=Path, help="folder for CSV exports and the report (default reports/NAME)"
    )
    for model in MODEL_INFO.values():
        p.add_argument(
            f"--{model.name}",
            type=Path,
            help=f"reuse this result of {model.label} (.csv/.tsv/.npz)",
        )
    p.add_argument(
        "--reference",
        type=Path,
        metavar="MAPPING_OR_RESULT",
        help="a foreign result as a third side: a mapping TOML file (docs/mapping.md) or a "
        "result file of hoist import; pairs 'reference' and 'reference-lumped'",
    )
    p.add_argument(
        "--models",
        type=_sides,
        metavar="SIDES",
        help="the sides compared, comma-separated, of "
        + ", ".join(SIDES)
        + " (default: all given; galerkin,reference skips the chain)",
    )
    p.add_argument(
        "--convergence",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="run the convergence study (default: [validate] convergence, true; "
        "hoist.cross_validate has the same default)",
    )
    p.add_argument(
        "--thorough",
        action="store_true",
        help="also the whole-segment dx levels finer than the compared chain, when the "
        "exact-top-segment family gives the dx estimate ([validate] convergence_thorough)",
    )
    p.add_argument(
        "--perturb",
        action="append",
        default=[],
        metavar="MODEL:KEY=VALUE",
        help=(
            "change a scenario value for one model only, e.g. "
            "'lumped:rope.axial_stiffness=[5.4e8, 5.4e8]' (TOML value); the check must then "
            "fail. Repeatable."
        ),
    )
    p.add_argument(
        "--allow-different",
        action="append",
        default=[],
        metavar="KEY",
        help=(
            "accept that a stored result's run differs from this scenario at KEY (or in "
            "the section KEY, e.g. rope.axial_stiffness); named on the report's title page "
            "and in the JSON. Repeatable."
        ),
    )
    uncertainty_option(p, "adds the V&V 20 statement: 2 extra runs per uncertain input")
    table_format_option(p)
    p.add_argument("--no-report", action="store_true", help="skip the PDF and PNG files")
    ci_options(p)
    p.set_defaults(func=validate_command)

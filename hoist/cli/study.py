"""``hoist study frequencies|response|actuator``: the paper's questions asked of a scenario.

Exit codes as ``hoist``: 0 ok, 1 a run did not complete, 2 bad input.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

from hoist.cli.options import named_by_options, option_keys, scenario_argument
from hoist.core.errors import HoistError
from hoist.core.files import check_writable_file, check_writable_folder, safe_name, write_text
from hoist.core.models import MODEL_INFO, MODELS
from hoist.core.scenario import load_scenario

DEFAULT_OUT = Path("reports") / "studies"


def _model_args(parser) -> None:
    parser.add_argument("--model", choices=MODELS, default="galerkin", help="model to run")
    parser.add_argument(
        "--basis",
        choices=("paper", "enriched"),
        help="Galerkin trial functions (default: the converged model hoist validate compares)",
    )
    parser.add_argument(
        "--modes",
        type=int,
        metavar="N",
        help="Galerkin trial functions per rope (default: as hoist validate compares)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"folder (default {DEFAULT_OUT})",
    )
    parser.add_argument("--json", action="store_true", help="print the results as JSON")


def _settings(args) -> dict:
    given = {k: v for k, v in (("basis", args.basis), ("modes", args.modes)) if v is not None}
    if given and MODEL_INFO[args.model].section != "galerkin":
        raise HoistError(f"--{next(iter(given))}: only for --model galerkin")
    return given


def _jsonable(value):
    """NaN as null: JSON has no NaN."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_jsonable(v) for v in value]
    return value


def _csv(rows: list[dict]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue()


def cmd_frequencies(args) -> int:
    from hoist.studies.frequencies import frequency_study

    scenario = load_scenario(args.scenario)
    if args.plot is not None:
        if Path(args.plot).suffix.lower() not in (".png", ".pdf", ".svg"):
            raise HoistError(f"--plot '{args.plot}': must end in .png, .pdf or .svg")
        check_writable_file(args.plot, "--plot")
    study = frequency_study(scenario)
    if args.plot is not None:
        from hoist.studies.plotting import frequency_figure

        frequency_figure(study, Path(args.plot))
    if args.json:
        print(json.dumps(_jsonable(study.to_dict())))
        return 0
    print(f"{scenario.name}: predicted resonance passages (rope alone, carrying M/2)")
    print(
        f"{'rope':>4} {'excitation Hz':>13} {'time s':>8} {'length m':>9} {'df/dt Hz/s':>11}  "
        "excitation"
    )
    for p in study.passages:
        print(
            f"{p.rope + 1:>4} {p.frequency:13g} {p.time:8.2f} {p.length:9.1f} "
            f"{p.sweep_rate:11.3e}  {p.excitation}"
        )
    for c in study.coupled_passages:
        print(
            f"coupled mode {c.mode + 1}: {c.frequency:g} Hz ({c.excitation}) at {c.time:.2f} s, "
            f"l = {c.length:.1f} m"
        )
    if args.plot is not None:
        print(f"plot -> {args.plot}")
    return 0


def cmd_response(args) -> int:
    from hoist.studies.plotting import peak_lines, response_report
    from hoist.studies.response import response_study

    scenario = load_scenario(args.scenario)
    settings = _settings(args)
    out = check_writable_folder(args.out, "--out")
    stem = safe_name(scenario.name, "name")  # before the run: it names the files
    with named_by_options(option_keys("galerkin", settings)):
        study = response_study(scenario, args.model, **settings)
    written = response_report(study, out / f"{stem}_response.pdf")
    rows = [{"model": study.model, **p.to_dict()} for p in study.peaks]
    if rows:
        written.append(write_text(out / f"{stem}_peaks.csv", _csv(rows)))
    if args.json:
        print(json.dumps(_jsonable(study.to_dict())))
    else:
        print(f"{scenario.name}: responses at the resonance passages")
        print("\n".join(peak_lines(study)))
        print("wrote " + ", ".join(str(p) for p in written))
    return 0


def cmd_actuator(args) -> int:
    from hoist.studies.actuator import actuator_study
    from hoist.studies.plotting import actuator_lines, actuator_report

    laws = tuple(law.strip() for law in args.laws.split(","))
    scenarios = [load_scenario(s) for s in args.scenario]
    for law in laws:
        for s in scenarios:
            # checked before any run ("table" needs the scenario's actuator.file)
            with named_by_options({"actuator.law": "--laws"}):
                s.replace("actuator", law=law, file=s.actuator.file if law == "table" else None)
    settings = _settings(args)
    out = check_writable_folder(args.out, "--out")
    stem = "actuator_" + "_".join(safe_name(s.name, "name") for s in scenarios)
    with named_by_options(option_keys("galerkin", settings)):
        studies = [actuator_study(s, laws, args.model, **settings) for s in scenarios]
    written = actuator_report(studies, out / f"{stem}.pdf")
    rows = [row for s in studies for row in s.rows()]
    written.append(write_text(out / f"{stem}.csv", _csv(rows)))
    if args.json:
        models = {s.scenario.name: s.model for s in studies}
        print(json.dumps(_jsonable({"models": models, "rows": rows})))
    else:
        print("\n".join(actuator_lines(studies)))
        print("wrote " + ", ".join(str(p) for p in written))
    return 0


def register(commands) -> None:
    """Add ``study`` and its subcommands to the ``hoist`` subparsers."""
    study = commands.add_parser(
        "study",
        help="resonance passages, responses and actuator control of a scenario",
        description="The paper's studies (Wang et al. 2015, Figs. 7-14) of a scenario.",
    )
    kinds = study.add_subparsers(dest="study", required=True, metavar="STUDY")

    freqs = kinds.add_parser(
        "frequencies",
        help="first natural frequencies along the run and the resonance passages",
        description=(
            "First natural frequency of each rope alone (carrying half the suspended mass) "
            "and of the coupled system along the run, and every crossing of a rope's "
            "frequency through an excitation frequency: the predicted resonance passages. "
            '--json prints {"passages": [{"time_s", "rope", "excitation_hz", "length_m", '
            '"sweep_hz_per_s"}, ...], "coupled_passages": [...], "t_s", "rope_hz", '
            '"coupled_hz"}.'
        ),
    )
    scenario_argument(freqs)
    freqs.add_argument("--json", action="store_true", help="print JSON")
    freqs.add_argument(
        "--plot", metavar="FILE", help="write the frequency plot (paper Figs. 8/10): .png/.pdf/.svg"
    )
    freqs.set_defaults(func=cmd_frequencies)

    response = kinds.add_parser(
        "response",
        help="both ropes' responses and the peaks and sweep lags per passage",
        description=(
            "Run the model with and without the excitations and write DIR/NAME_response.pdf "
            "(both ropes' responses, the frequency plot, the table of peaks, their times and "
            "the sweep lags per passage), a PNG of its first page and DIR/NAME_peaks.csv."
        ),
    )
    scenario_argument(response)
    _model_args(response)
    response.set_defaults(func=cmd_response)

    actuator = kinds.add_parser(
        "actuator",
        help="the head-sheave actuator laws: peak reductions and actuator sizing",
        description=(
            "Run each [actuator] law on each scenario and write DIR/actuator_NAMES.pdf "
            "(responses with and without the actuators; the table of lower-end peak "
            "reductions, peak stroke, velocity, acceleration, sheave force and power), a "
            "PNG of its first page and DIR/actuator_NAMES.csv."
        ),
    )
    scenario_argument(actuator, many=True)
    actuator.add_argument(
        "--laws",
        default="none,cancel,balance",
        metavar="LAWS",
        help="comma-separated laws (default none,cancel,balance; table uses actuator.file)",
    )
    _model_args(actuator)
    actuator.set_defaults(func=cmd_actuator)

"""``hoist run MODEL``: run one model on a scenario and write its time history."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from hoist.cli.options import (
    apply,
    named_by_options,
    option_keys,
    output_options,
    print_warnings,
    scenario_argument,
    with_output,
)
from hoist.core import interrupt
from hoist.core.errors import EXIT_FAILED, EXIT_OK, HoistError, SimulationError
from hoist.core.files import check_writable_file, refuse_overwriting_inputs, run_inputs
from hoist.core.models import BACKENDS, MODEL_INFO, Model
from hoist.core.results import TimeHistory, sidecar_path
from hoist.core.scenario import Scenario, load_scenario


def _run_and_save(model: Model, scenario: Scenario, out: Path, source: str) -> int:
    if out.suffix.lower() not in (".csv", ".tsv", ".npz"):
        raise HoistError(f"--out '{out}': must end in .csv, .tsv or .npz")
    if scenario.output.field_points and out.suffix.lower() != ".npz":
        raise HoistError(f"--out '{out}': the displacement field is stored only in .npz files")
    # find out now, not after a long run, that the result cannot be written
    check_writable_file(out, "--out")
    if out.suffix.lower() != ".npz":
        check_writable_file(sidecar_path(out), "--out (its metadata file)")
    refuse_overwriting_inputs([out, sidecar_path(out)], run_inputs(scenario, source), "--out")
    model.check(scenario)
    try:
        result = model.run(scenario, f"{model.name} {scenario.name}")
    except (SimulationError, interrupt.Interrupted) as exc:
        partial: TimeHistory | None = getattr(exc, "partial", None)
        if partial is not None:
            written = partial.save(out)
            print(f"hoist: partial results up to the stop written to {written}", file=sys.stderr)
        raise
    written = result.save(out)
    print_warnings(result, model.name)
    wall = result.meta.get("wall_time_s", float("nan"))
    if result.partial:
        reason = result.meta.get("stop_reason", "stopped early")
        print(
            f"hoist: run {reason} at t = {result.t[-1]:.3f} s; partial results written to "
            f"{written}",
            file=sys.stderr,
        )
        return EXIT_FAILED
    print(
        f"{model.name}: {len(result.t)} samples to t = {result.t[-1]:g} s in {wall:.2f} s "
        f"-> {written}"
    )
    return EXIT_OK


@dataclass(frozen=True)
class Option:
    """One option of ``hoist run MODEL``: ``--KEY`` sets ``KEY`` of a scenario section.

    ``section`` None means the model's own section; ``argparse`` holds the keywords of
    ``add_argument`` (its ``dest`` is ``key``; not given means not changed).
    """

    key: str
    argparse: dict
    section: str | None = None


#: what ``hoist run MODEL`` says and which scenario keys it sets, by model (a model
#: without an entry gets the scenario, output and --out options only)
RUN_COMMANDS: dict[str, tuple[str, tuple[Option, ...]]] = {
    "galerkin": (
        "Run the Galerkin model; writes t,u1,u2,uc,ac,T1,T2,Ttop1,Ttop2 (SI units).",
        (
            Option("modes", {"type": int, "metavar": "N", "help": "trial functions per rope"}),
            Option("basis", {"choices": ("paper", "enriched"), "help": "trial functions"}),
            Option(
                "damping_model",
                {"choices": ("paper", "material"), "help": "form of the rope damping"},
            ),
            Option("time_step", {"type": float, "metavar": "H", "help": "integrator step, s"}),
            Option(
                "field_points",
                {
                    "type": int,
                    "metavar": "P",
                    "help": "also store u_i(x, t) at P points per rope (.npz only)",
                },
                section="output",
            ),
        ),
    ),
    "lumped": (
        "Run the lumped-mass model with the sheave-release (and, hoisting up, capture) "
        "driving strategy; writes "
        "the Galerkin columns plus lever_angle (rad), released1, released2 (segments "
        "paid out) and Ttop1, Ttop2 (tension at the sheave, N). Ctrl-C stops cleanly "
        "and writes the partial result, marked partial (exit 130).",
        (
            Option("backend", {"choices": BACKENDS, "help": "multibody engine"}),
            Option("segment_length", {"type": float, "metavar": "DX", "help": "segment length, m"}),
            Option(
                "time_step",
                {
                    "type": float,
                    "metavar": "H",
                    "help": "integrator step, s (default from the scenario; where it sets none, "
                    "the backend's for the top segment, lumped.exudyn.exact_time_step with "
                    "Exudyn's exact one)",
                },
            ),
            Option(
                "prestrain",
                {
                    "action": argparse.BooleanOptionalAction,
                    "default": None,
                    "help": "pre-strain wound segments to their release tension "
                    "(default from the scenario)",
                },
            ),
            Option(
                "top_segment",
                {
                    "choices": ("whole", "exact"),
                    "help": "rope between the top segment and the sheave: a whole segment "
                    "(the paper's) or its exact free length (default from the scenario)",
                },
            ),
        ),
    ),
}


def run_scenario(args) -> Scenario:
    """The scenario ``hoist run MODEL`` runs: the file's, with the options given.

    The lumped options count as keys the file set (``Scenario.replace`` records them),
    so the backend's own defaults
    (:meth:`~hoist.core.scenario.LumpedSettings.for_backend`) then fill only the
    others: ``--backend pybullet`` brings PyBullet's segment length, ``--top-segment
    exact`` the step of the exact top segment, unless ``--time-step`` is given.
    """
    model = MODEL_INFO[args.model]
    scenario = with_output(load_scenario(args.scenario), args)
    for option in RUN_COMMANDS.get(model.name, ("", ()))[1]:
        section = option.section or model.section
        scenario = apply(scenario, section, **{option.key: getattr(args, option.key)})
    if model.section == "lumped":
        lumped = scenario.lumped
        scenario = scenario.replace(None, lumped=lumped.for_backend(lumped.backend))
    return scenario


def given_options(args) -> dict[str, str]:
    """Dotted scenario key -> option, for the options of ``hoist run MODEL`` given."""
    model = MODEL_INFO[args.model]
    sections = {"t_end": "output", "dt": "output"} | {
        option.key: option.section or model.section
        for option in RUN_COMMANDS.get(model.name, ("", ()))[1]
    }
    return {
        key: flag
        for name, section in sections.items()
        if getattr(args, name) is not None
        for key, flag in option_keys(section, [name]).items()
    }


def cmd_run(args) -> int:
    """Handler of ``hoist run MODEL``: a value an option gave is named by that option,
    also when the model refuses the run it makes (too many steps)."""
    model = MODEL_INFO[args.model]
    with named_by_options(given_options(args)):
        return _run_and_save(model, run_scenario(args), Path(args.out), args.scenario)


def register(commands) -> None:
    """Add ``run`` and its one subcommand per model to the ``hoist`` subparsers."""
    run = commands.add_parser("run", help="run one model and write its time history")
    models = run.add_subparsers(dest="model", required=True, metavar="MODEL")

    for model in MODEL_INFO.values():
        description, options = RUN_COMMANDS.get(model.name, (f"Run {model.label}.", ()))
        sub = models.add_parser(model.name, help=model.label, description=description)
        scenario_argument(sub)
        for option in options:
            sub.add_argument(
                f"--{option.key.replace('_', '-')}", dest=option.key, **option.argparse
            )
        output_options(sub)
        sub.add_argument("--out", required=True, metavar="FILE", help="result file, .csv/.tsv/.npz")
        sub.set_defaults(func=cmd_run)

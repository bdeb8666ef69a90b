"""``hoist freqs``: natural frequencies of the coupled system at a frozen rope length."""

from __future__ import annotations

import json

from hoist.cli.options import apply, scenario_argument
from hoist.core.errors import EXIT_OK, HoistError
from hoist.core.scenario import load_scenario


def cmd_freqs(args) -> int:
    """Handler of ``hoist freqs``."""
    from hoist.galerkin import natural_frequencies

    scenario = apply(load_scenario(args.scenario), "galerkin", modes=args.modes, basis=args.basis)
    basis, modes = scenario.galerkin.basis, scenario.galerkin.modes
    # each rope has one frequency per trial function: more are not computed
    count = min(5, modes) if args.count is None else args.count
    if not 1 <= count <= modes:
        raise HoistError(
            f"--count: from 1 to {modes}, the trial functions per rope (galerkin.modes; "
            f"--modes raises it), got {count}"
        )
    freqs = natural_frequencies(scenario, args.length)
    if args.json:
        print(
            json.dumps(
                {
                    "length_m": freqs.length,
                    "basis": basis,
                    "modes": modes,
                    "coupled_hz": freqs.coupled_hz[:count].tolist(),
                    "rope_hz": [r[:count].tolist() for r in freqs.rope_hz],
                }
            )
        )
        return EXIT_OK
    print(f"frozen length {freqs.length:g} m, {scenario.name}; {basis} basis, n = {modes} per rope")
    print(f"{'k':>3} {'coupled Hz':>14} {'rope 1 Hz':>14} {'rope 2 Hz':>14}")
    for k in range(count):
        print(
            f"{k + 1:>3} {freqs.coupled_hz[k]:14.6g} "
            f"{freqs.rope_hz[0][k]:14.6g} {freqs.rope_hz[1][k]:14.6g}"
        )
    return EXIT_OK


def register(commands) -> None:
    """Add ``freqs`` to the ``hoist`` subparsers."""
    freqs = commands.add_parser(
        "freqs",
        help="frozen-length natural frequencies",
        description=(
            "Natural frequencies at a frozen rope length: of the coupled system and of "
            "each rope alone carrying half the suspended mass (the paper's Figs. 8, 10)."
        ),
    )
    scenario_argument(freqs)
    freqs.add_argument("--length", type=float, required=True, metavar="L", help="rope length, m")
    freqs.add_argument("--modes", type=int, metavar="N", help="trial functions per rope")
    freqs.add_argument("--basis", choices=("paper", "enriched"), help="trial functions")
    freqs.add_argument(
        "--count",
        type=int,
        metavar="K",
        help="how many, at most the trial functions per rope (default 5, or all if fewer)",
    )
    freqs.add_argument("--json", action="store_true", help="print JSON")
    freqs.set_defaults(func=cmd_freqs, prints_result=True)

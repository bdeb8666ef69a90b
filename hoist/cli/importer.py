"""``hoist import``: a foreign result (Adams, MATLAB, a table) as a result file of the project.

The mapping file (``docs/mapping.md``) names the file and its columns; the written file
holds ``t`` and the mapped channels in SI units, with the provenance in its metadata
(source file name and SHA-256, format, the mapping as given, units, rows dropped), and
is accepted wherever a stored result is (``hoist validate --reference FILE``).
"""

from __future__ import annotations

from pathlib import Path

from hoist.cli.options import print_lines
from hoist.core.errors import EXIT_OK, HoistError
from hoist.core.files import check_writable_file, refuse_overwriting_inputs
from hoist.core.scenario import load_scenario
from hoist.reference.mapping import load_mapping


def cmd_import(args) -> int:
    """Handler of ``hoist import``."""
    from hoist.reference import load_reference

    if args.out.suffix.lower() not in (".csv", ".tsv", ".npz"):
        raise HoistError(f"--out '{args.out}': must end in .csv, .tsv or .npz")
    out = check_writable_file(args.out, "--out")
    mapping = load_mapping(args.mapping)
    refuse_overwriting_inputs([out], [mapping.source, mapping.reference.file], "--out")
    scenario = load_scenario(args.scenario) if args.scenario else None
    history = load_reference(mapping, scenario)
    written = history.save(out)
    meta = history.meta
    lines = [
        f"{meta['name']}: {meta['source']} ({meta['format']}, "
        f"sha256 {meta['source_sha256'][:12]}...)",
        f"  {history.t.size} samples, {history.t[0]:g} to {history.t[-1]:g} s; "
        f"channels {', '.join(history.channels)}; {meta['rows_dropped']} rows dropped",
        *(f"  note: {n}" for n in meta["notes"]),
        f"wrote {written}",
    ]
    print_lines(lines)
    return EXIT_OK


def register(commands) -> None:
    """Add ``import`` to the ``hoist`` subparsers."""
    p = commands.add_parser(
        "import",
        help="read a foreign result (Adams .res/.tab, MATLAB .mat, CSV) through a mapping file",
        description=(
            "Read the result a mapping file names (keys: docs/mapping.md) and write it in "
            "the project's result format, with its provenance: source file and SHA-256, "
            "format, the mapping, units, rows dropped."
        ),
    )
    p.add_argument("mapping", type=Path, metavar="MAPPING", help="the mapping TOML file")
    p.add_argument(
        "--out", type=Path, required=True, metavar="FILE", help="result file: .csv, .tsv or .npz"
    )
    p.add_argument(
        "--scenario",
        metavar="SCENARIO",
        help='keep only its 0 to t_end and allow baseline = "quasi-static" (preset or TOML)',
    )
    p.set_defaults(func=cmd_import)

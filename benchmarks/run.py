"""Run the benchmarks and write the performance table (docs/performance.md and .json).

Usage::

    python benchmarks/run.py                  # every bench_*.py, full cases
    python benchmarks/run.py --quick          # short cases, a few minutes (to reports/)
    python benchmarks/run.py --only lumped    # bench_lumped.py only; other rows are kept

Protocol for benchmark modules: every ``benchmarks/bench_*.py`` defines::

    def run(quick: bool) -> list[dict]: ...

returning one dict per measured case with the keys ``name`` (unique over all modules),
``command`` (the shell command that reproduces it), ``wall_s`` and ``cpu_s`` (median wall
and CPU time over the runs, s), ``accuracy`` (text), ``target`` (text, "" if none) and
``met`` (True, False, or None without a target); ``repeats`` (runs behind the medians) is
optional. A row whose target is not met must say why in ``reason``: the measured cause and
the best figure reached (the page lists these under "Targets not met").
``common.measure`` times a call and ``common.row`` builds the dict. ``quick`` asks for
short cases (the whole ``--quick`` run takes a few minutes); its table goes to
``reports/performance-quick.md`` unless ``--out`` says otherwise, so the committed table
only ever holds full runs. Each module keeps its own command line for detailed studies.

The table records the commit, date and machine (cores, CPU model, load average before and
after) and, per row, the ratio of its times to the previous table at the same path (read
from the JSON file beside it). With ``--only``, rows of the modules not run are carried
over unchanged, marked with the commit they were measured at.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import os
import platform
import subprocess
import sys
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DEFAULT_OUT = ROOT / "docs" / "performance.md"
QUICK_OUT = ROOT / "reports" / "performance-quick.md"

#: keys every row must carry, and their types
ROW_KEYS = {
    "name": str,
    "command": str,
    "wall_s": (int, float),
    "cpu_s": (int, float),
    "accuracy": str,
    "target": str,
    "met": (bool, type(None)),
}


def check_row(module: str, row: dict) -> dict:
    """``row`` with ``repeats`` filled in, or ValueError naming the module and key."""
    for key, kind in ROW_KEYS.items():
        if key not in row:
            raise ValueError(f"{module}: row {row.get('name', '?')!r} lacks key {key!r}")
        if not isinstance(row[key], kind):
            raise ValueError(f"{module}: row {row['name']!r}: {key} = {row[key]!r} has wrong type")
    if row["met"] is False and not str(row.get("reason", "")).strip():
        raise ValueError(f"{module}: row {row['name']!r} misses its target and gives no reason")
    return {**row, "repeats": int(row.get("repeats", 1)), "module": module}


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> dict:
    """Cores, CPU model, load average (1 min), Python and thread settings of this machine."""
    return {
        "cores": os.cpu_count(),
        "cpu": cpu_model(),
        "load_start": os.getloadavg()[0],
        "python": platform.python_version(),
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS", "unset"),
    }


def commit() -> str:
    """Short hash of HEAD, with ``+dirty`` when tracked files differ from it."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "diff", "--quiet", "HEAD", "--", ".", ":!docs/performance.*"], cwd=ROOT
        ).returncode
    except OSError:
        return "unknown"
    return (head or "unknown") + ("+dirty" if dirty else "")


def discover(only: list[str] | None = None) -> list[str]:
    """Names (``lumped`` for bench_lumped.py) of the benchmark modules, sorted."""
    names = sorted(p.stem.removeprefix("bench_") for p in HERE.glob("bench_*.py"))
    if only:
        unknown = sorted(set(only) - set(names))
        if unknown:
            raise SystemExit(f"--only: no benchmarks/bench_{unknown[0]}.py (have {names})")
        names = [n for n in names if n in only]
    return names


def run_module(name: str, quick: bool) -> list[dict]:
    """Rows of ``bench_<name>.run(quick)``; a failure becomes one row saying so."""
    if str(HERE) not in sys.path:
        sys.path.insert(0, str(HERE))
    try:
        spec = importlib.util.spec_from_file_location(f"bench_{name}", HERE / f"bench_{name}.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
        return [check_row(name, r) for r in module.run(quick)]
    except Exception as error:  # one broken benchmark must not lose the others' rows
        traceback.print_exc()
        reason = f"FAILED: {type(error).__name__}: {error}".splitlines()[0]
        failed = {"name": f"{name} (failed)", "command": f"python benchmarks/bench_{name}.py"}
        failed |= {"wall_s": 0.0, "cpu_s": 0.0, "accuracy": reason, "target": "", "met": False}
        return [check_row(name, failed | {"reason": reason})]


def merge(new: dict, previous: dict | None, ran: list[str]) -> dict:
    """``new`` with the rows of ``previous`` from modules not in ``ran`` carried over."""
    rows = list(new["rows"])
    for old in (previous or {}).get("rows", []):
        if old["module"] not in ran:
            rows.append({**old, "carried": True})
    order = {m: k for k, m in enumerate(sorted({r["module"] for r in rows}))}
    rows.sort(key=lambda r: order[r["module"]])
    return {**new, "rows": rows}


def ratio(row: dict, previous: dict | None) -> str:
    """Wall and CPU time over the previous table's row of the same name ("-" if none)."""
    if row.get("carried"):
        return "(kept)"
    before = {r["name"]: r for r in (previous or {}).get("rows", [])}
    old = before.get(row["name"])
    if old is None or not old["wall_s"] or not old["cpu_s"] or not row["wall_s"]:
        return "-"
    return f"{row['wall_s'] / old['wall_s']:.2f} / {row['cpu_s'] / old['cpu_s']:.2f}"


def cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render(table: dict, previous: dict | None = None) -> str:
    """The Markdown page of ``table`` (as written to the JSON file), with ratios to
    ``previous`` (the table it replaces, or None)."""
    m = table["machine"]
    mode = " --quick" if table.get("quick") else ""
    lines = [
        "# Performance",
        "",
        f"Generated by `python benchmarks/run.py{mode}`; do not edit by hand, rerun it.",
        "",
        f"- commit `{table['commit']}`, {table['date']}",
        f"- machine: {m['cores']} cores, {m['cpu']}; load average (1 min) "
        f"{m['load_start']:.2f} before, {m.get('load_end', float('nan')):.2f} after; "
        f"Python {m['python']}, OMP_NUM_THREADS={m['omp_num_threads']}",
        "- times: median wall and CPU time of the runs (CPU: every thread of the process "
        "and its waited-for workers; the steadier figure on a shared machine)",
    ]
    if previous:
        lines.append(
            f"- ratio: this table's wall / CPU time over the previous one "
            f"(commit `{previous['commit']}`, {previous['date']}); below 1 is faster"
        )
    lines += [
        "",
        "| benchmark | command | wall s | CPU s | runs | ratio wall / CPU | accuracy | target "
        "| met |",
        "|---|---|---:|---:|---:|---|---|---|---|",
    ]
    met_text = {True: "yes", False: "**no**", None: ""}
    for r in table["rows"]:
        name = r["name"] + (f" (from `{r['commit']}`)" if r.get("carried") else "")
        lines.append(
            "| "
            + " | ".join(
                cell(c)
                for c in (
                    name,
                    f"`{r['command']}`",
                    f"{r['wall_s']:.2f}",
                    f"{r['cpu_s']:.2f}",
                    r["repeats"],
                    ratio(r, previous),
                    r["accuracy"],
                    r["target"],
                    met_text[r["met"]],
                )
            )
            + " |"
        )
    missed = [r for r in table["rows"] if r["met"] is False]
    if missed:
        lines += ["", "## Targets not met", ""]
        lines += [f"- **{r['name']}** ({r['target']}): {r['reason']}" for r in missed]
    return "\n".join(lines) + "\n"


def load_previous(json_path: Path) -> dict | None:
    try:
        return json.loads(json_path.read_text())
    except (OSError, ValueError):
        return None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short cases (a few minutes)")
    parser.add_argument(
        "--only", action="append", metavar="NAME", help="run bench_NAME.py only (repeatable)"
    )
    parser.add_argument("--out", type=Path, help="Markdown file (JSON beside it)")
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    out = args.out or (QUICK_OUT if args.quick else DEFAULT_OUT)
    json_path = out.with_suffix(".json")
    previous = load_previous(json_path)
    names = discover(args.only)

    stamp = {
        "commit": commit(),
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
    }
    table = {**stamp, "quick": args.quick, "machine": machine(), "rows": []}
    for name in names:
        print(f"== bench_{name}.py", flush=True)
        for r in run_module(name, args.quick):
            table["rows"].append({**r, **stamp})
            met = {True: "met", False: "NOT met", None: "no target"}[r["met"]]
            print(f"   {r['name']}: wall {r['wall_s']:.2f} s, CPU {r['cpu_s']:.2f} s; "
                  f"{r['accuracy']}; {r['target']} {met}", flush=True)  # fmt: skip
    table["machine"]["load_end"] = os.getloadavg()[0]
    if previous is not None and previous.get("quick") != args.quick:
        previous = None  # quick and full rows are not comparable
    table = merge(table, previous, names)

    out.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(json.dumps(table, indent=1) + "\n")
    out.write_text(render(table, previous))
    print(f"wrote {out} and {json_path.name}")
    return 1 if any(r["name"].endswith("(failed)") for r in table["rows"]) else 0


if __name__ == "__main__":
    sys.exit(main())

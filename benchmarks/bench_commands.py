"""Whole commands as a user types them: ``hoist run galerkin paper-fig6`` and the main job
``hoist validate paper-fig6`` (both models, the convergence study, the report).

On a shared machine the wall time says more about the other users than about the
command, so each row also gives the CPU time, split for the main job into the process
itself (the compared runs, the report) and its worker processes (the study's levels),
and the wall time that makes on an idle machine: the CPU time of a single-threaded
command, and for the main job the process's own CPU plus its workers' CPU shared over
the cores (the levels run costliest first, so the shares come out even).

    python benchmarks/bench_commands.py [--quick]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from common import measure, row

RUN_TARGET_S = 1.0
MAIN_JOB_TARGET_S = 150.0
RUN_COMMAND = "hoist run galerkin paper-fig6 --out x.csv"


#: the stages of the galerkin command in one fresh interpreter, CPU s at the end of each
#: (the first includes the interpreter's own start-up), printed as JSON
STAGES = """
import json, time
at = {"start-up": time.process_time()}
from hoist.cli import build_parser
build_parser()
import hoist.galerkin.solver as solver
at["imports"] = time.process_time()
from hoist.core.scenario import load_scenario
scenario = load_scenario("paper-fig6")
at["scenario load"] = time.process_time()
result = solver.simulate(scenario)
at["solver"] = time.process_time()
result.save("x.csv")
at["CSV write"] = time.process_time()
print(json.dumps(at))
"""


def _environment() -> dict[str, str]:
    """This environment with the bytecode cache on, as for an installed package (pip
    compiles it at install): without it every run compiles the project's modules anew."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def stage_split(folder: str, repeats: int) -> str:
    """Median CPU time of each stage of :data:`STAGES` over ``repeats`` runs, as text."""
    runs = []
    for _ in range(repeats):
        done = subprocess.run(
            [sys.executable, "-c", STAGES],
            cwd=folder,
            env=_environment(),
            check=True,
            capture_output=True,
            text=True,
        )
        at = json.loads(done.stdout.splitlines()[-1])
        ends = list(at.values())
        runs.append(np.diff(ends, prepend=0.0))
    medians = np.median(runs, axis=0)
    return ", ".join(f"{name} {cpu:.2f} s" for name, cpu in zip(at, medians, strict=True))


def run_galerkin_command(repeats: int) -> dict:
    """The galerkin command in a fresh interpreter, median of ``repeats`` after one
    untimed run (which writes the bytecode cache)."""
    with tempfile.TemporaryDirectory() as tmp:
        argv = [
            sys.executable,
            "-c",
            "import sys; from hoist.cli import main; sys.exit(main())",
            *RUN_COMMAND.split()[1:],
        ]

        def command():
            subprocess.run(argv, cwd=tmp, env=_environment(), check=True, capture_output=True)

        command()
        _, wall, cpu = measure(command, repeats)
        met = cpu <= RUN_TARGET_S
        reason = "" if met else f"CPU by stage (median of {repeats}): {stage_split(tmp, repeats)}"
    return row(
        f"`{RUN_COMMAND}`, whole command",
        RUN_COMMAND,
        wall,
        cpu,
        accuracy="single-threaded: its CPU time is its wall time on an idle core; "
        "bytecode cache on, as installed",
        target=f"<= {RUN_TARGET_S:g} s (judged on CPU time)",
        met=met,
        repeats=repeats,
        reason=reason,
    )


def main_job(quick: bool) -> dict:
    """``hoist validate paper-fig6`` in this process (workers are its children)."""
    from hoist.cli import main

    argv = ["validate", "paper-fig6"]
    with tempfile.TemporaryDirectory() as tmp:
        if quick:  # the same case shortened to 20 s: only the machinery is timed
            from hoist.core.scenario import load_scenario

            short = Path(tmp) / "fig6-20s.toml"
            scenario = load_scenario("paper-fig6").replace("output", t_end=20.0)
            short.write_text(scenario.to_toml())
            argv = ["validate", str(short)]
        before, wall = os.times(), time.perf_counter()
        text = io.StringIO()
        with contextlib.redirect_stdout(text):
            code = main([*argv, "--out", str(Path(tmp) / "out")])
        wall = time.perf_counter() - wall
        after = os.times()
    own = (after.user - before.user) + (after.system - before.system)
    workers = (after.children_user - before.children_user) + (
        after.children_system - before.children_system
    )
    cores = os.cpu_count() or 1
    idle = own + workers / cores
    lines = text.getvalue().splitlines()
    u1 = next((x.split()[3] for x in lines if x.split()[:3] == ["models", "u1", "rel_l2"]), "?")
    budget = next((x.strip() for x in lines if "error budget:" in x), "no budget line")
    return row(
        "`hoist validate paper-fig6`, the main job" + (" (20 s of it)" if quick else ""),
        "hoist validate " + " ".join(argv[1:]),
        wall,
        own + workers,
        accuracy=f"exit {code}; u1 rel L2 chain vs Galerkin {u1}; CPU {own:.0f} s in the "
        f"process + {workers:.0f} s in its workers: about {idle:.0f} s on {cores} idle cores; "
        f"{budget}",
        target=""
        if quick
        else f"<= {MAIN_JOB_TARGET_S:g} s on 2 cores (judged on the idle estimate)",
        met=None if quick else idle <= MAIN_JOB_TARGET_S,
        reason=f"the process's own work (the compared runs and the report, serial) took "
        f"{own:.0f} s of CPU and the study's levels {workers:.0f} s, shared over {cores} "
        f"cores: {idle:.0f} s",
    )


def run(quick: bool) -> list[dict]:
    """Rows for ``benchmarks/run.py``: the galerkin command, then the main job."""
    return [run_galerkin_command(3 if quick else 5), main_job(quick)]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    for item in run(parser.parse_args().quick):
        print(item)

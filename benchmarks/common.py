"""Helpers shared by the benchmark modules (see ``run.py`` for the protocol)."""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

SUITES = Path(__file__).resolve().parents[1] / "validate" / "suites"
PRESETS = ("paper-fig6", "paper-fig7", "paper-fig9", "paper-fig13", "paper-fig14")
#: the scenarios of the CI tier (the PyBullet one run on Exudyn where a bench says so)
CI_CASES = (
    "ci-fig6-first-passage",
    "ci-short-lowering",
    "ci-short-asymmetric",
    "ci-short-hoisting",
    "ci-short-s-curve",
    "ci-pybullet-short",
)


def presets_and_ci_cases(quick: bool) -> dict:
    """Name -> scenario of the paper presets and the CI cases, or with ``quick`` two short
    ones (the Fig. 6 case to 30 s and the 200 m CI shaft)."""
    from hoist.core.scenario import load_scenario

    if quick:
        return {
            "paper-fig6 to 30 s": load_scenario("paper-fig6").replace("output", t_end=30.0),
            "ci-short-lowering": load_scenario(SUITES / "ci-short-lowering.toml"),
        }
    chosen = {name: load_scenario(name) for name in PRESETS}
    return chosen | {name: load_scenario(SUITES / f"{name}.toml") for name in CI_CASES}


def cpu_seconds() -> float:
    """CPU time of this process and its waited-for children (user + system), s."""
    user, system, child_user, child_system, _ = os.times()
    return user + system + child_user + child_system


def measure(fn: Callable[[], Any], repeats: int = 1) -> tuple[Any, float, float]:
    """The last result of ``fn()`` and the median wall and CPU times of ``repeats`` calls, s.

    CPU time counts every thread of this process and the worker processes it waited for,
    so on a shared machine it is the steadier figure.
    """
    walls, cpus, result = [], [], None
    for _ in range(max(1, repeats)):
        wall, cpu = time.perf_counter(), cpu_seconds()
        result = fn()
        walls.append(time.perf_counter() - wall)
        cpus.append(cpu_seconds() - cpu)
    return result, statistics.median(walls), statistics.median(cpus)


def row(
    name: str,
    command: str,
    wall_s: float,
    cpu_s: float,
    accuracy: str = "",
    target: str = "",
    met: bool | None = None,
    repeats: int = 1,
    reason: str = "",
) -> dict:
    """One benchmark row as ``run.py`` expects it (``repeats``: runs behind the medians;
    ``reason``: why a missed target is missed, measured, with the best figure reached)."""
    return {
        "name": name,
        "command": command,
        "wall_s": float(wall_s),
        "cpu_s": float(cpu_s),
        "accuracy": accuracy,
        "target": target,
        "met": met,
        "repeats": int(repeats),
        "reason": reason,
    }


def converged_galerkin(scenario):
    """The converged Galerkin result of ``scenario`` (enriched basis, material damping, 1 ms
    step): the reference the lumped benchmarks are measured against."""
    from hoist import galerkin

    return galerkin.simulate(
        scenario.replace("galerkin", basis="enriched", damping_model="material", time_step=0.001)
    )


def print_rows(run: Callable[[bool], list[dict]], doc: str) -> None:
    """The command line of a benchmark module run on its own: ``--quick``, then one line
    per row of ``run(quick)``."""
    import argparse

    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="two short cases")
    for r in run(parser.parse_args().quick):
        print(f"{r['name']}: CPU {r['cpu_s']:.1f} s; {r['accuracy']}; met: {r['met']}")

"""Sweep specs: read, checked and expanded into cases before any case runs.

A sweep spec is a TOML file::

    scenario = "paper-fig6"          # preset name, or a scenario file relative to the spec
    model = "galerkin"               # or "lumped"
    [fixed]                          # optional: applied to every case
    "output.t_end" = 20.0
    [grid]                           # every combination of these values
    "conveyance.mass" = [40000.0, 66500.0]
    "rope.damping" = [0.005, 0.01]
    [latin_hypercube]                # optional: samples x (every grid point)
    samples = 8
    seed = 0
    [latin_hypercube.ranges]
    "lever.length" = [8.0, 12.0]

Its keys are declared in :class:`hoist.studies.sweep.file.SweepFile` (reference page
``docs/sweep.md``) and read by :func:`hoist.core.schema.read_toml`; this module checks
what needs the base scenario (the dotted keys, every case's values) and expands the
cases.

Each case runs through :func:`hoist.studies.sweep.run.run_sweep`.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hoist.core.errors import ScenarioError
from hoist.core.overrides import perturbed
from hoist.core.scenario import Scenario, load_scenario
from hoist.core.schema import read_toml
from hoist.studies.sweep.file import (
    HeatMap,
    LatinHypercube,
    SweepFile,
    cell_text,
    heat_map_or_default,
    quoted,
    toml_value,
)
from hoist.studies.sweep.table import RESULT_COLUMNS

__all__ = ["Case", "HeatMap", "LatinHypercube", "SweepSpec", "load_sweep"]

#: cases a sweep may have: each is built (a scenario each) before the first runs
MAX_CASES = 10_000


@dataclass(frozen=True)
class Case:
    """One point of the sweep.

    Attributes
    ----------
    index : int
        Position in the spec's expansion (grid in spec order, first key slowest, then
        the Latin-hypercube samples).
    values : dict of str to Any
        Swept key -> value of this case.
    scenario : Scenario
        The base scenario with ``[fixed]`` and ``values`` applied.
    """

    index: int
    values: dict[str, Any]
    scenario: Scenario

    @property
    def cells(self) -> tuple[str, ...]:
        """The swept values as they appear in ``sweep.csv`` (what ``--resume`` matches)."""
        return tuple(cell_text(v) for v in self.values.values())


@dataclass(frozen=True)
class SweepSpec:
    """A read, checked and expanded sweep spec (see :func:`load_sweep`)."""

    path: Path
    base: Scenario
    model: str
    fixed: dict[str, Any]
    grid: dict[str, list]
    latin_hypercube: LatinHypercube | None
    heat_map: HeatMap | None
    cases: tuple[Case, ...]

    @property
    def swept_keys(self) -> tuple[str, ...]:
        lhs = self.latin_hypercube.ranges if self.latin_hypercube else {}
        return (*self.grid, *lhs)

    @property
    def columns(self) -> tuple[str, ...]:
        """Header of ``sweep.csv``."""
        return ("case", *self.swept_keys, *RESULT_COLUMNS)


def _applied(base: Scenario, model: str, values: dict[str, Any]) -> Scenario:
    """``base`` with dotted-key ``values`` applied, through the ``--perturb`` logic."""
    assignments = [f"{model}:{key}={toml_value(v)}" for key, v in values.items()]
    return perturbed(base, assignments)[model] if assignments else base


def _check_keys(base: Scenario, model: str, sections: dict[str, dict[str, Any]]) -> None:
    """Refuse a dotted key that names no scenario value, by its spec key."""
    samples = {}
    for section, values in sections.items():
        for key, value in values.items():
            sample = value[0] if section == "grid" else value
            samples[key] = (section, sample[0] if section == "latin_hypercube.ranges" else sample)
    try:
        # one scenario build when all is well (each costs tens of ms on a long run)
        _applied(base, model, {key: sample for key, (_, sample) in samples.items()})
        return
    except ScenarioError:
        pass
    for key, (section, sample) in samples.items():
        try:
            _applied(base, model, {key: sample})
        except ScenarioError as exc:
            if exc.key == "--perturb":  # the key itself, not its value (the cases report that)
                raise ScenarioError(quoted(section, key), exc.reason) from None


def _check_case_count(grid: dict[str, list], lhs: LatinHypercube | None) -> None:
    """Refuse more than :data:`MAX_CASES` cases before any is built (each is a scenario,
    a row of ``sweep.csv`` and a run)."""
    count = math.prod(len(values) for values in grid.values()) * (lhs.samples if lhs else 1)
    if count > MAX_CASES:
        key = "latin_hypercube.samples" if lhs else "grid"
        raise ScenarioError(
            key,
            f"the sweep has {count:.3g} cases ({' x '.join(_factors(grid, lhs))}); at most "
            f"{MAX_CASES} (split it into several sweeps)",
        )


def _factors(grid: dict[str, list], lhs: LatinHypercube | None) -> list[str]:
    factors = [f"{len(v)} {k}" for k, v in grid.items()]
    return factors + ([f"{lhs.samples} samples"] if lhs else [])


def load_sweep(path: str | Path) -> SweepSpec:
    """Read a sweep spec and build every case's scenario.

    Parameters
    ----------
    path : str or Path
        The spec TOML file.

    Raises
    ------
    ScenarioError
        Naming the spec file and key (``grid."rope.damping"``,
        ``latin_hypercube.samples``) or, for a value that makes a case's scenario
        invalid, the scenario key and the case.
    """
    path = Path(path)
    declared, _ = read_toml(path, SweepFile, "sweep")
    beside = path.parent / declared.scenario
    base = load_scenario(beside if beside.is_file() else declared.scenario)
    model = declared.model
    fixed, grid = declared.fixed or {}, declared.grid or {}
    lhs = declared.latin_hypercube
    lhs_ranges = lhs.ranges if lhs else {}
    sections = {"fixed": fixed, "grid": grid, "latin_hypercube.ranges": lhs_ranges}
    try:
        _check_case_count(grid, lhs)
        _check_keys(base, model, sections)
    except ScenarioError as exc:
        exc.file = path
        raise
    swept = declared.swept_keys

    fixed_base = _applied(base, model, fixed)
    grid_points = list(itertools.product(*grid.values()))
    lhs_points = lhs.points() if lhs else [()]
    cases = []
    for index, (g, s) in enumerate(itertools.product(grid_points, lhs_points)):
        values = dict(zip(swept, (*g, *s), strict=True))
        try:
            scenario = _applied(fixed_base, model, values)
        except ScenarioError as exc:
            where = ", ".join(f"{k} = {toml_value(v)}" for k, v in values.items())
            raise ScenarioError(exc.key, f"{exc.reason}, in sweep case {index} ({where})") from None
        cases.append(Case(index, values, scenario))
    heat_map = heat_map_or_default(declared)
    return SweepSpec(path, base, model, fixed, grid, lhs, heat_map, tuple(cases))

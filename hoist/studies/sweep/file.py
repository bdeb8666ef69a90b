"""The sweep spec's keys: each declared once, read by :func:`~hoist.core.schema.read_toml`
and documented by the generated page ``docs/sweep.md``; what needs the base scenario is
checked by :func:`hoist.studies.sweep.spec.load_sweep`.

Also the TOML texts of swept values, as ``sweep.csv`` and the messages show them.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from hoist.core.channels import CHANNEL_INFO, Channel
from hoist.core.errors import ScenarioError
from hoist.core.models import MODEL_INFO
from hoist.core.schema import Section, bind, setting

#: the numeric result columns of ``sweep.csv`` (what a heat map can show), with the
#: units of the channels they come from
SWEEP_VALUE_INFO: dict[str, Channel] = {
    c.name: c
    for c in (
        Channel("peak_u1", CHANNEL_INFO["u1"].unit, "largest |u1| of the run"),
        Channel("peak_u1_time", "s", "when it occurs"),
        Channel("peak_u2", CHANNEL_INFO["u2"].unit, "largest |u2| of the run"),
        Channel("peak_u2_time", "s", "when it occurs"),
        Channel("min_tension", CHANNEL_INFO["T1"].unit, "smallest of T1, T2, Ttop1, Ttop2"),
        Channel("min_tension_time", "s", "when it occurs"),
        Channel("wall_time_s", "s", "wall time of the case"),
    )
}


def quoted(section: str, key: str) -> str:
    """The spec's own TOML path of a dotted scenario key, e.g. ``grid."rope.damping"``."""
    return f'{section}."{key}"'


def _check_value(key: str, value: Any) -> None:
    if isinstance(value, list | dict):
        for v in value.values() if isinstance(value, dict) else value:
            _check_value(key, v)
    elif not isinstance(value, str | int | float | bool):
        raise ScenarioError(
            key, f"must be a number, string, boolean, list or inline table (got {value!r})"
        )


def _check_assignments(key: str, values: dict[str, Any]) -> None:
    for name, value in values.items():
        _check_value(quoted(key, name), value)


def toml_value(value: Any) -> str:
    """``value`` (a number, string, boolean, list or table of them) as TOML inline text."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a JSON string is a TOML basic string
    if isinstance(value, int | float):
        return repr(value)  # shortest text that reads back to the same float
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    return "[" + ", ".join(toml_value(v) for v in value) + "]"


def cell_text(value: Any) -> str:
    """How a swept value appears in ``sweep.csv``: strings bare, the rest as TOML."""
    return value if isinstance(value, str) else toml_value(value)


def _check_grid(key: str, grid: dict[str, Any]) -> None:
    _check_assignments(key, grid)
    for name, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ScenarioError(
                quoted(key, name), f"must be a non-empty list of values (got {values!r})"
            )
        texts = [cell_text(v) for v in values]
        for text in texts:
            if texts.count(text) > 1:
                raise ScenarioError(quoted(key, name), f"value {text} appears twice")


@dataclass(frozen=True)
class LatinHypercube(Section):
    """Latin-hypercube samples over numeric ranges (scipy.stats.qmc), run at every grid
    point. The same seed gives the same points, which is what lets ``--resume`` recognise
    finished cases."""

    samples: int = setting("integer", "Number of points", bound="positive")
    seed: int = setting("integer", "Seed of the random generator", 0, bound="non-negative")
    ranges: dict[str, Any] = setting(
        "assignments",
        'Dotted scenario key = [low, high], sampled uniformly, e.g. "lever.length" = [8.0, 12.0]',
        None,
        optional=True,
        check=_check_assignments,
    )

    def _check(self) -> None:
        if not self.ranges:
            raise ScenarioError(
                self.key_of("ranges"), "missing: give at least one key = [low, high]"
            )
        for name, bounds in self.ranges.items():
            numeric = isinstance(bounds, list) and len(bounds) == 2
            numeric = numeric and all(
                isinstance(b, int | float) and not isinstance(b, bool) and np.isfinite(b)
                for b in bounds
            )
            if not numeric or not bounds[0] < bounds[1]:
                raise ScenarioError(
                    quoted(self.key_of("ranges"), name),
                    f"must be [low, high], two finite numbers with low < high (got {bounds!r})",
                )

    @property
    def bounds(self) -> dict[str, tuple[float, float]]:
        """Dotted key -> (low, high)."""
        return {k: (float(a), float(b)) for k, (a, b) in self.ranges.items()}

    def points(self) -> list[tuple[float, ...]]:
        """The sample points, one value per key of :attr:`ranges`."""
        from scipy.stats import qmc

        unit = qmc.LatinHypercube(len(self.ranges), seed=np.random.default_rng(self.seed))
        lows, highs = zip(*self.bounds.values(), strict=True)
        scaled = qmc.scale(unit.random(self.samples), lows, highs)
        return [tuple(float(v) for v in row) for row in scaled]


@dataclass(frozen=True)
class HeatMap(Section):
    """Which two swept keys span the heat map ``hoist sweep`` draws, and which result
    columns it shows."""

    x: str = setting("string", "Swept key along x", "", placeholder='"": the first swept key')
    y: str = setting("string", "Swept key along y", "", placeholder='"": the second swept key')
    values: tuple[str, ...] = setting(
        "strings",
        "Result columns shown, one panel each",
        ("peak_u1", "peak_u2"),
        choices={name: f"{c.meaning}, {c.unit}" for name, c in SWEEP_VALUE_INFO.items()},
    )

    def _check(self) -> None:
        if not self.values:
            raise ScenarioError(self.key_of("values"), "missing: give at least one result column")


@dataclass(frozen=True, kw_only=True)
class SweepFile(Section):
    """One model run over a grid and/or Latin-hypercube samples of scenario values.

    Keys of ``[fixed]``, ``[grid]`` and ``[latin_hypercube.ranges]`` are dotted scenario
    keys, as in ``hoist validate --perturb``, with TOML values (``"rope.axial_stiffness"
    = [[4e8, 4e8], [5e8, 5e8]]`` sweeps a two-rope value). Every case's scenario is built
    when the spec is read, so a bad key or value is refused, by key, before any case
    runs.
    """

    scenario: str = setting(
        "string", "Base scenario: a preset name, or a scenario file relative to the spec"
    )
    model: str = setting(
        "string",
        "The model every case runs",
        "galerkin",
        choices={m.name: m.label for m in MODEL_INFO.values()},
    )
    fixed: dict[str, Any] = setting(
        "assignments",
        "Dotted scenario key = value, applied to every case",
        None,
        optional=True,
        check=_check_assignments,
    )
    grid: dict[str, Any] = setting(
        "assignments",
        "Dotted scenario key = [values]: every combination of these values is a case",
        None,
        optional=True,
        check=_check_grid,
    )
    latin_hypercube: LatinHypercube | None = setting(
        "table",
        "Samples over ranges, at every grid point",
        None,
        optional=True,
        table=LatinHypercube,
        placeholder="left out: none",
    )
    heat_map: HeatMap | None = setting(
        "table",
        "The heat map",
        None,
        optional=True,
        table=HeatMap,
        placeholder="left out: over the first two swept keys, when there are two",
    )

    def _check(self) -> None:
        if not self.grid and self.latin_hypercube is None:
            raise ScenarioError("grid", "missing: give a [grid] or a [latin_hypercube] section")
        sections = {"fixed": self.fixed, "grid": self.grid}
        if self.latin_hypercube is not None:
            sections["latin_hypercube.ranges"] = self.latin_hypercube.ranges
        seen: dict[str, str] = {}
        for section, values in sections.items():
            for key in values or {}:
                if key in seen:
                    raise ScenarioError(quoted(section, key), f"already set in [{seen[key]}]")
                seen[key] = section
        swept = self.swept_keys
        if self.heat_map is not None:
            axes = self.heat_map_axes
            for name, key in zip(("x", "y"), axes, strict=True):
                if key not in swept:
                    raise ScenarioError(
                        self.heat_map.key_of(name),
                        f"{key!r} is not a swept key (swept: {', '.join(swept)})",
                    )
            if axes[0] == axes[1]:
                raise ScenarioError(self.heat_map.key_of("y"), f"must differ from x ({axes[0]!r})")

    @property
    def swept_keys(self) -> tuple[str, ...]:
        """The grid keys, then the Latin-hypercube keys."""
        lhs = self.latin_hypercube.ranges if self.latin_hypercube else {}
        return (*(self.grid or {}), *lhs)

    @property
    def heat_map_axes(self) -> tuple[str, str] | None:
        """The keys along x and y of the heat map, placeholders resolved (None: no map)."""
        swept = self.swept_keys
        heat = self.heat_map or HeatMap()
        x = heat.x or (swept[0] if swept else "")
        y = heat.y or (swept[1] if len(swept) > 1 else "")
        if self.heat_map is None and len(swept) < 2:
            return None
        return x, y


def heat_map_or_default(spec: SweepFile) -> HeatMap | None:
    """The heat map of ``spec`` with its axes resolved, or None when there is none."""
    axes = spec.heat_map_axes
    if axes is None:
        return None
    return dataclasses.replace(spec.heat_map or HeatMap(), x=axes[0], y=axes[1])


bind(SweepFile)

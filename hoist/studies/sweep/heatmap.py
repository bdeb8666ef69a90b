"""The heat map of a sweep: result columns over two swept keys (matplotlib, lazily).

Drawn by ``hoist sweep`` after :func:`~hoist.studies.sweep.run.run_sweep`; the units
are those of the channels the columns come from
(:data:`~hoist.studies.sweep.table.COLUMN_UNITS`).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from hoist.core.files import atomic_paths
from hoist.studies.sweep.file import cell_text
from hoist.studies.sweep.spec import SweepSpec
from hoist.studies.sweep.table import COLUMN_UNITS


def key_unit(key: str) -> str:
    """The unit of the dotted scenario ``key`` (``rope.damping``, ``excitation[0].frequency``)
    as declared in :mod:`hoist.core.scenario`; "" when it has none."""
    from hoist.core.scenario import Scenario
    from hoist.core.schema import declared, toml_key, walk

    bare = re.sub(r"\[\d+\]", "[{index}]", key)
    for cls, table, _ in walk(Scenario):
        for f, s in declared(cls):
            if f"{table}.{toml_key(f, s)}" == bare or (not table and toml_key(f, s) == bare):
                return "" if s.unit == "-" else s.unit
    return ""


def axis_label(key: str) -> str:
    """``key`` and its unit, for an axis."""
    unit = key_unit(key)
    return f"{key} ({unit})" if unit else key


def tick_text(value) -> str:
    """A swept value as a tick label: numbers to four significant digits."""
    if isinstance(value, bool) or isinstance(value, str):
        return cell_text(value)
    if isinstance(value, int | float):
        return f"{value:.4g}"
    return "[" + ", ".join(tick_text(v) for v in value) + "]"


def _worst(values: list[float], column: str) -> float:
    # several cases share a cell when more keys are swept: show the worst of them
    return min(values) if column == "min_tension" else max(values)


def write_heat_map(spec: SweepSpec, rows: list[dict[str, str]], path: str | Path) -> Path:
    """Draw each of ``spec.heat_map.values`` over its ``x`` and ``y`` keys into ``path``.

    Two grid keys give a table of cells in the spec's order of values (so values that
    are lists, such as two-rope stiffnesses, work too), each cell annotated; a
    Latin-hypercube key gives a scatter over the numeric values. Failed cases are
    marked with a cross, cases outside the models' validity (status "warning") circled.
    The axes carry the keys' units and the ticks numbers to four significant digits.
    When more than two keys are swept, a cell shows the worst case over the others (the
    largest value, the smallest for ``min_tension``).

    Returns
    -------
    Path
        ``path``, written atomically.
    """
    from matplotlib.figure import Figure  # no pyplot: leaves the caller's backend alone

    heat = spec.heat_map
    columns = heat.values
    others = [k for k in spec.swept_keys if k not in (heat.x, heat.y)]
    fig = Figure(figsize=(5.2 * len(columns), 4.4), layout="constrained")
    axes = fig.subplots(1, len(columns), squeeze=False)
    gridded = heat.x in spec.grid and heat.y in spec.grid
    # a "warning" case (outside the models' validity) has its numbers: shown, circled
    warned = [r for r in rows if r["status"] == "warning"]
    ok = [r for r in rows if r["status"] != "error"]
    failed = [r for r in rows if r["status"] == "error"]
    for ax, column in zip(axes[0], columns, strict=True):
        label = f"{column} ({COLUMN_UNITS[column]})"
        if gridded:
            xs = [cell_text(v) for v in spec.grid[heat.x]]
            ys = [cell_text(v) for v in spec.grid[heat.y]]
            table = np.full((len(ys), len(xs)), np.nan)
            for j, y in enumerate(ys):
                for i, x in enumerate(xs):
                    here = [float(r[column]) for r in ok if (r[heat.x], r[heat.y]) == (x, y)]
                    if here:
                        table[j, i] = _worst(here, column)
            image = ax.imshow(table, origin="lower", aspect="auto", cmap="viridis")
            for j in range(len(ys)):
                for i in range(len(xs)):
                    if np.isfinite(table[j, i]):
                        dark = image.norm(table[j, i]) < 0.5  # the low end of viridis
                        ax.text(
                            i,
                            j,
                            f"{table[j, i]:.3g}",
                            ha="center",
                            va="center",
                            fontsize=8,
                            color="white" if dark else "black",
                        )
            for r in failed:
                ax.plot(xs.index(r[heat.x]), ys.index(r[heat.y]), "rx", markersize=12)
            for r in warned:
                ax.plot(xs.index(r[heat.x]), ys.index(r[heat.y]), "o", mfc="none", mec="C1", ms=18)
            xticks = [tick_text(v) for v in spec.grid[heat.x]]
            yticks = [tick_text(v) for v in spec.grid[heat.y]]
            ax.set_xticks(range(len(xs)), xticks, rotation=30, ha="right", fontsize=8)
            ax.set_yticks(range(len(ys)), yticks, fontsize=8)
        else:
            x = [float(r[heat.x]) for r in ok]
            y = [float(r[heat.y]) for r in ok]
            image = ax.scatter(x, y, c=[float(r[column]) for r in ok], cmap="viridis", s=40)
            ax.plot([float(r[heat.x]) for r in failed], [float(r[heat.y]) for r in failed], "rx")
            ax.plot(
                [float(r[heat.x]) for r in warned],
                [float(r[heat.y]) for r in warned],
                "o",
                mfc="none",
                mec="C1",
                ms=10,
            )
        fig.colorbar(image, ax=ax, label=label)
        ax.set_xlabel(axis_label(heat.x))
        ax.set_ylabel(axis_label(heat.y))
        ax.set_title(column + (f"\nworst over {', '.join(others)}" if others else ""), fontsize=9)
    fig.suptitle(f"sweep of {spec.base.name} ({spec.model}), {len(rows)} cases", fontsize=10)
    path = Path(path)
    with atomic_paths(path) as (tmp,):
        fig.savefig(tmp, dpi=120)
    return path

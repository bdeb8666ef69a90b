"""The tolerance check: gated metrics against the bounds of ``[[validate.gate]]``.

Tolerances come only from the scenario or suite file; this module holds no numbers of
its own. Every gate yields one line with the actual value, the tolerance and the verdict.
"""

from __future__ import annotations

import csv
import dataclasses
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from hoist.core.channels import COMPARED_CHANNEL_INFO, COMPARED_CHANNELS, METRIC_INFO, METRICS
from hoist.core.errors import HoistError, ScenarioError
from hoist.core.files import atomic_open
from hoist.core.models import MODELS
from hoist.core.scenario import REFERENCE_PAIRS, Gate, Scenario
from hoist.validate.metrics import COMPUTATIONS, FILTERED_CHANNELS, SYMMETRIC_METRICS, Comparison

#: the gates used when a scenario names none
DEFAULT_GATES = Path(str(resources.files("hoist.validate") / "suites" / "default-gates.toml"))


@dataclass(frozen=True)
class GateResult:
    """Verdict of one gate.

    Attributes
    ----------
    gate : Gate
        The bound from the file.
    actual : float
        The measured metric value (unit per :data:`hoist.core.channels.METRIC_INFO`).
    """

    gate: Gate
    actual: float

    @property
    def passed(self) -> bool:
        return self.gate.passes(self.actual)

    @property
    def verdict(self) -> str:
        return "PASS" if self.passed else "FAIL"


def default_gates() -> tuple[Gate, ...]:
    """The gates of ``validate/suites/default-gates.toml`` (symmetric metrics only).

    Used for a scenario without ``[[validate.gate]]`` entries, so that it is still
    checked and the bounds still live in a file.
    """
    data = tomllib.loads(DEFAULT_GATES.read_text(encoding="utf-8"))
    return tuple(Gate(**g, index=i) for i, g in enumerate(data["gate"]))


def gates_for(scenario: Scenario) -> tuple[tuple[Gate, ...], str]:
    """The scenario's own gates, or the defaults; and where they come from."""
    if scenario.validate.gates:
        return scenario.validate.gates, "scenario file"
    return default_gates(), f"defaults ({DEFAULT_GATES.name}: symmetric metrics only)"


@dataclass(frozen=True)
class Unchecked:
    """A gate that is not evaluated, and why: listed with the verdicts, never a failure.

    Attributes
    ----------
    gate : Gate
        The gate.
    why : str
        "not in the reference" (a default gate on a channel the mapping does not name)
        or "pair not run" (a pair that ``--models`` leaves out).
    """

    gate: Gate
    why: str


def plan_gates(
    gates: tuple[Gate, ...], pairs: tuple[str, ...], reference_channels: tuple[str, ...] = ()
) -> tuple[tuple[Gate, ...], list[Unchecked]]:
    """The gates to evaluate when the comparisons ``pairs`` are made, checked before any run.

    A reference pair without a gate of its own is checked against the default gates
    (:func:`default_gates`, given that pair); of those, a channel the reference does not
    hold is listed as "not in the reference". A gate of a pair that is not run (the
    chain left out of ``--models``) is listed as "pair not run".

    Parameters
    ----------
    gates : tuple of Gate
        The scenario's gates (or the defaults).
    pairs : tuple of str
        The pairs this validation compares.
    reference_channels : tuple of str
        The channels the reference holds (empty without a reference).

    Raises
    ------
    ScenarioError
        For a gate that names a reference pair with a channel not in the reference, or
        a reference pair that is not compared.
    """
    planned, unchecked = [], []
    for g in gates:
        if g.pair in REFERENCE_PAIRS:
            if g.pair not in pairs:
                need = "--reference" if not reference_channels else "the lumped model (--models)"
                raise ScenarioError(g.key_of("pair"), f'"{g.pair}" needs {need}')
            if g.channel not in reference_channels:
                raise ScenarioError(
                    g.key_of("channel"),
                    f"{g.channel} is not in the reference (its mapping names "
                    f"{', '.join(reference_channels)})",
                )
        if g.pair in pairs:
            planned.append(g)
        else:
            unchecked.append(Unchecked(g, "pair not run"))
    for pair in REFERENCE_PAIRS:
        if pair in pairs and not any(g.pair == pair for g in gates):
            for g in default_gates():
                g = dataclasses.replace(g, pair=pair)
                if g.channel in reference_channels:
                    planned.append(g)
                else:
                    unchecked.append(Unchecked(g, "not in the reference"))
    return tuple(planned), unchecked


def check(
    comparisons: Comparison | dict[str, Comparison | None], gates: tuple[Gate, ...]
) -> list[GateResult]:
    """Evaluate every gate on the comparison its ``pair`` names.

    ``comparisons`` maps a pair name (see :data:`hoist.core.scenario.COMPARED_PAIRS`)
    to its comparison; a single Comparison is the pair "models". A gate on a channel
    the comparison lacks (a stored result without Ttop1, Ttop2) raises HoistError.
    """
    if isinstance(comparisons, Comparison):
        comparisons = {"models": comparisons}
    results = []
    for g in gates:
        comparison = comparisons.get(g.pair)
        if comparison is None or g.channel not in comparison.metrics:
            what = "was not run" if comparison is None else f"has no channel {g.channel}"
            raise HoistError(f"{g.key_of('channel')}: the comparison '{g.pair}' {what}")
        results.append(GateResult(g, comparison.value(g.channel, g.metric)))
    return results


def metric_unit(channel: str, metric: str) -> str:
    """Unit of ``metric`` on ``channel`` ("-" for dimensionless, else SI)."""
    unit = METRIC_INFO[metric].unit
    return COMPARED_CHANNEL_INFO[channel].unit if unit == "channel" else unit


def gate_lines(
    results: list[GateResult],
    labels: dict[str, str] | None = None,
    unchecked: list[Unchecked] | None = None,
) -> list[str]:
    """One line per gate: pair, channel, metric, actual, tolerance, verdict, reason.

    With ``labels`` (settings by model name), a header names the compared settings;
    ``unchecked`` gates follow, each with why it was not evaluated.
    """
    header = (
        f"{'pair':<17}{'channel':<7} {'metric':<24} {'actual':>12} {'unit':<6} "
        f"{'tolerance':>11}  verdict  reason"
    )
    lines = ["compared: " + " | ".join(labels[m] for m in MODELS)] if labels else []
    lines += [header, "-" * len(header)]
    for r in results:
        g = r.gate
        unit = metric_unit(g.channel, g.metric)
        lines.append(
            f"{g.pair:<17}{g.channel:<7} {g.metric:<24} {r.actual:>12.6g} {unit:<6} "
            f"{g.tolerance:>11}  {r.verdict:<7}  {g.reason}"
        )
    for u in unchecked or []:
        g = u.gate
        lines.append(
            f"{g.pair:<17}{g.channel:<7} {g.metric:<24} {'-':>12} {'':<6} "
            f"{g.tolerance:>11}  {u.why}"
        )
    failed = sum(not r.passed for r in results)
    lines.append(
        f"{len(results) - failed} of {len(results)} gates passed"
        + (f"; {failed} FAILED" if failed else "")
    )
    return lines


def metric_rows(comparison: Comparison) -> list[tuple[str, list[str], str]]:
    """The metric table as (metric, one formatted value per channel, unit) rows.

    Every registered metric (:data:`hoist.validate.metrics.COMPUTATIONS`, in declaration
    order) gets a row, then the locations of the extremes; asymmetric metrics are marked
    with " *".
    """
    channels = [c for c in COMPARED_CHANNELS if c in comparison.metrics]
    rows = []
    for metric in METRICS:
        computation = COMPUTATIONS[metric]
        mark = "" if metric in SYMMETRIC_METRICS else " *"
        values = [f"{comparison.value(c, metric):{computation.format}}" for c in channels]
        rows.append((metric + mark, values, computation.metric.unit))
    located = [comparison.metrics[c].locations() for c in channels]
    for key, first in located[0].items():
        rows.append(("  " + first.label, [f"{row[key].value:.5g}" for row in located], first.unit))
    return rows


def not_in_reference(pair: str, comparison: Comparison) -> list[str]:
    """The compared channels a reference pair lacks (empty for the other pairs)."""
    if pair not in REFERENCE_PAIRS:
        return []
    return [ch for ch in COMPARED_CHANNELS if ch not in comparison.metrics]


def metric_lines(
    comparisons: Comparison | dict[str, Comparison | None], paper: Comparison | None = None
) -> list[str]:
    """The full metric table of each pair, metrics as rows and channels as columns.

    ``comparisons`` maps a pair name to its comparison (a single Comparison is pair
    "models", with ``paper``, the paper's formulation against the compared Galerkin
    model, after it). A reference pair lists the channels the reference lacks as "not
    in the reference".
    """
    if isinstance(comparisons, Comparison):
        comparisons = {"models": comparisons, "paper-model": paper}
    width = 12
    lines = []
    shown = [(pair, c) for pair, c in comparisons.items() if c is not None]
    for pair, c in shown:
        channels = [ch for ch in COMPARED_CHANNELS if ch in c.metrics]
        name = c.meta.get("reference", {}).get("name") if pair in REFERENCE_PAIRS else None
        lines += [
            f"pair {pair}: reference: {c.reference_model}{f' ({name})' if name else ''}; "
            f"compared: {c.other_model}; {c.t[0]:g} to {c.t[-1]:g} s",
            f"{'metric':<24}" + "".join(f"{ch:>{width}}" for ch in channels) + "  unit",
        ]
        for name, values, unit in metric_rows(c):
            lines.append(f"{name:<24}" + "".join(f"{x:>{width}}" for x in values) + f"  {unit}")
        missing = not_in_reference(pair, c)
        if missing:
            lines.append(f"not in the reference: {', '.join(missing)}")
        lines.append("")
    lines.append(
        "* normalised by the reference model; the other metrics are symmetric. max_error and "
        "peaks are in the channel unit (m, m/s^2, N)."
    )
    lines.append(
        f"{', '.join(FILTERED_CHANNELS)}: dynamic part (rigid-body value subtracted), "
        f"zero-phase Butterworth low-pass at {shown[0][1].lowpass_hz:g} Hz (-6 dB)."
    )
    return lines


def write_metric_table(
    comparison: Comparison | dict[str, Comparison | None],
    results: list[GateResult],
    path: Path,
    paper: Comparison | None = None,
    unchecked: list[Unchecked] | None = None,
) -> Path:
    """Write the metric table as CSV or TSV (by suffix): one row per pair, channel and metric.

    Columns: pair ("models", "paper-model" for ``paper``, the paper's formulation
    against the compared Galerkin model, or a key of ``comparison`` given as a dict of
    pairs), channel, metric, value, unit, symmetric, tolerance, verdict, reason. Rows
    without a gate leave the last three empty; the rows after the metrics of a channel
    (max_error_time, peak_reference, ...) locate its extremes and have symmetric empty.
    A channel a reference lacks is one row with metric and value empty and verdict "not
    in the reference"; an ``unchecked`` gate is a row with its tolerance, why it was not
    evaluated as verdict, and its reason. MATLAB ``readtable`` and spreadsheet tools read
    it directly.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".tsv"):
        raise HoistError(f"metric table '{path}': must end in .csv or .tsv")
    gated = {(r.gate.pair, r.gate.channel, r.gate.metric): r for r in results}
    pairs = comparison if isinstance(comparison, dict) else {"models": comparison}
    pairs = {**pairs, "paper-model": pairs.get("paper-model", paper)}
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_open(path, newline="") as fh:
        writer = csv.writer(fh, delimiter="," if suffix == ".csv" else "\t")
        writer.writerow(
            [
                "pair",
                "channel",
                "metric",
                "value",
                "unit",
                "symmetric",
                "tolerance",
                "verdict",
                "reason",
            ]
        )
        for pair, c in pairs.items():
            if c is None:
                continue
            for channel, cm in c.metrics.items():
                for metric, value in cm.values.items():
                    r = gated.get((pair, channel, metric))
                    writer.writerow(
                        [
                            pair,
                            channel,
                            metric,
                            f"{value:.8g}" if np.isfinite(value) else "nan",
                            metric_unit(channel, metric),
                            int(metric in SYMMETRIC_METRICS),
                            r.gate.tolerance if r else "",
                            r.verdict if r else "",
                            r.gate.reason if r else "",
                        ]
                    )
                for key, location in cm.locations().items():
                    unit = (
                        COMPARED_CHANNEL_INFO[channel].unit
                        if location.unit == "channel"
                        else location.unit
                    )
                    writer.writerow(
                        [pair, channel, key, f"{location.value:.8g}", unit, "", "", "", ""]
                    )
            for channel in not_in_reference(pair, c):
                writer.writerow([pair, channel, "", "", "", "", "", "not in the reference", ""])
        for u in unchecked or []:
            g = u.gate
            unit = metric_unit(g.channel, g.metric)
            writer.writerow(
                [g.pair, g.channel, g.metric, "", unit, "", g.tolerance, u.why, g.reason]
            )
    return path

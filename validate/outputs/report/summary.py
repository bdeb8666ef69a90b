"""The summary pages: the title page, the agreement metrics and the gates."""

from __future__ import annotations

import datetime as _dt
import textwrap

import numpy as np

from hoist.core.channels import METRIC_INFO
from hoist.core.models import MODELS
from hoist.core.scenario import REFERENCE
from hoist.validate.gate import metric_rows
from hoist.validate.metrics import COMPUTATIONS, FILTERED_CHANNELS
from hoist.validate.outputs.report.histories import response_windows
from hoist.validate.outputs.report.layout import PAGE, VERDICT_COLOUR, _overlay, _table, _unit
from hoist.validate.validation import Validation


def title_page(plt, v: Validation):
    """Summary: the verdict, the compared models, key numbers, the headline overlay, warnings."""
    s = v.scenario
    fig = plt.figure(figsize=PAGE)
    fig.text(0.04, 0.95, f"Cross-validation report: {s.name}", fontsize=16, weight="bold")
    fig.text(0.04, 0.92, s.description, fontsize=9)
    verdict = "PASS" if v.passed and not v.partial else "FAIL"
    fig.text(
        0.04, 0.82, verdict, fontsize=44, weight="bold", color=VERDICT_COLOUR[verdict == "PASS"]
    )
    failed = sum(not r.passed for r in v.gates)
    status = [f"{len(v.gates) - failed} of {len(v.gates)} gates within tolerance ({v.gate_source})"]
    if v.convergence is not None:
        status.append("convergence: " + v.convergence.headline())
        if v.convergence.budget is not None:
            status.append("error budget: " + v.convergence.budget.headline())
    else:
        status.append("convergence study not run: the numerical uncertainties are not estimated")
    status.append(
        f"{_dt.datetime.now(_dt.UTC):%Y-%m-%d %H:%M UTC}; settings and versions: appendix"
    )
    wrapped = [line for text in status for line in textwrap.wrap(text, 80)]
    fig.text(0.20, 0.895, "\n".join(wrapped), fontsize=8.5, va="top")

    rows = []
    for name, h in v.histories.items():
        wall = float(h.meta.get("wall_time_s", np.nan))
        how = "stored" if name in v.stored else "run now"
        role = {v.comparison.reference_model: "reference", v.comparison.other_model: "compared"}
        run = "data" if name == REFERENCE else f"{wall:.1f} s ({how})"
        rows.append([name, role.get(name, "beside"), v.labels.get(name, name), run])
    if REFERENCE in v.histories:
        meta = v.histories[REFERENCE].meta
        fig.text(
            0.04,
            0.605,
            f"reference {meta.get('name', REFERENCE)}: {meta.get('source', '?')}, SHA-256 "
            f"{meta.get('source_sha256', 'not recorded')}\nmapping "
            f"{meta.get('mapping_file') or 'not recorded'}",
            fontsize=7,
            va="top",
            family="monospace",
        )
    _table(
        fig.add_axes([0.04, 0.62, 0.53, 0.15]),
        ["model", "role", "settings", "run time"],
        rows,
        [11, 9, 46, 19],
    )

    gate_rows, colours = [], {}
    for k, r in enumerate(v.gates):
        g = r.gate
        where = g.channel if g.pair == "models" else f"{g.channel} ({g.pair})"
        gate_rows.append(
            [where, g.metric, f"{r.actual:{COMPUTATIONS[g.metric].format}}", g.tolerance, r.verdict]
        )
        colours[k, 4] = VERDICT_COLOUR[r.passed]
    height = min(0.48, 0.03 * (len(gate_rows) + 1))
    _table(
        fig.add_axes([0.04, 0.56 - height, 0.53, height]),
        ["channel", "metric", "actual", "tolerance", "verdict"],
        gate_rows,
        [16, 24, 10, 10, 7],
        colours=colours,
    )

    ax = fig.add_axes([0.67, 0.50, 0.31, 0.31])
    lo, hi = response_windows(v, "u1")[-1]
    _overlay(ax, v, "u1", lo, hi)
    ax.set_xlabel("time t [s]", fontsize=8)
    ax.set_ylabel(f"u1 [{_unit('u1')}]", fontsize=8)
    ax.set_title(f"u1, rope 1's lower end, {lo:.0f}-{hi:.0f} s (whole run: page 3)", fontsize=9)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(0.0, -0.16))

    warnings = v.warnings()
    lines = ["Warnings:"] + (
        [f"- {w}" for w in warnings] if warnings else ["- none: no model-validity warning"]
    )
    # skipped levels are notes, as on the terminal: they do not question the verdict
    lines += ["Notes:"] + [f"- {n}" for n in v.notes()] if v.notes() else []
    text = "\n".join(
        line for item in lines for line in textwrap.wrap(item, 70, subsequent_indent="  ")
    )
    fig.text(0.64, 0.33, text, fontsize=7.5, va="top")
    return fig


def _metric_table(ax, comparison, title: str):
    channels = list(comparison.metrics)
    rows = [[name, *values, unit] for name, values, unit in metric_rows(comparison)]
    _table(ax, ["metric", *channels, "unit"], rows, [24] + [10] * len(channels) + [8], fontsize=7)
    ax.set_title(title, fontsize=9, loc="left")


def metrics_page(plt, v: Validation, pairs: list[str]):
    """The metric tables of ``pairs`` (two to a page), channels a reference lacks named."""
    from hoist.validate.gate import not_in_reference

    fig = plt.figure(figsize=PAGE)
    fig.suptitle("Agreement metrics", fontsize=14, x=0.04, ha="left")
    tall = 0.85 / len(pairs)
    for k, pair in enumerate(pairs):
        c = v.comparisons[pair]
        missing = not_in_reference(pair, c)
        title = (
            f"{pair}: {v.labels[c.other_model]} against {v.labels[c.reference_model]} "
            f"(reference), {c.t[0]:g} to {c.t[-1]:g} s"
        )
        if missing:
            title += f"; not in the reference: {', '.join(missing)}"
        top = 0.92 - k * tall
        _metric_table(fig.add_axes([0.04, top - tall + 0.05, 0.92, tall - 0.08]), c, title)
    fig.text(
        0.04,
        0.015,
        "* normalised by the reference. max_error and peaks in the channel unit; "
        f"{', '.join(FILTERED_CHANNELS)} as dynamic parts low-passed at "
        f"{v.comparison.lowpass_hz:g} Hz.",
        fontsize=7.5,
    )
    return fig


def gates_page(plt, v: Validation):
    """The gate verdicts with their reasons."""
    fig = plt.figure(figsize=PAGE)
    fig.suptitle(f"Gates (tolerances from the {v.gate_source})", fontsize=14, x=0.04, ha="left")
    fig.text(
        0.04,
        0.91,
        "compared: " + " | ".join(v.labels[m] for m in (*MODELS, REFERENCE) if m in v.histories),
        fontsize=9,
    )
    rows, colours = [], {}
    for k, r in enumerate(v.gates):
        g = r.gate
        unit = METRIC_INFO[g.metric].unit
        unit = _unit(g.channel) if unit == "channel" else unit
        rows.append(
            [g.pair, g.channel, g.metric, f"{r.actual:.6g}", unit, g.tolerance, r.verdict, g.reason]
        )
        colours[k, 6] = VERDICT_COLOUR[r.passed]
    for u in v.unchecked:
        g = u.gate
        rows.append([g.pair, g.channel, g.metric, "-", "", g.tolerance, u.why, g.reason])
    height = min(
        0.84, 0.045 * (len(rows) + 1) + 0.01 * sum(len(g.gate.reason) // 60 for g in v.gates)
    )
    _table(
        fig.add_axes([0.04, 0.88 - height, 0.92, height]),
        ["pair", "channel", "metric", "actual", "unit", "tolerance", "verdict", "reason"],
        rows,
        [11, 7, 22, 11, 5, 10, 7, 62],
        colours=colours,
    )
    return fig

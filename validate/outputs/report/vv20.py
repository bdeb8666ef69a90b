"""The V&V 20 page: the validation statement and the compared model's input band."""

from __future__ import annotations

import textwrap

from hoist.validate.outputs.report.layout import PAGE, VERDICT_COLOUR, _overlay, _table
from hoist.validate.validation import Validation


def vv20_page(plt, v: Validation):
    """The V&V 20 statement: the table, and u1 of the compared model in its input band."""
    from hoist.validate.vv20 import METHOD, VV20_COLUMNS, K, vv20_rows

    study = v.vv20
    fig = plt.figure(figsize=PAGE)
    gated = (
        "a gate ([validate] require_vv20)"
        if v.scenario.validate.require_vv20
        else ("reported, not gated")
    )
    fig.suptitle(
        f"V&V 20: |E| <= {K:g} u_val, u_val = sqrt(u_num^2 + u_input^2 + u_D^2) ({gated})",
        fontsize=13,
        x=0.04,
        ha="left",
    )
    fig.text(
        0.04,
        0.915,
        textwrap.fill(f"u_input: {METHOD}; inputs stepped: {', '.join(study.steps)}", 190),
        fontsize=7.5,
        va="top",
    )
    rows = vv20_rows(study)
    colours = {
        (k, VV20_COLUMNS.index("verdict")): VERDICT_COLOUR[s.holds]
        for k, s in enumerate(study.statements)
    }
    # both pairs (models, reference) make up to ~20 rows: the notes and the band below
    height = min(0.44, 0.022 * (len(rows) + 1))
    _table(
        fig.add_axes([0.04, 0.88 - height, 0.92, height]),
        list(VV20_COLUMNS),
        rows,
        [9, 27, 5, 10, 10, 10, 6, 10, 9, 8, 9],
        fontsize=7.0,
        colours=colours,
    )
    notes = "\n".join(textwrap.fill(f"- {n}", 170) for n in study.notes)
    fig.text(0.04, 0.865 - height, notes, fontsize=7.0, va="top")
    ax = fig.add_axes([0.07, 0.05, 0.9, 0.17])
    band = study.band
    sim = v.comparison.other_model
    t, u1, width = band["t"], band["u1"], K * band["u1_u_input"]
    ax.fill_between(
        t,
        u1 - width,
        u1 + width,
        color="tab:orange",
        alpha=0.35,
        linewidth=0,
        label=f"{v.labels[sim]} +- {K:g} u_input",
    )
    _overlay(ax, v, "u1")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("u1 (m)")
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title("u1 of both models, and the compared model's input band", fontsize=9)
    return fig

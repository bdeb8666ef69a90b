"""What the pages share: the page size, line styles, verdict colours, the wrapped table
and the overlay of the compared histories.
"""

from __future__ import annotations

import textwrap

import numpy as np

from hoist.core.channels import COMPARED_CHANNEL_INFO
from hoist.core.scenario import REFERENCE
from hoist.validate.pairs import PAPER_MODEL
from hoist.validate.validation import Validation

PAGE = (11.69, 8.27)  # A4 landscape, inches
#: reference: solid black; compared model: dashed, open circles every few points;
#: the paper's formulation: thin dash-dot blue
STYLE_REF = {"color": "black", "linestyle": "-", "linewidth": 1.1}
STYLE_OTHER = {
    "color": "tab:red",
    "linestyle": "--",
    "linewidth": 1.0,
    "marker": "o",
    "markersize": 3.5,
    "markerfacecolor": "none",
}
STYLE_PAPER = {"color": "tab:blue", "linestyle": "-.", "linewidth": 0.8}
#: the foreign reference (--reference) beside the compared pair: thin solid green
STYLE_DATA = {"color": "tab:green", "linestyle": "-", "linewidth": 0.9}
VERDICT_COLOUR = {True: "tab:green", False: "tab:red"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _other_style(n_points: int) -> dict:
    return {**STYLE_OTHER, "markevery": max(n_points // 40, 1)}


def _unit(channel: str) -> str:
    return COMPARED_CHANNEL_INFO[channel].unit


def _table(ax, header, rows, widths, fontsize=8.0, colours=None):
    """A table filling ``ax`` whose cells wrap at ``widths`` characters per column.

    ``colours`` maps (row, column) of ``rows`` to a text colour.
    """
    ax.axis("off")
    wrapped = [
        [textwrap.wrap(str(x), w) or [""] for x, w in zip(r, widths, strict=True)] for r in rows
    ]
    heights = [1] + [max(len(cell) for cell in r) for r in wrapped]
    text = [["\n".join(cell) for cell in r] for r in wrapped]
    table = ax.table(
        cellText=text,
        colLabels=header,
        colWidths=[w / sum(widths) for w in widths],
        loc="upper left",
        cellLoc="left",
        colLoc="left",
    )
    table.auto_set_font_size(False)
    table.set_fontsize(fontsize)
    unit = 1.0 / max(sum(heights), 1)
    for (i, j), cell in table.get_celld().items():
        cell.set_height(unit * heights[i] * 0.98)
        cell.set_linewidth(0.4)
        cell.PAD = 0.02
        if i == 0:
            cell.set_text_props(weight="bold")
            cell.set_facecolor("0.92")
        elif colours and (i - 1, j) in colours:
            cell.get_text().set_color(colours[i - 1, j])
    return table


def _overlay(ax, v: Validation, channel: str, lo: float = -np.inf, hi: float = np.inf):
    """Reference, compared model, the foreign reference (with ``--reference``) and (for
    u1, u2) the paper's formulation on [lo, hi]."""
    c = v.comparison
    sel = (c.t >= lo) & (c.t <= hi)
    t = c.t[sel]
    ax.plot(t, c.reference[channel][sel], label=v.labels[c.reference_model], **STYLE_REF)
    ax.plot(t, c.other[channel][sel], label=v.labels[c.other_model], **_other_style(t.size))
    data = next((r for r in v.pairs.values() if channel in r.reference), None)
    if data is not None:
        dsel = (data.t >= lo) & (data.t <= hi)
        ax.plot(
            data.t[dsel], data.reference[channel][dsel], label=v.labels[REFERENCE], **STYLE_DATA
        )
    paper = v.paper
    if paper is not None and channel in ("u1", "u2"):
        psel = (paper.t >= lo) & (paper.t <= hi)
        ax.plot(
            paper.t[psel], paper.other[channel][psel], label=v.labels[PAPER_MODEL], **STYLE_PAPER
        )
    ax.grid(alpha=0.3)

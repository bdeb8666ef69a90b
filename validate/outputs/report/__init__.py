"""The validation report: a multi-page PDF and one PNG per page beside it.

matplotlib is imported inside the functions (with the non-interactive Agg backend), so
importing :mod:`validate` for a headless check never loads it. Every overlay uses line
style and markers as well as colour, so the pages read in black and white. Tables,
legends and titles are built from the registries (channels, metrics, gates, models), so
a newly registered metric or channel appears without a change here.

Modules
-------
document
    The pages in order and :func:`write_report`.
layout
    What the pages share: page size, line styles, verdict colours, the wrapped table and
    the overlay of the compared histories.
summary
    The title page, the agreement metrics and the gates.
histories
    The u1/u2 overlays, the paper-ready Fig. 6 and the filtered lever and sheave channels.
studies
    The prescribed motion and the natural and excitation frequencies.
criteria, convergence, vv20
    The rope safety, convergence and V&V 20 pages.
appendix
    Settings and package versions.
"""

from hoist.validate.outputs.report.appendix import package_versions
from hoist.validate.outputs.report.document import write_report
from hoist.validate.outputs.report.histories import (
    _lever_inertia,
    paper_figure,
    response_page,
    write_paper_figure,
)
from hoist.validate.outputs.report.layout import _pyplot

__all__ = [
    "_lever_inertia",
    "_pyplot",
    "package_versions",
    "paper_figure",
    "response_page",
    "write_paper_figure",
    "write_report",
]

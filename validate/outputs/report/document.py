"""The report as a whole: its pages in order, written to one PDF and a PNG per page."""

from __future__ import annotations

from pathlib import Path

from hoist.core.channels import SHEAVE_CHANNEL_INFO
from hoist.core.files import atomic_paths
from hoist.validate.outputs.report.appendix import appendix_page
from hoist.validate.outputs.report.convergence import convergence_page
from hoist.validate.outputs.report.criteria import criteria_page
from hoist.validate.outputs.report.histories import (
    filtered_page,
    response_page,
    sheave_page,
    write_paper_figure,
)
from hoist.validate.outputs.report.layout import _pyplot
from hoist.validate.outputs.report.studies import frequency_page, motion_page
from hoist.validate.outputs.report.summary import gates_page, metrics_page, title_page
from hoist.validate.outputs.report.vv20 import vv20_page
from hoist.validate.validation import Validation


def _pages(v: Validation):
    """(slug, builder) of every page, in order."""
    pages = [
        ("title", title_page),
        ("motion", motion_page),
        *(
            (f"response_{ch}", lambda plt, v, ch=ch: response_page(plt, v, ch))
            for ch in ("u1", "u2")
            if ch in v.comparison.metrics
        ),
        ("filtered", filtered_page),
    ]
    if any(ch in v.comparison.metrics for ch in SHEAVE_CHANNEL_INFO):
        pages.append(("sheave", sheave_page))
    pages += [("frequencies", frequency_page), ("criteria", criteria_page)]
    pairs = list(v.comparisons)
    for k in range(0, len(pairs), 2):
        shown = pairs[k : k + 2]
        slug = "metrics" if k == 0 else f"metrics_{'_'.join(shown)}"
        pages.append((slug, lambda plt, v, shown=shown: metrics_page(plt, v, shown)))
    pages.append(("gates", gates_page))
    if v.convergence is not None:
        pages.append(("convergence", convergence_page))
    if v.vv20 is not None:
        pages.append(("vv20", vv20_page))
    pages.append(("appendix", appendix_page))
    return pages


def write_report(v: Validation, path: Path, png: bool = True) -> list[Path]:
    """Write the PDF report to ``path`` and, with ``png``, ``<stem>_<page>.png`` beside it.

    Returns
    -------
    list of pathlib.Path
        The PDF first, then the PNG files (``<stem>_response_u1.png`` is the Fig. 6-style
        overlay), then (with ``png``) the paper-ready Fig. 6 (:func:`paper_figure`) as
        ``<stem>_fig6.pdf`` and ``<stem>_fig6.png``.
    """
    from matplotlib.backends.backend_pdf import PdfPages

    plt = _pyplot()
    path = Path(path)
    pages = list(_pages(v))
    pngs = [path.with_name(f"{path.stem}_{slug}.png") for slug, _ in pages] if png else []
    # all pages to temporaries, renamed together: a failed or killed run leaves the
    # earlier report and its PNGs untouched
    with atomic_paths(path, *pngs) as (pdf_tmp, *png_tmps):
        with PdfPages(pdf_tmp, metadata={"Title": f"hoist validate {v.scenario.name}"}) as pdf:
            for k, (_, build) in enumerate(pages):
                fig = build(plt, v)
                pdf.savefig(fig)
                if png:
                    fig.savefig(png_tmps[k], dpi=110)
                plt.close(fig)
    return [path, *pngs, *(write_paper_figure(v, path.with_suffix("")) if png else [])]

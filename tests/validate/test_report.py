"""The PDF report from synthetic data (Agg backend, no solver)."""

import re

import pytest

from hoist.core.passages import resonance_passages
from hoist.validate.convergence import ConvergenceRow, ConvergenceStudy
from hoist.validate.gate import check
from hoist.validate.metrics import compare, compare_pair
from hoist.validate.outputs.exports import write_results
from hoist.validate.validation import Validation


def pdf_pages(path):
    return len(re.findall(rb"/Type\s*/Page\b(?!s)", path.read_bytes()))


def validation(scenario, pair, study=None):
    c = compare(pair, scenario)
    return Validation(scenario, pair, c, check(c, scenario.validate.gates), study)


def test_report_pages_and_pngs(scenario, pair, tmp_path):
    """10 pages without the convergence study (the rope criteria among them), one PNG
    each; fails if a page is lost."""
    from hoist.validate.outputs.report import write_report

    written = write_report(validation(scenario, pair), tmp_path / "r.pdf")
    assert pdf_pages(written[0]) == 10
    assert (tmp_path / "r_criteria.png") in written
    assert len(written) == 13 and all(p.stat().st_size > 10_000 for p in written)
    assert (tmp_path / "r_response_u1.png") in written


def test_paper_ready_fig6_two_panels_vector_and_300_dpi(scenario, pair, tmp_path):
    """Fig. 6 for a paper: (a) u1 over (b) u2, the compared curve over the reference,
    a vector PDF (no raster image in it) and a 300 dpi PNG, and the compared window
    stated because validate.t_start is not 0."""
    import matplotlib.image

    from hoist.validate.outputs.report import _pyplot, paper_figure, write_report

    v = validation(scenario, pair)
    assert v.scenario.validate.t_start > 0.0
    written = write_report(v, tmp_path / "r.pdf")
    pdf, png = tmp_path / "r_fig6.pdf", tmp_path / "r_fig6.png"
    assert written[-2:] == [pdf, png]
    assert b"/Subtype /Image" not in pdf.read_bytes() and pdf_pages(pdf) == 1
    assert matplotlib.image.imread(png).shape[:2] == (1560, 1950)  # 5.2 x 6.5 in at 300 dpi
    figure = paper_figure(_pyplot(), v)
    a, b = figure.axes
    texts = [t.get_text() for ax in (a, b) for t in ax.texts]
    assert "(a)" in texts and "(b)" in texts
    assert any(f"from t = {v.scenario.validate.t_start:g} s" in t for t in texts)
    reference, compared, *_ = a.get_lines()
    assert compared.get_zorder() > reference.get_zorder() and compared.get_marker() == "o"
    assert a.get_legend().get_texts()[0].get_fontsize() >= 8


def test_report_with_convergence_page(scenario, pair, tmp_path):
    """The convergence study adds a page (table and log-log plot) and is judged in it."""
    from hoist.validate.outputs.report import write_report

    rows = [
        ConvergenceRow(
            "galerkin-paper", n, {"u1": 1 / n, "u2": 1.1 / n}, {"u1": 0.99, "u2": 0.99}, 1.0
        )
        for n in (5, 10, 20)
    ]
    rows.append(ConvergenceRow("lumped-dt", 0.005, {"u1": 0.02, "u2": 0.02}, {"u1": 1, "u2": 1}, 1))
    study = ConvergenceStudy(rows, 0.005)
    v = validation(scenario, pair, study)
    written = write_report(v, tmp_path / "r.pdf", png=False)
    assert pdf_pages(written[0]) == 11 and len(written) == 1
    exported = write_results(v, tmp_path / "out")
    assert (tmp_path / "out" / "convergence.csv") in exported
    assert (tmp_path / "out" / "convergence.csv").read_text().count("\n") == 1 + len(rows)


def test_convergence_verdict():
    """A refinement that worsens agreement beyond the slack is reported; fails if ignored."""
    good = {"u1": 0.01, "u2": 0.01}
    rows = [
        ConvergenceRow("galerkin-paper", 5, {"u1": 0.1, "u2": 0.1}, good, 1.0),
        ConvergenceRow("galerkin-paper", 10, good, good, 1.0),
        ConvergenceRow("galerkin-enriched", 5, good, good, 1.0),
        ConvergenceRow("galerkin-enriched", 10, {"u1": 0.012, "u2": 0.01}, good, 1.0),
    ]
    assert ConvergenceStudy(rows, 0.005).converges
    rows[1] = ConvergenceRow("galerkin-paper", 10, {"u1": 0.2, "u2": 0.01}, good, 1.0)
    study = ConvergenceStudy(rows, 0.005)
    assert not study.converges and "u1" in study.violations()[0]


def test_resonance_passages_of_fig6(scenario):
    """Physics notes: first frequency hits 1 Hz at 40.6 s and 0.5 Hz at 132.8 s (Fig. 6)."""
    from hoist.core.scenario import load_scenario

    fig6 = load_scenario("paper-fig6")
    times = sorted({round(p.time, 1) for p in resonance_passages(fig6)})
    assert times == pytest.approx([40.6, 132.8], abs=0.15)


def test_exports_of_the_paper_model_and_the_study(scenario, pair, synthesize, tmp_path):
    """paper-model.csv beside the two models' files, the metric table with its pair column
    (the paper's rows after the models'), convergence.csv with observed_order and
    uncertainty; and the report draws the third curve in the u1 panel."""
    from hoist.validate.outputs.report import _pyplot, response_page

    paper_history = synthesize(scenario, "galerkin", gain=1.1)
    paper = compare_pair(pair["galerkin"], paper_history, scenario, ("galerkin", "paper-model"))
    histories = {**pair, "paper-model": paper_history}
    c = compare(pair, scenario)
    rows = [ConvergenceRow("lumped-dx", 1.0, {"u1": 0.01, "u2": 0.01}, {"u1": 1, "u2": 1}, 1.0)]
    v = Validation(
        scenario,
        histories,
        c,
        check(c, scenario.validate.gates),
        ConvergenceStudy(rows, 0.005),
        paper=paper,
    )
    out = tmp_path / "out"
    write_results(v, out)
    assert (out / "paper-model.csv").exists()
    metrics = (out / "metrics.csv").read_text().splitlines()
    assert metrics[0].startswith("pair,channel,metric,value")
    assert any(line.startswith("paper-model,u1,rel_l2,") for line in metrics)
    header = (out / "convergence.csv").read_text().splitlines()[0].split(",")
    assert header[-2:] == ["observed_order", "uncertainty"]
    plt = _pyplot()
    fig = response_page(plt, v, "u1")
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert any(label.startswith("paper's formulation") for label in labels), labels
    plt.close(fig)

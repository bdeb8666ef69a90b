"""The convergence page: refinement plots, the table, orders, budget and findings."""

from __future__ import annotations

import textwrap

import numpy as np

from hoist.validate.convergence import FAMILIES, SAFETY_ASSUMED, SAFETY_OBSERVED
from hoist.validate.outputs.report.layout import PAGE, _table
from hoist.validate.validation import Validation


def convergence_page(plt, v: Validation):
    """Refinement plots by setting, the table, orders, the budget and the findings."""
    study = v.convergence
    fig = plt.figure(figsize=PAGE)
    fig.suptitle(
        "Convergence: each level against the other model's compared run "
        f"({' | '.join(study.compared.values())})",
        fontsize=10,
    )
    axes = {
        "modes": fig.add_axes([0.08, 0.58, 0.24, 0.32]),
        "segment_length": fig.add_axes([0.41, 0.58, 0.24, 0.32]),
        "time_step": fig.add_axes([0.74, 0.58, 0.24, 0.32]),
    }
    xlabels = {
        "modes": "Galerkin trial functions per rope n",
        "segment_length": "chain segment length dx [m]",
        "time_step": "time step h of the Galerkin model and the chain [ms]",
    }
    scale = {"modes": 1.0, "segment_length": 1.0, "time_step": 1e3}
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, ScalarFormatter

    for family in dict.fromkeys(r.family for r in study.rows):
        f = FAMILIES[family]
        rows = [r for r in study.rows if r.family == family]
        if family == "paper-model":
            for r in rows:
                axes["modes"].loglog(
                    [r.level],
                    [r.rel_l2["u1"]],
                    linestyle="none",
                    marker=f.marker,
                    color="tab:blue",
                    label="paper's formulation, u1",
                )
        if family == "lumped-dx-extrapolated":
            for ch, ls in (("u1", "-"), ("u2", "--")):
                axes["segment_length"].axhline(
                    rows[0].rel_l2[ch],
                    color="tab:blue",
                    linestyle=ls,
                    linewidth=0.8,
                    label=f"Richardson dx -> 0, {ch}",
                )
        if f.setting not in axes:
            continue
        ax = axes[f.setting]
        for ch, ls in (("u1", "-"), ("u2", "--")):
            ax.loglog(
                [r.level * scale[f.setting] for r in rows],
                [r.rel_l2[ch] for r in rows],
                linestyle=ls,
                marker=f.marker,
                color="black" if ch == "u1" else "0.45",
                markerfacecolor="none" if ch == "u2" else "black",
                label=f"{f.label.split(' =')[0]}, {ch}",
            )
    for key, ax in axes.items():
        ax.set_xlabel(xlabels[key], fontsize=8)
        ax.set_ylabel("rel. L2 distance of u to the other model", fontsize=8)
        levels = sorted(
            {r.level * scale[key] for r in study.rows if FAMILIES[r.family].setting == key}
        )
        if levels:
            ax.set_xticks(levels)
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3, which="both")
        if key != "modes":
            ax.invert_xaxis()  # finer to the right, as on the Galerkin axis
        if ax.has_data():
            ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{100 * y:.3g} %"))
            ax.yaxis.set_minor_formatter(NullFormatter())
            ax.legend(fontsize=6.5)
        else:
            ax.text(0.5, 0.5, "no levels", ha="center", transform=ax.transAxes)
    rows = []
    for r in study.rows:
        order = f"{r.observed_order:.2f}" if np.isfinite(r.observed_order) else ""
        unc = f"{r.uncertainty:.3g}" if np.isfinite(r.uncertainty) else ""
        wall = (
            "compared run" if r.compared and r.family != "paper-model" else f"{r.wall_time_s:.1f}"
        )
        if not np.isfinite(r.wall_time_s):
            wall = "estimate"
        rows.append(
            [r.family, r.label, f"{r.rel_l2['u1']:.4g}", f"{r.rel_l2['u2']:.4g}", order, unc, wall]
        )
    _table(
        fig.add_axes([0.04, 0.04, 0.52, 0.45]),
        ["family", "level", "rel_l2 u1", "rel_l2 u2", "order", "uncertainty", "run time s"],
        rows,
        [18, 28, 9, 9, 6, 10, 12],
        fontsize=6.5,
    )
    lines = []
    for name, est in study.estimates.items():
        if est.observed:
            order = f"observed order {est.order:.2f}"
        else:
            order = f"order {est.order:g} assumed" if np.isfinite(est.order) else "no order"
        lines.append(f"{name}: {order} ({est.note}; safety factor {est.safety:g})")
    if study.budget is not None:
        lines.append("Error budget: " + study.budget.verdict() + ".")
    for pair, budget in study.reference_budgets.items():
        lines.append(f"Error budget against the reference ({pair}): {budget.verdict()}.")
    violations = study.violations()
    lines.append("Verdict: " + ("converging." if not violations else "NOT CONVERGING:"))
    lines += violations + study.findings() + study.notes
    lines += [
        "",
        "rel_l2: ||u_level - u_other|| / ||u_other|| over the comparison window, u_other the "
        "other model's compared run; uncertainty: the level's distance to the Richardson "
        f"estimate of its family, u1 and u2 together, times Roache's factor of safety "
        f"({SAFETY_OBSERVED:g} with an order fitted to three or more levels, {SAFETY_ASSUMED:g} "
        "with two and the formal order assumed: 1 in dx, 2 in h; ASME V&V 20).",
        f"Allowed worsening: a refinement may raise rel_l2 by at most {study.slack:g} "
        f"(absolute, i.e. {study.slack:.1%} of the reference's norm) before its family counts "
        "as not converging. as-specified: the scenario file's own [galerkin] settings; "
        "paper's formulation: sine basis, n = 10, strong-form damping.",
    ]
    text = "\n".join(ln for item in lines for ln in (textwrap.wrap(item, 78) or [""]))
    fig.text(0.59, 0.49, text, fontsize=7, va="top")
    return fig

"""What ``hoist validate`` prints: the validation as terminal text."""

from __future__ import annotations

import numpy as np

from hoist.core.scenario import SIDES
from hoist.validate.gate import gate_lines, metric_lines
from hoist.validate.pairs import PAPER_MODEL
from hoist.validate.validation import Validation
from hoist.validate.vv20 import METHOD as VV20_METHOD
from hoist.validate.vv20 import K as VV20_K
from hoist.validate.vv20 import vv20_table


def terminal_lines(v: Validation) -> list[str]:
    """What ``hoist validate`` prints: the compared settings, both metric tables, the gates,
    the convergence study with its budget, and the warnings."""
    labels = v.labels
    first = v.comparison.reference_model
    others = [m for m in SIDES if m in v.histories and m != first]
    lines = [f"compared: {labels[first]} (reference: {first})"]
    lines += [f"      and {labels[m]}" for m in others]
    if v.paper is not None:
        lines += [f"beside:   {labels[PAPER_MODEL]}"]
    lines += [""] + metric_lines(v.comparisons)
    lines += ["", f"gates from the {v.gate_source}:"]
    lines += gate_lines(v.gates, None, v.unchecked)
    lines += ["", *criteria_lines(v)]
    study = v.convergence
    if study is not None:
        lines += ["", "convergence (each level against the other model's compared run):"]
        for r in study.rows:
            extra = f"  order {r.observed_order:.2f}" if np.isfinite(r.observed_order) else ""
            if np.isfinite(r.uncertainty):
                extra += f"  uncertainty {r.uncertainty:.3g}"
            lines.append(
                f"  {r.family:<23}{r.label:<34} rel_l2 u1 {r.rel_l2['u1']:.4g}  "
                f"u2 {r.rel_l2['u2']:.4g}{extra}"
            )
        if study.budget is not None:
            lines.append(f"  error budget: {study.budget.verdict()}")
        for pair, budget in study.reference_budgets.items():
            lines.append(f"  error budget ({pair}): {budget.verdict()}")
        lines += [f"  {text}" for text in study.violations()] or [f"  {study.headline()}"]
        lines += [f"  finding: {text}" for text in study.findings()]
        lines += [f"  note: {text}" for text in study.notes]
    if v.vv20 is not None:
        lines += ["", f"V&V 20 (|E| <= {VV20_K:g} u_val; u_input by {VV20_METHOD}):"]
        lines += [f"  {line}" for line in vv20_table(v.vv20).splitlines()]
        lines += [f"  note: {text}" for text in v.vv20.notes]
        gate = (
            "a gate ([validate] require_vv20)"
            if v.scenario.validate.require_vv20
            else ("reported, not gated")
        )
        holding = len(v.vv20.statements) - len(v.vv20.failing)
        lines.append(
            f"  V&V 20: {holding} of {len(v.vv20.statements)} statements hold "
            f"(|E| <= {VV20_K:g} u_val); {gate}"
        )
    # the study's own notes, violations and budget are printed with it above
    shown = ("convergence:", "error budget:") if study else ()
    warnings = [w for w in v.warnings() if not w.startswith(shown)]
    lines += ["", "warnings:"] + [f"  {w}" for w in warnings] if warnings else []
    return lines


def criteria_lines(v: Validation) -> list[str]:
    """The rope safety numbers of each compared model and the ``[criteria]`` verdict."""
    from hoist.core.criteria import limits_text, safety_lines

    lines = [f"rope criteria ({limits_text(v.scenario.criteria.limits)}):"]
    for model, found in v.criteria.items():
        lines += [f"  {model:<9}{line}" for line in safety_lines(found)]
    lines += [f"  VIOLATED {line}" for line in v.criteria_violations]
    if v.scenario.criteria.limits:
        lines.append(f"  {'all criteria hold' if v.criteria_passed else 'criteria FAIL'}")
    return lines

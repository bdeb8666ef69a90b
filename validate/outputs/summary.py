"""The JSON summary of validation cases, for scripts (``--json FILE``).

One document, :data:`SCHEMA_VERSION` in its ``schema_version`` field; the README
("JSON summary") lists every field. Numbers are SI floats; a value that is not finite
(NaN, infinity) is ``null``, so that any JSON parser reads the file.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

from hoist.core.models import MODELS
from hoist.core.scenario import REFERENCE
from hoist.validate.convergence import ConvergenceStudy
from hoist.validate.gate import metric_unit
from hoist.validate.metrics import SYMMETRIC_METRICS
from hoist.validate.suite import CaseOutcome
from hoist.validate.validation import Validation

#: raised when a field changes meaning or disappears; adding a field keeps it
SCHEMA_VERSION = 1


def _number(value: Any) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _gates(v: Validation) -> list[dict]:
    return [
        {
            "pair": r.gate.pair,
            "channel": r.gate.channel,
            "metric": r.gate.metric,
            "actual": _number(r.actual),
            "unit": metric_unit(r.gate.channel, r.gate.metric),
            "tolerance": r.gate.tolerance,
            "max": r.gate.max,
            "min": r.gate.min,
            "passed": r.passed,
            "reason": r.gate.reason,
        }
        for r in v.gates
    ]


def _unchecked(v: Validation) -> list[dict]:
    return [
        {
            "pair": u.gate.pair,
            "channel": u.gate.channel,
            "metric": u.gate.metric,
            "tolerance": u.gate.tolerance,
            "why": u.why,
            "reason": u.gate.reason,
        }
        for u in v.unchecked
    ]


def _metrics(v: Validation, pair: str | None = None) -> dict[str, dict]:
    """The metric table of ``pair`` (default the main comparison) by channel."""
    pair = pair or v.main_pair
    gated = {
        (r.gate.channel, r.gate.metric): r.gate.tolerance for r in v.gates if r.gate.pair == pair
    }
    table = {}
    for channel, cm in v.comparisons[pair].metrics.items():
        table[channel] = {
            metric: {
                "value": _number(value),
                "unit": metric_unit(channel, metric),
                "symmetric": metric in SYMMETRIC_METRICS,
                "tolerance": gated.get((channel, metric)),
            }
            for metric, value in cm.values.items()
        }
        table[channel]["extremes"] = {
            key: _number(loc.value) for key, loc in cm.locations().items()
        }
    return table


def _pairs(v: Validation) -> dict[str, dict]:
    """Every comparison: its two sides, its metric table, the channels a reference lacks."""
    from hoist.validate.gate import not_in_reference

    return {
        pair: {
            "reference": c.reference_model,
            "other": c.other_model,
            "metrics": _metrics(v, pair),
            "not_in_reference": not_in_reference(pair, c),
        }
        for pair, c in v.comparisons.items()
    }


def _reference(v: Validation) -> dict | None:
    """Provenance of the reference (``--reference``), None without one."""
    if REFERENCE not in v.histories:
        return None
    meta = v.histories[REFERENCE].meta
    keys = ("name", "source", "source_sha256", "format", "mapping_file", "rows_dropped")
    return {
        **{k: meta.get(k) for k in keys},
        "channels": list(v.histories[REFERENCE].channels),
        "uncertainty": {k: _number(x) for k, x in (meta.get("uncertainty") or {}).items()},
        "notes": list(meta.get("notes", [])),
    }


def _settings(v: Validation) -> dict:
    """The settings of each compared result (a stored one's from its own record) and how
    they were compared."""
    c = v.comparison
    return {
        **{model: v.settings_of(model) for model in MODELS if model in v.histories},
        "comparison": {
            "reference": c.reference_model,
            "other": c.other_model,
            "lowpass_hz": c.lowpass_hz,
            "window_s": v.scenario.validate.window_s,
            "t_from": _number(c.t[0]),
            "t_to": _number(c.t[-1]),
        },
        "gate_source": v.gate_source,
    }


def _runs(v: Validation) -> dict[str, dict]:
    return {
        model: {
            "wall_time_s": _number(h.meta.get("wall_time_s", math.nan)),
            "partial": h.partial,
            "t_end": _number(h.t[-1]),
        }
        for model, h in v.histories.items()
    }


def _warnings(v: Validation) -> list[dict]:
    """Each model's ``meta["warnings"]`` (a list, written by the model), tagged with it."""
    return [
        {"model": model, "warning": w}
        for model, h in v.histories.items()
        for w in h.meta.get("warnings", [])
    ]


def criteria_summary(v: Validation) -> dict:
    """The ``[criteria]`` given, whether they hold, their violations and each compared
    model's rope safety numbers (:func:`hoist.core.criteria.rope_safety`)."""
    return {
        "limits": dict(v.scenario.criteria.limits),
        "passed": v.criteria_passed,
        "violations": v.criteria_violations,
        "models": {
            model: [
                {k: _number(x) if isinstance(x, float) else x for k, x in rope.items()}
                for rope in found["ropes"]
            ]
            for model, found in v.criteria.items()
        },
    }


def _level(row) -> dict:
    """One convergence level: every field of the row (numbers made JSON-safe) and its label."""
    out: dict = {"label": row.label}
    for f in dataclasses.fields(row):
        value = getattr(row, f.name)
        if isinstance(value, dict):
            out[f.name] = {ch: _number(x) for ch, x in value.items()}
        else:
            out[f.name] = _number(value) if isinstance(value, float) else value
    return out


def _budget_terms(budget) -> dict:
    """The budget's numbers: distance, terms by name (with the family of each), the model
    form's difference and uncertainty (null where not estimated)."""
    form = budget.model_form
    return {
        "distance": _number(budget.distance),
        "terms": {k: _number(v) for k, v in budget.terms.items()},
        "sources": dict(budget.sources),
        "missing": list(budget.missing),
        "holds": budget.holds,
        "model_form": None
        if form is None
        else {
            "difference": _number(form.difference),
            "uncertainty": _number(form.uncertainty),
            "significant": form.significant,
            "how": form.how,
        },
    }


def convergence_summary(study: ConvergenceStudy | None) -> dict | None:
    """Verdict, slack, violations and every level of the study (None when not run)."""
    if study is None:
        return None
    return {
        "converges": study.converges,
        "slack": study.slack,
        "compared": dict(study.compared),
        "budget": None if study.budget is None else study.budget.verdict(),
        "budget_terms": None if study.budget is None else _budget_terms(study.budget),
        "reference_budgets": {p: b.verdict() for p, b in study.reference_budgets.items()},
        "notes": list(study.notes),
        "violations": study.violations(),
        "levels": [_level(r) for r in study.rows],
    }


def case_summary(outcome: CaseOutcome) -> dict:
    """One case: verdicts, gates, metric table, settings, run times, warnings, convergence.

    A case whose run crashed has ``error`` set and no measured fields (``gates``,
    ``unchecked_gates`` and ``warnings`` empty, ``metrics``, ``pairs``, ``reference``,
    ``settings``, ``runs`` and ``convergence`` null).
    """
    case, v = outcome.case, outcome.validation
    crashed = v is None
    error = None
    if outcome.error:
        error = outcome.summary if crashed else "a result is partial (the run stopped early)"
    return {
        "name": case.name,
        "scenario": case.scenario,
        "expect": case.expect,
        "verdict": outcome.verdict,
        "as_expected": outcome.as_expected,
        "error": error,
        "wall_time_s": _number(outcome.wall_time_s),
        "perturb": list(case.perturb),
        "reference_file": case.reference,
        "gates": [] if crashed else _gates(v),
        "unchecked_gates": [] if crashed else _unchecked(v),
        "metrics": None if crashed else _metrics(v),
        "pairs": None if crashed else _pairs(v),
        "reference": None if crashed else _reference(v),
        "settings": None if crashed else _settings(v),
        "runs": None if crashed else _runs(v),
        "warnings": [] if crashed else _warnings(v),
        "allowed_differences": []
        if crashed
        else [dataclasses.asdict(d) for d in v.allowed_differences],
        "convergence": None if crashed else convergence_summary(v.convergence),
        "vv20": None if crashed else vv20_summary(v),
        "criteria": None if crashed else criteria_summary(v),
    }


def vv20_summary(v: Validation) -> dict | None:
    """The V&V 20 statement (None without ``[uncertainty]``), numbers made JSON-safe."""
    if v.vv20 is None:
        return None
    found = v.vv20.as_dict()
    found["required"] = v.scenario.validate.require_vv20
    for statement in found["statements"]:
        for key in ("E", "u_num", "u_input", "u_D", "u_val"):
            statement[key] = _number(statement[key])
    found["u_input_simulation_alone"] = {
        k: _number(x) for k, x in found["u_input_simulation_alone"].items()
    }
    return found


def summary_document(
    outcomes: list[CaseOutcome], command: str, source: str, wall_time_s: float
) -> dict:
    """The whole JSON document of one ``hoist validate`` or ``hoist suite`` run.

    Parameters
    ----------
    outcomes : list of CaseOutcome
        The cases in the order run (one for ``hoist validate``).
    command : str
        "validate" or "suite".
    source : str
        The scenario (validate) or suite file (suite) as given.
    wall_time_s : float
        Time of the whole command, s.
    """
    from hoist.validate.outputs.report import package_versions

    return {
        "schema_version": SCHEMA_VERSION,
        "command": command,
        "source": source,
        "as_expected": all(o.as_expected for o in outcomes),
        "cases_as_expected": sum(o.as_expected for o in outcomes),
        "cases_total": len(outcomes),
        "wall_time_s": _number(wall_time_s),
        "versions": package_versions(),
        "cases": [case_summary(o) for o in outcomes],
    }


def summary_text(document: dict) -> str:
    """``document`` as indented JSON text (strict: no NaN; other objects as strings)."""
    return json.dumps(document, indent=2, allow_nan=False, default=str) + "\n"

"""The JSON summary: strict JSON, every metric of the table, the verdicts and the settings."""

import dataclasses
import json
import math

import pytest

from hoist.core.channels import CHANNELS, METRICS
from hoist.validate.convergence import ConvergenceRow, ConvergenceStudy
from hoist.validate.outputs.summary import SCHEMA_VERSION, summary_document, summary_text
from hoist.validate.runner import validate_scenario
from hoist.validate.suite import CaseOutcome, SuiteCase


def strict_load(text):
    """json.loads that refuses NaN and Infinity (not JSON, though Python writes them)."""

    def refuse(name):
        raise ValueError(f"non-JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture
def validation(scenario, pair):
    return validate_scenario(scenario, histories=pair)


def document(*outcomes):
    return strict_load(summary_text(summary_document(list(outcomes), "suite", "s.toml", 3.0)))


def test_passing_case_has_every_metric_gate_and_setting(validation):
    """Metrics of all channels with the tolerance where gated; gates with actual and verdict."""
    case = SuiteCase("short", "short.toml")
    doc = document(CaseOutcome(case, True, 2.5, "", validation=validation))
    assert doc["schema_version"] == SCHEMA_VERSION == 1
    assert (doc["command"], doc["source"], doc["wall_time_s"]) == ("suite", "s.toml", 3.0)
    assert doc["as_expected"] and (doc["cases_as_expected"], doc["cases_total"]) == (1, 1)
    (c,) = doc["cases"]
    assert (c["name"], c["expect"], c["verdict"], c["as_expected"], c["error"]) == (
        "short",
        "pass",
        "pass",
        True,
        None,
    )
    assert set(c["metrics"]) == set(CHANNELS)
    for channel in CHANNELS:
        assert set(c["metrics"][channel]) == {*METRICS, "extremes"}
        for metric in METRICS:
            expected = validation.comparison.value(channel, metric)
            got = c["metrics"][channel][metric]["value"]
            assert got == (expected if math.isfinite(expected) else None)
    gated = {(g["channel"], g["metric"]): g for g in c["gates"]}
    assert list(gated) == [(r.gate.channel, r.gate.metric) for r in validation.gates]
    for r in validation.gates:
        g = gated[r.gate.channel, r.gate.metric]
        assert g["actual"] == pytest.approx(r.actual, rel=1e-15)
        assert (g["tolerance"], g["passed"], g["reason"]) == (r.gate.tolerance, True, r.gate.reason)
        assert c["metrics"][r.gate.channel][r.gate.metric]["tolerance"] == r.gate.tolerance
    assert c["metrics"]["u1"]["nrmse"]["tolerance"] is None  # not gated
    assert c["settings"]["galerkin"] == validation.scenario.to_dict()["galerkin"]
    assert c["settings"]["lumped"]["segment_length"] == validation.scenario.lumped.segment_length
    assert c["settings"]["comparison"]["reference"] == "galerkin"
    assert c["runs"]["lumped"]["wall_time_s"] == 1.0  # the synthetic results' meta
    assert c["warnings"] == [] and c["convergence"] is None


def test_warnings_are_read_from_the_results_meta(validation):
    """A model's meta["warnings"] list reaches the summary, tagged with the model."""
    lumped = validation.histories["lumped"]
    warned = dataclasses.replace(lumped, meta={**lumped.meta, "warnings": ["dx too coarse"]})
    v = dataclasses.replace(validation, histories={**validation.histories, "lumped": warned})
    (c,) = document(CaseOutcome(SuiteCase("w", "w.toml"), True, 1.0, "", validation=v))["cases"]
    assert c["warnings"] == [{"model": "lumped", "warning": "dx too coarse"}]


def test_convergence_summary_and_a_nan_metric(validation):
    """The study's levels and violations are listed; a NaN becomes null, not NaN."""
    rows = [
        ConvergenceRow("lumped-dx", dx, {"u1": e, "u2": e}, {"u1": 1.0, "u2": 1.0}, 0.5)
        for dx, e in ((4.0, 0.01), (2.0, 0.03))
    ]
    study = ConvergenceStudy(rows, slack=0.005)
    metrics = dict(validation.comparison.metrics)
    u1 = metrics["u1"]
    metrics["u1"] = dataclasses.replace(u1, values={**u1.values, "peak_diff": math.nan})
    comparison = dataclasses.replace(validation.comparison, metrics=metrics)
    v = dataclasses.replace(validation, convergence=study, comparison=comparison)
    (c,) = document(CaseOutcome(SuiteCase("c", "c.toml"), False, 1.0, "", validation=v))["cases"]
    assert c["metrics"]["u1"]["peak_diff"]["value"] is None
    conv = c["convergence"]
    assert not conv["converges"] and conv["slack"] == 0.005
    assert [lvl["label"] for lvl in conv["levels"]] == ["chain dx = 4 m", "chain dx = 2 m"]
    assert len(conv["violations"]) == 2  # u1 and u2 both worse at 2 m


def test_crashed_and_negative_control_cases():
    """A crash has the error and no measured fields; the document is not as expected."""
    crash = CaseOutcome(
        SuiteCase("x", "x.toml", expect="fail"), False, 4.0, "run failed: NaN", True
    )
    doc = document(crash)
    (c,) = doc["cases"]
    assert (c["verdict"], c["as_expected"], c["error"]) == ("error", False, "run failed: NaN")
    assert c["gates"] == [] and c["metrics"] is None and c["convergence"] is None
    assert not doc["as_expected"] and doc["cases_as_expected"] == 0


def test_criteria_entry(validation):
    """The criteria given, the verdict, the violations naming model and key, and each
    compared model's rope numbers (a sheave tension the synthetic results lack is null,
    and a criterion on it is violated rather than passed)."""
    from hoist.core.scenario import Criteria

    s = validation.scenario.replace("rope", breaking_load=(3e6, 3e6))
    strict = dataclasses.replace(
        validation, scenario=s.replace(None, criteria=Criteria(min_safety_factor=4.0))
    )
    doc = document(CaseOutcome(SuiteCase("c", "c.toml"), strict.passed, 1.0, "", validation=strict))
    entry = doc["cases"][0]["criteria"]
    assert entry["limits"] == {"min_safety_factor": 4.0} and entry["passed"] is False
    assert doc["cases"][0]["verdict"] == "fail"
    rope = entry["models"]["lumped"][0]
    assert rope["static_safety_factor"] == pytest.approx(3e6 / rope["max_static_tension_N"])
    assert rope["safety_factor"] is None and rope["max_sheave_tension_N"] is None
    assert sum("lumped: rope 2: dynamic safety factor unknown" in v for v in entry["violations"])
    assert set(entry["models"]) == {"galerkin", "lumped"}

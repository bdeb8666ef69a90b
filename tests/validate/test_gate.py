"""The tolerance gate, its printed table, the metric CSV and the [validate] parsing."""

import csv
import math
import tomllib

import pytest

from hoist.core.channels import COMPARED_CHANNELS, METRICS
from hoist.core.errors import HoistError, ScenarioError
from hoist.core.scenario import ComparedGalerkin, Gate, load_scenario, scenario_from_dict
from hoist.validate.gate import GateResult, check, gate_lines, gates_for, write_metric_table
from hoist.validate.metrics import SYMMETRIC_METRICS, compare


def test_gate_bounds():
    """max bounds the magnitude, min the value, nan never passes; fails if signs leak through."""
    upper = Gate("u1", "russell_magnitude", max=0.1, reason="r")
    lower = Gate("u1", "correlation", min=0.999, reason="r")
    assert upper.passes(0.05) and upper.passes(-0.05) and not upper.passes(-0.2)
    assert lower.passes(0.9995) and not lower.passes(0.99)
    assert not upper.passes(math.nan) and not lower.passes(math.nan)
    assert (upper.tolerance, lower.tolerance) == ("<= 0.1", ">= 0.999")


def test_gate_needs_one_bound_and_a_reason():
    """Tolerances must say why; fails if an unexplained or two-sided gate slips through."""
    with pytest.raises(ScenarioError, match="reason"):
        Gate("u1", "rel_l2", max=0.1)
    with pytest.raises(ScenarioError, match="exactly one"):
        Gate("u1", "rel_l2", max=0.1, min=0.0, reason="r")
    with pytest.raises(ScenarioError, match="metric"):
        Gate("u1", "l2", max=0.1, reason="r")


def test_check_passes_and_fails_on_known_inputs(scenario, pair, capsys):
    """1 % apart passes a 5 % gate and fails a 0.1 % gate; every line shows actual/tolerance."""
    c = compare(pair, scenario)
    loose = Gate("u1", "rel_l2", max=0.05, reason="loose")
    tight = Gate("u1", "rel_l2", max=0.001, reason="tight")
    results = check(c, (loose, tight))
    assert [r.passed for r in results] == [True, False]
    lines = gate_lines(results)
    actual = f"{c.value('u1', 'rel_l2'):.6g}"
    assert actual in lines[2] and "<= 0.05" in lines[2] and "PASS" in lines[2]
    assert "<= 0.001" in lines[3] and "FAIL" in lines[3]
    assert "1 FAILED" in lines[-1]


def test_default_gates_are_symmetric(scenario):
    """Without gates of its own a scenario gets the file defaults, symmetric metrics only.

    Fails if the defaults file is missing or gates an asymmetric metric (which would take
    one model's side).
    """
    own, source = gates_for(scenario)
    assert own == scenario.validate.gates and source == "scenario file"
    defaults, source = gates_for(scenario.replace("validate", gates=()))
    assert defaults and "default" in source
    assert all(g.metric in SYMMETRIC_METRICS for g in defaults)
    assert {g.channel for g in defaults} == set(COMPARED_CHANNELS)


def test_metric_table_csv(scenario, pair, tmp_path):
    """One row per channel and metric with unit and verdict; fails if the export drops rows."""
    c = compare(pair, scenario)
    results = check(c, scenario.validate.gates)
    path = write_metric_table(c, results, tmp_path / "metrics.csv")
    rows = list(csv.DictReader(path.open()))
    extremes = 5  # max-error time, both peaks and their times
    assert len(rows) == len(c.metrics) * (len(METRICS) + extremes)
    gated = [r for r in rows if r["verdict"]]
    assert {(r["channel"], r["metric"]) for r in gated} == {("u1", "rel_l2"), ("u2", "correlation")}
    assert (
        next(r for r in rows if r["metric"] == "max_error" and r["channel"] == "T1")["unit"] == "N"
    )
    with pytest.raises(HoistError):
        write_metric_table(c, results, tmp_path / "metrics.xlsx")


def test_validate_table_round_trip(scenario):
    """The extended [validate] keys survive to_toml and back; fails if a key is not parsed."""
    s = scenario.replace(
        "validate",
        galerkin=ComparedGalerkin(basis="enriched", modes=12),
        convergence_time_steps=(0.005, 0.002),
        convergence_paper_modes=(5, 10),
    )
    back = scenario_from_dict(tomllib.loads(s.to_toml()))
    assert back.validate == s.validate


def test_validate_table_rejects_bad_values():
    """Bad [validate] values name their key; fails if a typo is silently ignored."""
    data = tomllib.loads(load_scenario("paper-fig6").to_toml())
    for key, value in [
        ("galerkin", {"basis": "sines"}),
        ("convergence_paper_modes", [5, 0]),
        ("convergence_time_steps", [-1.0]),
        ("lowpas_hz", 3.0),
    ]:
        bad = {**data, "validate": {**data["validate"], key: value}}
        with pytest.raises(ScenarioError, match=key.rstrip("_")[:6]):
            scenario_from_dict(bad)


def test_gate_result_verdict():
    """The verdict text follows the bound."""
    g = Gate("u2", "peak_time_diff", max=0.5, reason="r")
    assert GateResult(g, 0.2).verdict == "PASS" and GateResult(g, 0.7).verdict == "FAIL"


def test_gate_pairs(scenario, pair, synthesize):
    """A gate names its comparison: the same u1 rel_l2 bound passes on the model pair and
    fails on a 10 % larger "paper-model" result; a pair that was not run is an error."""
    models = compare(pair, scenario)
    paper = compare(
        {"galerkin": pair["galerkin"], "lumped": synthesize(scenario, "galerkin", gain=1.1)},
        scenario,
    )
    gates = (
        Gate("u1", "rel_l2", max=0.05, reason="r", index=0),
        Gate("u1", "rel_l2", max=0.05, reason="r", pair="paper-model", index=1),
    )
    results = check({"models": models, "paper-model": paper}, gates)
    assert [r.passed for r in results] == [True, False]
    assert results[1].actual == pytest.approx(0.1, rel=1e-6)
    with pytest.raises(HoistError, match="paper-model"):
        check(models, gates)

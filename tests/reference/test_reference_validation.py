"""A reference as a side of the validation: pairs, default gates, tables, without a solver."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from hoist.core.errors import HoistError, ScenarioError
from hoist.core.provenance import RECORD, import_record, run_record
from hoist.core.results import TimeHistory
from hoist.core.scenario import Gate, load_scenario
from hoist.validate.metrics import rigid_body_part
from hoist.validate.outputs.terminal import terminal_lines
from hoist.validate.runner import validate_scenario


@pytest.fixture
def scenario():
    """The Fig. 6 case, 30 s of a 150 m lowering, the paper's formulation not run."""
    base = load_scenario("paper-fig6")
    return (
        base.replace("motion", travel=150.0)
        .replace("output", t_end=30.0)
        .replace("validate", convergence=False, paper_model=False, window_s=6.0, gates=())
    )


def _history(scenario, model, gain=1.0, channels=None):
    t = scenario.times()
    env = 1.0 - np.exp(-t / 4.0)
    u1 = gain * 0.02 * env * np.sin(2 * np.pi * 0.5 * t)
    u2 = gain * 0.03 * env * np.sin(2 * np.pi * 1.0 * t)
    rigid = rigid_body_part(scenario, t)
    ac = gain * 0.2 * env * np.sin(2 * np.pi * 0.75 * t)
    half = 0.5 * scenario.suspended_mass
    every = {
        "u1": u1,
        "u2": u2,
        "uc": 0.5 * (u1 + u2),
        "ac": rigid["ac"] + ac,
        "T1": rigid["T1"] - half * ac,
        "T2": rigid["T2"] - half * ac,
        "Ttop1": rigid["Ttop1"] - half * ac,
        "Ttop2": rigid["Ttop2"] - half * ac,
    }
    kept = {k: v for k, v in every.items() if channels is None or k in channels}
    meta = {"model": model, "wall_time_s": 1.0, RECORD: run_record(scenario)}
    if model == "reference":
        provenance = import_record(Path("run.res"), "0" * 64, {}, None)
        meta = {"model": model, "provenance": provenance}
        meta.update(name="Adams", source="run.res", uncertainty={}, notes=["a note"])
    return TimeHistory(t, kept, meta)


def test_reference_is_a_third_side_with_default_gates(scenario, tmp_path):
    from hoist.validate.outputs.exports import write_results

    runs = {m: _history(scenario, m, gain) for m, gain in (("galerkin", 1.0), ("lumped", 1.002))}
    ref = _history(scenario, "reference", gain=1.001, channels=("u1", "u2", "T1"))
    v = validate_scenario(scenario, histories=runs, reference=ref)
    assert list(v.comparisons) == ["models", "reference", "reference-lumped"]
    c = v.comparisons["reference"]
    assert (c.reference_model, c.other_model) == ("reference", "galerkin")
    assert set(c.metrics) == {"u1", "u2", "T1"}
    # normalised by the data: |g - r| / |r| with g = r / 1.001
    assert c.value("u1", "rel_l2") == pytest.approx(1 - 1 / 1.001, rel=1e-6)
    pairs = {r.gate.pair for r in v.gates}
    assert pairs == {"models", "reference", "reference-lumped"} and v.passed
    assert {u.gate.channel for u in v.unchecked} == {"uc", "ac", "T2", "Ttop1", "Ttop2"}
    text = "\n".join(terminal_lines(v))
    assert "pair reference: reference: reference (Adams); compared: galerkin" in text
    assert "not in the reference: uc, ac, T2, Ttop1, Ttop2" in text
    assert "reference: a note" in text and "Adams (run.res)" in text
    written = write_results(v, tmp_path)
    assert tmp_path / "reference.csv" in written
    rows = list(csv.DictReader((tmp_path / "metrics.csv").open()))
    missing = [r for r in rows if r["verdict"] == "not in the reference"]
    assert {(r["pair"], r["channel"]) for r in missing if not r["metric"]} == {
        (p, ch)
        for p in ("reference", "reference-lumped")
        for ch in ("uc", "ac", "T2", "Ttop1", "Ttop2")
    }
    assert any(r["pair"] == "reference" and r["verdict"] == "PASS" for r in rows)


def test_models_galerkin_reference_skips_the_chain(scenario):
    runs = {"galerkin": _history(scenario, "galerkin")}
    ref = _history(scenario, "reference", gain=1.5, channels=("u1", "u2"))
    gate = Gate("u1", "rel_l2", max=0.03, reason="test", index=0)
    v = validate_scenario(
        scenario.replace("validate", gates=(gate,)),
        histories=runs,
        reference=ref,
        models=("galerkin", "reference"),
    )
    assert v.main_pair == "reference" and "lumped" not in v.histories
    assert [u.why for u in v.unchecked if u.gate is gate] == ["pair not run"]
    assert not v.passed  # a 50 % larger reference fails the default russell gates
    assert {r.gate.pair for r in v.gates} == {"reference"}


@pytest.mark.parametrize(
    ("models", "message"),
    [
        (("galerkin", "adams"), "unknown side 'adams'"),
        (("reference",), "needs two sides to compare"),
        (("galerkin", "lumped"), '--reference is given: add "reference"'),
    ],
)
def test_bad_sides_are_refused(scenario, models, message):
    ref = _history(scenario, "reference", channels=("u1",))
    with pytest.raises(ScenarioError, match=message):
        validate_scenario(scenario, reference=ref, models=models)


def test_a_gate_on_a_channel_not_in_the_reference_is_refused_before_any_run(scenario):
    gate = Gate("T2", "rel_l2", max=0.1, pair="reference", reason="test", index=0)
    ref = _history(scenario, "reference", channels=("u1",))
    # no stored model results: a run would start if the gate were not refused first
    with pytest.raises(ScenarioError, match=r"gate\[0\].channel': T2 is not in the reference"):
        validate_scenario(scenario.replace("validate", gates=(gate,)), reference=ref)


def test_a_reference_short_of_the_window_is_refused(scenario):
    ref = _history(scenario, "reference", channels=("u1",))
    short = TimeHistory(ref.t[:500], {"u1": ref["u1"][:500]}, ref.meta)
    with pytest.raises(HoistError, match="reference result: covers 0 to 4.99 s, but the comp"):
        validate_scenario(scenario, reference=short)

"""The V&V 20 arithmetic: E, u_val, the verdict and the dominant term."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hoist.core.models import MODEL_INFO
from hoist.core.results import TimeHistory
from hoist.core.scenario import Gate, load_scenario, scenario_from_dict
from hoist.validate.convergence import Budget
from hoist.validate.gate import gates_for
from hoist.validate.metrics import compare, compare_pair
from hoist.validate.settings import compared_scenario
from hoist.validate.vv20 import (
    Vv20Statement,
    assess,
    input_steps,
    input_uncertainty,
    reference_statements,
    run_steps,
)


def test_worked_example_within_the_validation_uncertainty():
    """The illustration of the V&V 20 validation metric on novasolver.jp (ASME V&V 20
    validation metrics page): a simulated stress of 105 MPa against a measured 100 MPa,
    a measurement uncertainty of 8 MPa and a mesh dependency of 3 MPa. E = 5 MPa,
    u_val = sqrt(3^2 + 8^2) = 8.544 MPa: the 5 % difference lies within the noise of the
    validation, and the measurement dominates it."""
    s = Vv20Statement("stress", error=105.0 - 100.0, u_num=3.0, u_input=0.0, u_D=8.0)
    assert s.u_val == pytest.approx(np.sqrt(73.0))
    assert s.holds and s.dominant == "u_D"
    assert s.model_error_interval == pytest.approx((5.0 - 2 * 8.5440037, 5.0 + 2 * 8.5440037))
    assert "within the validation uncertainty" in s.verdict


def test_error_that_stands_out_of_the_noise():
    s = Vv20Statement("peak_u1", error=-0.020, u_num=0.003, u_input=0.004, u_D=0.0)
    assert s.u_val == pytest.approx(0.005)  # a 3-4-5 triangle
    assert not s.holds and s.dominant == "u_input"
    lo, hi = s.model_error_interval
    assert lo == pytest.approx(-0.030) and hi == pytest.approx(-0.010)  # excludes 0
    assert "stands out" in s.verdict
    assert s.as_dict()["holds"] is False


def test_a_term_not_estimated_counts_as_zero_and_is_named():
    """A missing u_num makes u_val smaller: the verdict can only get stricter."""
    s = Vv20Statement("u1", error=0.25, u_num=float("nan"), u_input=0.1, u_D=0.0)
    assert s.missing == ("u_num",) and s.u_val == pytest.approx(0.1)
    assert not s.holds and s.dominant == "u_input"
    assert "u_num not estimated, taken as 0" in s.verdict
    assert "no verdict" in Vv20Statement("u1", float("nan"), 0.1, 0.1, 0.0).verdict


def test_paired_inputs_cancel_when_the_reference_is_a_model():
    """Two models that respond alike to an input: the std of S - D is far below that of S."""
    rng = np.random.default_rng(1)
    ea = rng.normal(1.0, 0.03, 500)
    s, d = 0.1 / ea, 0.1 / ea * (1.0 + 0.001)  # a 0.1 % model difference
    assert input_uncertainty(s) == pytest.approx(np.std(s, ddof=1))
    assert input_uncertainty(s, d) == pytest.approx(0.001 * np.std(s, ddof=1), rel=1e-6)


# --- the statement of a validation -------------------------------------------------------


def short_case(t_end=3.0, **settings):
    """paper-fig6's start with an [uncertainty] of EA, mu and the mass."""
    data = load_scenario("paper-fig6").to_dict()
    data["output"]["t_end"] = t_end
    data["uncertainty"] = {
        "samples": 8,
        **settings,
        "input": [
            {"key": "rope.axial_stiffness", "distribution": "normal", "relative_std": 0.03},
            {"key": "rope.damping", "distribution": "uniform", "low": 0.005, "high": 0.015},
        ],
    }
    return compared_scenario(scenario_from_dict(data))


def test_input_steps_are_one_standard_deviation():
    s = short_case()
    (ea_name, ea), (mu_name, mu) = input_steps(s)
    assert ea_name == "rope.axial_stiffness" and mu_name == "rope.damping"
    # the normal is cut at 5 std, which leaves its std 7.5e-6 short of 3 %
    assert ea["rope.axial_stiffness"] == pytest.approx((4.894e8 * 1.03,) * 2, rel=1e-6)
    assert mu["rope.damping"] == pytest.approx(0.01 + 0.01 / np.sqrt(12))


@pytest.mark.exudyn
def test_inputs_cancel_when_both_models_see_them():
    """The Galerkin and the lumped model respond alike to EA and mu, so the paired u_input
    of their peak difference is a small fraction of the peak's own u_input (8 s: the
    peak is the first resonance, not the start-up transient, where the models differ;
    measured 2 %)."""
    s = short_case(t_end=8.0)
    per_model = {m: s for m in ("galerkin", "lumped")}
    histories = {m: MODEL_INFO[m].run(s) for m in per_model}
    comparison = compare(histories, s)
    steps = input_steps(s)
    study = assess(
        s, histories, comparison, gates_for(s)[0], None, run_steps(per_model, steps), steps
    )
    peak = next(x for x in study.statements if x.quantity == "peak_u1")
    assert peak.u_input < 0.1 * study.alone["peak_u1"]
    assert "largely cancel" in " ".join(study.notes)
    assert study.band["u1_u_input"].shape == study.band["t"].shape
    assert study.band["u1_u_input"][-1] > 0.0


@pytest.mark.exudyn
def test_validate_states_vv20_and_require_vv20_makes_it_a_gate(tmp_path, capsys):
    """hoist validate with --uncertainty prints the V&V 20 table and writes its JSON and
    JUnit entries; lenient gates pass, and [validate] require_vv20 turns the statement
    (which does not hold here: u_num is not estimated without the study) into a gate."""
    import json

    from hoist.cli import main

    base = load_scenario("paper-fig6")
    lenient = (Gate("u1", "rel_l2", max=0.5, reason="test: lenient", index=0),)
    short = base.replace("output", t_end=8.0).replace(
        "validate", gates=lenient, convergence=False, paper_model=False, window_s=3.0
    )
    inputs = tmp_path / "inputs.toml"
    inputs.write_text(
        '[uncertainty]\nsamples = 8\n[[uncertainty.input]]\nkey = "rope.damping"\n'
        'distribution = "uniform"\nlow = 0.005\nhigh = 0.015\n'
    )
    for required, code in ((False, 0), (True, 1)):
        scenario = tmp_path / f"short-{required}.toml"
        scenario.write_text(short.replace("validate", require_vv20=required).to_toml())
        out = tmp_path / f"out-{required}"
        argv = ["validate", str(scenario), "--uncertainty", str(inputs), "--out", str(out)]
        argv += ["--no-report", "--json", str(out / "s.json"), "--junit", str(out / "j.xml")]
        assert main(argv) == code
        printed = capsys.readouterr().out
        assert "V&V 20 (|E| <= 2 u_val" in printed and "| peak_u1 | m |" in printed
        found = json.loads((out / "s.json").read_text())["cases"][0]["vv20"]
        assert found["required"] is required and found["holds"] is False
        assert found["steps"] == ["rope.damping"]
        junit = (out / "j.xml").read_text()
        assert 'name="V&amp;V 20"' in junit
        assert ("<failure" in junit) is required


# --- against imported data: S the Galerkin run, D the data -------------------------------


def data_pair(sigma, data=None, t_end=3.0, budget=None):
    """short_case's Galerkin run against data (default: the run itself), the mapping's
    ``sigma`` in the data's meta; the input steps through the Galerkin model only."""
    s = short_case(t_end=t_end)
    run = MODEL_INFO["galerkin"].run(s)
    data = run if data is None else data
    data = TimeHistory(data.t, dict(data.channels), {"uncertainty": sigma})
    gates = (
        Gate("u1", "rel_l2", max=0.5, reason="test", pair="reference", index=0),
        Gate("u1", "russell_comprehensive", max=0.5, reason="test", pair="reference", index=1),
    )
    steps = input_steps(s)
    stepped = [h["galerkin"] for h in run_steps({"galerkin": s}, steps)]
    comparison = compare_pair(data, run, s, ("reference", "galerkin"))
    return s, run, stepped, reference_statements(s, data, comparison, gates, budget, stepped)


def by_quantity(statements):
    return {x.quantity: x for x in statements}


def test_data_uncertainty_from_the_mapping_sigma():
    """Data u1 = A sign(cos(2 pi t + 0.1)), a square wave of amplitude A: |data_u1| =
    A sqrt(N) on any grid of N points, so white noise of std sigma adds sqrt(N) sigma /
    (A sqrt(N)) = sigma / A to a relative L2; a peak's u_D is sigma itself."""
    a, sigma = 0.01, 2e-4
    t = np.arange(0.0, 3.0 + 1e-9, 0.001)
    template = MODEL_INFO["galerkin"].run(short_case())
    channels = {c: np.interp(t, template.t, template[c]) for c in template.channels}
    square = a * np.sign(np.cos(2 * np.pi * t + 0.1))
    channels |= {"u1": square, "u2": a * np.sin(2 * np.pi * t)}
    _, _, _, (statements, notes) = data_pair({"u1": sigma, "u2": sigma}, TimeHistory(t, channels))
    found = by_quantity(statements)
    assert {x.pair for x in statements} == {"reference"}
    assert found["u1 rel_l2"].u_D == pytest.approx(sigma / a, rel=1e-12)
    assert found["peak_u1"].u_D == sigma and found["peak_u2"].u_D == sigma
    assert found["peak_u1"].unit == "m"
    # no conversion of sigma for a Russell error: not estimated, and said
    assert found["u1 russell_comprehensive"].missing == ("u_num", "u_D")
    assert any("u_D of u1 russell_comprehensive not estimated" in n for n in notes)
    assert not any("taken as 0 for" in n for n in notes)


def test_input_uncertainty_through_the_simulation_alone():
    """Data equal to the nominal run: had the data moved with the inputs (the model pair),
    every change of S - D would cancel and u_input would be 0; the data do not move, so
    u_input is that of S alone, the root sum of squares of S's own changes."""
    s, run, stepped, (statements, notes) = data_pair({"u1": 1e-4, "u2": 1e-4})
    found = by_quantity(statements)
    span = run.t >= s.validate.t_start - 1e-9
    peak = np.abs(run["u1"][span]).max()
    alone = np.sqrt(sum((np.abs(h["u1"][span]).max() - peak) ** 2 for h in stepped))
    assert found["peak_u1"].error == 0.0 and found["u1 rel_l2"].error == 0.0
    assert found["peak_u1"].u_input == pytest.approx(alone, rel=1e-9)
    assert alone > 1e-3 * peak  # a real spread, not the paired 0
    assert found["u1 rel_l2"].u_input > 1e-3
    assert any("S alone" in n for n in notes)


def test_without_a_mapping_sigma_u_d_is_zero_and_said():
    _, _, _, (statements, notes) = data_pair({})
    assert all(x.u_D == 0.0 for x in statements if x.quantity != "u1 russell_comprehensive")
    assert "reference: u_D was taken as 0 for u1, u2" in " ".join(notes)


def test_the_joint_statement_takes_the_pairs_budget():
    """With the convergence study, the joint u1, u2 distance of the pair's budget is
    stated: u_num from the run's own terms only (modes), u_D the budget's data term."""
    budget = Budget(0.02, {"modes": 0.003, "data": 0.004}, (), "distance to the reference")
    _, _, _, (statements, notes) = data_pair({"u1": 1e-4, "u2": 1e-4}, budget=budget)
    found = by_quantity(statements)
    joint = found["u1+u2 rel_l2"]
    assert (joint.error, joint.u_num, joint.u_D) == (0.02, 0.003, 0.004)
    assert joint.u_input > 1e-3  # S moves, the data do not
    assert found["u1 rel_l2"].u_num == 0.003 and np.isnan(found["peak_u1"].u_num)
    assert not any("u_num of the galerkin run not estimated" in n for n in notes)


def test_validate_states_vv20_against_imported_data(tmp_path, capsys):
    """hoist validate --models galerkin,reference on the Adams example: only the data pair
    is stated (the chain is not run), each row names it in the table, the JSON and the
    JUnit, and a peak's u_D is the mapping's sigma (1 um)."""
    import json

    from hoist.cli import main

    example = Path(__file__).resolve().parents[2] / "docs" / "examples" / "adams"
    inputs = tmp_path / "inputs.toml"
    inputs.write_text(
        '[uncertainty]\nsamples = 8\n[[uncertainty.input]]\nkey = "rope.damping"\n'
        'distribution = "uniform"\nlow = 0.005\nhigh = 0.015\n'
    )
    out = tmp_path / "out"
    argv = ["validate", str(example / "short-shaft.toml"), "--models", "galerkin,reference"]
    argv += ["--reference", str(example / "adams-map.toml"), "--uncertainty", str(inputs)]
    argv += ["--out", str(out), "--no-report", "--json", str(out / "s.json")]
    assert main([*argv, "--junit", str(out / "j.xml")]) == 0
    assert "| reference | peak_u1 | m |" in capsys.readouterr().out
    found = json.loads((out / "s.json").read_text())["cases"][0]["vv20"]
    peaks = {s["quantity"]: s for s in found["statements"] if s["quantity"].startswith("peak")}
    assert {s["pair"] for s in found["statements"]} == {"reference"}
    assert peaks["peak_u1"]["u_D"] == 1e-6 and peaks["peak_u1"]["u_input"] > 0.0
    assert "| reference | peak_u2 | m |" in (out / "j.xml").read_text()

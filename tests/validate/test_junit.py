"""JUnit XML of validation cases, parsed back with xml.etree (not with the writer's library)."""

import dataclasses
import xml.etree.ElementTree as ET

import pytest

from hoist.validate.convergence import ConvergenceRow, ConvergenceStudy
from hoist.validate.outputs.junit import junit_text
from hoist.validate.runner import validate_scenario
from hoist.validate.suite import CaseOutcome, SuiteCase


def outcome(v, expect="pass", name="case", wall=12.5):
    """The CaseOutcome run_case gives for the validation ``v`` (None: a crashed run)."""
    case = SuiteCase(name, "case.toml", expect=expect, perturb=tuple(v.perturbations) if v else ())
    if v is None:
        return CaseOutcome(case, False, wall, "run failed: the lumped run diverged", error=True)
    return CaseOutcome(case, v.passed and not v.partial, wall, "", error=v.partial, validation=v)


def parse(outcomes):
    root = ET.fromstring(junit_text(outcomes, "suite test").encode("utf-8"))
    assert root.tag == "testsuites"
    return root


def counts(element):
    return {k: int(element.get(k)) for k in ("tests", "failures", "errors", "skipped")}


def kinds(testcase):
    return [child.tag for child in testcase if child.tag in ("failure", "error", "skipped")]


@pytest.fixture
def passing(scenario, pair):
    return validate_scenario(scenario, histories=pair)


@pytest.fixture
def failing(scenario, synthesize):
    """The lumped result 20 % too large: u1 rel_l2 fails, u2 correlation still holds."""
    pair = {
        "galerkin": synthesize(scenario, "galerkin"),
        "lumped": synthesize(scenario, "lumped", gain=1.2),
    }
    return validate_scenario(scenario, histories=pair)


def check_gate_table(suite, v, expect="pass"):
    """The gate testcases of ``suite`` are the gate table of ``v``, in order, with the verdicts."""
    gate_cases = suite.findall("testcase")[1 : 1 + len(v.gates)]
    assert [tc.get("name") for tc in gate_cases] == [
        f"{r.gate.channel} {r.gate.metric}" for r in v.gates
    ]
    assert {tc.get("classname") for tc in suite.iter("testcase")} == {suite.get("name")}
    for tc, r in zip(gate_cases, v.gates, strict=True):
        if r.passed or expect == "fail":
            assert kinds(tc) == [], (tc.get("name"), r.actual)
        else:
            (failure,) = tc.findall("failure")
            message = failure.get("message")
            # actual, tolerance and reason in the message a CI shows first
            assert f"{r.actual:.6g}" in message and r.gate.tolerance in message
            assert r.gate.reason in message


def test_passing_case_counts_match_the_gate_table(passing):
    """2 gates pass: run + 2 gates + criteria + convergence (skipped, not run); nothing
    failed."""
    root = parse([outcome(passing)])
    (suite,) = root.findall("testsuite")
    n = len(passing.gates)
    assert n == 2 and all(r.passed for r in passing.gates)
    assert counts(suite) == {"tests": n + 3, "failures": 0, "errors": 0, "skipped": 1}
    assert counts(root) == counts(suite)
    check_gate_table(suite, passing)
    run, *_, convergence = suite.findall("testcase")
    assert run.get("name") == "run" and float(run.get("time")) == pytest.approx(12.5)
    assert float(suite.get("time")) == pytest.approx(12.5)  # the case's wall time
    assert kinds(convergence) == ["skipped"]
    props = {p.get("name"): p.get("value") for p in suite.iter("property")}
    assert props == {
        "scenario": "case.toml",
        "expect": "pass",
        "verdict": "pass",
        "as_expected": "true",
    }


def test_failing_case_names_the_failed_gate(failing):
    """A 20 % amplitude error fails u1 rel_l2 only; the counts follow the gate table."""
    (suite,) = parse([outcome(failing)]).findall("testsuite")
    failed = [r for r in failing.gates if not r.passed]
    assert [(r.gate.channel, r.gate.metric) for r in failed] == [("u1", "rel_l2")]
    assert counts(suite)["failures"] == len(failed) == 1
    assert counts(suite)["errors"] == 0
    check_gate_table(suite, failing)


def test_crashed_case_is_an_error_with_the_message():
    """A case whose run crashed has one testcase, run, with an <error>: no gate was judged."""
    (suite,) = parse([outcome(None)]).findall("testsuite")
    assert counts(suite) == {"tests": 1, "failures": 0, "errors": 1, "skipped": 0}
    (error,) = suite.find("testcase").findall("error")
    assert error.get("message") == "run failed: the lumped run diverged"


def test_partial_result_is_an_error_and_its_gates_are_skipped(passing):
    """A run that stopped early: run is an error, every gate is skipped (it does not apply)."""
    lumped = dataclasses.replace(
        passing.histories["lumped"],
        meta={"model": "lumped", "partial": True, "stop_reason": "interrupted"},
    )
    partial = dataclasses.replace(passing, histories={**passing.histories, "lumped": lumped})
    (suite,) = parse([outcome(partial)]).findall("testsuite")
    n = len(partial.gates)
    assert counts(suite) == {"tests": n + 3, "failures": 0, "errors": 1, "skipped": n + 2}
    assert "interrupted" in suite.find("testcase/error").text


def study(errors_u1):
    """A convergence study whose u1 errors at three paper-basis levels are ``errors_u1``."""
    rows = [
        ConvergenceRow("galerkin-paper", n, {"u1": e, "u2": 0.01}, {"u1": 1.0, "u2": 1.0}, 0.1)
        for n, e in zip((5, 10, 20), errors_u1, strict=True)
    ]
    return ConvergenceStudy(rows, slack=0.005)


def test_convergence_violation_is_a_failure(passing):
    """u1 error growing from 0.02 to 0.04 under refinement fails the convergence testcase."""
    worse = dataclasses.replace(passing, convergence=study([0.05, 0.02, 0.04]))
    (suite,) = parse([outcome(worse)]).findall("testsuite")
    (convergence,) = [tc for tc in suite.findall("testcase") if tc.get("name") == "convergence"]
    (failure,) = convergence.findall("failure")
    assert failure.get("message").startswith("1 refinement made the agreement worse")
    assert "n = 10 -> sine basis n = 20): u1 rel_l2 rose from 0.02 to 0.04" in failure.text
    assert counts(suite)["failures"] == 1 and counts(suite)["skipped"] == 0

    better = dataclasses.replace(passing, convergence=study([0.05, 0.02, 0.01]))
    (suite,) = parse([outcome(better)]).findall("testsuite")
    assert counts(suite)["failures"] == 0 and counts(suite)["skipped"] == 0


def test_negative_control_that_fails_counts_as_passed(failing):
    """expect = "fail" and a gate failed: no failure anywhere, and the file says why."""
    (suite,) = parse([outcome(failing, expect="fail")]).findall("testsuite")
    n = len(failing.gates)
    assert counts(suite) == {"tests": n + 4, "failures": 0, "errors": 0, "skipped": 1}
    check_gate_table(suite, failing, expect="fail")
    u1 = suite.findall("testcase")[1]
    assert u1.find("system-out").text.startswith("FAIL as expected: u1 rel_l2")
    control = suite.findall("testcase")[-1]
    assert control.get("name") == "negative control" and kinds(control) == []
    assert "failed as expected" in control.find("system-out").text
    text = control.find("system-out").text
    assert "caught by 1 of 3 gates and checks: u1 rel_l2" in text  # 2 gates, the criteria


def test_negative_control_counts_the_convergence_check_among_the_checks(failing):
    """Caught by a gate and by the study: "2 of 4" (two gates, the rope criteria, the
    study; the tester saw "11 of 10": the study was counted among the catches but not
    among the checks)."""
    control = dataclasses.replace(failing, convergence=study([0.05, 0.02, 0.04]))
    (suite,) = parse([outcome(control, expect="fail")]).findall("testsuite")
    text = suite.findall("testcase")[-1].find("system-out").text
    assert "caught by 2 of 4 gates and checks: u1 rel_l2, convergence" in text


def test_negative_control_that_passes_is_a_failure(passing):
    """expect = "fail" but every gate held: the negative control testcase fails."""
    (suite,) = parse([outcome(passing, expect="fail")]).findall("testsuite")
    assert counts(suite)["failures"] == 1
    control = suite.findall("testcase")[-1]
    assert control.get("name") == "negative control" and kinds(control) == ["failure"]


def test_one_testsuite_per_case_and_totals(passing, failing):
    """Three cases, three testsuites; failures + errors == 0 only if all are as expected."""
    outcomes = [
        outcome(passing, name="a"),
        outcome(failing, name="b"),
        outcome(None, name="c"),
    ]
    root = parse(outcomes)
    assert [s.get("name") for s in root.findall("testsuite")] == ["a", "b", "c"]
    total = {k: sum(counts(s)[k] for s in root.findall("testsuite")) for k in counts(root)}
    assert counts(root) == total == {"tests": 5 + 5 + 1, "failures": 1, "errors": 1, "skipped": 2}
    fine = parse([outcome(passing, name="a"), outcome(failing, name="b", expect="fail")])
    assert counts(fine)["failures"] + counts(fine)["errors"] == 0


def test_violated_criterion_fails_its_own_testcase(passing):
    """Every gate holds but the ropes fall below criteria.min_tension: the criteria
    testcase fails with type "criteria" (not "tolerance") naming the key, and the case
    fails; without the criterion it passes with the numbers in its output."""
    from hoist.core.scenario import Criteria

    (suite,) = parse([outcome(passing)]).findall("testsuite")
    (tc,) = [t for t in suite.findall("testcase") if t.get("name") == "criteria"]
    assert kinds(tc) == [] and tc.find("system-out").text.startswith("PASS: criteria: none")
    assert "rope 1: dynamic factor" in tc.find("system-out").text
    strict = passing.scenario.replace(None, criteria=Criteria(min_tension=1e9))
    unsafe = dataclasses.replace(passing, scenario=strict)
    assert all(r.passed for r in unsafe.gates) and not unsafe.passed
    (suite,) = parse([outcome(unsafe)]).findall("testsuite")
    (tc,) = [t for t in suite.findall("testcase") if t.get("name") == "criteria"]
    (failure,) = tc.findall("failure")
    assert failure.get("type") == "criteria"
    assert "criteria.min_tension = 1e+09 N" in failure.get("message")
    assert counts(suite)["failures"] == 1
    props = {p.get("name"): p.get("value") for p in suite.iter("property")}
    assert props["verdict"] == "fail"


@pytest.mark.parametrize("required", [False, True])
def test_model_form_is_reported_and_gated_on_request(passing, required):
    """A converged difference larger than its uncertainty is a warning and an "error
    budget" testcase that only reports it, unless [validate] require_model_form makes it
    a gate: then the check fails and the testcase is a failure naming the difference.
    Fails if the term is silently dropped, or gates a scenario that did not ask."""
    from hoist.validate.convergence import Budget
    from hoist.validate.convergence.budget import ModelForm

    form = ModelForm(0.0016, 0.0001, "lumped-dx-exact and lumped-dt extrapolated against ...")
    budget = Budget(0.0064, {"dx": 0.0095, "galerkin h": 0.0001}, model_form=form)
    scenario = passing.scenario.replace("validate", require_model_form=required)
    v = dataclasses.replace(
        passing, scenario=scenario, convergence=ConvergenceStudy([], 0.005, budget=budget)
    )
    assert v.passed == (not required)
    assert any("LARGER than its uncertainty" in w for w in v.warnings())
    (suite,) = parse([outcome(v)]).findall("testsuite")
    (tc,) = [tc for tc in suite.findall("testcase") if tc.get("name") == "error budget"]
    if required:
        (failure,) = tc.findall("failure")
        assert failure.get("message").startswith("converged difference (model form) 0.16 %")
    else:
        assert kinds(tc) == [] and "reported, not gated" in tc.find("system-out").text

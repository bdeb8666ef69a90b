"""JUnit XML of validation cases, the file CI systems show as test results.

One ``<testsuite>`` per case (named after the case), holding these ``<testcase>``
elements, each with the case name as ``classname``:

``run``
    Carries the case's wall time (models, comparison, reports), s. An ``<error>`` when
    the check could not be made: a model run crashed or a result is partial.
``CHANNEL METRIC`` (one per gate, e.g. ``u1 rel_l2``)
    A ``<failure>`` with actual value, tolerance and the gate's reason when the gate
    fails; ``<system-out>`` gives the same line when it holds. ``<skipped>`` when a result
    is partial: a gate measured on a run that stopped early does not apply. A gate of
    another pair than "models" carries it in brackets, with the reference's name for
    the reference pairs (``u1 correlation [reference: Adams]``); a gate not evaluated
    (a channel not in the reference, a pair not run) is ``<skipped>`` saying why.
``criteria``
    The rope safety numbers of both models in ``<system-out>``; a ``<failure>`` of type
    "criteria" (not "tolerance": the ropes are unsafe, whether or not the models agree)
    naming each violated ``[criteria]`` entry; ``<skipped>`` when a result is partial.
``convergence``
    A ``<failure>`` listing the refinements that made the agreement worse by more than
    the slack; ``<skipped>`` when the study was not run.
``negative control`` (only for ``expect = "fail"``)
    Passes when the case failed as expected, with ``<system-out>`` naming what caught
    it, and fails when the check passed. The gates and the convergence check of such a
    case never carry a ``<failure>``: their failing is what the case expects, and their
    ``<system-out>`` says "FAIL as expected".

So the file has ``failures + errors == 0`` exactly when every case gave its expected
verdict, i.e. when ``hoist suite`` exits 0. Written with junitparser.
"""

from __future__ import annotations

from xml.dom import minidom

from junitparser import Error, Failure, JUnitXml, Skipped, TestCase, TestSuite

from hoist.core.scenario import REFERENCE, REFERENCE_PAIRS
from hoist.validate.convergence import ConvergenceStudy
from hoist.validate.gate import GateResult, metric_unit
from hoist.validate.suite import CaseOutcome


def gate_line(result: GateResult) -> str:
    """Actual value, tolerance and reason of one gate, e.g.
    ``u1 rel_l2 = 0.0112, tolerance <= 0.03: measured 0.8-1.2 %``."""
    g = result.gate
    unit = metric_unit(g.channel, g.metric)
    actual = f"{result.actual:.6g}" + ("" if unit == "-" else f" {unit}")
    return f"{g.channel} {g.metric} = {actual}, tolerance {g.tolerance}: {g.reason}"


def _testcase(outcome: CaseOutcome, name: str, time_s: float = 0.0) -> TestCase:
    return TestCase(name, classname=outcome.case.name, time=round(time_s, 3))


def _judged(outcome: CaseOutcome, tc: TestCase, ok: bool, message: str, detail: str) -> None:
    """Mark ``tc`` after one check: a failure when it failed in a case expected to pass;
    for a negative control, failing is the expected outcome and is only reported."""
    if outcome.case.expect == "fail":
        tc.system_out = f"{'FAIL as expected' if not ok else 'PASS'}: {detail}"
    elif ok:
        tc.system_out = f"PASS: {detail}"
    else:
        failure = Failure(message, type_="tolerance")
        failure.text = detail
        tc.result = [failure]


def _run_testcase(outcome: CaseOutcome) -> TestCase:
    tc = _testcase(outcome, "run", outcome.wall_time_s)
    v = outcome.validation
    if v is None:
        tc.result = [Error(outcome.summary, type_="run failed")]
        return tc
    if v.partial:
        stopped = [
            f"{model}: {h.meta.get('stop_reason', 'stopped early')} at {h.t[-1]:g} s"
            for model, h in v.histories.items()
            if h.partial
        ]
        error = Error("a result is partial (the run stopped early)", type_="partial")
        error.text = "; ".join(stopped)
        tc.result = [error]
        return tc
    walls = ", ".join(
        f"{model} {float(h.meta.get('wall_time_s', float('nan'))):.2f} s"
        for model, h in v.histories.items()
    )
    perturbed = f"; perturbed: {', '.join(v.perturbations)}" if v.perturbations else ""
    tc.system_out = f"run times: {walls}; gates from the {v.gate_source}{perturbed}"
    return tc


def _gate_name(outcome: CaseOutcome, gate) -> str:
    """``u1 rel_l2`` for pair "models", else with the pair (and the reference's name)."""
    name = f"{gate.channel} {gate.metric}"
    if gate.pair == "models":
        return name
    reference = outcome.validation.histories.get(REFERENCE)
    label = f": {reference.meta.get('name', REFERENCE)}" if gate.pair in REFERENCE_PAIRS else ""
    return f"{name} [{gate.pair}{label if reference is not None else ''}]"


def _unchecked_testcase(outcome: CaseOutcome, unchecked) -> TestCase:
    tc = _testcase(outcome, _gate_name(outcome, unchecked.gate))
    tc.result = [Skipped(f"{unchecked.why}: {unchecked.gate.reason}")]
    return tc


def _gate_testcase(outcome: CaseOutcome, result: GateResult) -> TestCase:
    g = result.gate
    tc = _testcase(outcome, _gate_name(outcome, g))
    line = gate_line(result)
    if outcome.validation.partial:
        tc.result = [Skipped(f"not judged, a result is partial: {line}")]
    else:
        _judged(outcome, tc, result.passed, line, line)
    return tc


def _convergence_testcase(outcome: CaseOutcome, study: ConvergenceStudy | None) -> TestCase:
    tc = _testcase(outcome, "convergence")
    if study is None:
        tc.result = [Skipped("convergence study not run")]
        return tc
    if outcome.validation.partial:
        tc.result = [Skipped("not judged, a result is partial")]
        return tc
    rows = "\n".join(
        f"{r.label}: rel_l2 u1 {r.rel_l2['u1']:.4g}, u2 {r.rel_l2['u2']:.4g} "
        f"({r.wall_time_s:.1f} s)"
        for r in study.rows
    )
    found = study.violations()
    summary = (
        f"{len(found)} refinement{'s' * (len(found) > 1)} made the agreement worse by more "
        f"than {study.slack:g}"
        if found
        else f"every refinement within {study.slack:g} of the coarser level"
    )
    detail = "\n".join([f"{summary} (against the other model's compared run):", *found, rows])
    _judged(outcome, tc, not found, summary, detail)
    return tc


def _budget_testcase(outcome: CaseOutcome, study: ConvergenceStudy) -> TestCase:
    """The error budget with its model-form term: judged with ``[validate]
    require_model_form``, else reported."""
    tc = _testcase(outcome, "error budget")
    budget = study.budget
    form = budget.model_form
    summary = form.sentence(budget.distance) if form is not None else "no model-form term"
    if outcome.validation.partial:
        tc.result = [Skipped("not judged, a result is partial")]
    elif outcome.validation.scenario.validate.require_model_form:
        _judged(outcome, tc, outcome.validation.model_form_passed, summary, budget.verdict())
    else:
        tc.system_out = (
            f"reported, not gated ([validate] require_model_form = false): {budget.verdict()}"
        )
    return tc


def _vv20_testcase(outcome: CaseOutcome) -> TestCase:
    """The V&V 20 statement: judged with ``[validate] require_vv20``, else reported."""
    from hoist.validate.vv20 import vv20_table

    v = outcome.validation
    tc = _testcase(outcome, "V&V 20")
    study = v.vv20
    failing = [s.verdict for s in study.failing]
    summary = (
        f"|E| <= 2 u_val for all {len(study.statements)} statements"
        if not failing
        else f"|E| > 2 u_val for {len(failing)} of {len(study.statements)} statements"
    )
    detail = "\n".join([summary, *failing, vv20_table(study), *study.notes])
    if v.partial:
        tc.result = [Skipped("not judged, a result is partial")]
    elif v.scenario.validate.require_vv20:
        _judged(outcome, tc, study.holds, summary, detail)
    else:
        tc.system_out = f"reported, not gated ([validate] require_vv20 = false): {detail}"
    return tc


def _criteria_testcase(outcome: CaseOutcome) -> TestCase:
    from hoist.core.criteria import limits_text, safety_lines

    tc = _testcase(outcome, "criteria")
    v = outcome.validation
    if v.partial:
        tc.result = [Skipped("not judged, a result is partial")]
        return tc
    numbers = [f"{m}: {line}" for m, found in v.criteria.items() for line in safety_lines(found)]
    given = f"criteria: {limits_text(v.scenario.criteria.limits)}"
    found = v.criteria_violations
    if not found or outcome.case.expect == "fail":
        verdict = "FAIL as expected" if found else "PASS"
        tc.system_out = "\n".join([f"{verdict}: {given}", *found, *numbers])
        return tc
    failure = Failure(f"rope criteria violated: {'; '.join(found)}", type_="criteria")
    failure.text = "\n".join([given, *found, *numbers])
    tc.result = [failure]
    return tc


def _negative_control_testcase(outcome: CaseOutcome) -> TestCase:
    tc = _testcase(outcome, "negative control")
    v = outcome.validation
    caught = [f"{r.gate.channel} {r.gate.metric}" for r in v.gates if not r.passed]
    # every gate, the rope criteria and (when run) the convergence study are checks,
    # whether or not they caught the perturbation
    checks = len(v.gates) + 1
    if v.convergence is not None:
        checks += 1
        if not v.convergence.converges:
            caught.append("convergence")
    if not v.criteria_passed:
        caught.append("criteria")
    perturbed = ", ".join(v.perturbations) or "no perturbation"
    if outcome.as_expected:
        tc.system_out = (
            f"failed as expected ({perturbed}): caught by {len(caught)} of "
            f"{checks} gates and checks: {', '.join(caught)}"
        )
    else:
        failure = Failure(
            "negative control passed: no gate caught the perturbation", type_="negative control"
        )
        failure.text = f"expected the check to fail with {perturbed}"
        tc.result = [failure]
    return tc


def case_testsuite(outcome: CaseOutcome) -> TestSuite:
    """The ``<testsuite>`` of one case (see the module docstring for its testcases)."""
    case = outcome.case
    suite = TestSuite(case.name)
    for key, value in (
        ("scenario", case.scenario),
        ("expect", case.expect),
        ("verdict", outcome.verdict),
        ("as_expected", str(outcome.as_expected).lower()),
    ):
        suite.add_property(key, value)
    for text in case.perturb:
        suite.add_property("perturb", text)
    testcases = [_run_testcase(outcome)]
    v = outcome.validation
    if v is not None:
        testcases += [_gate_testcase(outcome, r) for r in v.gates]
        testcases += [_unchecked_testcase(outcome, u) for u in v.unchecked]
        if REFERENCE in v.histories:
            meta = v.histories[REFERENCE].meta
            suite.add_property(
                "reference",
                f"{meta.get('name', REFERENCE)}: {meta.get('source', '?')} "
                f"(sha256 {meta.get('source_sha256', 'not recorded')})",
            )
        testcases.append(_criteria_testcase(outcome))
        testcases.append(_convergence_testcase(outcome, v.convergence))
        if v.convergence is not None and v.convergence.budget is not None:
            testcases.append(_budget_testcase(outcome, v.convergence))
        if v.vv20 is not None:
            testcases.append(_vv20_testcase(outcome))
        if case.expect == "fail" and not v.partial:
            testcases.append(_negative_control_testcase(outcome))
    for tc in testcases:
        suite.add_testcase(tc)
    return suite


def junit_document(outcomes: list[CaseOutcome], name: str) -> JUnitXml:
    """The ``<testsuites>`` element named ``name`` with one ``<testsuite>`` per case."""
    xml = JUnitXml(name)
    for outcome in outcomes:
        xml.add_testsuite(case_testsuite(outcome))
    xml.update_statistics()
    return xml


def junit_text(outcomes: list[CaseOutcome], name: str) -> str:
    """The JUnit XML of ``outcomes`` as indented text with an XML declaration."""
    flat = junit_document(outcomes, name).tostring()
    return minidom.parseString(flat).toprettyxml(indent="  ", encoding="utf-8").decode("utf-8")

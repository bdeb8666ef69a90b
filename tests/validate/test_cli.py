"""`hoist validate` and `hoist suite` through argparse, with stored synthetic results."""

import argparse

import pytest

from hoist.cli import suite as suite_command
from hoist.cli import validate as validate_command
from hoist.core.errors import HoistError, ScenarioError
from hoist.core.overrides import perturbed
from hoist.core.scenario import Criteria
from hoist.validate.suite import load_suite, suite_path


def run(argv):
    parser = argparse.ArgumentParser(prog="hoist")
    commands = parser.add_subparsers(dest="command", required=True)
    validate_command.register(commands)
    suite_command.register(commands)
    args = parser.parse_args(argv)
    return args.func(args)


@pytest.fixture
def files(scenario, synthesize, tmp_path):
    path = tmp_path / "case.toml"
    path.write_text(scenario.to_toml())
    synthesize(scenario, "galerkin").save(tmp_path / "g.csv")
    synthesize(scenario, "lumped", gain=1.01, ripple=0.05).save(tmp_path / "l.csv")
    synthesize(scenario, "lumped", gain=1.2).save(tmp_path / "bad.npz")
    return tmp_path


def test_validate_with_stored_results_passes(files, capsys):
    """Agreeing files exit 0 and print table, verdict lines and exports; fails on a wrong code."""
    code = run(
        [
            "validate",
            str(files / "case.toml"),
            "--galerkin",
            str(files / "g.csv"),
            "--lumped",
            str(files / "l.csv"),
            "--no-convergence",
            "--no-report",
            "--out",
            str(files / "out"),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    assert "russell_comprehensive" in out and "2 of 2 gates passed" in out and "PASS" in out
    assert {p.name for p in (files / "out").iterdir()} >= {
        "galerkin.csv",
        "lumped.csv",
        "metrics.csv",
        "scenario.toml",
    }


def test_validate_fails_on_disagreement(files, capsys):
    """A 20 % amplitude error exits 1 and names the failed gate; fails if the gate is ignored."""
    code = run(
        [
            "validate",
            str(files / "case.toml"),
            "--galerkin",
            str(files / "g.csv"),
            "--lumped",
            str(files / "bad.npz"),
            "--no-convergence",
            "--no-report",
            "--out",
            str(files / "out"),
        ]
    )
    out = capsys.readouterr().out
    assert code == 1 and "FAIL" in out and "1 FAILED" in out


def test_violated_criterion_fails_with_its_own_reason(files, scenario, capsys):
    """Agreeing models, but the ropes fall below criteria.min_tension: exit 1, every gate
    passed, and a FAIL line of its own naming the criterion; fails if a criterion is not
    part of the verdict or is reported as a disagreement."""
    strict = files / "strict.toml"
    strict.write_text(scenario.replace(None, criteria=Criteria(min_tension=4e5)).to_toml())
    code = run(
        [
            "validate",
            str(strict),
            "--galerkin",
            str(files / "g.csv"),
            "--lumped",
            str(files / "l.csv"),
            "--no-convergence",
            "--no-report",
            "--out",
            str(files / "out"),
        ]
    )
    captured = capsys.readouterr()
    assert code == 1 and "2 of 2 gates passed" in captured.out
    assert "criteria FAIL" in captured.out
    (line,) = [ln for ln in captured.err.splitlines() if ln.startswith("FAIL: rope criteria")]
    assert "criteria.min_tension = 400000 N" in line and "galerkin: rope 1" in line


def test_validate_exports_tsv(files):
    """--format tsv writes tab-separated tables that TimeHistory reads back unchanged."""
    from hoist.core.results import TimeHistory

    run(
        [
            "validate",
            str(files / "case.toml"),
            "--galerkin",
            str(files / "g.csv"),
            "--lumped",
            str(files / "l.csv"),
            "--no-convergence",
            "--no-report",
            "--format",
            "tsv",
            "--out",
            str(files / "tsv"),
        ]
    )
    back = TimeHistory.load(files / "tsv" / "lumped.tsv")
    original = TimeHistory.load(files / "l.csv")
    assert back.t.size == original.t.size and abs(back["u1"] - original["u1"]).max() < 1e-9
    assert "\t" in (files / "tsv" / "metrics.tsv").read_text().splitlines()[0]


def test_validate_bad_input_raises(files):
    """Bad input raises HoistError (the main CLI turns it into exit code 2)."""
    with pytest.raises(HoistError, match="not found"):
        run(
            [
                "validate",
                str(files / "case.toml"),
                "--galerkin",
                str(files / "none.csv"),
                "--lumped",
                str(files / "l.csv"),
                "--no-convergence",
            ]
        )
    with pytest.raises(ScenarioError, match="neither a file nor a preset"):
        run(["validate", "no-such-scenario"])


def test_perturb_changes_one_model_only(scenario):
    """`lumped:rope.axial_stiffness=...` changes the lumped scenario only; bad syntax is refused."""
    both = perturbed(scenario, ["lumped:rope.axial_stiffness=[5e8, 5e8]"])
    assert both["lumped"].rope.axial_stiffness == (5e8, 5e8)
    assert both["galerkin"] is scenario
    for bad in [
        "rope.axial_stiffness=1",
        "lumped:rope.stiff=1",
        "lumped:rope.density=[",
        "lumped:rope.density=-1",
    ]:
        with pytest.raises(ScenarioError):
            perturbed(scenario, [bad])


def test_shipped_suites_load():
    """Both tiers parse and name existing scenarios; fails if a suite file is broken."""
    for tier in ("ci", "full"):
        suite = load_suite(suite_path(tier))
        assert suite.cases
    assert any(c.expect == "fail" for c in load_suite(suite_path("ci")).cases)


def test_suite_rejects_bad_cases(tmp_path):
    """A misspelt key or perturbation is an input error at load time.

    Fails if a broken negative control could run and "fail as expected" for the wrong reason.
    """
    path = tmp_path / "s.toml"
    path.write_text('[[case]]\nname = "a"\nscenario = "paper-fig6"\nexpected = "fail"\n')
    with pytest.raises(ScenarioError, match="expected"):
        load_suite(path)
    path.write_text(
        '[[case]]\nname = "a"\nscenario = "paper-fig6"\nexpect = "fail"\n'
        'perturb = ["lumped:rope.axial_stifness=[5e8, 5e8]"]\n'
    )
    with pytest.raises(ScenarioError, match="axial_stifness"):
        load_suite(path)


@pytest.mark.exudyn
def test_real_models_short_run_and_wrong_stiffness(tmp_path, capsys):
    """The two real models agree on a 6 s start of the CI shaft and a 10 % EA error fails.

    Fails if either solver changed its physics or the gates stopped catching a wrong EA.
    """
    from hoist.core.scenario import load_scenario
    from hoist.validate.runner import validate_scenario
    from hoist.validate.settings import compared_scenario

    base = load_scenario(str(suite_path("ci").parent / "ci-short-lowering.toml"))
    short = compared_scenario(base.replace("output", t_end=6.0)).replace(
        "validate", convergence=False, window_s=3.0
    )
    good = validate_scenario(short)
    assert good.comparison.value("u1", "rel_l2") < 0.05, good.comparison.value("u1", "rel_l2")
    bad = validate_scenario(
        short,
        histories={"galerkin": good.histories["galerkin"]},
        perturb=["lumped:rope.axial_stiffness=[5.3834e8, 5.3834e8]"],
    )
    assert not bad.passed


@pytest.mark.exudyn
def test_suite_command_on_a_short_case(tmp_path, capsys):
    """A two-case suite (agreeing case, negative control) exits 0 and writes its summary.

    Fails if expected failures are not honoured or the summary CSV is not written.
    """
    from hoist.core.scenario import load_scenario

    base = load_scenario(str(suite_path("ci").parent / "ci-short-lowering.toml"))
    # 20 s: in the first 16 s the 1 m chain is 3 % from the step-converged Galerkin model,
    # past the case's 3 % gate (the full 29 s case: 1.2 %)
    short = base.replace("output", t_end=20.0).replace("validate", convergence=False, window_s=4.0)
    (tmp_path / "short.toml").write_text(short.to_toml())
    (tmp_path / "suite.toml").write_text(
        '[[case]]\nname = "ok"\nscenario = "short.toml"\n\n'
        '[[case]]\nname = "wrong"\nscenario = "short.toml"\nexpect = "fail"\n'
        'perturb = ["lumped:rope.axial_stiffness=[7e8, 7e8]"]\n'
    )
    code = run(
        [
            "suite",
            "--file",
            str(tmp_path / "suite.toml"),
            "--out",
            str(tmp_path / "r"),
            "--no-report",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0, out
    assert "2 of 2 cases as expected" in out
    assert (tmp_path / "r" / "suite-suite.csv").read_text().count("\n") == 3

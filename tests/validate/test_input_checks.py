"""Input checks of `hoist validate` and `hoist suite`: stored results, perturbations,
suite files, crashed cases and [validate] values. No solver runs."""

import argparse
import re

import pytest
import tomli_w

from hoist.cli import suite as suite_command
from hoist.cli import validate as validate_command
from hoist.core.errors import HoistError, ScenarioError, SimulationError
from hoist.core.provenance import run_record
from hoist.core.results import TimeHistory
from hoist.core.scenario import ComparedLumped, load_scenario
from hoist.core.schema import reader
from hoist.validate.runner import validate_scenario
from hoist.validate.settings import check_settings, compared_scenario
from hoist.validate.suite import SuiteCase, load_suite, run_case


def run(argv):
    parser = argparse.ArgumentParser(prog="hoist")
    commands = parser.add_subparsers(dest="command", required=True)
    validate_command.register(commands)
    suite_command.register(commands)
    args = parser.parse_args(argv)
    return args.func(args)


def validate_files(folder, galerkin, lumped, *extra):
    return run(
        [
            "validate",
            str(folder / "case.toml"),
            "--galerkin",
            str(galerkin),
            "--lumped",
            str(lumped),
            "--no-convergence",
            "--no-report",
            "--out",
            str(folder / "out"),
            *extra,
        ]
    )


@pytest.fixture
def stored(scenario, synthesize, tmp_path):
    """The scenario file and agreeing stored results that name their model and scenario."""
    (tmp_path / "case.toml").write_text(scenario.to_toml())
    for model, gain in (("galerkin", 1.0), ("lumped", 1.01)):
        h = synthesize(scenario, model, gain=gain)
        h.meta["scenario"] = scenario.name
        h.save(tmp_path / f"{model}.csv")
    return tmp_path


def cut(history, keep, **meta):
    return TimeHistory(
        t=history.t[keep],
        channels={k: v[keep] for k, v in history.channels.items()},
        meta={**history.meta, **meta},
    )


def test_stored_results_that_fit_pass(stored, capsys):
    """Matching files, one ending a single output interval early, still pass.

    Fails if the new checks refuse good files (or the one-dt allowance is lost)."""
    lumped = TimeHistory.load(stored / "lumped.csv")
    cut(lumped, slice(0, -1)).save(stored / "short1.csv")
    assert validate_files(stored, stored / "galerkin.csv", stored / "short1.csv") == 0
    assert "PASS" in capsys.readouterr().out


def test_swapped_or_identical_stored_files_are_refused(stored):
    """Swapped --galerkin/--lumped files and one file for both raise HoistError naming it.

    Fails if such a comparison can PASS again (a result always agrees with itself)."""
    g, lump = stored / "galerkin.csv", stored / "lumped.csv"
    with pytest.raises(HoistError, match=r"galerkin result '.*lumped\.csv'.*lumped result"):
        validate_files(stored, lump, g)
    with pytest.raises(HoistError, match="both name"):
        validate_files(stored, g, g)
    with pytest.raises(HoistError, match="both name"):
        validate_files(stored, g, stored / "." / "galerkin.csv")


def test_stored_result_of_other_scenario_short_or_partial_is_refused(stored):
    """A file whose run had another conveyance mass, one not covering t_start..t_end, or
    a partial run raises.

    Fails if such a file is compared (on the overlap only) without a word."""
    lumped = TimeHistory.load(stored / "lumped.csv")
    g = stored / "galerkin.csv"
    other = load_scenario(stored / "case.toml").replace("conveyance", mass=67000.0)
    cut(lumped, slice(None), run_scenario=run_record(other)).save(stored / "other.csv")
    with pytest.raises(HoistError, match=r"other\.csv'.*conveyance\.mass = 67000\.0.*66500"):
        validate_files(stored, g, stored / "other.csv")
    cut(lumped, lumped.t <= 30.0).save(stored / "short.csv")
    with pytest.raises(HoistError, match=r"short\.csv'.*covers 0 to 30 s.*1 to 60 s"):
        validate_files(stored, g, stored / "short.csv")
    cut(lumped, lumped.t >= 5.0).save(stored / "late.csv")
    with pytest.raises(HoistError, match=r"late\.csv'.*covers 5 to 60 s"):
        validate_files(stored, g, stored / "late.csv")
    cut(lumped, slice(None), partial=True, stop_reason="interrupted").save(stored / "part.npz")
    with pytest.raises(HoistError, match=r"part\.npz'.*partial \(interrupted\)"):
        validate_files(stored, g, stored / "part.npz")


def test_stored_result_of_an_edited_table_file_is_refused(scenario, synthesize, tmp_path):
    """A drive log or excitation table edited under the same name: the stored results
    ran on the old content, so they are refused (and named), not trusted by the path.

    Fails if the record compares a table file by its path alone."""
    table = tmp_path / "e2.csv"
    table.write_text("t,e\n0,0\n30,0.01\n60,0\n")
    sine = scenario.excitation[1]
    wobble = type(sine)(kind="table", file=table.resolve())
    case = scenario.replace(excitation=(scenario.excitation[0], wobble))
    (tmp_path / "case.toml").write_text(case.to_toml())
    for model, gain in (("galerkin", 1.0), ("lumped", 1.01)):
        synthesize(case, model, gain=gain).save(tmp_path / f"{model}.csv")
    g, lump = tmp_path / "galerkin.csv", tmp_path / "lumped.csv"
    table.write_text("t,e\n0,0\n30,0.02\n60,0\n")
    with pytest.raises(
        HoistError, match=r"galerkin.*excitation\[1\]\.file_sha256 = '[0-9a-f]{64}'"
    ):
        validate_files(tmp_path, g, lump)
    assert validate_files(tmp_path, g, lump, "--allow-different", "excitation") == 0


def test_perturbing_a_stored_model_is_refused(stored):
    """--perturb of a model whose result is a stored file raises instead of being ignored.

    Fails if a negative control against stored files silently checks the unperturbed case."""
    with pytest.raises(ScenarioError, match=r"--perturb.*stored file.*lumped\.csv"):
        validate_files(
            stored,
            stored / "galerkin.csv",
            stored / "lumped.csv",
            "--perturb",
            "lumped:rope.axial_stiffness=[5e8, 5e8]",
        )


@pytest.mark.parametrize("expect", ["pass", "fail"])
def test_crashed_case_is_an_error_never_as_expected(monkeypatch, tmp_path, expect):
    """A SimulationError gives verdict "error", unexpected even for a negative control.

    Fails if a solver crash again satisfies expect = "fail"."""

    def crash(*args, **kwargs):
        raise SimulationError("lumped model (exudyn): diverged at t = 3 s")

    monkeypatch.setattr("hoist.validate.runner.validate_scenario", crash)
    outcome = run_case(SuiteCase("c", "paper-fig6", expect=expect), tmp_path, report=False)
    assert outcome.verdict == "error" and not outcome.as_expected
    assert "diverged" in outcome.summary


def test_suite_command_exits_1_on_a_crashed_negative_control(monkeypatch, tmp_path, capsys):
    """`hoist suite` prints ERROR, writes "error" to the summary and exits 1.

    Fails if a crash counts as the expected failure of a negative control."""

    def crash(*args, **kwargs):
        raise SimulationError("diverged")

    monkeypatch.setattr("hoist.validate.runner.validate_scenario", crash)
    (tmp_path / "s.toml").write_text(
        '[[case]]\nname = "neg"\nscenario = "paper-fig6"\nexpect = "fail"\n'
        'perturb = ["lumped:rope.axial_stiffness=[5e8, 5e8]"]\n'
    )
    code = run(["suite", "--file", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o")])
    assert code == 1
    assert "ERROR (expected fail) UNEXPECTED" in capsys.readouterr().out
    assert ",error,0," in (tmp_path / "o" / "suite-s.csv").read_text()


def test_a_case_whose_outputs_cannot_be_written_is_an_error_and_the_suite_goes_on(
    monkeypatch, tmp_path, capsys
):
    """A full disk or a plotting failure while one case writes its results: that case is
    an error (never its expected verdict) and the next case still runs.

    Fails if the exception ends the suite without a summary."""
    ran = []

    def validated(scenario, **kwargs):
        ran.append(scenario.name)
        return object()

    def full_disk(validation, folder):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("hoist.validate.runner.validate_scenario", validated)
    monkeypatch.setattr("hoist.validate.outputs.exports.write_results", full_disk)
    (tmp_path / "s.toml").write_text(
        '[[case]]\nname = "a"\nscenario = "paper-fig6"\n'
        '[[case]]\nname = "b"\nscenario = "paper-fig7"\n'
    )
    code = run(["suite", "--file", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o")])
    assert code == 1 and len(ran) == 2
    err = capsys.readouterr().err
    assert "case a: writing its results failed (" in err and "No space left" in err
    summary = (tmp_path / "o" / "suite-s.csv").read_text()
    assert summary.count(",error,") == 2


@pytest.mark.parametrize(
    "line, key",
    [
        ("name = 3", "case[0].name"),
        ("scenario = 3", "case[0].scenario"),
        ("expect = 1", "case[0].expect"),
        ('convergence = "no"', "case[0].convergence"),
        ("perturb = [1]", "case[0].perturb"),
        ('perturb = "lumped:rope.density=8.5"', "case[0].perturb"),
    ],
)
def test_suite_values_are_type_checked(tmp_path, line, key):
    """Wrong types in a [[case]] raise ScenarioError naming the key.

    Fails if they give TypeError/AttributeError, are split into characters or read as true."""
    fields = {"name": '"a"', "scenario": '"paper-fig6"'}
    name = line.split(" = ")[0]
    fields[name] = line.split(" = ", 1)[1]
    text = "[[case]]\n" + "".join(f"{k} = {v}\n" for k, v in fields.items())
    (tmp_path / "s.toml").write_text(text)
    with pytest.raises(ScenarioError, match=re.escape(key)):
        load_suite(tmp_path / "s.toml")


def test_suite_case_must_be_tables(tmp_path):
    """`case = 3` or a list of non-tables raises ScenarioError, not TypeError."""
    for text in ("case = 3\n", "case = [1]\n"):
        (tmp_path / "s.toml").write_text(text)
        with pytest.raises(ScenarioError, match="suite.case"):
            load_suite(tmp_path / "s.toml")


@pytest.mark.parametrize(
    "changes, key",
    [
        ({"t_start": 60.0}, "validate.t_start"),
        ({"t_start": 75.0}, "validate.t_start"),
        ({"lowpass_hz": 50.0}, "validate.lowpass_hz"),
        ({"convergence_time_steps": [0.003]}, "validate.convergence_time_steps"),
        ({"convergence_time_steps": [0.02]}, "validate.convergence_time_steps"),
        ({"convergence_galerkin_time_steps": [0.003]}, "validate.convergence_galerkin_time_steps"),
        ({"galerkin": {"time_step": 0.003}}, "validate.galerkin.time_step"),
        ({"lumped": {"segment_length": 0.3}}, "validate.lumped.segment_length"),
        ({"lumped": {"time_step": 0.003}}, "validate.lumped.time_step"),
    ],
)
def test_validate_values_refused_before_any_run(stored, monkeypatch, changes, key):
    """[validate] values no run could use are refused by the CLI, a suite and the API
    before a model runs, naming the validate.* key.

    The fixture has t_end = 60 s, output.dt = 0.01 s and a 1 m initial rope length. Fails
    if they are found only after both models ran (or under a lumped.* key)."""

    def no_run(*args, **kwargs):
        raise AssertionError("a model ran before the bad value was refused")

    monkeypatch.setattr("hoist.core.models.Model.run", no_run)
    scenario = load_scenario(stored / "case.toml")
    data = scenario.to_dict()
    data["validate"].update(changes)
    (stored / "bad.toml").write_text(tomli_w.dumps(data))
    match = re.escape(f"'{key}'")
    with pytest.raises(ScenarioError, match=match):
        run(["validate", str(stored / "bad.toml"), "--no-report", "--out", str(stored / "o")])
    (stored / "s.toml").write_text('[[case]]\nname = "a"\nscenario = "bad.toml"\n')
    with pytest.raises(ScenarioError, match=match):
        load_suite(stored / "s.toml")
    with pytest.raises(ScenarioError, match=match):
        validate_scenario(load_scenario(stored / "bad.toml"))


def test_gate_on_the_paper_model_needs_it_run(stored, monkeypatch):
    """A gate with pair = "paper-model" while validate.paper_model is false is refused
    before any run, naming the gate's pair key. Fails if it is found only after both
    models ran (a KeyError or a wrong gate)."""

    def no_run(*args, **kwargs):
        raise AssertionError("a model ran before the bad value was refused")

    monkeypatch.setattr("hoist.core.models.Model.run", no_run)
    data = load_scenario(stored / "case.toml").to_dict()
    data["validate"]["paper_model"] = False
    data["validate"]["gate"] = [
        {"pair": "paper-model", "channel": "u1", "metric": "rel_l2", "max": 0.2, "reason": "t"}
    ]
    (stored / "bad.toml").write_text(tomli_w.dumps(data))
    with pytest.raises(ScenarioError, match=r"gate.*pair"):
        validate_scenario(load_scenario(stored / "bad.toml"))


def test_validate_values_that_fit_are_accepted(scenario):
    """Dividing steps and lengths, a cut-off below Nyquist and a late t_start pass the check,
    and a plain model scenario shorter than its t_start can still be built.

    Fails if the checks overshoot or move into Scenario and break short model runs."""
    fits = scenario.replace(
        "validate",
        t_start=59.98,
        lowpass_hz=49.0,
        convergence_time_steps=(0.01, 0.005, 0.002),
        convergence_segment_lengths=(1.0, 0.5),
    ).replace("validate", lumped=ComparedLumped(segment_length=0.5, time_step=0.001))
    check_settings(fits)
    assert compared_scenario(fits).lumped.segment_length == 0.5
    assert fits.replace("output", t_end=0.5, dt=0.001).t_end == 0.5


def test_compared_by_default_is_the_converged_galerkin(stored):
    """A scenario without [validate.galerkin] is compared with the enriched basis, n = 10,
    material damping, whatever its [galerkin] says (here the paper's settings)."""
    data = load_scenario(stored / "case.toml").to_dict()
    data["galerkin"] = {"modes": 4, "basis": "paper", "damping_model": "paper"}
    data["validate"].pop("galerkin", None)
    (stored / "plain.toml").write_text(tomli_w.dumps(data))
    g = compared_scenario(load_scenario(stored / "plain.toml")).galerkin
    assert (g.basis, g.modes, g.damping_model) == ("enriched", 10, "material")


def test_compared_settings_change_only_the_keys_given(stored):
    """[validate.galerkin] modes = 20 changes the modes and leaves the converged basis and
    damping; [validate.lumped] time_step changes the step and keeps [lumped]'s dx. Fails if
    a key left out takes the settings class's own default (the paper's sine basis)."""
    data = load_scenario(stored / "case.toml").to_dict()
    data["galerkin"] = {"modes": 4, "basis": "paper", "damping_model": "paper"}
    data["validate"]["galerkin"] = {"modes": 20}
    data["validate"]["lumped"] = {"time_step": 0.001}
    (stored / "some.toml").write_text(tomli_w.dumps(data))
    compared = compared_scenario(load_scenario(stored / "some.toml"))
    g, lump = compared.galerkin, compared.lumped
    assert (g.basis, g.modes, g.damping_model) == ("enriched", 20, "material")
    assert (lump.segment_length, lump.time_step) == (1.0, 0.001)


def test_old_compared_keys_still_read_with_a_note(stored, capsys, monkeypatch):
    """The old [validate] galerkin_* and lumped_* keys give the same compared scenario as
    the tables that replaced them, each named once on standard error; an old placeholder
    (0: keep [lumped]'s) is read as left out, and both spellings at once are refused."""
    data = load_scenario(stored / "case.toml").to_dict()
    data["validate"].pop("galerkin", None)
    data["validate"].pop("lumped", None)
    renamed = {"galerkin_modes": 20, "lumped_time_step": 0.001, "lumped_segment_length": 0.0}
    old = {**data, "validate": {**data["validate"], **renamed}}
    tables = {"galerkin": {"modes": 20}, "lumped": {"time_step": 0.001}}
    new = {**data, "validate": {**data["validate"], **tables}}
    (stored / "old.toml").write_text(tomli_w.dumps(old))
    (stored / "new.toml").write_text(tomli_w.dumps(new))
    monkeypatch.setattr(reader, "_NOTED", set())
    capsys.readouterr()
    from_old = load_scenario(stored / "old.toml")
    notes = capsys.readouterr().err
    assert compared_scenario(from_old) == compared_scenario(load_scenario(stored / "new.toml"))
    for key in ("galerkin_modes", "lumped_time_step", "lumped_segment_length"):
        assert notes.count(f"validate.{key} is the old spelling of") == 1
    both = {**new, "validate": {**new["validate"], "galerkin_modes": 12}}
    (stored / "both.toml").write_text(tomli_w.dumps(both))
    with pytest.raises(ScenarioError, match=r"validate\.galerkin_modes.*also given"):
        load_scenario(stored / "both.toml")

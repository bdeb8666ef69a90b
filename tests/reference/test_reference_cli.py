"""hoist import and hoist validate --reference: the worked example, bad input, a suite case."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from hoist.cli import main
from hoist.core.results import TimeHistory

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "adams"


@pytest.fixture
def example(tmp_path):
    """A copy of docs/examples/adams, so that nothing is written into the repository."""
    folder = tmp_path / "adams"
    shutil.copytree(EXAMPLE, folder)
    return folder


def test_import_writes_the_project_format_with_provenance(example, tmp_path, capsys):
    out = tmp_path / "adams.csv"
    code = main(
        [
            "import",
            str(example / "adams-map.toml"),
            "--out",
            str(out),
            "--scenario",
            str(example / "short-shaft.toml"),
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "Adams: adams.res (adams-res, sha256" in printed and "100 rows dropped" in printed
    history = TimeHistory.load(out)
    assert list(history.channels) == ["u1", "u2", "ac", "T1", "T2"]
    meta = json.loads((tmp_path / "adams.csv.json").read_text())
    record = meta["provenance"]
    assert record["mapping"]["reference"]["file"] == "adams.res"
    assert record["source_file"] == str((example / "adams.res").resolve())
    assert record["scenario"]["motion"]["travel"] == 192.0  # the scenario it was made for
    assert meta["units"]["u1"] == "mm" and meta["rows_dropped"] == 100


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--out", "x.xlsx"], "--out 'x.xlsx': must end in .csv, .tsv or .npz"),
        (["--out", "rig.csv"], "--out 'rig.csv': would overwrite an input of this run"),
        (["--out", "x.csv"], "key 'reference.channel[0].baseline': \"quasi-static\" needs"),
    ],
)
def test_import_bad_input_is_one_line_exit_2(example, monkeypatch, capsys, args, message):
    monkeypatch.chdir(example)
    (example / "rig.csv").write_text("t,y\n0,0\n1,0\n")
    mapping = (example / "adams-map.toml").read_text()
    if "rig.csv" in args:
        mapping = mapping.replace('file = "adams.res"', 'file = "rig.csv"')
        (example / "adams-map.toml").write_text(mapping)
    assert main(["import", "adams-map.toml", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err


@pytest.mark.exudyn
def test_worked_example_validates_against_the_reference(example, tmp_path, capsys):
    """The how-to page's example (docs/howto/reference.md): the reference pair passes the
    default gates."""
    out = tmp_path / "report"
    code = main(
        [
            "validate",
            str(example / "short-shaft.toml"),
            "--reference",
            str(example / "adams-map.toml"),
            "--out",
            str(out),
            "--no-report",
            "--json",
            str(tmp_path / "s.json"),
            "--junit",
            str(tmp_path / "j.xml"),
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "pair reference: reference: reference (Adams); compared: galerkin" in printed
    case = json.loads((tmp_path / "s.json").read_text())["cases"][0]
    assert set(case["pairs"]) == {"models", "paper-model", "reference", "reference-lumped"}
    table = case["pairs"]["reference"]["metrics"]
    # the chain in Adams' layout against the converged Galerkin model: as close as the
    # models pair itself (1 % relative L2 of u1 on this shaft)
    models = case["pairs"]["models"]["metrics"]
    for ch in ("u1", "u2"):
        assert table[ch]["rel_l2"]["value"] == pytest.approx(
            models[ch]["rel_l2"]["value"], rel=0.05
        )
    chain = case["pairs"]["reference-lumped"]["metrics"]
    assert chain["u1"]["rel_l2"]["value"] < 1e-3  # only the quasi-static baseline differs
    assert case["pairs"]["reference"]["not_in_reference"] == ["uc", "Ttop1", "Ttop2"]
    assert "[reference: Adams]" in (tmp_path / "j.xml").read_text()
    assert (out / "reference.csv").is_file()


@pytest.mark.exudyn
def test_models_galerkin_reference_runs_no_chain(example, tmp_path, capsys):
    code = main(
        [
            "validate",
            str(example / "short-shaft.toml"),
            "--reference",
            str(example / "adams-map.toml"),
            "--models",
            "galerkin,reference",
            "--out",
            str(tmp_path / "r"),
            "--no-report",
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "lumped" not in printed.split("run times:")[1]
    assert "pair not run" in printed


def test_a_gate_on_an_unmapped_channel_is_exit_2_before_any_run(example, tmp_path, capsys):
    scenario = (example / "short-shaft.toml").read_text() + (
        '\n[[validate.gate]]\nchannel = "Ttop1"\nmetric = "rel_l2"\nmax = 0.1\n'
        'pair = "reference"\nreason = "test"\n'
    )
    (example / "gated.toml").write_text(scenario)
    code = main(
        [
            "validate",
            str(example / "gated.toml"),
            "--reference",
            str(example / "adams-map.toml"),
            "--out",
            str(tmp_path / "r"),
            "--no-report",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert "'validate.gate[0].channel': Ttop1 is not in the reference" in err


def test_suite_case_takes_a_reference(example, tmp_path):
    from hoist.validate.suite import load_suite

    (example / "suite.toml").write_text(
        '[[case]]\nname = "adams"\nscenario = "short-shaft.toml"\nreference = "adams-map.toml"\n'
    )
    (case,) = load_suite(example / "suite.toml").cases
    assert case.reference == (example / "adams-map.toml").resolve()
    (example / "bad.toml").write_text(
        '[[case]]\nname = "adams"\nscenario = "short-shaft.toml"\nreference = "nope.toml"\n'
    )
    with pytest.raises(Exception, match=r"bad.toml: key 'case\[0\].reference': file not found"):
        load_suite(example / "bad.toml")


@pytest.mark.exudyn
def test_cross_validate_takes_a_reference(example):
    import hoist

    scenario = hoist.load_scenario(example / "short-shaft.toml")
    ref = hoist.load_reference(example / "adams-map.toml", scenario)
    check = hoist.cross_validate(scenario, reference=ref, models=("lumped", "reference"))
    assert list(check.comparisons) == ["reference-lumped"]
    assert check.comparisons["reference-lumped"].value("T1", "correlation") == pytest.approx(1.0)
    assert np.isfinite(check.comparison.value("u1", "rel_l2")) and check.passed


# --- issue 28: an import stands for what it read, and for its scenario only -----------


def refuse_runs(monkeypatch):
    from hoist.core.models import Model

    def no_run(self, scenario, label=""):
        raise AssertionError("a model ran before the reference was checked")

    monkeypatch.setattr(Model, "run", no_run)


def imported(example, tmp_path) -> Path:
    """adams.csv: the example imported for its own scenario (a quasi-static baseline)."""
    out = tmp_path / "adams.csv"
    scenario = str(example / "short-shaft.toml")
    assert (
        main(["import", str(example / "adams-map.toml"), "--out", str(out), "--scenario", scenario])
        == 0
    )
    return out


def validate_reference(scenario: Path, reference: Path, tmp_path) -> int:
    args = ["--reference", str(reference), "--models", "galerkin,reference", "--no-report"]
    return main(["validate", str(scenario), *args, "--out", str(tmp_path / "r")])


def test_an_import_for_another_scenario_is_refused(example, tmp_path, monkeypatch, capsys):
    """An import made with baseline = "quasi-static" under --scenario other.toml was
    accepted against another scenario: the import recorded no scenario."""
    from hoist.core.scenario import load_scenario
    from hoist.validate.settings import compared_scenario
    from hoist.validate.stored import check_stored

    out = imported(example, tmp_path)
    own = compared_scenario(load_scenario(example / "short-shaft.toml"))
    check_stored("reference", TimeHistory.load(out), own, str(out))  # its own: accepted
    refuse_runs(monkeypatch)
    heavier = (example / "short-shaft.toml").read_text().replace("66500.0", "70000.0")
    (example / "heavier.toml").write_text(heavier)
    capsys.readouterr()
    assert validate_reference(example / "heavier.toml", out, tmp_path) == 2
    err = capsys.readouterr().err.strip()
    assert "the stored reference result" in err and "\n" not in err
    assert "imported for another scenario: conveyance.mass = 66500.0 in the import's, " in err
    assert "70000.0 in this comparison" in err and "hoist import --scenario" in err


def test_a_source_changed_after_its_import_is_refused(example, tmp_path, monkeypatch, capsys):
    out = imported(example, tmp_path)
    refuse_runs(monkeypatch)
    with (example / "adams.res").open("a") as fh:
        fh.write("<!-- edited -->\n")
    capsys.readouterr()
    assert validate_reference(example / "short-shaft.toml", out, tmp_path) == 2
    err = capsys.readouterr().err.strip()
    assert f"its source '{(example / 'adams.res').resolve()}' changed after the import" in err


def test_an_excitation_table_in_a_mapping_is_an_unknown_key(example, capsys):
    """Item 9 of issue 28 said an [[excitation]] table with an unknown key was accepted:
    in a mapping (and in a scenario: tests/core/test_core_hoist_inputs.py) it is refused."""
    mapping = example / "adams-map.toml"
    mapping.write_text(mapping.read_text() + '\n[[excitation]]\nkind = "none"\ncolour = 1\n')
    assert main(["import", str(mapping), "--out", str(example / "x.csv")]) == 2
    assert f"{mapping}: key 'excitation': unknown key" in capsys.readouterr().err

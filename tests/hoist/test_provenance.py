"""Stored results prove who made them (issue 17, item 1): each fault reproduced.

A stored result is compared only when its own record of the run (the sidecar of a
CSV) agrees with the run it stands in for; its labels come from that record.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import pytest

from hoist.cli import main
from hoist.core.provenance import RECORD, data_sha256, differences, run_record
from hoist.core.results import TimeHistory, sidecar_path
from hoist.core.scenario import load_scenario

#: the Galerkin settings ``hoist validate`` compares (hoist.core.overrides)
COMPARED_GALERKIN = [
    *("--basis", "enriched", "--modes", "10", "--damping-model", "material"),
    *("--time-step", "0.002"),
]


def one_line(err: str) -> str:
    lines = [line for line in err.strip().splitlines() if not line.startswith("warning:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> Path:
    """A 6 s scenario on a short shaft, its compared Galerkin run (g.csv) and, where
    Exudyn is installed, its chain run (l.csv)."""
    folder = tmp_path_factory.mktemp("runs")
    scenario = (
        load_scenario("paper-fig6")
        .replace("motion", initial_length=8.0, travel=92.0)
        .replace("output", t_end=6.0)
        .replace("validate", convergence=False)
    )
    (folder / "s.toml").write_text(scenario.to_toml())
    s = str(folder / "s.toml")
    assert main(["run", "galerkin", s, *COMPARED_GALERKIN, "--out", str(folder / "g.csv")]) == 0
    return folder


@pytest.fixture(scope="module")
def chain(runs) -> Path:
    pytest.importorskip("exudyn")
    out = runs / "l.csv"
    if not out.exists():
        assert main(["run", "lumped", str(runs / "s.toml"), "--out", str(out)]) == 0
    return out


def validate(runs, galerkin, lumped, *extra) -> int:
    return main(
        [
            "validate",
            str(runs / "s.toml"),
            "--galerkin",
            str(galerkin),
            "--lumped",
            str(lumped),
            "--no-report",
            "--out",
            str(runs / "out"),
            *extra,
        ]
    )


def copy(source: Path, target: Path, sidecar: bool, **meta) -> Path:
    shutil.copy(source, target)
    if sidecar:
        data = json.loads(sidecar_path(source).read_text())
        sidecar_path(target).write_text(json.dumps({**data, **meta}))
    else:
        sidecar_path(target).unlink(missing_ok=True)
    return target


def test_a_copy_without_sidecar_is_refused(runs, capsys):
    """`cp g.csv c.csv` then --lumped c.csv: was PASS with rel_l2 = 0, labelled "Exudyn
    chain, dx = 1 m"."""
    c = copy(runs / "g.csv", runs / "c.csv", sidecar=False)
    assert validate(runs, runs / "g.csv", c) == 2
    assert "has no metadata" in one_line(capsys.readouterr().err)


def test_a_copy_relabelled_as_the_chain_is_refused_by_its_data_hash(runs, capsys):
    """The sidecar copied and its model edited: the data hash pairs the two inputs."""
    c = copy(runs / "g.csv", runs / "c.csv", sidecar=True, model="lumped")
    assert validate(runs, runs / "g.csv", c) == 2
    assert "holds the same data as the stored galerkin result" in one_line(capsys.readouterr().err)


def test_a_chain_run_with_other_stiffness_is_refused_naming_key_and_values(runs, chain, capsys):
    """A lumped result made with EA + 1 % under the same scenario name: was PASS."""
    scenario = load_scenario(runs / "s.toml")
    stiff = tuple(1.01 * ea for ea in scenario.rope.axial_stiffness)
    history = TimeHistory.load(chain)
    history.meta[RECORD] = run_record(scenario.replace("rope", axial_stiffness=stiff))
    history.save(runs / "stiff.csv")
    assert validate(runs, runs / "g.csv", runs / "stiff.csv") == 2
    line = one_line(capsys.readouterr().err)
    assert "rope.axial_stiffness" in line and repr(list(stiff)) in line
    assert repr(list(scenario.rope.axial_stiffness)) in line


def test_allowed_difference_is_shown_and_labels_come_from_the_file(runs, chain, capsys):
    """A stored paper-basis Galerkin result was labelled "enriched n = 10, material
    damping" (the scenario's compared settings): now it is refused, and accepted with
    --allow-different it is named for what it is in the terminal and the JSON."""
    s = str(runs / "s.toml")
    paper = runs / "paper.csv"
    assert main(["run", "galerkin", s, "--basis", "paper", "--out", str(paper)]) == 0
    capsys.readouterr()
    assert validate(runs, paper, chain) == 2
    assert "galerkin.basis = 'paper', this comparison has 'enriched'" in one_line(
        capsys.readouterr().err
    )
    summary = runs / "v.json"
    validate(runs, paper, chain, "--allow-different", "galerkin", "--json", str(summary))
    out = capsys.readouterr().out
    assert "compared: Galerkin, paper n = 10" in out and "(stored paper.csv)" in out
    assert "ACCEPTED DIFFERENCE (--allow-different): galerkin result: galerkin.basis" in out
    case = json.loads(summary.read_text())["cases"][0]
    assert case["settings"]["galerkin"]["basis"] == "paper"
    assert {d["key"] for d in case["allowed_differences"]} >= {"galerkin.basis"}


def test_allow_different_of_a_key_that_does_not_differ_is_refused(runs, chain, capsys):
    args = ["--allow-different", "rope.density"]
    assert validate(runs, runs / "g.csv", chain, *args) == 2
    assert "--allow-different rope.density: no stored result" in one_line(capsys.readouterr().err)


def test_the_record_covers_motion_excitation_t_end_and_model_settings():
    """Each kind of key the issue names is compared; validate-only keys are not."""
    base = load_scenario("paper-fig6").replace("output", t_end=20.0)
    record = run_record(base)
    changed = {
        "motion.travel": base.replace("motion", travel=base.motion.travel - 1.0),
        "excitation[1].amplitude": base.replace(
            None,
            excitation=(
                base.excitation[0],
                dataclasses.replace(base.excitation[1], amplitude=(0.02,)),
            ),
        ),
        "output.t_end": base.replace("output", t_end=10.0),
        "lumped.segment_length": base.replace("lumped", segment_length=2.0),
        "gravity": base.replace(None, gravity=9.8),
    }
    for key, other in changed.items():
        found = [d.key for d in differences(record, other, "lumped", "lumped")]
        assert found == [key], (key, found)
    ignored = base.replace("validate", t_start=2.0).replace("galerkin", modes=4)
    assert differences(record, ignored, "lumped", "lumped") == []


def test_imported_results_are_checked_by_their_provenance(runs, chain, capsys):
    """The hook for `hoist import` (issue 18): no run record, but a provenance of kind
    "import" that names its source and the source's SHA-256."""
    history = TimeHistory.load(chain)
    del history.meta[RECORD]
    history.meta.update(name="Adams chain", provenance={"kind": "import", "source": "a.res"})
    history.save(runs / "imported.csv")
    assert validate(runs, runs / "g.csv", runs / "imported.csv") == 2
    assert "provenance has no 'source_sha256'" in one_line(capsys.readouterr().err)
    history.meta["provenance"]["source_sha256"] = "0" * 64
    history.save(runs / "imported.csv")
    validate(runs, runs / "g.csv", runs / "imported.csv")
    assert "Adams chain, imported from a.res (stored imported.csv)" in capsys.readouterr().out


def test_a_stored_result_without_a_gated_column_says_so(runs, chain, capsys):
    """Was "validate.gate[13].channel: the comparison 'models' has no channel Ttop2"."""
    history = TimeHistory.load(chain)
    del history.channels["Ttop2"]
    history.save(runs / "no-top.csv")
    assert validate(runs, runs / "g.csv", runs / "no-top.csv") == 2
    line = one_line(capsys.readouterr().err)
    assert "the stored lumped result" in line and "has no column Ttop2" in line


def test_a_text_file_named_npz_is_not_called_a_pickle(runs, capsys):
    (runs / "t.npz").write_text("t,u1\n0,0\n")
    assert validate(runs, runs / "g.csv", runs / "t.npz") == 2
    line = one_line(capsys.readouterr().err)
    assert "not an NPZ file" in line and "pickle" not in line


def test_the_data_hash_ignores_the_file_format(runs):
    """A CSV and the NPZ of the same loaded data are the same data under two names."""
    history = TimeHistory.load(runs / "g.csv")
    again = TimeHistory.load(history.save(runs / "g-again.npz"))
    assert data_sha256(again) == data_sha256(history)

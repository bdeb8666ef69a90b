"""Stored results prove who made them (issue 17, item 1): each fault reproduced.

A stored result is compared only when its own record of the run (the sidecar of a
CSV) agrees with the run it stands in for; its labels come from that record.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from hoist.cli import main
from hoist.core.provenance import RECORD, differences, import_record, run_record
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
    assert "import record has no 'source_file'" in one_line(capsys.readouterr().err)
    history.meta["provenance"] = import_record(runs / "a.res", "0" * 64, {}, None)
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


def test_the_same_data_ignores_the_file_format(runs):
    """A CSV and the NPZ of the same loaded data are the same data under two names."""
    from hoist.validate.stored import same_data

    history = TimeHistory.load(runs / "g.csv")
    again = TimeHistory.load(history.save(runs / "g-again.npz"))
    assert same_data(again, history) and same_data(history, again)


# --- issue 28: a result proves itself whatever its format and kind -------------------


@pytest.fixture(scope="module")
def near(runs) -> Path:
    """near.csv: a stored chain run that agrees with g.csv to 1e-6 (the Galerkin run's
    data scaled, its record that of the scenario), and paper.csv: the Galerkin run of
    the paper's basis, other data under the same scenario."""
    history = TimeHistory.load(runs / "g.csv")
    history.channels = {name: values * (1 + 1e-6) for name, values in history.channels.items()}
    history.meta.update(model="lumped", **{RECORD: run_record(load_scenario(runs / "s.toml"))})
    history.save(runs / "near.csv")
    paper = ["run", "galerkin", str(runs / "s.toml"), "--basis", "paper"]
    assert main([*paper, "--out", str(runs / "paper.csv")]) == 0
    return runs / "near.csv"


def test_an_npz_edited_in_place_is_refused_by_its_data_hash(runs, near, capsys):
    """The chain's NPZ with another run's arrays put in and its metadata kept was
    accepted as the chain (exit 0)."""
    npz = TimeHistory.load(near).save(runs / "near.npz")
    assert validate(runs, runs / "g.csv", npz) == 0  # as written, it is accepted
    with np.load(npz) as data:
        meta = str(data["meta"])
    other = TimeHistory.load(runs / "paper.csv")
    arrays = {name: other[name] for name in ("t", *other.channels)}
    np.savez_compressed(runs / "edited.npz", **arrays, meta=meta)
    capsys.readouterr()
    assert validate(runs, runs / "g.csv", runs / "edited.npz") == 2
    assert "edited.npz': its metadata was written for other data" in one_line(
        capsys.readouterr().err
    )


IMPORT_ONLY = {"provenance": {"kind": "import", "source": "a.res"}}


@pytest.mark.parametrize(
    ("sidecar", "message"),
    [
        (lambda chain, own: chain, "its metadata names no data ('data_sha256'"),
        (lambda chain, own: IMPORT_ONLY, "its metadata names no data"),
        (lambda chain, own: {**IMPORT_ONLY, "data_sha256": own}, "its metadata names no model"),
        (
            lambda chain, own: {**IMPORT_ONLY, "data_sha256": own, "model": "lumped"},
            "its import record has no 'source_file'",
        ),
    ],
    ids=["hash-removed", "import-only", "import-no-model", "import-no-record"],
)
def test_a_sidecar_without_its_full_record_is_refused(runs, near, capsys, sidecar, message):
    """Another run's table under the chain's sidecar with its data_sha256 removed was
    accepted as the chain; a sidecar that only said it was an import skipped every
    check."""
    table = runs / "any.csv"
    shutil.copy(runs / "paper.csv", table)
    chain = json.loads(sidecar_path(near).read_text())
    del chain["data_sha256"]
    own = json.loads(sidecar_path(runs / "paper.csv").read_text())["data_sha256"]
    sidecar_path(table).write_text(json.dumps(sidecar(chain, own)))
    assert validate(runs, runs / "g.csv", table) == 2
    assert message in one_line(capsys.readouterr().err)


@pytest.mark.parametrize("through", ["result", "mapping"])
def test_a_reference_holding_the_galerkin_runs_own_data_is_refused(runs, capsys, through):
    """`--reference g.csv` (or a mapping reading it) beside the Galerkin run of the same
    settings passed as a comparison with itself."""
    reference = runs / "g.csv"
    if through == "mapping":
        reference = runs / "g-map.toml"
        channels = "".join(
            f'[[reference.channel]]\nchannel = "{c}"\ncolumn = "{c}"\n' for c in ("u1", "T1")
        )
        reference.write_text(f'[reference]\nfile = "g.csv"\ntime = {{ column = "t" }}\n{channels}')
    args = ["--reference", str(reference), "--models", "galerkin,reference"]
    code = main(["validate", str(runs / "s.toml"), "--no-report", "--out", str(runs / "o"), *args])
    assert code == 2
    line = one_line(capsys.readouterr().err)
    assert f"reference result '{reference}' holds the same data as the galerkin run" in line


def test_stored_results_are_judged_by_the_comparisons_validity(runs, near, capsys):
    """Results stored under a lenient [validity] passed under a strict one whose own
    runs FAIL: the stored results' warnings are this comparison's."""
    assert validate(runs, runs / "g.csv", near) == 0
    assert "warning" not in capsys.readouterr().err
    strict = load_scenario(runs / "s.toml").replace("validity", max_strain=1e-4)
    (runs / "strict.toml").write_text(strict.to_toml())
    code = main(
        [
            "validate",
            str(runs / "strict.toml"),
            *("--galerkin", str(runs / "g.csv"), "--lumped", str(near)),
            *("--no-report", "--out", str(runs / "o")),
        ]
    )
    err = capsys.readouterr().err
    assert code == 1
    assert "warning: galerkin: T1 reaches" in err and "above the limit 0.0001" in err
    assert "warning: lumped: T1 reaches" in err and "FAIL: a model left its validity" in err


def test_an_npz_zip_bomb_is_refused_before_reading(runs, capsys, monkeypatch):
    """A 1 MB NPZ zip bomb as --lumped took 1.1 GB. An entry declaring more than it holds
    (here 16 GiB in 200 bytes) and entries inflating past the limit (here lowered to
    1 MiB, as the real 2 GiB would take seconds to write) are refused unread."""
    import io
    import zipfile

    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        header, {"descr": "<f8", "fortran_order": False, "shape": (2**31,)}
    )
    with zipfile.ZipFile(runs / "lying.npz", "w") as archive:
        archive.writestr("t.npy", header.getvalue() + bytes(64))
    assert validate(runs, runs / "g.csv", runs / "lying.npz") == 2
    line = one_line(capsys.readouterr().err)
    assert "array 't.npy' declares shape (2147483648,) (17179869184 bytes) but its entry" in line
    from hoist.core import results

    monkeypatch.setattr(results, "MAX_RESULT_BYTES", 2**20)
    np.savez_compressed(runs / "bomb.npz", t=np.zeros(2**18))
    assert (runs / "bomb.npz").stat().st_size < 10_000
    assert validate(runs, runs / "g.csv", runs / "bomb.npz") == 2
    line = one_line(capsys.readouterr().err)
    assert (
        "bomb.npz': cannot be read (its arrays declare 2 MiB; a result holds at most 1 MiB)" in line
    )


def test_a_stored_run_is_held_to_the_comparisons_nyquist_rule(runs, near, capsys):
    """What the comparison refuses before its own runs, it refuses of a stored run."""
    fussy = load_scenario(runs / "s.toml").replace("validity", nyquist_fraction=0.001)
    (runs / "fussy.toml").write_text(fussy.to_toml())
    code = main(
        [
            "validate",
            str(runs / "fussy.toml"),
            *("--galerkin", str(runs / "g.csv"), "--lumped", str(near)),
            *("--no-report", "--out", str(runs / "o")),
        ]
    )
    assert code == 2
    line = one_line(capsys.readouterr().err)
    # the stored run's own step, 2 ms: 0.001 of its Nyquist frequency 250 Hz
    assert "'excitation[0].frequency': 0.5 Hz is above 0.25 Hz" in line
    assert "galerkin.time_step = 0.002 s" in line

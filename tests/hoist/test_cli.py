"""The hoist command as a user runs it: files, exit codes, one-line errors."""

import json
import shutil
import subprocess
import sysconfig

import numpy as np
import pytest

from hoist.cli import main
from hoist.core.results import TimeHistory


def test_run_galerkin_writes_the_shared_columns(tmp_path, capsys):
    """The CSV must carry t,u1,u2,uc,ac,T1,T2 on the output grid, and start from the
    static state (u = 0, each end carrying half the suspended weight)."""
    out = tmp_path / "r.csv"
    assert main(["run", "galerkin", "paper-fig6", "--t-end", "2", "--out", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[:7] == ["t", "u1", "u2", "uc", "ac", "T1", "T2"]
    result = TimeHistory.load(out)
    np.testing.assert_allclose(result.t, np.arange(201) * 0.01, atol=1e-12)
    assert result["u1"][0] == 0.0
    assert result["T1"][0] == pytest.approx(66501 / 2 * 9.81, rel=1e-6)
    assert result.meta["basis"] == "paper"


@pytest.mark.parametrize(
    ("options", "expected"),
    [
        ([], ("exudyn", 1.0, "whole", 0.002)),
        (["--top-segment", "exact"], ("exudyn", 1.0, "exact", 0.005)),
        (["--top-segment", "exact", "--time-step", "0.001"], ("exudyn", 1.0, "exact", 0.001)),
        (["--backend", "pybullet"], ("pybullet", 10.0, "exact", 0.002)),
        (["--backend", "pybullet", "--segment-length", "2"], ("pybullet", 2.0, "exact", 0.002)),
        (["--backend", "exudyn", "--top-segment", "exact"], ("exudyn", 1.0, "exact", 0.005)),
    ],
)
def test_run_lumped_options_count_as_set(tmp_path, options, expected):
    """hoist run lumped: an option wins over the backend's defaults like a file's key,
    and the step left out follows the top segment asked for (the exact top's own 5 ms
    with Exudyn)."""
    from hoist.cli import build_parser
    from hoist.cli.run import run_scenario

    args = build_parser().parse_args(["run", "lumped", "paper-fig6", *options, "--out", "r.csv"])
    lump = run_scenario(args).lumped
    assert (lump.backend, lump.segment_length, lump.top_segment, lump.time_step) == expected


def test_run_galerkin_options_reach_the_solver(tmp_path):
    out = tmp_path / "r.npz"
    args = ["run", "galerkin", "paper-fig6", "--t-end", "1", "--modes", "6", "--basis", "enriched"]
    args += [
        "--damping-model",
        "material",
        "--dt",
        "0.02",
        "--field-points",
        "5",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    result = TimeHistory.load(out)
    assert result.meta["modes"] == 6 and result.meta["damping_model"] == "material"
    assert len(result.t) == 51 and result.fields["u1"].shape == (51, 5)


def test_freqs_json(capsys):
    """The JSON keys users script against, and the paper's 0.4557 Hz at 1501 m."""
    assert main(["freqs", "paper-fig6", "--length", "1501", "--basis", "enriched", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["coupled_hz"] == sorted(data["coupled_hz"])
    assert len(data["rope_hz"]) == 2
    assert data["rope_hz"][0][0] == pytest.approx(0.4557, rel=1e-3)
    assert (data["basis"], data["modes"]) == ("enriched", 10)  # the preset's n, the asked basis
    assert main(["freqs", "paper-fig6", "--length", "1501", "--modes", "4"]) == 0
    assert "paper basis, n = 4 per rope" in capsys.readouterr().out


def test_scenario_prints_loadable_toml(tmp_path, capsys):
    assert main(["scenario", "paper-fig14"]) == 0
    path = tmp_path / "s.toml"
    path.write_text(capsys.readouterr().out)
    assert main(["scenario", str(path)]) == 0


@pytest.mark.parametrize(
    "args, key",
    [
        (["run", "galerkin", "paper-fig6", "--modes", "0", "--out", "x.csv"], "--modes: "),
        (["run", "galerkin", "no-such", "--out", "x.csv"], "neither a file nor a preset"),
        (["run", "galerkin", "paper-fig6", "--out", "x.txt"], "--out"),
        (["run", "galerkin", "paper-fig6", "--dt", "-1", "--out", "x.csv"], "--dt: "),
        (["freqs", "paper-fig6", "--length", "0"], "length"),
        (["freqs", "paper-fig6", "--length", "inf"], "length"),
        (["freqs", "paper-fig6", "--length", "9", "--modes", "-3"], "--modes: "),
        (["freqs", "paper-fig6", "--length", "9", "--modes", "100000"], "--modes: "),
        (["freqs", "paper-fig6", "--length", "9", "--count", "0"], "--count"),
        # issue 28: was accepted (and printed the 10 that the 10 trial functions give)
        (["freqs", "paper-fig6", "--length", "9", "--count", "1000000"], "--count: from 1 to 10"),
        (["run", "galerkin", "paper-fig6", "--out", "/proc/x/r.csv"], "is not writable"),
        (["run", "galerkin", "paper-fig6", "--field-points", "3", "--out", "x.csv"], ".npz"),
        (["run", "galerkin", "paper-fig6", "--t-end", "0.001", "--out", "x.csv"], "--t-end: "),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, key, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert key in err and "Traceback" not in err and len(err.splitlines()) == 1


def test_installed_entry_point_has_help(tmp_path):
    """Every subcommand answers --help (exit 0) through the installed console script
    (the interpreter's scripts folder, run from outside the repository), so a broken
    [project.scripts] entry fails here, not only for users."""
    scripts = sysconfig.get_path("scripts")
    hoist = shutil.which("hoist", path=scripts)
    assert hoist is not None, f"no hoist script in {scripts}: is the package installed?"
    for sub in (["run", "galerkin"], ["run", "lumped"], ["freqs"], ["scenario"]):
        done = subprocess.run([hoist, *sub, "--help"], capture_output=True, text=True, cwd=tmp_path)
        assert done.returncode == 0 and "usage:" in done.stdout, (sub, done.stderr)


@pytest.mark.parametrize(
    "name, text",
    [
        ("cell.csv", "t,u1,u2,uc,ac,T1,T2\n0,abc,0,0,0,0,0\n"),
        ("empty.csv", "t,u1,u2,uc,ac,T1,T2\n"),
        ("ragged.csv", "t,u1,u2,uc,ac,T1,T2\n0,0,0,0,0,0,0,0\n"),
        ("fake.npz", "not a zip file"),
    ],
)
def test_malformed_result_files_are_bad_input(tmp_path, name, text):
    """A stored result that cannot be parsed is the user's input: one line naming the
    file, exit 2, never a parser traceback."""
    from hoist.core.errors import HoistError

    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(HoistError, match=name):
        TimeHistory.load(path)


def test_a_failed_write_check_leaves_no_file(tmp_path):
    """Checking that --out is writable must not leave an empty result behind when the
    run is then refused."""
    out = tmp_path / "r.csv"
    assert main(["run", "galerkin", "paper-fig6", "--time-step", "0.003", "--out", str(out)]) == 2
    assert not out.exists()

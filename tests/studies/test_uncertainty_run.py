"""hoist uncertainty: the same samples on every executor, resume, the written files, and
the command's errors."""

from __future__ import annotations

import json

import numpy as np
import pytest
import tomli_w

from hoist.cli import main
from hoist.cli import uncertainty as uncertainty_command
from hoist.core.scenario import load_scenario, with_uncertainty
from hoist.studies.sweep.table import SweepTable
from hoist.studies.uncertainty.run import read_bands, run_uncertainty

#: 3 s of the Fig. 6 start on the converged basis: about 20 ms a run; 4 x (3 + 2) runs
INPUTS = """
[uncertainty]
samples = 4
method = "saltelli"
seed = 1
[[uncertainty.input]]
key = "rope.axial_stiffness"
distribution = "normal"
relative_std = 0.03
[[uncertainty.input]]
key = "rope.damping"
distribution = "uniform"
low = 0.005
high = 0.015
[[uncertainty.input]]
key = "conveyance.mass"
distribution = "normal"
relative_std = 0.01
"""


@pytest.fixture(scope="module")
def inputs_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("inputs") / "uncertainty.toml"
    path.write_text(INPUTS)
    return path


@pytest.fixture(scope="module")
def short(inputs_file):
    s = load_scenario("paper-fig6").replace("output", t_end=3.0)
    s = s.replace("galerkin", basis="enriched", modes=5)
    return with_uncertainty(s, inputs_file)


@pytest.fixture(scope="module")
def serial(short, tmp_path_factory):
    return run_uncertainty(short, tmp_path_factory.mktemp("serial"), workers=0)


def numbers(rows):
    """Rows in sample order without the wall time: what must not depend on the executor."""
    ordered = sorted(rows, key=lambda r: int(r["case"]))
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in ordered]


def test_files_and_summary(serial):
    out = serial.out
    assert len(serial.rows) == 4 * 5 and not serial.failed
    for name in ("samples.csv", "bands.csv", "bands.png", "sensitivity.png", "summary.json"):
        assert (out / name).is_file(), name
    found = json.loads((out / "summary.json").read_text())
    assert found["schema_version"] == 1 and found["completed"] == 20
    assert set(found["sobol"]) == {"peak_u1", "peak_u2", "peak_sheave_tension", "dynamic_factor"}
    identity, columns = (out / "samples.csv").read_text().splitlines()[:2]
    assert identity.startswith("# spec sha256=")
    header = columns.split(",")
    assert header[:6] == [
        "case",
        "rope.axial_stiffness",
        "rope.damping",
        "conveyance.mass",
        "status",
        "error",
    ]
    assert "peak_sheave_tension" in header and "dynamic_factor" in header
    # what an interrupted command counts its kept rows with
    assert uncertainty_command._header(out / "samples.csv") == tuple(header)
    # the largest sheave tension of the first 3 s is the static one at t = 0,
    # (M/2 + rho l) g: a function of the mass alone (4 base samples estimate its total
    # index roughly; the others are exactly 0)
    indices = found["sobol"]["peak_sheave_tension"]
    assert indices["conveyance.mass"]["ST"] > 0.3
    for name in ("rope.axial_stiffness", "rope.damping"):
        assert abs(indices[name]["ST"]) < 1e-6 and abs(indices[name]["S1"]) < 1e-6


def test_bands_hold_the_samples(serial):
    bands = read_bands(serial.out / "bands.csv")
    assert np.all(bands["u1_p2.5"] <= bands["u1_mean"] + 1e-15)
    assert np.all(bands["u1_mean"] <= bands["u1_p97.5"] + 1e-15)
    # the excitation sets u1 at first, the inputs spread it: the band has a width
    late = bands["t"] > 1.0
    assert np.all(bands["u1_std"][late] > 0.0)
    inside = (bands["u1_nominal"] >= bands["u1_p2.5"]) & (bands["u1_nominal"] <= bands["u1_p97.5"])
    assert inside.mean() > 0.9


def test_two_worker_processes_give_the_same_samples(serial, short, tmp_path):
    pooled = run_uncertainty(short, tmp_path, workers=2, plots=False)
    assert numbers(pooled.rows) == numbers(serial.rows)
    assert (tmp_path / "bands.csv").read_text() == (serial.out / "bands.csv").read_text()


def test_dask_local_cluster_gives_the_same_samples(serial, short, tmp_path):
    distributed = pytest.importorskip("distributed")  # the [sweep] extra
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, dashboard_address=None, silence_logs=40
    ) as cluster:
        remote = run_uncertainty(short, tmp_path, scheduler=cluster.scheduler_address, plots=False)
    assert numbers(remote.rows) == numbers(serial.rows)


def test_resume_runs_only_the_missing_samples(serial, short, tmp_path):
    lines = (serial.out / "samples.csv").read_text().splitlines(keepends=True)
    assert lines[0].startswith("# spec sha256=")  # the study's identity, then the columns
    (tmp_path / "samples.csv").write_text("".join(lines[:7]) + lines[7][:7])  # a cut row
    (tmp_path / "runs").mkdir()
    for row in SweepTable(tmp_path / "samples.csv", tuple(lines[1].strip().split(","))).read():
        name = f"case-{int(row['case']):05d}.npz"
        (tmp_path / "runs" / name).write_bytes((serial.out / "runs" / name).read_bytes())
    with pytest.raises(Exception, match="--resume"):
        run_uncertainty(short, tmp_path, workers=0)
    resumed = run_uncertainty(short, tmp_path, workers=0, resume=True, plots=False)
    assert (resumed.ran, resumed.skipped) == (15, 5)
    assert numbers(resumed.rows) == numbers(serial.rows)


def test_resume_with_other_distributions_is_refused_naming_the_change(serial, short, tmp_path):
    """A resumed samples.csv of another seed (or distribution, or base case) would mix two
    designs' samples into one band: refused, naming what changed."""
    (tmp_path / "samples.csv").write_bytes((serial.out / "samples.csv").read_bytes())
    (tmp_path / "samples.csv.json").write_bytes((serial.out / "samples.csv.json").read_bytes())
    other = short.replace("uncertainty", seed=2)
    with pytest.raises(Exception, match=r"another spec \(scenario\.uncertainty\.seed: 1 -> 2"):
        run_uncertainty(other, tmp_path, workers=0, resume=True, plots=False)


def test_command_runs_and_refuses_bad_input(inputs_file, tmp_path, capsys):
    code = main(
        [
            "uncertainty",
            "paper-fig6",
            "--uncertainty",
            str(inputs_file),
            "--out",
            str(tmp_path / "run"),
            "--t-end",
            "1.0",
            "--workers",
            "0",
            "--no-plots",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    assert "cost estimate: 20 runs x" in out and "| peak_u1 | rope.axial_stiffness |" in out
    bad = tmp_path / "bad.toml"
    bad.write_text(INPUTS.replace("conveyance.mass", "conveyance.mas"))
    code = main(
        ["uncertainty", "paper-fig6", "--uncertainty", str(bad), "--out", str(tmp_path / "bad")]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "uncertainty.input[2].key" in err and "did you mean 'conveyance.mass'" in err
    assert not (tmp_path / "bad").exists()
    code = main(["uncertainty", "paper-fig6", "--out", str(tmp_path / "none")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and "no [uncertainty] table" in err


def test_failed_samples_are_rows_not_a_crash(inputs_file, tmp_path, capsys):
    """Issue 28: any failed sample ended hoist uncertainty with KeyError:
    'peak_sheave_tension' (its row lacked the scalar outputs); now exit 1, each failed
    sample a row and a line, no bands drawn from no sample."""
    out = tmp_path / "run"
    args = ["uncertainty", "paper-fig6", "--uncertainty", str(inputs_file), "--out", str(out)]
    code = main([*args, "--t-end", "1.0", "--workers", "0", "--timeout", "1e-9"])
    captured = capsys.readouterr()
    assert code == 1 and captured.err == ""
    assert "0 ok, 20 failed of 20 runs" in captured.out
    assert "  sample 0: timed out after" in captured.out
    path = out / "samples.csv"
    rows = SweepTable(path, uncertainty_command._header(path)).read()
    assert len(rows) == 20 and all(r["status"] == "error" for r in rows)
    assert all(r["peak_sheave_tension"] == "" for r in rows)
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["completed"], summary["failed"]) == (0, 20)
    assert not (out / "bands.png").exists()


def test_an_input_the_run_does_not_read_is_refused_before_any_run(tmp_path, capsys):
    """Issue 28, item 8, on the command line: exit 2, one line naming the file and the
    key, and no output folder."""
    log = tmp_path / "log.csv"
    log.write_text("t,l\n" + "".join(f"{t},{100.0 + t}\n" for t in range(6)))
    data = load_scenario("paper-fig6").to_dict()
    data["motion"] = {"kind": "table", "file": str(log)}
    scenario = tmp_path / "log.toml"
    scenario.write_text(tomli_w.dumps(data) + INPUTS.replace("rope.damping", "motion.travel"))
    assert main(["uncertainty", str(scenario), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"hoist: error: {scenario}: key 'uncertainty.input[1].key': ")
    assert len(err.splitlines()) == 1 and not (tmp_path / "out").exists()


def test_workers_are_bounded_by_the_cores_and_the_samples(inputs_file, tmp_path, capsys):
    """Issue 28, item 15: --workers 3000 forked 3000 workers for 20 samples."""
    from hoist.studies.sweep.executors import cores

    args = ["uncertainty", "paper-fig6", "--uncertainty", str(inputs_file), "--t-end", "0.5"]
    assert main([*args, "--out", str(tmp_path / "o"), "--workers", "3000", "--no-plots"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first == (
        f"uncertainty paper-fig6: galerkin on {min(cores(), 20)} local worker processes "
        f"(--workers 3000: at most one per core, {cores()}, and per run, 20)"
    )

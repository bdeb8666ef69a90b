"""A verdict you can trust: each fault a reliability tester found, reproduced.

Interrupts give no verdict and the shell's exit code; outputs are checked before any
run and never written onto an input; user-side faults are one line; the same value
gets the same answer everywhere; a run outside the models' validity cannot pass.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hoist.cli import main
from hoist.core import progress
from hoist.core.models import Model
from hoist.core.results import TimeHistory
from hoist.core.scenario import Excitation, load_scenario

SUITES = Path(__file__).resolve().parents[2] / "validate" / "suites"
STOPS = [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)]


def one_line(err: str) -> str:
    lines = [line for line in err.strip().splitlines() if not line.startswith("warning:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# --- 1. an interrupt gives no verdict --------------------------------------------------


@pytest.mark.parametrize(("signum", "code"), STOPS)
def test_interrupted_validate_prints_no_pass_and_keeps_what_finished(
    short, tmp_path, fake_runs, capsys, signum, code
):
    fake_runs.update(stop_in="lumped", signal=signum)
    out = tmp_path / "v"
    assert main(["validate", str(short), "--no-report", "--out", str(out)]) == code
    captured = capsys.readouterr()
    assert "PASS" not in captured.out
    kept = TimeHistory.load(out / "galerkin.partial.csv")
    assert kept.partial and kept.meta["stop_reason"] == "interrupted"
    assert not (out / "galerkin.csv").exists()  # no complete-looking export


@pytest.mark.parametrize(("signum", "code"), STOPS)
def test_interrupted_suite_reports_no_verdict(short, tmp_path, fake_runs, capsys, signum, code):
    suite = tmp_path / "s.toml"
    suite.write_text(
        f'[[case]]\nname = "a"\nscenario = "{short}"\n\n[[case]]\nname = "b"\n'
        f'scenario = "{short}"\n'
    )
    fake_runs.update(signal=signum)
    calls = fake_runs["ran"]

    def stop_second_case(self, scenario, progress=None):  # the lumped run of case b
        if self.name == "lumped" and calls.count("lumped") == 1:
            os.kill(os.getpid(), signum)
            signal.sigtimedwait([], 0.5)
        calls.append(self.name)
        from hoist.galerkin import simulate

        history = simulate(scenario.replace("galerkin", basis="enriched"))
        history.meta["model"] = self.name
        return history

    Model.simulate = stop_second_case  # restored by fake_runs' monkeypatch
    assert (
        main(["suite", "--file", str(suite), "--out", str(tmp_path / "o"), "--no-report"]) == code
    )
    captured = capsys.readouterr()
    assert "as expected" not in captured.out and "1 of 2 cases" in captured.err
    assert (tmp_path / "o" / "suite-s.partial.csv").is_file()


@pytest.mark.exudyn
@pytest.mark.parametrize(("signum", "code"), STOPS)
def test_stopped_lumped_run_keeps_its_partial_result(tmp_path, monkeypatch, signum, code):
    """The real Exudyn loop: the signal arrives mid-solve and ends it cleanly."""

    def progress_bar(total, label, time_step):
        def update(t):
            if t > 0.5:
                os.kill(os.getpid(), signum)

        class Bar:
            def __enter__(self):
                return update

            def __exit__(self, *exc):
                return False

        return Bar()

    monkeypatch.setattr(progress, "progress_bar", progress_bar)
    out = tmp_path / "r.csv"
    scenario = str(SUITES / "ci-short-lowering.toml")
    assert main(["run", "lumped", scenario, "--out", str(out)]) == code
    kept = TimeHistory.load(out)
    assert kept.partial and kept.meta["stop_reason"] == "interrupted"
    assert 0.5 <= kept.t[-1] < 5.0


# --- 2.-4. outputs: checked first, never onto an input, never outside the folder -------


def refuse_runs(monkeypatch):
    def no_run(self, scenario, label=""):
        raise AssertionError("a model ran before the outputs were checked")

    monkeypatch.setattr(Model, "run", no_run)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--out", "{tmp}/afile"], "afile' is a file"),
        (["--report", "{tmp}/afile/r.pdf"], "afile' is a file"),
        (["--out", "/proc/v"], "not writable"),
        (["--json", "{tmp}/short.toml"], "would overwrite an input"),
        (["--out", "{tmp}"], "holds an input"),
    ],
)
def test_validate_checks_every_output_before_running(
    short, tmp_path, monkeypatch, capsys, options, message
):
    refuse_runs(monkeypatch)
    (tmp_path / "afile").write_text("")
    args = [o.format(tmp=tmp_path) for o in options]
    assert main(["validate", str(short), *args]) == 2
    assert message in one_line(capsys.readouterr().err)


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("../../evil", "cannot be a file name"),
        ("/abs", "cannot be a file name"),
        ("x" * 300, "characters long"),
        ("nul\0name", "cannot be a file name"),
    ],
)
def test_scenario_names_cannot_leave_the_folder(
    short, tmp_path, monkeypatch, capsys, name, message
):
    refuse_runs(monkeypatch)
    scenario = load_scenario(short).replace(None, name=name)
    path = tmp_path / "named.toml"
    path.write_text(scenario.to_toml())
    monkeypatch.chdir(tmp_path)
    assert main(["validate", str(path)]) == 2
    assert message in one_line(capsys.readouterr().err)
    assert not (tmp_path.parent / "evil").exists()


def test_suite_case_names_cannot_leave_the_folder(short, tmp_path, monkeypatch, capsys):
    refuse_runs(monkeypatch)
    suite = tmp_path / "s.toml"
    suite.write_text(f'[[case]]\nname = "../x"\nscenario = "{short}"\n')
    assert main(["suite", "--file", str(suite), "--out", str(tmp_path / "o")]) == 2
    assert f"{suite}: key 'case[0].name'" in one_line(capsys.readouterr().err)


def test_run_does_not_write_onto_its_excitation_table(tmp_path, monkeypatch, capsys):
    refuse_runs(monkeypatch)
    table = tmp_path / "e.csv"
    t = np.linspace(0.0, 10.0, 101)
    np.savetxt(table, np.column_stack([t, 0.001 * np.sin(t)]), delimiter=",")
    base = load_scenario("paper-fig6").replace("output", t_end=5.0)
    tabled = Excitation(kind="table", file=table, index=0)
    scenario = base.replace(None, excitation=(tabled, base.excitation[1]))
    path = tmp_path / "s.toml"
    path.write_text(scenario.to_toml())
    assert main(["run", "galerkin", str(path), "--out", str(table)]) == 2
    assert "would overwrite an input" in one_line(capsys.readouterr().err)


# --- 5.-6. faults on the user's side are one line ---------------------------------------


def test_stored_result_faults_are_one_line(short, tmp_path, capsys):
    from hoist.galerkin import simulate

    scenario = load_scenario(short)
    good = simulate(scenario)
    good.save(tmp_path / "g.csv")
    truncated = good.save(tmp_path / "g.npz")
    truncated.write_bytes(truncated.read_bytes()[:300])
    swapped = tmp_path / "l.csv"
    header, *rows = (tmp_path / "g.csv").read_text().splitlines()
    swapped.write_text("\n".join([header, rows[0], rows[2], rows[1], *rows[3:]]) + "\n")
    for lumped, message in ((truncated, "cannot be read"), (swapped, "strictly increasing")):
        code = main(
            [
                "validate",
                str(short),
                "--galerkin",
                str(tmp_path / "g.csv"),
                "--lumped",
                str(lumped),
                "--no-report",
                "--out",
                str(tmp_path / "o"),
            ]
        )
        assert code == 2
        assert message in one_line(capsys.readouterr().err)


def test_deeply_nested_toml_is_one_line(tmp_path, capsys):
    path = tmp_path / "deep.toml"
    path.write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n")
    assert main(["scenario", str(path)]) == 2
    assert "too deeply" in one_line(capsys.readouterr().err)


def test_closed_pipe_and_full_disk_end_quietly():
    cmd = [
        sys.executable,
        "-m",
        "hoist",
        "freqs",
        "paper-fig6",
        "--length",
        "500",
        "--count",
        "10",
    ]
    reader = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    reader.stdout.close()  # the reader went away, like `| head -0`
    _, err = reader.communicate(timeout=60)
    assert reader.returncode == 128 + signal.SIGPIPE and b"Traceback" not in err, err
    with open("/dev/full", "w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "hoist", "scenario", "paper-fig6"],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=60,
        )
    assert done.returncode == 1 and "No space left" in one_line(done.stderr)


def test_broken_engine_is_one_line(monkeypatch, capsys, tmp_path):
    import importlib

    real = importlib.import_module

    def broken(name, *args):
        if name == "exudyn":
            raise OSError("libexudyn.so: cannot open shared object file")
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", broken)
    out = tmp_path / "r.csv"
    assert main(["run", "lumped", "paper-fig6", "--t-end", "1", "--out", str(out)]) == 2
    assert "does not load" in one_line(capsys.readouterr().err)


@pytest.mark.parametrize(
    ("args", "key"),
    [
        (["run", "galerkin", "paper-fig6", "--time-step", "1e-9"], "--time-step"),
        (["run", "galerkin", "paper-fig6", "--t-end", "1e12"], "--t-end"),
        (["run", "galerkin", "paper-fig6", "--dt", "100", "--t-end", "6.5"], "--t-end"),
        (["run", "lumped", "paper-fig6", "--dt", "100", "--t-end", "6.5"], "--t-end"),
    ],
)
def test_runs_too_big_or_too_short_are_refused_before_allocating(tmp_path, capsys, args, key):
    assert main([*args, "--out", str(tmp_path / "r.csv")]) == 2
    assert f"error: {key}: " in one_line(capsys.readouterr().err)


# --- 7. one rule per value ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["validate", "paper-fig6", "--modes", "0"], "--modes: must be a positive integer"),
        (
            ["run", "galerkin", "paper-fig6", "--modes", "0", "--out", "x.csv"],
            "--modes: must be a positive integer",
        ),
        (["validate", "paper-fig6", "--perturb", "lumped:validate.t_start=100"], "comparison"),
        (["freqs", "paper-fig6", "--length", "1e300"], "outside what the model"),
    ],
)
def test_the_same_value_gets_the_same_answer(monkeypatch, capsys, args, message):
    refuse_runs(monkeypatch)
    assert main(args) == 2
    assert message in one_line(capsys.readouterr().err)


def test_perturbing_t_end_is_a_known_key():
    from hoist.core.overrides import perturbed

    scenario = load_scenario("paper-fig6")
    assert perturbed(scenario, ["lumped:output.t_end=3"])["lumped"].t_end == 3.0


# --- 8. the model's validity ----------------------------------------------------------------


def test_unresolved_excitation_is_refused_before_the_run(tmp_path, capsys):
    base = load_scenario("paper-fig6")
    fast = Excitation(kind="sine", amplitude=(1e-4,), frequency=(1e4,), phase=(0.0,), index=0)
    path = tmp_path / "fast.toml"
    path.write_text(base.replace(None, excitation=(fast, base.excitation[1])).to_toml())
    assert main(["run", "galerkin", str(path), "--out", str(tmp_path / "r.csv")]) == 2
    assert "excitation[0].frequency" in one_line(capsys.readouterr().err)


@pytest.mark.parametrize("expected", [False, True])
def test_a_slack_rope_fails_the_check_unless_the_case_expects_it(
    tmp_path, fake_runs, capsys, expected
):
    """Head acceleration (2 pi 3 Hz)^2 0.055 m = 2 g on a 2 m rope: the rope goes slack.
    Both (fake) models agree perfectly, so only the validity decides."""
    base = load_scenario("paper-fig6")
    shake = tuple(
        Excitation(kind="sine", amplitude=(0.055,), frequency=(3.0,), phase=(0.0,), index=i)
        for i in range(2)
    )
    scenario = (
        base.replace(None, excitation=shake)
        .replace("motion", initial_length=2.0, travel=1.0, max_speed=0.5, acceleration=0.5)
        .replace("output", t_end=3.0)
        .replace("validate", convergence=False, expect_warnings=expected)
    )
    path = tmp_path / "slack.toml"
    path.write_text(scenario.to_toml())
    code = main(["validate", str(path), "--no-report", "--out", str(tmp_path / "o")])
    captured = capsys.readouterr()
    assert "warning: galerkin: T1 falls to" in captured.err
    assert code == (0 if expected else 1)
    assert captured.out.rstrip().endswith("PASS" if expected else "FAIL")

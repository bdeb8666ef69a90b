"""Inputs the models cannot represent, runs too big and failed runs, as a tester found them.

Issue 17, items 5-7: a table excitation is held to the Nyquist rule of a sine and must
cover the run; a run too big is refused before any work (exit 2, one line naming the
key); a run whose tensions leave physics ends as diverged, and a sweep case outside the
models' validity is a "warning", not "ok".
"""

from __future__ import annotations

import numpy as np
import pytest

from hoist.cli import main
from hoist.core.errors import ScenarioError, SimulationError
from hoist.core.models import Model
from hoist.core.results import TimeHistory
from hoist.core.scenario import Excitation, load_scenario
from hoist.core.validity import absurd_state, check_run, table_content_frequency

#: the tester's scenario S: the paper's Fig. 6 set-up on a 60 m travel
S = load_scenario("paper-fig6").replace("motion", travel=60.0)


def refuse_runs(monkeypatch):
    def no_run(self, scenario, label=""):
        raise AssertionError("a model ran before the run was checked")

    monkeypatch.setattr(Model, "run", no_run)


def one_line(err: str) -> str:
    lines = [line for line in err.strip().splitlines() if not line.startswith("warning:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def with_table(tmp_path, t, e, scenario=S, name="e.csv"):
    """``scenario`` with rope 1 excited by the table (t, e), written to a file."""
    table = tmp_path / name
    np.savetxt(table, np.column_stack([t, e]), delimiter=",", header="t,e", comments="")
    tabled = Excitation(kind="table", file=table, index=0)
    scenario = scenario.replace(None, excitation=(tabled, scenario.excitation[1]))
    path = tmp_path / "s.toml"
    path.write_text(scenario.to_toml())
    return scenario, path


# --- 5. a table the models cannot represent -----------------------------------------


def test_table_content_frequency_finds_the_highest_component():
    """A 0.5 Hz carrier with a 40 Hz ripple of 10 % and 1 ‰: the ripple counts as content
    above 1 % of the carrier and not below; a trend (the line between the ends) never."""
    t = np.arange(0.0, 20.0 + 1e-9, 1e-3)
    carrier = 0.01 * np.sin(np.pi * t) + 0.002 * t
    strong = table_content_frequency(t, carrier + 0.001 * np.sin(80 * np.pi * t))
    weak = table_content_frequency(t, carrier + 0.00001 * np.sin(80 * np.pi * t))
    assert strong == pytest.approx(40.0, abs=0.2)
    assert weak < 1.0


def test_table_with_40_hz_content_is_refused_at_5_ms_like_the_sine(tmp_path, monkeypatch, capsys):
    """The tester's table: 40 Hz content run at 5 ms passed with u2 5.5 % off; the same
    content as a sine was refused. Both are now refused before any run, naming the key."""
    refuse_runs(monkeypatch)
    t = np.arange(0.0, S.t_end + 0.5, 1e-3)
    e = 0.01 * np.sin(np.pi * t) + 0.001 * np.sin(80 * np.pi * t)
    coarse = S.replace("galerkin", time_step=0.005)
    scenario, path = with_table(tmp_path, t, e, coarse)
    with pytest.raises(ScenarioError, match=r"excitation\[0\]\.file.*40\.\d* Hz.*above 10 Hz"):
        check_run(scenario, 0.005, "galerkin.time_step")
    check_run(scenario, 0.0005, "galerkin.time_step")  # the fine run resolves it
    assert main(["run", "galerkin", str(path), "--out", str(tmp_path / "r.csv")]) == 2
    assert "excitation[0].file" in one_line(capsys.readouterr().err)


@pytest.mark.parametrize(("start", "end"), [(0.0, 10.1), (1.0, 30.0)])
def test_table_that_does_not_cover_the_run_is_refused(tmp_path, monkeypatch, capsys, start, end):
    """A table ending at 10.1 s of a 15.5 s run (or starting late) held its end value for
    the rest without a word; it is refused before any run."""
    refuse_runs(monkeypatch)
    t = np.linspace(start, end, 200)
    _, path = with_table(tmp_path, t, 0.01 * np.sin(np.pi * t))
    assert main(["validate", str(path), "--no-report", "--out", str(tmp_path / "o")]) == 2
    line = one_line(capsys.readouterr().err)
    assert "excitation[0].file" in line and f"{end:g} s" in line and "15.49" in line


@pytest.mark.parametrize(
    ("rows", "message"),
    [
        ("t,e\n0,0\n30,0.01\n", "at least three rows"),
        ("t,e\n0,0\n1,0.01,5\n30,0\n", "line 3: 3 cells"),
        ("t,e\n0,0\n1\n30,0\n", "line 3: 1 cells"),
    ],
)
def test_two_rows_or_ragged_rows_are_refused_naming_the_row(
    tmp_path, monkeypatch, capsys, rows, message
):
    refuse_runs(monkeypatch)
    table = tmp_path / "e.csv"
    table.write_text(rows)
    rope1 = '{ kind = "sine", amplitude = 0.01, frequency = 0.5, phase = 0.0 }'
    text = S.to_toml().replace(rope1, f'{{ kind = "table", file = "{table}" }}')
    path = tmp_path / "s.toml"
    path.write_text(text)
    assert main(["scenario", str(path)]) == 2
    line = one_line(capsys.readouterr().err)
    assert "excitation[0].file" in line and message in line


# --- 6. runs too big are refused before any work ---------------------------------------


def test_tiny_segments_are_refused_before_any_run(tmp_path, monkeypatch, capsys):
    """``lumped.segment_length = 1e-4`` ran for minutes without progress: refused at once
    by validate (before the Galerkin run) and by run lumped."""
    refuse_runs(monkeypatch)
    path = tmp_path / "s.toml"
    path.write_text(S.replace("lumped", segment_length=1e-4).to_toml())
    assert main(["validate", str(path), "--no-report", "--out", str(tmp_path / "o")]) == 2
    line = one_line(capsys.readouterr().err)
    assert "lumped.segment_length" in line and "segments; at most 50000" in line


def test_segment_steps_and_step_tables_are_bounded():
    from hoist.lumped import check

    long_run = S.replace("lumped", segment_length=0.005, time_step=1e-5)
    with pytest.raises(ScenarioError, match="segment steps; at most 2e"):
        check(long_run)
    check(S)  # the tester's lumped run itself is fine


def test_a_300_character_out_name_is_refused_before_the_run(tmp_path, monkeypatch, capsys):
    refuse_runs(monkeypatch)
    path = tmp_path / "s.toml"
    path.write_text(S.to_toml())
    out = tmp_path / ("x" * 300)
    assert main(["validate", str(path), "--no-report", "--out", str(out)]) == 2
    assert "300 bytes long" in one_line(capsys.readouterr().err)
    assert main(["run", "galerkin", str(path), "--out", f"{out}.csv"]) == 2
    assert "304 bytes long" in one_line(capsys.readouterr().err)


# --- 7. failed runs are not called complete --------------------------------------------


def test_absurd_state_is_the_first_non_finite_or_unphysical_sample():
    t = np.arange(6) * 0.1
    history = TimeHistory(t, {"u1": np.zeros(6), "T1": np.array([1, 2, 3, 5e9, np.nan, 1.0])})
    k, what = absurd_state(history, tension_bound=1e6)
    assert k == 3 and "T1 = 5e+09 at t = 0.300 s, beyond 1e+06 N" in what
    history.channels["u1"][2] = np.inf
    assert absurd_state(history, 1e6)[0] == 2
    assert absurd_state(TimeHistory(t, {"T1": np.ones(6)}), 1e6) is None


@pytest.mark.pybullet
def test_pybullet_at_5_ms_with_2_m_whole_segments_ends_as_diverged(monkeypatch):
    """It reached tensions near 1e13 N and was marked completed (exit 0); the chain's
    state passes 100 times its static tension, so the run ends there as diverged. The
    backend no longer diverges there (its implicit solve now includes the pendulum
    torques): they are left out here to recreate the run."""
    import hoist
    from hoist.lumped.pybullet.forces import ImplicitForces

    monkeypatch.setattr(ImplicitForces, "_pendulum", lambda self, tension, axis: 0.0 * axis[:, :2])
    scenario = S.replace("motion", initial_length=2.0).replace(
        "lumped", backend="pybullet", time_step=0.005, segment_length=2.0, top_segment="whole"
    )
    with pytest.raises(SimulationError, match="diverged") as caught:
        hoist.simulate(scenario, model="lumped")
    kept = caught.value.partial
    assert kept.partial and kept.meta["stop_reason"] == "diverged"
    assert np.all(np.abs(kept["T1"]) < 100 * 3.4e5)  # nothing after the bound is kept


def test_a_sweep_of_1e8_samples_is_refused_before_any_case(tmp_path, capsys):
    """``latin_hypercube.samples = 1e8`` worked for minutes before any case."""
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        'scenario = "paper-fig6"\n[latin_hypercube]\nsamples = 100000000\n'
        '[latin_hypercube.ranges]\n"conveyance.mass" = [60000.0, 70000.0]\n'
    )
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o")]) == 2
    line = one_line(capsys.readouterr().err)
    assert "latin_hypercube.samples" in line and "1e+08 cases" in line
    assert not (tmp_path / "o").exists()


# --- 4. restarts never mix runs --------------------------------------------------------


@pytest.fixture
def quick(tmp_path, monkeypatch):
    """A 6 s scenario file whose model runs are instant Galerkin runs, and a report
    writer that draws two placeholder pages (or, with ``stop_in_report``, is stopped by
    SIGINT half-way, as the tester's Ctrl-C was)."""
    import os
    import signal

    from hoist.galerkin import simulate
    from hoist.validate.outputs import report

    state = {"stop_in_report": False, "stop_in": None}

    def run(self, scenario, progress=None):
        if self.name == state["stop_in"]:
            os.kill(os.getpid(), signal.SIGINT)
            signal.sigtimedwait([], 0.5)
        history = simulate(scenario.replace("galerkin", basis="enriched"))
        history.meta["model"] = self.name
        return history

    def write_report(validation, path):
        path.write_text(f"report of t_end = {validation.scenario.t_end}")
        page = path.with_name(f"{path.stem}-1.png")
        page.write_text("page")
        if state["stop_in_report"]:
            os.kill(os.getpid(), signal.SIGINT)
            signal.sigtimedwait([], 0.5)
        return [path, page]

    monkeypatch.setattr(Model, "simulate", run)
    monkeypatch.setattr(report, "write_report", write_report)
    scenario = (
        load_scenario("paper-fig6")
        .replace("motion", initial_length=8.0, travel=92.0)
        .replace("validate", convergence=False)
    )
    for t_end in (6.0, 5.0):
        (tmp_path / f"s{t_end:g}.toml").write_text(
            scenario.replace("output", t_end=t_end).to_toml()
        )
    return state


def contents(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_interrupt_in_the_report_of_a_second_run_leaves_the_first(tmp_path, quick):
    out = tmp_path / "v"
    assert main(["validate", str(tmp_path / "s6.toml"), "--out", str(out)]) in (0, 1)
    first = contents(out)
    assert "paper-fig6.pdf" in first and "galerkin.csv" in first
    quick["stop_in_report"] = True
    assert main(["validate", str(tmp_path / "s5.toml"), "--out", str(out)]) == 130
    assert contents(out) == first  # no new exports beside the old pages
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".v.")]  # stage removed
    quick["stop_in_report"] = False
    assert main(["validate", str(tmp_path / "s5.toml"), "--out", str(out)]) in (0, 1)
    assert b"t_end = 5.0" in (out / "paper-fig6.pdf").read_bytes()
    assert TimeHistory.load(out / "galerkin.csv").t[-1] == pytest.approx(5.0)


def test_repeated_interrupts_keep_one_partial_file_per_output(tmp_path, quick):
    out = tmp_path / "v"
    quick["stop_in"] = "lumped"
    for _ in range(3):
        args = ["validate", str(tmp_path / "s6.toml"), "--no-report", "--out", str(out)]
        assert main(args) == 130
    assert sorted(p.name for p in out.iterdir()) == [
        ".hoist-outputs",  # the record that runs wrote them: the next run may replace them
        "galerkin.partial.csv",
        "galerkin.partial.csv.json",
    ]


def test_a_folder_holding_other_files_is_refused_before_the_run(tmp_path, quick, capsys):
    out = tmp_path / "v"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert main(["validate", str(tmp_path / "s6.toml"), "--no-report", "--out", str(out)]) == 2
    assert "holds 'notes.txt', which no run wrote" in one_line(capsys.readouterr().err)
    assert (out / "notes.txt").read_text() == "mine"

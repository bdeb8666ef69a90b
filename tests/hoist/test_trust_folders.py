"""The user's folders, concurrent runs and interrupts, as a tester found them (issue 28,
items 1-3 and 10-12): a run never deletes what it did not write, holds its output
folder, leaves no earlier verdict behind when it stops, and a stop signal is one line
with the shell's exit code wherever it lands."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hoist.cli import main
from hoist.core.models import Model

SUITES = Path(__file__).resolve().parents[2] / "validate" / "suites"


def one_line(err: str) -> str:
    lines = [line for line in err.strip().splitlines() if not line.startswith("warning:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def contents(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` (hidden ones too) by relative path."""
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def hoist(*args: str, **popen) -> subprocess.Popen:
    """``python -m hoist ARGS`` started in a process group of its own (as a shell job:
    a signal to the group reaches its workers too), output captured as text."""
    return subprocess.Popen(
        [sys.executable, "-m", "hoist", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        **popen,
    )


def children(pid: int) -> set[int]:
    found = set()
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/children") as fh:
            found |= {int(c) for c in fh.read().split()}
    return found


def wait_for(condition, what: str, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.01)


@pytest.fixture
def refuse_runs(monkeypatch):
    def no_run(self, scenario, label=""):
        raise AssertionError("a model ran before the output folder was checked")

    monkeypatch.setattr(Model, "run", no_run)


@pytest.fixture
def drawn(monkeypatch):
    """A report writer that draws two placeholder pages at once (or, with
    ``stop_in`` set to a case name, is stopped by ``signal`` after the first page of
    that case's report, as the tester's signals were)."""
    from hoist.validate.outputs import report

    state = {"stop_in": None, "signal": signal.SIGINT}

    def write_report(validation, path):
        path.write_text(f"report of {validation.scenario.name}")
        title = path.with_name(f"{path.stem}_title.png")
        title.write_text("title page")
        if path.stem == state["stop_in"]:
            os.kill(os.getpid(), state["signal"])
            signal.sigtimedwait([], 0.5)
        return [path, title]

    monkeypatch.setattr(report, "write_report", write_report)
    return state


def two_cases(tmp_path, short) -> Path:
    suite = tmp_path / "s.toml"
    suite.write_text(
        f'[[case]]\nname = "a"\nscenario = "{short}"\n\n[[case]]\nname = "b"\n'
        f'scenario = "{short}"\n'
    )
    return suite


# --- 1.-2. the user's files are never deleted -----------------------------------------


def test_a_folder_of_the_users_own_files_is_refused_before_the_run(
    short, tmp_path, refuse_runs, capsys
):
    """`hoist validate S.toml --out mydata` replaced the folder of the user's thesis CSV
    and notes TOML (exit 0, PASS): files named like outputs passed as outputs."""
    mydata = tmp_path / "mydata"
    mydata.mkdir()
    (mydata / "thesis.csv").write_text("t,u1\n0,0\n")
    (mydata / "notes.toml").write_text('remark = "mine"\n')
    before = contents(mydata)
    assert main(["validate", str(short), "--no-report", "--out", str(mydata)]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"--out '{mydata}': holds 'notes.toml', which no run wrote" in line
    assert contents(mydata) == before
    cases = tmp_path / "o"
    (cases / "a").mkdir(parents=True)
    (cases / "a" / "thesis.csv").write_text("t,u1\n0,0\n")
    suite = two_cases(tmp_path, short)
    assert main(["suite", "--file", str(suite), "--out", str(cases), "--no-report"]) == 2
    assert f"'{cases / 'a'}': holds 'thesis.csv'" in one_line(capsys.readouterr().err)
    assert (cases / "a" / "thesis.csv").is_file()


def test_files_added_to_an_earlier_report_folder_are_never_deleted(
    short, tmp_path, fake_runs, drawn, capsys
):
    """A notebook and a folder added to a report folder were deleted by the rerun. The
    rerun is refused instead (naming one), until the folder holds only what runs wrote:
    a run cannot tell a user's file being worked on from one left behind."""
    out = tmp_path / "v"
    args = ["validate", str(short), "--out", str(out)]
    assert main(args) == 0
    (out / "analysis.ipynb").write_text("{}")
    (out / "mine").mkdir()
    (out / "mine" / "fit.py").write_text("print('mine')\n")
    before = contents(out)
    capsys.readouterr()
    assert main(args) == 2
    assert "holds 'analysis.ipynb', which no run wrote" in one_line(capsys.readouterr().err)
    (out / "analysis.ipynb").rename(tmp_path / "analysis.ipynb")
    assert main(args) == 2
    assert "holds 'mine', which no run wrote" in one_line(capsys.readouterr().err)
    assert contents(out) == {k: v for k, v in before.items() if k != "analysis.ipynb"}
    (out / "mine" / "fit.py").rename(tmp_path / "fit.py")
    (out / "mine").rmdir()
    assert main(args) == 0  # only what runs wrote: replaced


# --- 3. a run holds its output folder -------------------------------------------------


@pytest.mark.parametrize("command", ["validate", "suite", "sweep", "uncertainty"])
def test_a_second_run_on_a_held_folder_is_refused(
    short, tmp_path, refuse_runs, held_elsewhere, capsys, command
):
    out = tmp_path / "o"
    args = {
        "validate": ["validate", str(short), "--no-report"],
        "suite": ["suite", "--file", str(two_cases(tmp_path, short)), "--no-report"],
        "sweep": ["sweep", str(tmp_path / "spec.toml"), "--resume"],
        "uncertainty": ["uncertainty", str(short), "--uncertainty", str(tmp_path / "u.toml")],
    }[command]
    (tmp_path / "spec.toml").write_text(f'scenario = "{short}"\n[grid]\n"rope.damping" = [0.01]\n')
    (tmp_path / "u.toml").write_text(
        '[uncertainty]\nsamples = 4\nmethod = "lhs"\n[[uncertainty.input]]\n'
        'key = "rope.damping"\ndistribution = "uniform"\nlow = 0.005\nhigh = 0.015\n'
    )
    with held_elsewhere(out) as holder:
        assert main([*args, "--out", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"--out '{out}': in use by another hoist run (process {holder.pid}" in line


#: ``hoist ARGS`` whose model runs wait until the file argv[1] exists
GATED = """
import os, sys, time
import hoist
from hoist.cli import main
simulate = hoist.simulate
def gated(*args, **kwargs):
    while not os.path.exists(sys.argv[1]):
        time.sleep(0.01)
    return simulate(*args, **kwargs)
hoist.simulate = gated
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("command", ["uncertainty", "sweep"])
def test_two_resumed_runs_at_once_run_each_case_once(tmp_path, command):
    """Two `--resume` runs at once on one --out left 8 rows of 4 distinct samples (or no
    samples.csv at all); two sweeps ran every case twice. The second is refused."""
    out, gate = tmp_path / "o", tmp_path / "go"
    if command == "uncertainty":
        (tmp_path / "u.toml").write_text(
            '[uncertainty]\nsamples = 4\nmethod = "lhs"\n[[uncertainty.input]]\n'
            'key = "rope.damping"\ndistribution = "uniform"\nlow = 0.005\nhigh = 0.015\n'
        )
        args = ["uncertainty", "paper-fig6", "--uncertainty", tmp_path / "u.toml"]
        args += ["--t-end", "3", "--no-plots"]
        table, runs = out / "samples.csv", 4
    else:
        (tmp_path / "spec.toml").write_text(
            'scenario = "paper-fig6"\nmodel = "galerkin"\n[fixed]\n"output.t_end" = 3.0\n'
            '"galerkin.basis" = "enriched"\n"galerkin.modes" = 5\n[grid]\n'
            '"rope.damping" = [0.005, 0.01, 0.015]\n'
        )
        args = ["sweep", tmp_path / "spec.toml", "--no-heat-map"]
        table, runs = out / "sweep.csv", 3
    args = [str(a) for a in [*args, "--out", out, "--resume", "--workers", "1"]]
    first = subprocess.Popen([sys.executable, "-c", GATED, str(gate), *args], text=True)
    try:
        wait_for(lambda: (tmp_path / ".o.lock").is_file(), "the first run's lock")
        second = hoist(*args)
        _, err = second.communicate(timeout=120)
    finally:
        gate.touch()
        first.wait(timeout=120)
    assert (first.returncode, second.returncode) == (0, 2)
    assert f"in use by another hoist run (process {first.pid}" in one_line(err)
    rows = [line.split(",")[0] for line in table.read_text().splitlines()[2:]]
    assert len(rows) == len(set(rows)) == runs


# --- 10.-11. a stop leaves no old verdict, no traceback, and the verdict's exit code ---


def convergence_study(short, out, *extra):
    """``hoist validate`` of the short scenario with its convergence study, returned
    once the study's worker processes run."""
    run = hoist("validate", short, "--no-report", "--convergence", "--out", out, *extra)
    wait_for(lambda: children(run.pid) or run.poll() is not None, "the study's workers")
    assert run.poll() is None, run.communicate()
    return run


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")
def test_a_rerun_killed_in_the_convergence_study_leaves_no_earlier_verdict(
    short, tmp_path, fake_runs
):
    """The earlier run's j.json (as_expected: true) stayed while the killed rerun exited
    non-zero: a CI step reading it saw the old PASS. The files go when the run starts."""
    verdicts = ["--json", tmp_path / "j.json", "--junit", tmp_path / "j.xml"]
    out = tmp_path / "v"
    args = ["validate", short, "--no-report", "--out", out, *verdicts]
    assert main([str(a) for a in args]) == 0
    assert json.loads((tmp_path / "j.json").read_text())["as_expected"]
    exports = contents(out)
    run = convergence_study(short, out, *verdicts)
    run.kill()
    run.communicate()
    assert not (tmp_path / "j.json").exists() and not (tmp_path / "j.xml").exists()
    assert contents(out) == exports


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")
@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGHUP, 129)])
def test_a_stop_during_the_convergence_study_is_one_line(short, tmp_path, signum, code):
    """Ctrl-C or a hang-up (to the whole process group, as a terminal sends them) showed
    the tracebacks of the study's worker processes, or an internal error."""
    run = convergence_study(short, tmp_path / "v")
    os.killpg(run.pid, signum)
    _, err = run.communicate(timeout=120)
    assert run.returncode == code
    lines = err.splitlines()  # what the compared runs finished is kept, then the stop
    assert lines[-1] == f"hoist: interrupted by {signum.name}; stopped without a verdict"
    assert all(line.startswith("hoist: kept what") for line in lines[:-1]), err


#: the tester's signal landing inside a fork of the worker pool, made certain: sent by a
#: fork callback, in the parent (where the interpreter dropped the raise and the run
#: went on) or in the child before its set-up
IN_A_FORK = """
import os, signal, sys
from hoist.cli import main
sent = []
def stop():
    if not sent:
        sent.append(True)
        os.kill(os.getpid(), signal.SIGINT)
        signal.sigtimedwait([], 0.2)  # the handler runs here, inside the callback
os.register_at_fork(**{sys.argv[1]: stop})
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("where", ["before", "after_in_child"])
def test_a_stop_in_a_fork_of_the_workers_is_never_ignored(tmp_path, where):
    """SIGINT 0.26 s into `hoist uncertainty --workers 2` printed a traceback and then
    finished all 64 samples with exit 0. A stop the parent receives stops it (exit 130,
    one line, samples kept for --resume); one only a new worker receives is ignored."""
    (tmp_path / "u.toml").write_text(
        '[uncertainty]\nsamples = 16\nmethod = "lhs"\n[[uncertainty.input]]\n'
        'key = "rope.damping"\ndistribution = "uniform"\nlow = 0.005\nhigh = 0.015\n'
    )
    args = ["uncertainty", "paper-fig6", "--uncertainty", tmp_path / "u.toml", "--t-end", "3"]
    args += ["--out", tmp_path / "o", "--workers", "2", "--no-plots"]
    done = subprocess.run(
        [sys.executable, "-c", IN_A_FORK, where, *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert "Traceback" not in done.stderr and "Exception ignored" not in done.stderr
    rows = (tmp_path / "o" / "samples.csv").read_text().splitlines()[2:]
    if where == "before":
        assert done.returncode == 130 and len(rows) < 16
        assert "interrupted by SIGINT" in done.stdout
    else:
        assert done.returncode == 0 and len(rows) == 16


#: ``hoist ARGS`` as the console script runs it, then a signal in the interpreter's exit
AFTER_THE_VERDICT = """
import os, signal, sys, time
from hoist.cli import main
sys.argv = ["hoist", *sys.argv[1:]]
code = main()
os.kill(os.getpid(), signal.SIGTERM)
time.sleep(0.3)
sys.exit(code)
"""


def test_a_signal_after_the_verdict_keeps_the_verdicts_exit_code(tmp_path):
    """A signal 20-200 ms after PASS (the interpreter's teardown) gave exit 143 with PASS
    printed and the JSON saying as_expected: true. From the verdict on, the exit code
    is the verdict's."""
    args = [SUITES / "ci-short-lowering.toml", "--no-report", "--no-convergence"]
    args += ["--out", tmp_path / "v", "--json", tmp_path / "j.json"]
    done = subprocess.run(
        [sys.executable, "-c", AFTER_THE_VERDICT, "validate", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.stdout.splitlines()[-1] == "PASS"
    assert json.loads((tmp_path / "j.json").read_text())["as_expected"] is True
    assert done.returncode == 0, done.stderr


# --- 12. an interrupted suite rerun leaves every earlier case folder whole -------------


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_an_interrupted_suite_rerun_changes_no_earlier_case_folder(
    short, tmp_path, fake_runs, drawn, signum
):
    out = tmp_path / "o"
    args = ["suite", "--file", str(two_cases(tmp_path, short)), "--out", str(out)]
    assert main(args) == 0
    earlier = {case: contents(out / case) for case in ("a", "b")}
    drawn.update(stop_in="b", signal=signum)
    assert main(args) == 128 + signum
    assert set(contents(out / "a")) == set(earlier["a"])  # replaced whole by this run's
    assert contents(out / "b") == earlier["b"]
    assert hidden(out) == []
    earlier = {k: v for k, v in contents(out / "a").items() if k != ".hoist-outputs"}
    fake_runs.update(stop_in="lumped", signal=signum)  # now in case a's model runs
    assert main(args) == 128 + signum
    kept = contents(out / "a")
    assert {k: kept[k] for k in earlier} == earlier
    assert "galerkin.partial.csv" in kept  # what finished, beside the earlier files
    fake_runs.update(stop_in=None)
    drawn.update(stop_in=None)
    assert main(args) == 0  # the partial files are a run's: the folder is replaced


#: ``hoist ARGS`` whose report writer hangs after its first page until it is killed
HANGING_REPORT = """
import sys, time
from hoist.cli import main
from hoist.validate.outputs import report
def write_report(validation, path):
    path.write_text("half a report")
    print("drawing", path.stem, flush=True)
    time.sleep(120)
report.write_report = write_report
sys.exit(main(sys.argv[1:]))
"""


def test_a_killed_suite_rerun_leaves_the_case_folders_and_the_next_run_clears_it(
    short, tmp_path, fake_runs, drawn
):
    """SIGKILL of a suite rerun left hidden .staging folders mixed into the output; the
    case folders stay as the earlier run left them and the next run clears the rest."""
    out = tmp_path / "o"
    args = ["suite", "--file", str(two_cases(tmp_path, short)), "--out", str(out)]
    assert main(args) == 0
    earlier = {k: v for k, v in contents(out).items() if k.startswith(("a/", "b/"))}
    run = subprocess.Popen(
        [sys.executable, "-c", HANGING_REPORT, *args], stdout=subprocess.PIPE, text=True
    )
    try:
        while run.stdout.readline().split() != ["drawing", "a"]:
            assert run.poll() is None, "the rerun ended before its report"
    finally:
        run.kill()
        run.wait()
    assert [p for p in hidden(out) if p.endswith(".staging")]  # what the kill left
    assert {k: v for k, v in contents(out).items() if k.startswith(("a/", "b/"))} == earlier
    assert main(args) == 0
    assert hidden(out) == []

"""hoist sweep: the same rows on every executor, failures as rows, resume, spec errors,
and the sweep's numbers against the closed-form quasi-static offset."""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

import hoist
from hoist.cli import main
from hoist.core.analytic import quasi_static_end_offset
from hoist.core.errors import ScenarioError
from hoist.studies.sweep import SweepTable, load_sweep, run_sweep
from hoist.studies.sweep import run as sweep_run
from hoist.studies.sweep.heatmap import write_heat_map
from hoist.studies.sweep.identity import case_id

#: 3 s of the Fig. 6 start on the converged basis: about 20 ms a case
SHORT = """
scenario = "paper-fig6"
model = "galerkin"
[fixed]
"output.t_end" = 3.0
"galerkin.basis" = "enriched"
"galerkin.modes" = 5
"""
GRID = """
[grid]
"conveyance.mass" = [40000.0, 66500.0]
"rope.damping" = [0.005, 0.01, 0.02]
"""


def write_spec(folder, text, name="spec.toml"):
    path = folder / name
    path.write_text(text)
    return path


def numbers(rows, spec=None):
    """Rows without the wall time, in the spec's case order (that of ``rows`` when no
    ``spec`` is given: run_sweep returns them so): what must not depend on the executor."""
    if spec is not None:
        order = {case_id(case.cells): case.index for case in spec.cases}
        rows = sorted(rows, key=lambda r: order[r["case"]])
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def written_rows(spec_path, out):
    """The rows of ``out/sweep.csv`` in the spec's order, as :func:`numbers` gives them."""
    spec = load_sweep(spec_path)
    return numbers(SweepTable(out / "sweep.csv", spec.columns).read(), spec)


@pytest.fixture(scope="module")
def grid_spec(tmp_path_factory):
    return write_spec(tmp_path_factory.mktemp("spec"), SHORT + GRID)


@pytest.fixture(scope="module")
def serial(grid_spec, tmp_path_factory):
    """The grid run in this process, one case after the other."""
    return run_sweep(grid_spec, tmp_path_factory.mktemp("serial"), workers=0)


def test_serial_rows_have_every_column(serial, grid_spec):
    spec = load_sweep(grid_spec)
    assert [tuple(r) for r in serial.rows] == [spec.columns] * 6
    assert spec.columns[:3] == ("case", "conveyance.mass", "rope.damping")
    assert [r["status"] for r in serial.rows] == ["ok"] * 6
    first = serial.rows[0]
    assert (first["conveyance.mass"], first["rope.damping"]) == ("40000.0", "0.005")
    assert float(first["peak_u1"]) > 0.0 and 0.0 < float(first["peak_u1_time"]) <= 3.0
    assert first["min_tension_channel"] in ("T1", "T2", "Ttop1", "Ttop2")


def test_heat_map_of_the_serial_rows(serial, grid_spec):
    picture = write_heat_map(load_sweep(grid_spec), serial.rows, serial.path.parent / "h.png")
    assert picture.is_file() and picture.stat().st_size > 10_000


def test_two_worker_processes_give_the_same_rows(serial, grid_spec, tmp_path):
    pooled = run_sweep(grid_spec, tmp_path, workers=2)
    assert numbers(pooled.rows) == numbers(serial.rows)


def test_dask_local_cluster_gives_the_same_rows(serial, grid_spec, tmp_path):
    distributed = pytest.importorskip("distributed")  # the [sweep] extra
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, dashboard_address=None, silence_logs=40
    ) as cluster:
        remote = run_sweep(grid_spec, tmp_path, scheduler=cluster.scheduler_address)
    assert numbers(remote.rows) == numbers(serial.rows)


def test_quasi_static_offset_scales_with_the_stiffness(tmp_path):
    """Under a slow, constant downward acceleration a with overdamped ropes (mu = 1 s:
    every mode's slow pole 1/mu, so 9 s leave e^-9 of the start-up transient) the peak
    end displacement is the quasi-static stretch at the last sample,
    |u(l)| = a l (m/2 + rho l/2) / EA, so it halves when EA doubles. Swept values that
    are two-rope lists (EA) and inline tables (no excitation) must reach the model."""
    spec = write_spec(
        tmp_path,
        """
scenario = "paper-fig6"
[fixed]
"motion.initial_length" = 500.0
"motion.travel" = 5.0
"motion.max_speed" = 0.5
"motion.acceleration" = 0.05
"excitation" = [{kind = "none"}, {kind = "none"}]
"rope.damping" = 1.0
"output.t_end" = 9.0
"galerkin.basis" = "enriched"
"galerkin.damping_model" = "material"
[grid]
"rope.axial_stiffness" = [[2.447e8, 2.447e8], [4.894e8, 4.894e8], [9.788e8, 9.788e8]]
""",
    )
    result = run_sweep(spec, tmp_path / "out", workers=0)
    scenario = load_sweep(spec).cases[0].scenario
    accel, t_end = 0.05, 9.0
    length = scenario.rope_kinematics(0, t_end).position
    half = scenario.suspended_mass / 2
    peaks = []
    for row, ea in zip(numbers(result.rows), (2.447e8, 4.894e8, 9.788e8), strict=True):
        expected = abs(quasi_static_end_offset(scenario.rope.density, ea, half, length, accel))
        for rope in ("u1", "u2"):
            actual = float(row[f"peak_{rope}"])
            error = abs(actual - expected) / expected
            assert error < 5e-4, (
                f"EA {ea:g} N, {rope}: actual {actual:.6g} m, desired {expected:.6g} m, "
                f"relative error {error:.2g}, tolerance 5e-4"
            )
            assert float(row[f"peak_{rope}_time"]) == pytest.approx(t_end)
        peaks.append(float(row["peak_u1"]))
        # the ends unload to (m/2)(g - a); the stiffness term of Kelvin-Voigt damping
        # lets the conveyance's acceleration overshoot a little at the start (0.03 %)
        quasi_static = half * (scenario.gravity - accel)
        low = float(row["min_tension"])
        assert quasi_static * (1 - 1e-3) < low < quasi_static, (low, quasi_static)
    ratios = np.array(peaks[:-1]) / np.array(peaks[1:])
    np.testing.assert_allclose(ratios, 2.0, rtol=2e-4, err_msg="peak offset against 1/EA")


def test_latin_hypercube_is_stratified_and_reproducible(tmp_path):
    """Each of the n equal bins of a range holds exactly one of n samples, for every grid
    point; the same seed gives the same cases (what resume relies on)."""
    text = (
        SHORT
        + """
[grid]
"conveyance.mass" = [40000.0, 66500.0]
[latin_hypercube]
samples = 8
seed = 3
[latin_hypercube.ranges]
"rope.damping" = [0.004, 0.02]
"lever.length" = [8.0, 12.0]
"""
    )
    spec = load_sweep(write_spec(tmp_path, text))
    assert len(spec.cases) == 16
    assert spec.swept_keys == ("conveyance.mass", "rope.damping", "lever.length")
    for mass in (40000.0, 66500.0):
        cases = [c for c in spec.cases if c.values["conveyance.mass"] == mass]
        for key, (low, high) in spec.latin_hypercube.ranges.items():
            bins = np.floor([(c.values[key] - low) / (high - low) * 8 for c in cases])
            assert sorted(bins) == list(range(8)), (key, bins)
        assert cases[0].scenario.lever.length == cases[0].values["lever.length"]
    assert [c.cells for c in load_sweep(spec.path).cases] == [c.cells for c in spec.cases]


@pytest.fixture
def faulty(monkeypatch):
    """hoist.simulate with a fault for one conveyance mass (the workers fork after it)."""

    def install(fault, mass=66500.0):
        real = hoist.simulate

        def simulate(scenario, model="galerkin", progress=None, **settings):
            if scenario.conveyance.mass == mass:
                fault(scenario, progress)
            return real(scenario, model, progress=progress, **settings)

        monkeypatch.setattr(hoist, "simulate", simulate)

    return install


def test_exception_in_a_worker_is_an_error_row(faulty, tmp_path):
    def crash(scenario, progress):
        raise RuntimeError("solver blew up\n  on two lines")

    faulty(crash)
    spec = write_spec(tmp_path, SHORT + '[grid]\n"conveyance.mass" = [40000.0, 66500.0]\n')
    result = run_sweep(spec, tmp_path / "out", workers=2)
    rows = numbers(result.rows)
    assert [r["status"] for r in rows] == ["ok", "error"]
    assert rows[1]["error"] == "RuntimeError: solver blew up on two lines"


def test_slow_case_times_out_at_its_progress_reports(faulty, tmp_path):
    def crawl(scenario, progress):
        for k in range(200):
            time.sleep(0.01)
            progress(k * 0.01)

    faulty(crawl)
    spec = write_spec(tmp_path, SHORT + '[grid]\n"conveyance.mass" = [40000.0, 66500.0]\n')
    rows = numbers(run_sweep(spec, tmp_path / "out", workers=0, time_limit=0.3).rows)
    assert rows[0]["status"] == "ok"
    assert rows[1]["error"].startswith("timed out after") and "limit 0.3 s" in rows[1]["error"]


def test_hung_worker_is_killed_and_the_others_finish(faulty, tmp_path, monkeypatch):
    """A case that never reports progress (stuck in compiled code) is cut off when its
    time limit and the grace period have passed; its worker is replaced."""
    monkeypatch.setattr(sweep_run, "KILL_GRACE_S", 0.5)
    faulty(lambda scenario, progress: time.sleep(3600))
    spec = write_spec(
        tmp_path, SHORT + '[grid]\n"conveyance.mass" = [40000.0, 66500.0, 50000.0, 60000.0]\n'
    )
    started = time.monotonic()
    rows = numbers(run_sweep(spec, tmp_path / "out", workers=2, time_limit=0.5).rows)
    assert time.monotonic() - started < 30.0
    assert [r["status"] for r in rows] == ["ok", "error", "ok", "ok"]
    assert rows[1]["error"] == "timed out: no answer 1 s after it started"


def test_dead_worker_is_found_and_the_others_finish(faulty, tmp_path):
    """A worker killed mid-case (a crash in compiled code, the OOM killer) takes the
    cases beside it down too; run alone again, only the culprit fails."""
    faulty(lambda scenario, progress: os.kill(os.getpid(), signal.SIGKILL))
    spec = write_spec(
        tmp_path, SHORT + '[grid]\n"conveyance.mass" = [40000.0, 66500.0, 50000.0, 60000.0]\n'
    )
    rows = numbers(run_sweep(spec, tmp_path / "out", workers=2).rows)
    assert [r["status"] for r in rows] == ["ok", "error", "ok", "ok"]
    assert "worker process died" in rows[1]["error"]


def test_resume_skips_finished_rows(serial, grid_spec, tmp_path, monkeypatch):
    """A killed sweep leaves finished rows and at worst an unterminated line: --resume
    drops that line, runs only the missing cases and ends with the full table."""
    out = tmp_path / "out"
    out.mkdir()
    lines = serial.path.read_text().splitlines(keepends=True)
    # the spec's hash, the column names, two rows and a cut third
    (out / "sweep.csv").write_text("".join(lines[:4]) + lines[4][:25])
    ran = []
    real = hoist.simulate
    monkeypatch.setattr(
        hoist, "simulate", lambda s, model, **kw: ran.append(s) or real(s, model, **kw)
    )
    result = run_sweep(grid_spec, out, workers=0, resume=True)
    assert (result.ran, result.skipped, len(ran)) == (4, 2, 4)
    assert numbers(result.rows) == numbers(serial.rows)
    table = SweepTable(result.path, tuple(result.rows[0])).read()
    assert numbers(table, load_sweep(grid_spec)) == numbers(serial.rows)
    ran.clear()
    again = run_sweep(grid_spec, out, workers=0, resume=True)
    assert (again.ran, again.skipped, ran) == (0, 6, [])


def test_resume_refuses_another_specs_table(serial, tmp_path):
    other = write_spec(tmp_path, SHORT + '[grid]\n"conveyance.mass" = [50000.0]\n')
    with pytest.raises(hoist.HoistError, match="written by another spec"):
        run_sweep(other, serial.path.parent, resume=True)
    with pytest.raises(hoist.HoistError, match="pass --resume"):
        run_sweep(other, serial.path.parent)


def test_interrupt_keeps_finished_rows_then_resume_finishes(faulty, tmp_path, capsys):
    """SIGTERM to the sweep (sent here by a worker to its parent, as the system would):
    exit 143, the finished rows kept whole, and --resume runs only the rest."""
    faulty(lambda scenario, progress: os.kill(os.getppid(), signal.SIGTERM) or time.sleep(5))
    masses = [40000.0, 45000.0, 50000.0, 55000.0, 66500.0]
    spec = write_spec(tmp_path, SHORT + f'[grid]\n"conveyance.mass" = {masses}\n')
    args = ["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "1"]
    assert main(args) == 128 + signal.SIGTERM
    assert "rows kept" in capsys.readouterr().out
    kept = SweepTable(tmp_path / "out" / "sweep.csv", load_sweep(spec).columns).read()
    assert [r["status"] for r in kept] == ["ok"] * 4
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(hoist, "simulate", hoist.api.simulate)
        assert main([*args, "--resume"]) == 0
    assert "1 run, 4 already done" in capsys.readouterr().out


def test_workers_are_bounded_by_the_cores_and_the_cases(tmp_path, capsys):
    """Issue 28, item 15: --workers 3000 forked 3000 workers (2,462 processes, 6.5 GB)
    for a handful of cases; --workers with --scheduler was silently ignored."""
    from hoist.studies.sweep.executors import cores, local_workers

    assert local_workers(3000, 2) == min(cores(), 2)
    assert local_workers(None, 1) == 1 and local_workers(0, 5) == 0
    spec = write_spec(tmp_path, SHORT + '[grid]\n"rope.damping" = [0.005, 0.01]\n')
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "3000"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first == (
        f"sweep {spec}: 2 galerkin cases on {min(cores(), 2)} local worker processes "
        f"(--workers 3000: at most one per core, {cores()}, and per run, 2)"
    )
    both = ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"]
    assert main(["sweep", str(spec), "--out", str(tmp_path / "d"), *both]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "give one of them" in captured.err


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_a_full_disk_names_the_table(tmp_path, capsys):
    """Issue 28: a full disk during a sweep was "cannot write (standard output)"; the
    table is written through a descriptor, which names no file. /dev/full stands in."""
    spec = write_spec(tmp_path, SHORT + '[grid]\n"rope.damping" = [0.005]\n')
    table = tmp_path / "o" / "sweep.csv"
    table.parent.mkdir()
    table.symlink_to("/dev/full")
    assert main(["sweep", str(spec), "--out", str(table.parent), "--workers", "0"]) == 1
    err = capsys.readouterr().err
    assert err == f"hoist: error: cannot write '{table}': No space left on device\n"


@pytest.mark.parametrize(
    "text, key, reason",
    [
        (SHORT + '[grid]\n"rope.dampng" = [0.1]\n', 'grid."rope.dampng"', "unknown key"),
        (SHORT + '[grid]\n"rope.damping" = 0.1\n', 'grid."rope.damping"', "non-empty list"),
        (SHORT + '[grid]\n"rope.damping" = [0.1, 0.1]\n', 'grid."rope.damping"', "twice"),
        (
            SHORT + '[grid]\n"rope.damping" = [0.01, -0.01]\n',
            "rope.damping",
            "must not be negative (got -0.01), in sweep case 1 (rope.damping = -0.01)",
        ),
        (SHORT.replace("[fixed]", "[gird]"), "gird", "did you mean 'grid'"),
        (SHORT, "grid", "give a [grid] or a [latin_hypercube]"),
        (SHORT.replace('"galerkin"', '"fem"') + GRID, "model", "must be one of"),
        (SHORT + '[grid]\n"output.t_end" = [1.0]\n', 'grid."output.t_end"', "already set"),
        (
            SHORT + "[latin_hypercube]\nsamples = 4\n[latin_hypercube.ranges]\n"
            '"rope.damping" = [0.02, 0.01]\n',
            'latin_hypercube.ranges."rope.damping"',
            "low < high",
        ),
        (SHORT + "[latin_hypercube]\nsamples = 0\n", "latin_hypercube.samples", "positive integer"),
        (SHORT + GRID + '[heat_map]\nx = "lever.mass"\n', "heat_map.x", "not a swept key"),
        (SHORT + GRID + '[heat_map]\nvalues = ["error"]\n', "heat_map.values", "each must be one"),
    ],
)
def test_spec_errors_are_one_line_before_any_case_runs(
    text, key, reason, tmp_path, capsys, monkeypatch
):
    monkeypatch.setattr(hoist, "simulate", lambda *a, **k: pytest.fail("a case ran"))
    spec = write_spec(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_sweep(spec)
    assert (info.value.key, reason in info.value.reason) == (key, True), str(info.value)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"'{key}'" in err and reason in err
    assert not (tmp_path / "out" / "sweep.csv").exists()


def test_shipped_example_spec_reads():
    """docs/examples/sweep-fig6.toml, the sweeps page's figure: 5 x 4 converged full runs."""
    from pathlib import Path

    spec = load_sweep(Path(__file__).parents[2] / "docs" / "examples" / "sweep-fig6.toml")
    assert len(spec.cases) == 20 and spec.heat_map.values == ("peak_u1", "peak_u2")
    assert {c.scenario.galerkin.basis for c in spec.cases} == {"enriched"}
    assert spec.cases[-1].scenario.conveyance.mass == 75000.0


@pytest.mark.parametrize(
    ("grid", "code", "statuses", "counts", "listed"),
    [
        # a time step that does not divide output.dt is refused by the solver, not by the
        # scenario: the case becomes an error row naming the key, the others still run
        ('"galerkin.time_step" = [0.005, 0.003]', 1, ["ok", "error"], "1 ok, 0 warning", "0.003"),
        # lowering at 15 m/s^2 > g slackens the ropes: the tester saw status "ok"; it is
        # "warning" with the validity text, counted, and the sweep still exits 0
        ('"motion.acceleration" = [1.0, 15.0]', 0, ["ok", "warning"], "1 ok, 1 warning", "15.0"),
    ],
)
def test_failed_and_invalid_cases_are_rows_counted_and_listed(
    tmp_path, capsys, grid, code, statuses, counts, listed
):
    spec = write_spec(tmp_path, SHORT + f"[grid]\n{grid}\n")
    assert main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "2"]) == code
    rows = written_rows(spec, tmp_path / "o")
    assert [r["status"] for r in rows] == statuses
    assert (rows[1]["peak_u1"] == "") == bool(code)  # an error row has no numbers
    reason = rows[1]["error"] or rows[1]["warnings"]
    assert ("galerkin.time_step" if code else "goes slack") in reason
    out = capsys.readouterr().out
    failed = 1 if code else 0
    assert f"{counts} (outside the models' validity), {failed} failed of 2 cases" in out
    assert f"case {rows[1]['case']} ({grid.split(' = ')[0].strip(chr(34))} = {listed})" in out
    assert reason in out


def _children(pid: int) -> set[int]:
    tasks = f"/proc/{pid}/task"
    found = set()
    for task in os.listdir(tasks):
        with open(f"{tasks}/{task}/children") as fh:
            found |= {int(c) for c in fh.read().split()}
    return found


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc/self/task"), reason="needs Linux /proc")
def test_workers_exit_when_the_sweep_is_killed(tmp_path):
    """``kill -9`` of ``hoist sweep`` left its workers running their cases: they now die
    with their parent."""
    import subprocess
    import sys

    spec = write_spec(
        tmp_path,
        SHORT.replace('"output.t_end" = 3.0', '"output.t_end" = 160.0')
        + '[grid]\n"conveyance.mass" = [40000.0, 50000.0, 60000.0]\n',
    )
    sweep = subprocess.Popen(
        [sys.executable, "-m", "hoist", "sweep", str(spec), "--out", str(tmp_path / "o")]
        + ["--workers", "2"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 60.0
        while len(workers := _children(sweep.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.2)
        assert len(workers) >= 2, "the workers did not start"
        time.sleep(1.0)  # past their initializer
    finally:
        sweep.kill()
        sweep.wait()
    deadline = time.monotonic() + 10.0
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(_alive(w) for w in workers)


@pytest.mark.parametrize(
    ("old", "new", "named"),
    [
        ("[fixed]\n", '[fixed]\n"rope.density" = 8.5\n', "fixed.rope.density: (none) -> 8.5"),
        ('"galerkin.modes" = 5', '"galerkin.modes" = 6', "fixed.galerkin.modes: 5 -> 6"),
        ('model = "galerkin"', 'model = "lumped"', 'model: "galerkin" -> "lumped"'),
    ],
)
def test_resume_under_a_changed_spec_is_refused_naming_the_change(
    serial, grid_spec, tmp_path, old, new, named
):
    """Changing [fixed] (or the base scenario, or the model) and resuming reported the old
    rows as done. The spec's hash heads the table; a different one is refused (exit 2)
    naming what changed."""
    out = tmp_path / "out"
    out.mkdir()
    for name in ("sweep.csv", "sweep.csv.json"):
        (out / name).write_bytes((serial.path.parent / name).read_bytes())
    changed = write_spec(tmp_path, grid_spec.read_text().replace(old, new, 1))
    with pytest.raises(hoist.HoistError, match="written by another spec") as caught:
        run_sweep(changed, out, workers=0, resume=True)
    assert named in str(caught.value)
    assert main(["sweep", str(changed), "--out", str(out), "--resume", "--workers", "0"]) == 2


def test_an_inserted_grid_value_keeps_the_ids_and_runs_only_its_cases(serial, grid_spec, tmp_path):
    """Inserting a grid value shifted the positional ids (two cases shared one): ids come
    from the values, the old rows are kept and only the new cases run."""
    out = tmp_path / "out"
    out.mkdir()
    for name in ("sweep.csv", "sweep.csv.json"):
        (out / name).write_bytes((serial.path.parent / name).read_bytes())
    inserted = grid_spec.read_text().replace("[0.005, 0.01, 0.02]", "[0.005, 0.0075, 0.01, 0.02]")
    spec = write_spec(tmp_path, inserted)
    result = run_sweep(spec, out, workers=0, resume=True)
    assert (result.ran, result.skipped) == (2, 6)
    ids = [r["case"] for r in result.rows]
    assert len(set(ids)) == 8
    assert set(r["case"] for r in serial.rows) <= set(ids)

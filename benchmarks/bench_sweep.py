"""Throughput of ``hoist sweep``: cases per second on local worker processes and through
a local Dask cluster, on the same 200-case Galerkin grid, and whether the rows agree.

Each way of running is timed ``--repeats`` times (the median is reported); the Dask
cluster (``LocalCluster``, one single-threaded worker process per core) is started once
and its start-up is reported apart. The rows of every run, without the wall-time
column, must be identical to those of the in-process run.

    python benchmarks/bench_sweep.py [--repeats 3] [--t-end 10] [--workers 2]

``run(quick)`` gives ``benchmarks/run.py`` one row per way of running (``quick``: cases of
2 s, one run each); the target is 40 cases/s on the local worker processes.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from common import cpu_seconds, row

from hoist.studies.sweep import load_sweep, run_sweep

SPEC = """
scenario = "paper-fig6"
model = "galerkin"
[fixed]
"output.t_end" = {t_end}
"galerkin.basis" = "enriched"
"galerkin.modes" = 5
"galerkin.damping_model" = "material"
[grid]
"conveyance.mass" = {masses}
"rope.axial_stiffness" = {stiffnesses}
"""


def numbers(rows):
    # run_sweep returns the rows in the spec's case order
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


#: cases per second the local worker processes must reach (issue 20, target 6)
TARGET_RATE = 40.0


def timed(spec, folder: Path, repeats: int, **how) -> tuple[list[float], list[dict], float]:
    """Rates (cases/s) of ``repeats`` sweeps, the rows of the last, and the median CPU time
    of a sweep (this process and the worker processes it waited for), s."""
    rates, rows, cpus = [], None, []
    for k in range(repeats):
        cpu = cpu_seconds()
        result = run_sweep(spec, folder / f"run{k}", **how)
        cpus.append(cpu_seconds() - cpu)
        assert not result.failed, result.failed[:3]
        rates.append(result.ran / result.wall_time_s)
        rows = numbers(result.rows)
    return rates, rows, statistics.median(cpus)


def sweeps(repeats: int, t_end: float, workers: int) -> tuple[int, dict]:
    """Number of cases, and per way of running: (rates, rows, CPU s) of :func:`timed`."""
    masses = [40000.0 + 1500.0 * k for k in range(20)]
    stiffnesses = [[ea, ea] for ea in (3e8 + 0.4e8 * k for k in range(10))]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        spec_path = folder / "bench.toml"
        spec_path.write_text(SPEC.format(t_end=t_end, masses=masses, stiffnesses=stiffnesses))
        started = time.perf_counter()
        spec = load_sweep(spec_path)
        print(
            f"{len(spec.cases)} Galerkin cases of {t_end:g} s (enriched, n = 5); "
            f"spec read and every case built in {time.perf_counter() - started:.2f} s"
        )
        results = {}
        results["in this process"] = timed(spec, folder / "serial", repeats, workers=0)
        results[f"{workers} local worker processes"] = timed(
            spec, folder / "local", repeats, workers=workers
        )
        from dask.distributed import LocalCluster

        started = time.perf_counter()
        with LocalCluster(
            n_workers=workers, threads_per_worker=1, dashboard_address=None, silence_logs=40
        ) as cluster:
            up = time.perf_counter() - started
            results[f"Dask LocalCluster, {workers} workers x 1 thread"] = timed(
                spec, folder / "dask", repeats, scheduler=cluster.scheduler_address
            )
        print(f"(LocalCluster start-up {up:.1f} s, not counted)")
    return len(spec.cases), results


def run(quick: bool) -> list[dict]:
    """One row per way of running the 200-case sweep."""
    workers = os.cpu_count() or 1
    t_end, repeats = (2.0, 1) if quick else (10.0, 2)
    count, results = sweeps(repeats, t_end, workers)
    reference = results["in this process"][1]
    load = os.getloadavg()[0]
    out = []
    for name, (rates, rows, cpu) in results.items():
        rate = statistics.median(rates)
        local = "local worker" in name
        met = (rate >= TARGET_RATE and rows == reference) if local and not quick else None
        if met is False and rows != reference:
            reason = "the rows differ from those of the in-process run"
        elif met is False:
            # the CPU time depends far less than the wall time on what else runs
            reason = (
                f"load average {load:.1f} on {workers} cores after the runs (the sweep's own "
                f"workers are {workers} of it), best run {max(rates):.1f} cases/s; the "
                f"sweep's CPU time, {1e3 * cpu / count:.1f} ms per case, makes "
                f"{workers * count / cpu:.0f} cases/s on {workers} idle cores"
            )
        else:
            reason = ""
        out.append(
            row(
                f"sweep of {count} Galerkin cases of {t_end:g} s, {name}",
                "python benchmarks/run.py --only sweep" + (" --quick" if quick else ""),
                count / rate,
                cpu,
                accuracy=f"{rate:.1f} cases/s; "
                + (
                    f"{workers * count / cpu:.0f} cases/s on {workers} idle cores from the CPU "
                    "time; "
                    if local
                    else ""
                )
                + ("rows identical to the in-process run" if rows == reference else "ROWS DIFFER")
                + ("; CPU without the Dask worker processes" if "Dask" in name else ""),
                target=f">= {TARGET_RATE:g} cases/s" if local and not quick else "",
                met=met,
                repeats=repeats,
                reason=reason,
            )
        )
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--t-end", type=float, default=10.0, help="simulated s per case")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    _, results = sweeps(args.repeats, args.t_end, args.workers)
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"load average at the end (1, 5, 15 min): {load} on {os.cpu_count()} cores")
    reference = results["in this process"][1]
    for name, (rates, rows, _) in results.items():
        same = "identical rows" if rows == reference else "ROWS DIFFER"
        runs = ", ".join(f"{r:.1f}" for r in rates)
        print(f"{name:<40} median {statistics.median(rates):6.1f} cases/s (runs: {runs}); {same}")


if __name__ == "__main__":
    main()

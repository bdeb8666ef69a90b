"""Propagate a scenario's input uncertainty through one model, on the sweep executors.

:func:`run_uncertainty` runs the nominal scenario (its time gives the cost estimate),
then every sample of the design as a sweep case, and writes into the output folder

- ``samples.csv``: one row per sample as it finishes (the sweep table's columns: the
  sampled keys, ``status``, ``error``, ``peak_u1``, ..., then the scalar outputs of
  :data:`~hoist.studies.uncertainty.statistics.SCALAR_OUTPUTS`), headed by the study's
  identity like a sweep's (``samples.csv.json``); ``--resume`` skips the samples that
  have a row, and refuses a folder another scenario or model wrote;
- ``runs/case-NNNNN.npz``: each sample's channels on the band grid (written before its
  row, so a row always has its file) and ``nominal.npz``;
- ``bands.csv``: per channel, the nominal run and the mean, std, 2.5 % and 97.5 % over
  the samples at each time;
- ``summary.json`` (schema-versioned): inputs, scalar statistics, Sobol indices;
- ``bands.png`` and, with ``method = "saltelli"``, ``sensitivity.png``.
"""

from __future__ import annotations

import csv
import functools
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import hoist
from hoist.core.channels import COMPARED_CHANNELS
from hoist.core.errors import HoistError, SimulationError
from hoist.core.files import atomic_open, atomic_paths, check_writable_folder, write_text
from hoist.core.scenario import Scenario
from hoist.studies.sweep.executors import local_workers
from hoist.studies.sweep.identity import scenario_identity
from hoist.studies.sweep.run import run_case, run_cases
from hoist.studies.sweep.spec import Case
from hoist.studies.sweep.table import RESULT_COLUMNS, SweepTable
from hoist.studies.uncertainty.design import Design, make_design
from hoist.studies.uncertainty.statistics import (
    SCALAR_OUTPUTS,
    band,
    band_channels,
    scalar_outputs,
    sobol_indices,
    summary,
)

#: version of the layout of ``summary.json``
SCHEMA_VERSION = 1
#: the scalar outputs after the sweep's own result columns (peak_u1, peak_u2 are there)
EXTRA_COLUMNS = tuple(c for c in SCALAR_OUTPUTS if c not in RESULT_COLUMNS)


def sample_outputs(history, scenario: Scenario) -> dict:
    """The extra row entries of one sample: its scalar outputs, and its band channels
    under ``"bands"`` (taken off the row and stored beside it)."""
    out = scalar_outputs(history, scenario)
    row = {c: repr(out[c]) if c in out else "" for c in EXTRA_COLUMNS}
    row["bands"] = band_channels(history)
    return row


@dataclass(frozen=True)
class UncertaintyResult:
    """What :func:`run_uncertainty` did and found.

    Attributes
    ----------
    out : Path
        The output folder.
    rows : list of dict
        Every row of ``samples.csv`` (earlier ones of a resumed run included).
    ran, skipped : int
        Samples run by this call, and samples already done.
    summary : dict
        The content of ``summary.json``.
    wall_time_s : float
        Wall time of this call, s.
    """

    out: Path
    rows: list[dict[str, str]]
    ran: int
    skipped: int
    summary: dict
    wall_time_s: float

    @property
    def failed(self) -> list[dict[str, str]]:
        return [r for r in self.rows if r["status"] != "ok"]


def _save(path: Path, arrays: dict[str, np.ndarray]) -> None:
    with atomic_paths(path) as (tmp,), tmp.open("wb") as fh:
        np.savez(fh, **arrays)


def _load(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as data:
        return {k: data[k] for k in data.files}


def cost_estimate(runs: int, nominal_s: float, workers: int | None) -> str:
    """One line: runs x the nominal run's time, and the wall time on ``workers`` (None:
    a Dask cluster, whose size is not known here)."""
    total = runs * nominal_s
    where = (
        "shared by the Dask cluster's worker threads"
        if workers is None
        else f"about {total / max(workers, 1):.4g} s on {max(workers, 1)} worker(s)"
    )
    return f"{runs} runs x {nominal_s:.3g} s (the nominal run) = {total:.4g} s of compute, {where}"


def run_uncertainty(
    scenario: Scenario,
    out: str | Path,
    *,
    model: str = "galerkin",
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    time_limit: float | None = 600.0,
    plots: bool = True,
    report: Callable[[str], None] = lambda line: None,
) -> UncertaintyResult:
    """Run the design of ``scenario.uncertainty`` through ``model`` into ``out``.

    Parameters
    ----------
    scenario : Scenario
        With an ``[uncertainty]`` table.
    out : str or Path
        Output folder, created if needed.
    model : str
        "galerkin" or "lumped".
    workers, scheduler, resume, time_limit
        As for :func:`hoist.studies.sweep.run_sweep`.
    plots : bool
        Draw ``bands.png`` and ``sensitivity.png``.
    report : callable
        Receives the cost estimate before the samples start.

    Raises
    ------
    ScenarioError
        For a bad ``[uncertainty]`` (before any run).
    HoistError
        For bad options or an output folder of another design (``resume``).
    SimulationError
        When the nominal run fails.
    """
    design = make_design(scenario)
    out = check_writable_folder(out, "--out")
    keys = tuple(design.values)
    columns = ("case", *keys, *RESULT_COLUMNS, *EXTRA_COLUMNS)
    # the scenario (its [uncertainty] included) and the model: a resume with other
    # distributions, seed or base case is refused, not mixed into these samples
    table = SweepTable(out / "samples.csv", columns, scenario_identity(scenario, model))
    if (out / "samples.csv").is_file() and not resume:
        raise HoistError(f"--out: {table.path} exists; pass --resume to continue, or remove it")
    started = time.perf_counter()
    nominal = _nominal(design, model, out / "nominal.npz", resume)
    slots = None if scheduler else local_workers(workers, design.runs)
    report(cost_estimate(design.runs, nominal["wall_time_s"], slots))
    # built after the estimate: each sample's scenario is checked as a file's
    cases = [Case(i, design.sample(i), design.scenario(i)) for i in range(design.runs)]
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)

    def keep(case: Case, result: dict) -> None:
        arrays = result.pop("bands", None)
        if arrays is None:  # a failed sample: no outputs, and no file
            result.update(dict.fromkeys(EXTRA_COLUMNS, ""))
        else:
            _save(runs / f"case-{case.index:05d}.npz", arrays)

    rows, ran = run_cases(
        cases,
        table,
        keys,
        model,
        workers=workers,
        scheduler=scheduler,
        resume=resume,
        time_limit=time_limit,
        task=functools.partial(run_case, extra=sample_outputs),
        keep=keep,
        desc="uncertainty",
        # the sample number: it names the sample's file in runs/ and orders the bands
        case_name=lambda case: str(case.index),
    )
    found = analyse(design, model, rows, nominal, runs)
    _write_bands(out / "bands.csv", found.pop("_bands"), nominal)
    found["wall_time_s"] = time.perf_counter() - started
    write_text(out / "summary.json", json.dumps(found, indent=2, allow_nan=True) + "\n")
    if plots and found["completed"]:  # no band without a completed sample
        from hoist.studies.uncertainty.plots import write_bands_plot, write_sensitivity_plot

        write_bands_plot(read_bands(out / "bands.csv"), out / "bands.png", design.nominal.name)
        if found["sobol"]:
            write_sensitivity_plot(found, out / "sensitivity.png")
    return UncertaintyResult(
        out, rows, ran, design.runs - ran, found, time.perf_counter() - started
    )


def _nominal(design: Design, model: str, path: Path, resume: bool) -> dict:
    """The nominal run's band channels, scalar outputs and wall time (kept in ``path``)."""
    if resume and path.is_file():
        data = _load(path)
        return {k: (float(v) if v.ndim == 0 else v) for k, v in data.items()}
    started = time.perf_counter()
    history = hoist.simulate(design.nominal, model=model)
    if history.partial:
        raise SimulationError(
            f"the nominal run stopped at t = {history.t[-1]:.3f} s "
            f"({history.meta.get('stop_reason', 'stopped early')})"
        )
    data = {
        **band_channels(history),
        **{f"scalar_{k}": v for k, v in scalar_outputs(history, design.nominal).items()},
        "wall_time_s": time.perf_counter() - started,
    }
    _save(path, data)
    return data


def analyse(design: Design, model: str, rows: list[dict], nominal: dict, runs: Path) -> dict:
    """The statistics of the finished samples, as the plain data of ``summary.json``
    (plus ``"_bands"``: channel -> :class:`~hoist.studies.uncertainty.statistics.Band`)."""
    ok = sorted((r for r in rows if r["status"] == "ok"), key=lambda r: int(r["case"]))
    settings = design.settings
    outputs = [c for c in SCALAR_OUTPUTS if ok and ok[0][c] != ""]
    found: dict = {
        "schema_version": SCHEMA_VERSION,
        "scenario": design.nominal.name,
        "model": model,
        "method": settings.method,
        "samples": settings.samples,
        "seed": settings.seed,
        "runs": design.runs,
        "completed": len(ok),
        "failed": len(rows) - len(ok),
        "inputs": [_input_entry(item, design) for item in settings.inputs],
        "nominal": {k: float(nominal[f"scalar_{k}"]) for k in outputs},
        "outputs": {},
        "sobol": {},
        "sobol_note": "",
    }
    for name in outputs:
        found["outputs"][name] = {
            "unit": SCALAR_OUTPUTS[name][0],
            **summary([float(r[name]) for r in ok]),
        }
    if settings.method == "saltelli":
        if len(ok) == design.runs:
            for name in outputs:
                y = np.array([float(r[name]) for r in ok])
                found["sobol"][name] = sobol_indices(design.names, y, seed=settings.seed)
        else:
            found["sobol_note"] = (
                f"no Sobol indices: {design.runs - len(ok)} of {design.runs} runs failed, "
                "and the Saltelli estimators need every run"
            )
    else:
        found["sobol_note"] = 'Sobol indices need method = "saltelli"'
    channels = {c: [] for c in COMPARED_CHANNELS}
    for row in ok:
        arrays = _load(runs / f"case-{int(row['case']):05d}.npz")
        for c in channels:
            channels[c].append(arrays[c])
    found["_bands"] = {c: band(np.array(v)) for c, v in channels.items() if v}
    return found


def _input_entry(item, design: Design) -> dict:
    entry = {
        k: getattr(item, k)
        for k in ("relative_std", "std", "low", "high", "mode")
        if getattr(item, k) is not None
    }
    return {
        "key": item.name,
        "distribution": item.distribution,
        **entry,
        "each": item.each,
        "truncated": item.name in design.truncated,
    }


def _write_bands(path: Path, bands: dict, nominal: dict) -> None:
    """``bands.csv``: t, then per channel its nominal, mean, std, p2.5 and p97.5."""
    columns = ["t"]
    data = [nominal["t"]]
    for c, b in bands.items():
        columns += [f"{c}_{k}" for k in ("nominal", "mean", "std", "p2.5", "p97.5")]
        data += [nominal[c], b.mean, b.std, b.low, b.high]
    with atomic_open(path, newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(columns)
        for values in zip(*data, strict=True):
            writer.writerow([repr(float(v)) for v in values])


def read_bands(path: str | Path) -> dict[str, np.ndarray]:
    """``bands.csv`` as column name -> array."""
    path = Path(path)
    with path.open(newline="", encoding="utf-8") as fh:
        lines = list(csv.reader(fh))
    if not lines or lines[0][0] != "t":
        raise HoistError(f"{path} is not a bands.csv of hoist uncertainty")
    values = np.array(lines[1:], dtype=float)
    return {name: values[:, i] for i, name in enumerate(lines[0])}


def sensitivity_table(found: dict) -> str:
    """The Sobol indices of ``summary.json`` as a Markdown table (empty without them)."""
    if not found["sobol"]:
        return ""
    lines = ["| output | input | S1 | +- | ST | +- |", "|---|---|---|---|---|---|"]
    for output, indices in found["sobol"].items():
        for name, s in indices.items():
            lines.append(
                f"| {output} | {name} | {s['S1']:.3f} | {s['S1_conf']:.3f} | "
                f"{s['ST']:.3f} | {s['ST_conf']:.3f} |"
            )
    return "\n".join(lines)


def statistics_table(found: dict) -> str:
    """The scalar outputs' statistics of ``summary.json`` as a Markdown table."""
    lines = [
        "| output | unit | nominal | mean | std | 2.5 % | 97.5 % |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, s in found["outputs"].items():
        nominal = found["nominal"].get(name, math.nan)
        lines.append(
            f"| {name} | {s['unit']} | {nominal:.5g} | {s['mean']:.5g} | {s['std']:.3g} | "
            f"{s['p2.5']:.5g} | {s['p97.5']:.5g} |"
        )
    return "\n".join(lines)


__all__ = [
    "SCHEMA_VERSION",
    "UncertaintyResult",
    "read_bands",
    "run_uncertainty",
    "sensitivity_table",
    "statistics_table",
]

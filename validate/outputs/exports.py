"""CSV and TSV exports of a validation for ADAMS and MATLAB users."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hoist.core.files import atomic_open, record_outputs, write_text
from hoist.core.results import partial_path, sidecar_path
from hoist.validate.convergence import STUDIED, Budget, ConvergenceStudy
from hoist.validate.gate import write_metric_table

if TYPE_CHECKING:
    from hoist.validate.validation import Validation


def write_results(validation: Validation, out_dir: Path, suffix: str = ".csv") -> list[Path]:
    """Export both time histories and the metric table for ADAMS and MATLAB users.

    Writes ``galerkin<suffix>``, ``lumped<suffix>``, ``paper-model<suffix>`` (the
    paper's formulation, when run) and ``reference<suffix>`` (with ``--reference``),
    each with ``.json`` metadata beside it,
    ``metrics<suffix>``, ``convergence<suffix>`` and ``budget<suffix>`` (with the study)
    and ``scenario.toml``
    (the compared scenario) into ``out_dir``; ``suffix`` is ".csv" or ".tsv"
    (tab-separated, for ADAMS spline import).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [h.save(out_dir / f"{m}{suffix}") for m, h in validation.histories.items()]
    paths.append(
        write_metric_table(
            validation.comparisons,
            validation.gates,
            out_dir / f"metrics{suffix}",
            unchecked=validation.unchecked,
        )
    )
    if validation.convergence is not None:
        paths.append(
            write_convergence_table(validation.convergence, out_dir / f"convergence{suffix}")
        )
        if validation.convergence.budget is not None:
            budget = validation.convergence.budget
            paths.append(write_budget_table(budget, out_dir / f"budget{suffix}"))
    scenario_file = out_dir / "scenario.toml"
    write_text(scenario_file, validation.scenario.to_toml())
    paths.append(scenario_file)
    return paths


def write_convergence_table(study: ConvergenceStudy, path: Path) -> Path:
    """One row per refinement level.

    Columns: family, level (n, m or s; 0 for the extrapolated estimate), against (the
    run the rel_l2 and corr columns compare with: the other model's compared run),
    rel_l2 and correlation of u1 and u2, wall time in s (nan: not run), compared (1 for
    the compared run itself), observed_order (fitted to three or more levels of the
    family; empty otherwise) and uncertainty (the level's estimated numerical error,
    relative L2 of u1 and u2 together, with Roache's factor of safety; empty: none).
    """
    path = Path(path)
    with atomic_open(path, newline="") as fh:
        writer = csv.writer(fh, delimiter="\t" if path.suffix.lower() == ".tsv" else ",")
        writer.writerow(
            ["family", "level", "against"]
            + [f"rel_l2_{c}" for c in STUDIED]
            + [f"corr_{c}" for c in STUDIED]
            + ["wall_time_s", "compared", "observed_order", "uncertainty"]
        )
        for r in study.rows:
            writer.writerow(
                [r.family, f"{r.level:g}", study.against(r)]
                + [f"{r.rel_l2[c]:.6g}" for c in STUDIED]
                + [f"{r.correlation[c]:.8f}" for c in STUDIED]
                + [f"{r.wall_time_s:.2f}", int(r.compared)]
                + [_number(r.observed_order, ".4g"), _number(r.uncertainty, ".6g")]
            )
    return path


def write_budget_table(budget: Budget, path: Path) -> Path:
    """The error budget, one row per line of it.

    Columns: item (``distance``, ``term``, ``model_form``), name (the term, e.g. ``dx``,
    ``galerkin h``), value (relative L2 of u1 and u2 together; empty: not estimated),
    uncertainty (of the model form), source (the family that gave it, or how the model
    form was found).
    """
    path = Path(path)
    rows = [("distance", budget.distance_label, budget.distance, float("nan"), "")]
    rows += [
        ("term", k, v, float("nan"), budget.sources.get(k, "")) for k, v in budget.terms.items()
    ]
    rows += [("term", k, float("nan"), float("nan"), "not estimated") for k in budget.missing]
    form = budget.model_form
    if form is not None:
        rows.append(
            ("model_form", "converged difference", form.difference, form.uncertainty, form.how)
        )
    with atomic_open(path, newline="") as fh:
        writer = csv.writer(fh, delimiter="\t" if path.suffix.lower() == ".tsv" else ",")
        writer.writerow(["item", "name", "value", "uncertainty", "source"])
        for item, name, value, error, source in rows:
            writer.writerow([item, name, _number(value, ".6g"), _number(error, ".6g"), source])
    return path


def keep_interrupted(stop, out: Path, suffix: str = ".csv") -> list[Path]:
    """Write what an interrupted validation finished, each marked partial, beside the
    folder's complete exports (``MODEL.partial.csv``), which stay untouched; the files
    are added to the folder's record of what runs wrote
    (:func:`~hoist.core.files.record_outputs`), so that a later run may replace it.

    Parameters
    ----------
    stop : hoist.core.interrupt.Interrupted
        Carries the finished ``histories`` and the interrupted run's ``partial``.
    out : Path
        The validation's export folder.
    suffix : str
        ".csv" or ".tsv".

    Returns
    -------
    list of Path
        The files written.
    """
    finished = dict(stop.histories)
    if stop.partial is not None:
        finished[stop.partial.meta.get("model", "partial")] = stop.partial
    written = []
    for model, history in finished.items():
        history.meta.update(partial=True, stop_reason="interrupted")
        written.append(history.save(partial_path(out / f"{model}{suffix}")))
    record_outputs(out, [*written, *map(sidecar_path, written)])
    return written


def _number(value: float, spec: str) -> str:
    return f"{value:{spec}}" if np.isfinite(value) else ""

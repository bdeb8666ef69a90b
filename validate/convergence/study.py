"""The convergence study: its levels run, here or on worker processes, and estimated."""

from __future__ import annotations

import os

import numpy as np

from hoist.core.models import MODEL_INFO
from hoist.core.results import TimeHistory
from hoist.core.scenario import Scenario
from hoist.validate.convergence.budget import _budget
from hoist.validate.convergence.families import FAMILIES
from hoist.validate.convergence.levels import LEVELS
from hoist.validate.convergence.numerics import STUDIED, estimate, uncertainty
from hoist.validate.convergence.results import ConvergenceRow, ConvergenceStudy
from hoist.validate.metrics import correlation, rel_l2


def convergence_study(
    scenarios: dict[str, Scenario],
    compared: dict[str, TimeHistory],
    grid: np.ndarray,
    pair: tuple[str, str],
    as_specified: Scenario | None = None,
    workers: int | None = None,
) -> ConvergenceStudy:
    """Run the refinement levels of ``[validate]``, estimate each family and the budget.

    Parameters
    ----------
    scenarios : dict of str to Scenario
        The scenario each model runs (they differ only under a perturbation), with the
        compared settings.
    compared : dict of str to TimeHistory
        The compared runs by model name, and "paper-model" when the paper's formulation
        was run (its row is added).
    grid : numpy.ndarray
        The comparison grid, s.
    pair : tuple of str
        The two compared models, in the order of :data:`hoist.core.models.MODEL_INFO`:
        each one's levels are measured against the other's compared run.
    as_specified : Scenario, optional
        The scenario as its file gives it: its own model settings are added as a row of
        family "as-specified" when they differ from the compared run and from the
        paper's formulation (see :data:`LEVELS`).
    workers : int, optional
        Worker processes the levels run on, at most one per level (default: one per
        core); 0 or 1 runs them in this process. The rows are the same either way.
    """
    v = scenarios[pair[0]].validate

    def on_grid(history: TimeHistory) -> dict[str, np.ndarray]:
        return {ch: np.interp(grid, history.t, history[ch]) for ch in STUDIED}

    reference = {m: on_grid(compared[m]) for m in pair}
    other = dict(zip(pair, reversed(pair), strict=True))
    notes: list[str] = []
    plan = [
        level
        for model in pair
        if model in LEVELS
        for level in LEVELS[model](scenarios[model], as_specified, notes)
    ]

    histories = _run_levels(plan, scenarios, compared, workers)
    runs: dict[str, list[tuple[float, dict[str, np.ndarray], float, bool]]] = {}
    kept: dict[str, list[tuple[float, TimeHistory, bool]]] = {}
    for (family, level, settings), history in zip(plan, histories, strict=True):
        wall = float(history.meta.get("wall_time_s", np.nan))
        runs.setdefault(family, []).append((level, on_grid(history), wall, settings is None))
        kept.setdefault(family, []).append((level, history, settings is None))

    estimates = {}
    for family, levels in runs.items():
        if FAMILIES[family].ranked:
            found = estimate(FAMILIES[family], [(lv, u) for lv, u, _, _ in levels])
            if found is not None:
                estimates[family] = found

    def row(family, level, arrays, wall, is_compared) -> ConvergenceRow:
        against = reference[other[FAMILIES[family].model]]
        est = estimates.get(family)
        return ConvergenceRow(
            family=family,
            level=level,
            rel_l2={ch: rel_l2(against[ch], arrays[ch]) for ch in STUDIED},
            correlation={ch: correlation(against[ch], arrays[ch]) for ch in STUDIED},
            wall_time_s=wall,
            observed_order=est.order if est and est.observed else float("nan"),
            uncertainty=uncertainty(est, arrays) if est else float("nan"),
            compared=is_compared,
        )

    rows = []
    # the variants run beside the compared pair (the paper's formulation), one row each
    for name, history in compared.items():
        if name in FAMILIES and FAMILIES[name].model in pair:
            level = history.meta.get(FAMILIES[name].setting, float("nan"))
            wall = float(history.meta.get("wall_time_s", np.nan))
            rows.append(row(name, level, on_grid(history), wall, True))
    for family, levels in runs.items():
        rows += [row(family, *level) for level in levels]
        extrapolated = FAMILIES[family].extrapolated
        if extrapolated and family in estimates:
            rows.append(row(extrapolated, 0.0, estimates[family].extrapolated, float("nan"), False))

    budget = _budget(reference, estimates, runs, pair)
    chain_limit = budget.model_form.limits.get("lumped")
    if chain_limit is not None:
        rows.append(row("lumped-limit", 0.0, chain_limit, float("nan"), False))
    findings = tuple(
        f.name
        for f in FAMILIES.values()
        if f.finding_if is not None and f.model in pair and f.finding_if(scenarios[f.model])
    )
    return ConvergenceStudy(
        rows,
        v.convergence_slack,
        compared={m: MODEL_INFO[m].settings_line(scenarios[m], brief=True) for m in pair},
        estimates=estimates,
        budget=budget,
        notes=notes,
        findings_of=findings,
        histories=kept,
    )


def _run_level(model: str, scenario: Scenario, label: str) -> TimeHistory:
    """One refinement level (module level, so that a worker process can run it)."""
    return MODEL_INFO[model].run(scenario, label)


def _run_levels(plan, scenarios, compared, workers: int | None) -> list[TimeHistory]:
    """The histories of ``plan``, in its order: the compared runs as given, the others
    run here or, costliest first, on ``workers`` local worker processes."""
    jobs = {}
    for index, (family, level, settings) in enumerate(plan):
        if settings is not None:
            model = MODEL_INFO[FAMILIES[family].model]
            variant = model.with_settings(scenarios[model.name], **settings)
            label = ConvergenceRow(family, level, {}, {}, 0.0).label
            jobs[index] = (model.name, variant, label)
    workers = min((os.cpu_count() or 1) if workers is None else workers, len(jobs))
    if workers <= 1:
        done = {i: _run_level(*job) for i, job in jobs.items()}
    else:
        from hoist.studies.sweep.executors import executor

        # the longest runs first, so that the last to finish is a short one
        order = sorted(jobs, key=lambda i: -_cost(jobs[i][1], jobs[i][0]))
        with executor(workers, None) as pool:
            futures = {i: pool.submit(_run_level, *jobs[i]) for i in order}
            done = {i: future.result() for i, future in futures.items()}
    return [
        done[i] if i in done else compared[MODEL_INFO[FAMILIES[family].model].name]
        for i, (family, _, _) in enumerate(plan)
    ]


def _cost(scenario: Scenario, model: str) -> float:
    """Relative cost of a run: steps times, for the lumped model, segments."""
    steps = scenario.t_end / MODEL_INFO[model].time_step(scenario)
    if model == "lumped":
        steps *= scenario.motion.initial_length + abs(scenario.motion.travel)
        steps /= scenario.lumped.segment_length
    return steps

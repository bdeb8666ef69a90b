"""Run both models on one scenario, compare them and check the gates.

The models are imported only when a run is needed, so comparing stored results works
without either solver (or Exudyn) installed. The sides, pairs and compared settings
live in :mod:`hoist.validate.pairs` and :mod:`hoist.validate.settings`, the checks of
stored results in :mod:`hoist.validate.stored`, the result type in
:mod:`hoist.validate.validation`; the convergence study, the resonance passages and the
outputs (terminal text, exports) in :mod:`hoist.validate.convergence`,
:mod:`hoist.core.passages` and :mod:`hoist.validate.outputs`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hoist.core import interrupt
from hoist.core.errors import HoistError, ScenarioError, SimulationError
from hoist.core.models import MODEL_INFO, MODELS
from hoist.core.overrides import perturbed
from hoist.core.provenance import allowed
from hoist.core.results import TimeHistory
from hoist.core.scenario import REFERENCE, REFERENCE_PAIR_OF, Scenario
from hoist.validate.convergence import convergence_study, reference_budgets
from hoist.validate.gate import check, gates_for, plan_gates
from hoist.validate.metrics import Comparison, compare, compare_pair
from hoist.validate.pairs import (
    PAPER_FORMULATION,
    PAPER_MODEL,
    PAPER_VARIANT_OF,
    compared_models,
    compared_pairs,
    compared_sides,
)
from hoist.validate.settings import check_settings, named_as_compared
from hoist.validate.stored import check_stored, refuse_same_data
from hoist.validate.validation import Validation
from hoist.validate.vv20 import (
    Vv20Study,
    assess,
    input_band,
    input_steps,
    reference_statements,
    run_steps,
)


def validate_scenario(
    scenario: Scenario,
    histories: dict[str, TimeHistory] | None = None,
    perturb: list[str] | None = None,
    convergence: bool | None = None,
    as_specified: Scenario | None = None,
    sources: dict[str, str] | None = None,
    allow_different: tuple[str, ...] | list[str] = (),
    reference: TimeHistory | None = None,
    models: tuple[str, ...] | None = None,
) -> Validation:
    """Run (or reuse) both models on ``scenario``, compare them and check the gates.

    Parameters
    ----------
    scenario : Scenario
        The compared scenario (see :func:`~hoist.validate.settings.compared_scenario`).
    histories : dict, optional
        Results to reuse instead of running, by model name.
    perturb : list of str, optional
        One-model assignments for :func:`hoist.core.overrides.perturbed` (a negative control).
    convergence : bool, optional
        Run the convergence study; default ``scenario.validate.convergence``.
    as_specified : Scenario, optional
        The scenario as its file gives it, before
        :func:`~hoist.validate.settings.compared_scenario`: its own model settings are
        reported in the study beside the compared ones (see
        :func:`~hoist.validate.convergence.convergence_study`).
    sources : dict of str to str, optional
        Where each of ``histories`` came from (file names), for the messages and labels;
        ``sources["reference"]`` names the reference's file.
    allow_different : sequence of str, optional
        Scenario keys (or sections) on which a stored result's run may differ from
        ``scenario`` (``--allow-different``); each must name a difference found.
    reference : TimeHistory, optional
        A foreign result (:func:`hoist.reference.load_reference`), compared as data with
        each model that runs: pairs "reference" and "reference-lumped".
    models : tuple of str, optional
        The sides compared (of :data:`~hoist.core.scenario.SIDES`); default both
        models and, with ``reference``, the reference.

    A scenario without ``[[validate.gate]]`` entries is checked against the symmetric
    defaults of :func:`hoist.validate.gate.default_gates`.

    Raises
    ------
    HoistError
        If a perturbation is invalid or changes a model whose result is given, if a
        given result does not fit (see :func:`~hoist.validate.stored.check_stored`) or the
        results do not overlap.
    """
    check_settings(scenario)
    sides = compared_sides(models, reference)
    pairs = compared_pairs(sides, scenario.validate.paper_model)
    gates, gate_source = gates_for(scenario)
    scenario = scenario.replace("validate", gates=gates)
    held = tuple(reference.channels) if reference is not None else ()
    planned, unchecked = plan_gates(gates, pairs, held)
    perturb = list(perturb or [])
    per_model = perturbed(scenario, perturb)
    results = {m: h for m, h in (histories or {}).items() if m in sides}
    sources = dict(sources or {})
    # refuse stored results and perturbations that do not fit before any model runs
    allow = tuple(allow_different)
    accepted = [
        d
        for model, history in results.items()
        for d in check_stored(model, history, scenario, sources.get(model), allow)
    ]
    for key in allow:
        if not any(allowed(d.key, (key,)) for d in accepted):
            raise HoistError(f"--allow-different {key}: no stored result of this run differs there")
    if reference is not None:
        check_stored(REFERENCE, reference, scenario, sources.get(REFERENCE))
    given = {**results, REFERENCE: reference} if reference is not None else dict(results)
    refuse_same_data(given, sources, given)
    for text in perturb:
        model = text.partition(":")[0]
        if model in results:
            raise ScenarioError(
                "--perturb",
                f"'{text}' changes the {model} model, but its result is a stored file "
                f"({sources.get(model, 'given')}); the perturbation would be ignored",
            )
    # and runs too big or unresolved, which each model would refuse only when its turn came
    for model in MODELS:
        if model not in results:
            with named_as_compared(scenario):
                MODEL_INFO[model].check(per_model[model])
    try:
        v = _run_and_compare(
            scenario,
            per_model,
            results,
            planned,
            gate_source,
            perturb,
            convergence,
            as_specified,
            sides,
            reference,
            sources,
        )
    except interrupt.Interrupted as stop:
        stop.histories = results  # what finished, for the caller to keep
        raise
    return dataclasses.replace(
        v, sources=sources, allowed_differences=tuple(accepted), unchecked=unchecked
    )


def _run_and_compare(
    scenario,
    per_model,
    results,
    gates,
    gate_source,
    perturb,
    convergence,
    as_specified,
    sides=MODELS,
    reference=None,
    sources=None,
) -> Validation:
    """The runs, the comparisons and the study of :func:`validate_scenario`; ``results``
    (the stored results) is filled as the runs finish."""
    stored = tuple(results)
    for model in MODELS:
        if model in sides and model not in results:
            results[model] = MODEL_INFO[model].run(per_model[model])
    for model, history in results.items():
        if not np.all(np.isfinite(np.column_stack([history[c] for c in history.channels]))):
            # a stored file is bad input; a run that produced them failed (a case error)
            error = HoistError if model in stored else SimulationError
            raise error(f"the {model} result contains non-finite values")
    if reference is not None:
        results[REFERENCE] = reference
    # a side read from a file against a run: known to be the same data only now
    refuse_same_data(results, sources or {}, (*stored, REFERENCE))
    pairs = {}
    if reference is not None:
        for model, pair in REFERENCE_PAIR_OF.items():
            if model in results:
                pairs[pair] = compare_pair(reference, results[model], scenario, (REFERENCE, model))
    if all(m in results for m in MODELS):
        main_pair = "models"
        comparison: Comparison = compare(results, scenario, compared_models(scenario))
    else:
        main_pair = next(iter(pairs))
        comparison = pairs.pop(main_pair)
    paper = None
    if scenario.validate.paper_model and PAPER_VARIANT_OF in results:
        variant_of = MODEL_INFO[PAPER_VARIANT_OF]
        compared_settings = variant_of.settings(per_model[variant_of.name])
        if all(getattr(compared_settings, k) == x for k, x in PAPER_FORMULATION.items()):
            results[PAPER_MODEL] = results[variant_of.name]
        else:
            variant = variant_of.with_settings(per_model[variant_of.name], **PAPER_FORMULATION)
            results[PAPER_MODEL] = variant_of.run(variant, PAPER_MODEL)
        paper = compare_pair(
            results[variant_of.name],
            results[PAPER_MODEL],
            scenario,
            (variant_of.name, PAPER_MODEL),
        )
    comparisons = {main_pair: comparison, PAPER_MODEL: paper, **pairs}
    verdicts = check(comparisons, gates)
    study = None
    notes = []
    run_study = scenario.validate.convergence if convergence is None else convergence
    if run_study and main_pair != "models":
        notes.append("convergence study not run: it refines both models (--models)")
    elif run_study:
        pair = tuple(m for m in MODELS if m in compared_models(scenario))
        study = convergence_study(per_model, results, comparison.t, pair, as_specified)
        if reference is not None:
            ran = {m: results[m] for m in MODELS}
            study.reference_budgets, budget_notes = reference_budgets(
                study.budget, reference, ran, comparison.t
            )
            study.notes += budget_notes
    statement = None
    # stated with the study even without [uncertainty] (u_input = 0, said so)
    if scenario.uncertainty is not None or study is not None:
        steps = input_steps(scenario) if scenario.uncertainty is not None else []
        ran = [m for m in compared_models(scenario) if m in results]
        stepped = run_steps({m: per_model[m] for m in ran}, steps)
        if main_pair == "models":
            statement = assess(scenario, results, comparison, gates, study, stepped, steps)
        else:
            simulation = comparison.other_model
            band = input_band(results[simulation], [h[simulation] for h in stepped])
            no_pair = "models: no statement, the other model is not compared (--models)"
            statement = Vv20Study([], [name for name, _ in steps], {}, band, [no_pair])
        # the data against the run of pair "reference", whose input steps are already run
        if REFERENCE in comparisons:
            simulation = next(m for m, p in REFERENCE_PAIR_OF.items() if p == REFERENCE)
            found, texts = reference_statements(
                scenario,
                reference,
                comparisons[REFERENCE],
                gates,
                study.reference_budgets.get(REFERENCE) if study is not None else None,
                [h[simulation] for h in stepped],
            )
            statement.statements += found
            statement.notes += texts
        if not statement.statements:
            statement.notes.append(
                'nothing stated: V&V 20 is stated for pairs "models" and "reference" (the '
                "Galerkin run against the data)"
            )
    if study is not None:
        # the levels' full histories served the statement's u_num; a suite keeps every
        # case's Validation, which would otherwise hold all of them
        study.histories = {}
    return Validation(
        scenario,
        results,
        comparison,
        verdicts,
        study,
        perturb,
        gate_source,
        paper=paper,
        stored=stored,
        vv20=statement,
        pairs=pairs,
        main_pair=main_pair,
        run_notes=notes,
    )

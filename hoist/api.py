"""The Python interface for notebooks and scripts; the ``hoist`` command is a layer over it.

Each function takes a :class:`~hoist.core.scenario.Scenario` or what
:func:`~hoist.core.scenario.load_scenario` accepts (a preset name or a TOML path). The
models and the validation package are imported only when called, so ``import hoist``
stays cheap and works without the optional engines.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

from hoist.core.errors import ScenarioError
from hoist.core.models import MODEL_INFO, MODELS
from hoist.core.results import Progress, TimeHistory
from hoist.core.scenario import Scenario, load_scenario

if TYPE_CHECKING:
    from hoist.validate.validation import Validation


def _scenario(scenario: Scenario | str | Path) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


def simulate(
    scenario: Scenario | str | Path,
    model: str = "galerkin",
    *,
    progress: Progress | None = None,
    **settings,
) -> TimeHistory:
    """Run one model on a scenario.

    Parameters
    ----------
    scenario : Scenario, str or Path
        The scenario, a preset name or a scenario TOML file.
    model : str
        A name of :data:`hoist.core.models.MODEL_INFO`: "galerkin" (the moving-domain
        Galerkin model) or "lumped" (the lumped multibody chain).
    progress : callable, optional
        Called with the simulated time (s) as the run advances.
    **settings
        Keys of the model's scenario section to change for this run, for example
        ``modes=20, basis="enriched"`` (``[galerkin]``) or ``segment_length=0.5``
        (``[lumped]``); checked as in a scenario file.

    Returns
    -------
    TimeHistory
        Time ``t`` (s) and the channels ``u1``, ``u2``, ``uc`` (m), ``ac`` (m/s^2),
        ``T1``, ``T2``, ``Ttop1``, ``Ttop2`` (N) as numpy arrays, with ``meta`` saying what
        produced them.

    Raises
    ------
    hoist.core.errors.ScenarioError
        For an unknown model or a bad setting.
    hoist.core.errors.SimulationError
        If the run fails; the partial result, if any, is its ``partial`` attribute.
    """
    if model not in MODEL_INFO:
        raise ScenarioError("model", f"must be one of {', '.join(MODELS)}, got {model!r}")
    entry = MODEL_INFO[model]
    scenario = _scenario(scenario)
    known = {f.name for f in dataclasses.fields(entry.settings(scenario))}
    for key in settings:
        if key not in known:
            raise ScenarioError(
                f"{entry.section}.{key}", f"unknown setting; known: {', '.join(sorted(known))}"
            )
    if settings:
        scenario = entry.with_settings(scenario, **settings)
    return entry.simulate(scenario, progress=progress)


def cross_validate(
    scenario: Scenario | str | Path,
    *,
    convergence: bool | None = None,
    modes: int | None = None,
    backend: str | None = None,
    perturb: list[str] | None = None,
    histories: dict[str, TimeHistory] | None = None,
    allow_different: tuple[str, ...] = (),
    reference: TimeHistory | str | Path | None = None,
    models: tuple[str, ...] | None = None,
) -> Validation:
    """Run both models on a scenario, compare them and check the agreement gates.

    Parameters
    ----------
    scenario : Scenario, str or Path
        The scenario, a preset name or a scenario TOML file; its ``[validate]`` section
        says which model settings are compared and its ``[[validate.gate]]`` entries the
        tolerances (the shipped defaults where it has none).
    convergence : bool, optional
        Run the refinement study (several more runs of each model). By default, as the
        scenario's ``[validate] convergence`` says (true unless it says otherwise), the
        same default as ``hoist validate``; False for a quick comparison.
    modes : int, optional
        Galerkin trial functions per rope, instead of the scenario's.
    backend : str, optional
        Lumped-model engine, instead of the scenario's.
    perturb : list of str, optional
        ``"MODEL:KEY=VALUE"`` changes applied to one model only (a negative control).
    histories : dict of str to TimeHistory, optional
        Stored results to compare instead of running, by model name; each must record
        the run that made it (``meta["run_scenario"]``, as every model run does) and
        that run must agree with this comparison (see
        :func:`hoist.validate.stored.check_stored`).
    allow_different : tuple of str
        Scenario keys (or sections) on which a stored result's run may differ, as
        ``hoist validate --allow-different``.
    reference : TimeHistory, str or Path, optional
        A foreign result as a third side (:func:`load_reference`, a mapping TOML file or
        a stored result file): pairs "reference" (against the Galerkin model) and
        "reference-lumped" in ``comparisons`` and the gates.
    models : tuple of str, optional
        The sides compared, of "galerkin", "lumped", "reference" (default all that are
        available), e.g. ``("galerkin", "reference")`` to skip the chain.

    Returns
    -------
    hoist.validate.validation.Validation
        ``histories`` (both results), ``comparison`` (``comparison.value(channel,
        metric)``, aligned signals), ``gates`` (verdicts with actual values and
        tolerances), ``convergence`` and ``passed``.
    """
    from hoist.reference import as_reference
    from hoist.validate.runner import validate_scenario
    from hoist.validate.settings import compared_scenario

    original = _scenario(scenario)
    compared = compared_scenario(original, modes=modes, backend=backend)
    return validate_scenario(
        compared,
        histories=histories,
        perturb=perturb,
        convergence=convergence,
        as_specified=original,
        allow_different=allow_different,
        reference=None if reference is None else as_reference(reference, compared),
        models=models,
    )


def load_reference(mapping, scenario: Scenario | str | Path | None = None) -> TimeHistory:
    """Read a foreign result (Adams, MATLAB, a table) through its mapping file.

    Parameters
    ----------
    mapping : hoist.reference.mapping.Mapping, str or Path
        The mapping, or its TOML file (keys: ``docs/mapping.md``).
    scenario : Scenario, str or Path, optional
        The scenario it will be compared on: samples outside its 0 to t_end are dropped
        (counted in ``meta["notes"]``) and a ``"quasi-static"`` baseline subtracts its
        prescribed motion.

    Returns
    -------
    TimeHistory
        ``t`` (s) and the mapped channels only, SI; ``meta`` holds the provenance
        (source file and SHA-256, format, mapping, units, rows dropped, uncertainty).

    Raises
    ------
    hoist.core.errors.MappingError
        One line naming the mapping key, for any bad input.
    """
    from hoist.reference import load_reference as load

    return load(mapping, None if scenario is None else _scenario(scenario))

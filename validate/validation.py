"""What a validation produced (:class:`Validation`), and the labels naming its results."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from hoist.core.models import MODEL_INFO, MODELS
from hoist.core.provenance import RECORD, Difference, is_imported
from hoist.core.results import TimeHistory
from hoist.core.scenario import REFERENCE, Scenario
from hoist.core.schema import read_section
from hoist.validate.convergence import ConvergenceStudy
from hoist.validate.gate import GateResult, Unchecked
from hoist.validate.metrics import Comparison
from hoist.validate.pairs import PAPER_FORMULATION, PAPER_MODEL
from hoist.validate.vv20 import Vv20Study


def model_labels(scenario: Scenario) -> dict[str, str]:
    """One line per compared result naming its settings, for legends, headers and tables.

    ``scenario`` is the compared scenario (see
    :func:`~hoist.validate.settings.compared_scenario`).
    """
    labels = {m.name: m.settings_line(scenario) for m in MODEL_INFO.values()}
    labels[PAPER_MODEL] = (
        f"paper's formulation, sine basis n = {PAPER_FORMULATION['modes']}, paper damping"
    )
    return labels


def stored_label(
    model: str, history: TimeHistory, scenario: Scenario, source: str | None = None
) -> str:
    """One line naming a stored result for what it is: the settings its own metadata
    records (an imported one: its name and source file), and the file it was read from.

    ``scenario`` is the compared scenario; only the type of ``model``'s section is taken
    from it.
    """
    meta = history.meta
    where = f"stored {Path(source).name}" if source else "stored"
    if is_imported(meta):
        provenance = meta["provenance"]
        name = meta.get("name") or f"{model} result"
        return f"{name}, imported from {provenance['source']} ({where})"
    info = MODEL_INFO[model]
    kind = type(info.settings(scenario))
    settings = read_section(kind, meta[RECORD].get(info.section, {}), info.section, Path("."))
    return f"{info.describe(settings)} ({where})"


@dataclass
class Validation:
    """Everything a validation run produced.

    Attributes
    ----------
    scenario : Scenario
        The compared scenario (model overrides applied).
    histories : dict of str to TimeHistory
        "galerkin" and "lumped" results, and "paper-model" (the paper's formulation)
        unless ``[validate] paper_model`` is false.
    comparison : Comparison
        Metrics of all channels of the compared pair.
    gates : list of GateResult
        Verdicts of the ``[[validate.gate]]`` entries.
    convergence : ConvergenceStudy or None
        The refinement study, if run.
    perturbations : list of str
        Assignments applied to one model only (empty for a normal check).
    gate_source : str
        Where the gates come from: the scenario file or the symmetric defaults.
    paper : Comparison or None
        The paper's formulation against the compared Galerkin model.
    stored : tuple of str
        The histories read from files rather than run now.
    pairs : dict of str to Comparison
        The comparisons with the reference ("reference", "reference-lumped") other
        than ``comparison``.
    main_pair : str
        The pair of ``comparison``: "models", or a reference pair when ``--models``
        leaves a model out.
    unchecked : list of Unchecked
        Gates not evaluated, and why (a channel not in the reference, a pair not run).
    run_notes : list of str
        What was left out and why (the convergence study without both models).
    sources : dict of str to str
        The file each stored history was read from, by name.
    allowed_differences : tuple of Difference
        Where a stored result's run differs from ``scenario``, accepted by
        ``--allow-different``.
    vv20 : Vv20Study or None
        The ASME V&V 20 statement, made when the scenario has an ``[uncertainty]`` table.
    """

    scenario: Scenario
    histories: dict[str, TimeHistory]
    comparison: Comparison
    gates: list[GateResult]
    convergence: ConvergenceStudy | None = None
    perturbations: list[str] = field(default_factory=list)
    gate_source: str = "scenario file"
    paper: Comparison | None = None
    stored: tuple[str, ...] = ()
    pairs: dict[str, Comparison] = field(default_factory=dict)
    main_pair: str = "models"
    unchecked: list[Unchecked] = field(default_factory=list)
    run_notes: list[str] = field(default_factory=list)
    sources: dict[str, str] = field(default_factory=dict)
    allowed_differences: tuple[Difference, ...] = ()
    vv20: Vv20Study | None = None

    @property
    def passed(self) -> bool:
        """All gates within tolerance, if studied the models converge, both ran inside
        their validity (unless ``[validate] expect_warnings``), no rope criterion is
        violated, with ``[validate] require_vv20`` every V&V 20 statement holds and, with
        ``[validate] require_model_form``, the converged models agree within the
        uncertainty of their difference."""
        ok = all(r.passed for r in self.gates)
        valid = not self.validity_warnings or self.scenario.validate.expect_warnings
        converges = self.convergence is None or self.convergence.converges
        passed = ok and valid and converges and self.criteria_passed and self.vv20_passed
        return passed and self.model_form_passed

    @property
    def model_form_passed(self) -> bool:
        """The model-form gate: with ``[validate] require_model_form``, the study estimated
        the converged difference of the models and it lies within its own uncertainty."""
        if not self.scenario.validate.require_model_form:
            return True
        budget = self.convergence.budget if self.convergence is not None else None
        form = budget.model_form if budget is not None else None
        return form is not None and form.estimated and not form.significant

    @property
    def criteria(self) -> dict[str, dict]:
        """The rope safety numbers of each compared model (:func:`~hoist.core.criteria.
        rope_safety`), computed from the compared scenario (stored results too)."""
        from hoist.core.criteria import rope_safety

        return {
            model: rope_safety(self.scenario, self.histories[model])
            for model in MODELS
            if model in self.histories
        }

    @property
    def criteria_violations(self) -> list[str]:
        """Each violated ``[criteria]`` entry of a compared model, one line naming it."""
        return [
            f"{model}: {line}"
            for model, found in self.criteria.items()
            for line in found["violations"]
        ]

    @property
    def criteria_passed(self) -> bool:
        """No compared model violates a ``[criteria]`` entry (true when none is given)."""
        return not self.criteria_violations

    @property
    def vv20_passed(self) -> bool:
        """The V&V 20 gate: holds, or not required."""
        if not self.scenario.validate.require_vv20:
            return True
        return self.vv20 is not None and self.vv20.holds

    @property
    def validity_warnings(self) -> list[str]:
        """Where a compared model left its validity, one line each naming the model."""
        return [
            f"{model}: {line}"
            for model in MODELS
            if model in self.histories
            for line in self.histories[model].meta.get("warnings", [])
        ]

    @property
    def partial(self) -> bool:
        """Some history is partial: its run stopped early (interrupted or failed)."""
        return any(h.partial for h in self.histories.values())

    @property
    def labels(self) -> dict[str, str]:
        """Settings of each compared result, by history name: a stored result's from its
        own metadata, naming its file."""
        labels = model_labels(self.scenario)
        for name in self.stored:
            labels[name] = stored_label(
                name, self.histories[name], self.scenario, self.sources.get(name)
            )
        if REFERENCE in self.histories:
            meta = self.histories[REFERENCE].meta
            labels[REFERENCE] = f"{meta.get('name', REFERENCE)} ({meta.get('source', 'data')})"
        return labels

    def settings_of(self, model: str) -> dict:
        """The settings ``model``'s result was made with (its scenario section): a stored
        result's from its own record."""
        section = MODEL_INFO[model].section
        history = self.histories[model]
        if model in self.stored and RECORD in history.meta:
            return dict(history.meta[RECORD].get(section, {}))
        return self.scenario.to_dict()[section]

    @property
    def comparisons(self) -> dict[str, Comparison]:
        """The comparisons a gate can name (``Gate.pair``), the main one first."""
        found = {self.main_pair: self.comparison}
        if self.paper is not None:
            found[PAPER_MODEL] = self.paper
        return {**found, **self.pairs}

    @property
    def reference_pairs(self) -> dict[str, Comparison]:
        """The comparisons with the reference, by pair."""
        return {k: c for k, c in self.comparisons.items() if c.reference_model == REFERENCE}

    def warnings(self) -> list[str]:
        """What a reader must know before trusting the verdict, one sentence each."""
        found = []
        for name, h in self.histories.items():
            found += [f"{name}: {w}" for w in h.meta.get("warnings", [])]
            if h.partial:
                found.append(f"{name}: PARTIAL result, ends at {h.t[-1]:g} s")
        if self.perturbations:
            found.append("PERTURBED (negative control): " + "; ".join(self.perturbations))
        if self.stored:
            found.append(f"stored results reused (not run now): {', '.join(self.stored)}")
        if REFERENCE in self.histories:
            found += [f"reference: {n}" for n in self.histories[REFERENCE].meta.get("notes", [])]
        found += [f"ACCEPTED DIFFERENCE (--allow-different): {d}" for d in self.allowed_differences]
        study = self.convergence
        if study is not None:
            found += [f"convergence: {text}" for text in study.violations()]
            budgets = {"models": study.budget, **study.reference_budgets}
            found += [
                f"error budget ({pair}): {b.verdict()}"
                for pair, b in budgets.items()
                if b is not None and not (b.holds and b.complete)
            ]
            form = study.budget.model_form if study.budget is not None else None
            if form is not None and (form.significant or not form.estimated):
                found.append(f"error budget (models): {form.sentence(study.budget.distance)}")
        elif self.scenario.validate.require_model_form:
            found.append("error budget: no convergence study, so no model-form term to gate")
        return found

    def notes(self) -> list[str]:
        """What the reader should know but that does not question the verdict: a study
        not run, the convergence levels the study skipped, and why."""
        study = list(self.convergence.notes) if self.convergence is not None else []
        return [*self.run_notes, *study]

    def run_times(self) -> str:
        """Each history's run time, saying which were stored and which measured now."""
        return ", ".join(
            f"{name} (data)"
            if name == REFERENCE
            else f"{name} {float(h.meta.get('wall_time_s', float('nan'))):.1f} s "
            + ("(stored)" if name in self.stored else "(measured now)")
            for name, h in self.histories.items()
        )

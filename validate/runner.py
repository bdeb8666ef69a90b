"""Run both models on one scenario, compare them and check the gates.

The models are imported only when a run is needed, so comparing stored results works
without either solver (or Exudyn) installed. The convergence study, the resonance
passages and the exports live in :mod:`hoist.validate.convergence`,
:mod:`hoist.core.passages` and :mod:`hoist.validate.outputs.exports`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hoist.core import interrupt
from hoist.core.errors import HoistError, ScenarioError, SimulationError
from hoist.core.models import MODEL_INFO, MODELS
from hoist.core.overrides import compared_settings, perturbed
from hoist.core.provenance import (
    RECORD,
    Difference,
    allowed,
    check_imported,
    data_sha256,
    differences,
    is_imported,
    recorded_run,
    shown,
)
from hoist.core.results import TimeHistory
from hoist.core.scenario import REFERENCE, REFERENCE_PAIR_OF, SIDES, Scenario, whole_multiple
from hoist.core.schema import read_section
from hoist.validate.convergence import (
    ConvergenceStudy,
    convergence_study,
    reference_budgets,
    segment_tiles,
)
from hoist.validate.gate import GateResult, Unchecked, check, gates_for, plan_gates
from hoist.validate.metrics import Comparison, compare, compare_pair
from hoist.validate.vv20 import METHOD as VV20_METHOD
from hoist.validate.vv20 import K as VV20_K
from hoist.validate.vv20 import (
    Vv20Study,
    assess,
    input_band,
    input_steps,
    reference_statements,
    run_steps,
    vv20_table,
)

#: the paper's own formulation, run beside the compared pair as a third curve
PAPER_FORMULATION = {"basis": "paper", "modes": 10, "damping_model": "paper"}
#: its name in histories, exports (``paper-model.csv``), gates and tables
PAPER_MODEL = "paper-model"
#: the model whose settings it changes
PAPER_VARIANT_OF = "galerkin"


def compared_models(scenario: Scenario) -> tuple[str, str]:
    """The two models of gate pair "models": ``[validate] reference`` first, then the
    first other model of :data:`hoist.core.models.MODEL_INFO`."""
    reference = scenario.validate.reference
    return reference, next(m for m in MODELS if m != reference)


def compared_sides(models, reference: TimeHistory | None) -> tuple[str, ...]:
    """The sides of a validation: ``models`` as given (checked), or every model and, with
    a reference, the reference; in the order of :data:`SIDES`.

    Raises
    ------
    ScenarioError
        Naming ``--models``: an unknown side, "reference" without a reference, a
        reference left out, or fewer than two sides.
    """
    if not models:
        return SIDES if reference is not None else MODELS
    for m in models:
        if m not in SIDES:
            raise ScenarioError("--models", f"unknown side {m!r}; choose from {', '.join(SIDES)}")
    if REFERENCE in models and reference is None:
        raise ScenarioError("--models", '"reference" needs --reference MAPPING_OR_RESULT')
    if reference is not None and REFERENCE not in models:
        raise ScenarioError("--models", '--reference is given: add "reference" to the sides')
    chosen = tuple(m for m in SIDES if m in models)
    if len(chosen) < 2:
        raise ScenarioError("--models", f"needs two sides to compare (got {', '.join(chosen)})")
    return chosen


def compared_pairs(sides: tuple[str, ...], paper_model: bool) -> tuple[str, ...]:
    """The comparisons (gate pairs) the sides make."""
    has = set(sides)
    found = ["models"] if set(MODELS) <= has else []
    found += [PAPER_MODEL] if paper_model and PAPER_VARIANT_OF in has else []
    if REFERENCE in has:
        found += [pair for model, pair in REFERENCE_PAIR_OF.items() if model in has]
    return tuple(found)


# --- scenario variants ---------------------------------------------------------------


def check_settings(scenario: Scenario) -> None:
    """Refuse ``[validate]`` values that do not fit the rest of ``scenario``.

    Checked before any model runs (a long run is not lost to a bad value), but not when
    a scenario is built: a plain model run with a shorter ``output.t_end`` or another
    ``output.dt`` than its ``[validate]`` section assumes is fine.

    Raises
    ------
    ScenarioError
        Naming the ``validate.*`` key: t_start not at least two output intervals before
        the end of the run, lowpass_hz not below the Nyquist frequency 0.5 / output.dt,
        a convergence (or compared, validate.lumped.*) segment length that does not divide
        motion.initial_length, or such a time step that does not divide output.dt.
    """
    v, dt, t_end = scenario.validate, scenario.output.dt, scenario.t_end
    if v.t_start + 2.0 * dt > t_end * (1.0 + 1e-9):
        raise ScenarioError(
            "validate.t_start",
            f"{v.t_start:g} s must lie at least two output intervals (output.dt = {dt:g} s) "
            f"before the end of the run t_end = {t_end:g} s",
        )
    nyquist = 0.5 / dt
    if not v.lowpass_hz < nyquist:
        raise ScenarioError(
            "validate.lowpass_hz",
            f"{v.lowpass_hz:g} Hz must lie below the Nyquist frequency {nyquist:g} Hz "
            f"of the output samples (0.5 / output.dt)",
        )
    # the compared lumped settings too: the lumped model refuses them only after the
    # Galerkin run, and under the lumped.* key even when [validate] set them; a
    # convergence segment length that does not tile is skipped by the study with a note
    compared = v.lumped.changes()
    dx_key, dx = "lumped.segment_length", scenario.lumped.segment_length
    if "segment_length" in compared:
        dx_key, dx = "validate.lumped.segment_length", compared["segment_length"]
    steps = (
        [("validate.lumped.time_step", compared["time_step"])] if "time_step" in compared else []
    )
    steps += [("validate.convergence_time_steps", h) for h in v.convergence_time_steps]
    if not segment_tiles(scenario, dx):
        raise ScenarioError(
            dx_key,
            f"{dx:g} m must divide the initial rope length motion.initial_length = "
            f"{scenario.motion.initial_length:g} m a whole number of times (or use "
            'lumped.top_segment = "exact"; a drive log seldom starts on a whole metre)',
        )
    for gate in v.gates:
        if gate.pair == PAPER_MODEL and not v.paper_model:
            raise ScenarioError(
                gate.key_of("pair"),
                f'"{PAPER_MODEL}" needs the paper\'s formulation run: validate.paper_model '
                "is false",
            )
    if v.require_vv20 and scenario.uncertainty is None:
        raise ScenarioError(
            "validate.require_vv20",
            "the V&V 20 statement needs the inputs' uncertainty: add an [uncertainty] table "
            "(or pass --uncertainty FILE)",
        )
    for key, h in steps:
        if whole_multiple(dt, h) is None:
            raise ScenarioError(
                key,
                f"{h:g} s must divide the output interval output.dt = {dt:g} s a whole "
                "number of times",
            )


def compared_scenario(
    scenario: Scenario, modes: int | None = None, backend: str | None = None
) -> Scenario:
    """``scenario`` with the model settings the check compares.

    The Galerkin model is compared converged
    (:data:`~hoist.core.overrides.CONVERGED_GALERKIN`: enriched basis, n = 10, material
    damping) unless ``[validate.galerkin]`` says otherwise, whatever ``[galerkin]`` holds
    (the paper's own settings, kept for reproducing its figures, are run beside it as
    :data:`PAPER_FORMULATION`). The lumped model keeps ``[lumped]`` unless
    ``[validate.lumped]`` says otherwise. ``modes`` and ``backend`` (from
    the command line) replace those in turn. The ``[validate]`` values are checked against
    the rest of the scenario (see :func:`check_settings`), so that a bad one is refused
    before any model runs.
    """
    compared = compared_settings(scenario, modes, backend)
    check_settings(compared)
    return compared


# --- the whole validation -----------------------------------------------------------------


def model_labels(scenario: Scenario) -> dict[str, str]:
    """One line per compared result naming its settings, for legends, headers and tables.

    ``scenario`` is the compared scenario (see :func:`compared_scenario`).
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
        violated and, with ``[validate] require_vv20``, every V&V 20 statement holds."""
        ok = all(r.passed for r in self.gates)
        valid = not self.validity_warnings or self.scenario.validate.expect_warnings
        converges = self.convergence is None or self.convergence.converges
        return ok and valid and converges and self.criteria_passed and self.vv20_passed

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
                if b is not None and not b.holds
            ]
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


def terminal_lines(v: Validation) -> list[str]:
    """What ``hoist validate`` prints: the compared settings, both metric tables, the gates,
    the convergence study with its budget, and the warnings."""
    from hoist.validate.gate import gate_lines, metric_lines

    labels = v.labels
    first = v.comparison.reference_model
    others = [m for m in SIDES if m in v.histories and m != first]
    lines = [f"compared: {labels[first]} (reference: {first})"]
    lines += [f"      and {labels[m]}" for m in others]
    if v.paper is not None:
        lines += [f"beside:   {labels[PAPER_MODEL]}"]
    lines += [""] + metric_lines(v.comparisons)
    lines += ["", f"gates from the {v.gate_source}:"]
    lines += gate_lines(v.gates, None, v.unchecked)
    lines += ["", *criteria_lines(v)]
    study = v.convergence
    if study is not None:
        lines += ["", "convergence (each level against the other model's compared run):"]
        for r in study.rows:
            extra = f"  order {r.observed_order:.2f}" if np.isfinite(r.observed_order) else ""
            if np.isfinite(r.uncertainty):
                extra += f"  uncertainty {r.uncertainty:.3g}"
            lines.append(
                f"  {r.family:<23}{r.label:<34} rel_l2 u1 {r.rel_l2['u1']:.4g}  "
                f"u2 {r.rel_l2['u2']:.4g}{extra}"
            )
        if study.budget is not None:
            lines.append(f"  error budget: {study.budget.verdict()}")
        for pair, budget in study.reference_budgets.items():
            lines.append(f"  error budget ({pair}): {budget.verdict()}")
        lines += [f"  {text}" for text in study.violations()] or [f"  {study.headline()}"]
        lines += [f"  finding: {text}" for text in study.findings()]
        lines += [f"  note: {text}" for text in study.notes]
    if v.vv20 is not None:
        lines += ["", f"V&V 20 (|E| <= {VV20_K:g} u_val; u_input by {VV20_METHOD}):"]
        lines += [f"  {line}" for line in vv20_table(v.vv20).splitlines()]
        lines += [f"  note: {text}" for text in v.vv20.notes]
        gate = (
            "a gate ([validate] require_vv20)"
            if v.scenario.validate.require_vv20
            else ("reported, not gated")
        )
        holding = len(v.vv20.statements) - len(v.vv20.failing)
        lines.append(
            f"  V&V 20: {holding} of {len(v.vv20.statements)} statements hold "
            f"(|E| <= {VV20_K:g} u_val); {gate}"
        )
    # the study's own notes, violations and budget are printed with it above
    shown = ("convergence:", "error budget:") if study else ()
    warnings = [w for w in v.warnings() if not w.startswith(shown)]
    lines += ["", "warnings:"] + [f"  {w}" for w in warnings] if warnings else []
    return lines


def criteria_lines(v: Validation) -> list[str]:
    """The rope safety numbers of each compared model and the ``[criteria]`` verdict."""
    from hoist.core.criteria import limits_text, safety_lines

    lines = [f"rope criteria ({limits_text(v.scenario.criteria.limits)}):"]
    for model, found in v.criteria.items():
        lines += [f"  {model:<9}{line}" for line in safety_lines(found)]
    lines += [f"  VIOLATED {line}" for line in v.criteria_violations]
    if v.scenario.criteria.limits:
        lines.append(f"  {'all criteria hold' if v.criteria_passed else 'criteria FAIL'}")
    return lines


def _stored_what(model: str, source: str | None) -> str:
    return f"the stored {model} result" + (f" '{source}'" if source else "")


def check_stored(
    model: str,
    history: TimeHistory,
    scenario: Scenario,
    source: str | None = None,
    allow: tuple[str, ...] = (),
) -> list[Difference]:
    """Refuse a stored ``model`` result that does not stand for ``scenario``'s run.

    A result of this package must carry the record of its run (see
    :mod:`hoist.core.provenance`): its ``meta["model"]`` must be ``model`` and its
    recorded scenario must agree with ``scenario`` on every physical key, the excitation,
    the motion, the end time and the model's settings, except the keys (or sections)
    in ``allow``. An imported result is checked by its provenance instead. It must not
    be partial, must hold every channel the gates compare, and its samples must cover
    the comparison window from ``[validate] t_start`` to ``scenario.t_end`` to within
    one output interval.

    Returns
    -------
    list of Difference
        The differences ``allow`` accepted, for the report.

    Raises
    ------
    HoistError
        Naming ``source`` (the file) and the reason: for a difference the key, both
        values and the ``--allow-different`` that would accept it.
    """
    what = _stored_what(model, source)
    meta = history.meta
    stored_model = meta.get("model")
    if stored_model is not None and str(stored_model) != model:
        raise HoistError(f"{what}: it is a {stored_model} result (meta model = {stored_model!r})")
    accepted: list[Difference] = []
    if is_imported(meta):
        check_imported(meta, what)
    else:
        record = recorded_run(meta, what)
        found = differences(record, scenario, MODEL_INFO[model].section, model)
        refused = [d for d in found if not allowed(d.key, allow)]
        if refused:
            others = ", ".join(d.key for d in refused[1:])
            more = f" (it differs also at {others})" if others else ""
            raise HoistError(
                f"{what}: its run differs: {refused[0].key} = {shown(refused[0].stored)}, "
                f"this comparison has {shown(refused[0].compared)}{more}; "
                f"--allow-different {refused[0].key} accepts it deliberately"
            )
        accepted = [d for d in found if allowed(d.key, allow)]
    if history.partial:
        reason = meta.get("stop_reason", "stopped early")
        raise HoistError(f"{what}: the run is partial ({reason})")
    for gate in scenario.validate.gates:
        involved = compared_models(scenario) if gate.pair == "models" else (PAPER_VARIANT_OF,)
        if model in involved and gate.channel not in history.channels:
            raise HoistError(
                f"{what} has no column {gate.channel} ({gate.key_of('channel')} compares it)"
            )
    t = np.asarray(history.t, dtype=float)
    start, end, dt = scenario.validate.t_start, scenario.t_end, scenario.output.dt
    slack = dt * (1.0 + 1e-6)
    if t.size < 2 or t[0] > start + slack or t[-1] < end - slack:
        span = f"{t[0]:g} to {t[-1]:g} s" if t.size else "no samples"
        raise HoistError(
            f"{what}: covers {span}, but the comparison needs {start:g} to {end:g} s "
            f"(validate.t_start to the end of the run, within output.dt = {dt:g} s)"
        )
    return accepted


def refuse_same_data(results: dict[str, TimeHistory], sources: dict[str, str]) -> None:
    """Refuse two stored results holding the same data (one file under two names).

    Raises
    ------
    HoistError
        Naming both results and their common SHA-256.
    """
    seen: dict[str, str] = {}
    for model, history in results.items():
        digest = data_sha256(history)
        if digest in seen:
            first = seen[digest]
            raise HoistError(
                f"{_stored_what(model, sources.get(model))} holds the same data as "
                f"{_stored_what(first, sources.get(first))} (SHA-256 {digest[:16]}...): a "
                "result compared with itself always agrees"
            )
        seen[digest] = model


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
        The compared scenario (see :func:`compared_scenario`).
    histories : dict, optional
        Results to reuse instead of running, by model name.
    perturb : list of str, optional
        One-model assignments for :func:`hoist.core.overrides.perturbed` (a negative control).
    convergence : bool, optional
        Run the convergence study; default ``scenario.validate.convergence``.
    as_specified : Scenario, optional
        The scenario as its file gives it, before :func:`compared_scenario`: its own
        model settings are reported in the study beside the compared ones (see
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
        The sides compared (of :data:`SIDES`); default both models and, with
        ``reference``, the reference.

    A scenario without ``[[validate.gate]]`` entries is checked against the symmetric
    defaults of :func:`hoist.validate.gate.default_gates`.

    Raises
    ------
    HoistError
        If a perturbation is invalid or changes a model whose result is given, if a
        given result does not fit (see :func:`check_stored`) or the results do not
        overlap.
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
    refuse_same_data(results, sources)
    if reference is not None:
        check_stored(REFERENCE, reference, scenario, sources.get(REFERENCE))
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
    pairs = {}
    if reference is not None:
        results[REFERENCE] = reference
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
                study, reference, ran, comparison.t
            )
            study.notes += budget_notes
    statement = None
    if scenario.uncertainty is not None:
        steps = input_steps(scenario)
        ran = [m for m in compared_models(scenario) if m in results]
        stepped = run_steps({m: per_model[m] for m in ran}, steps)
        budget = study.budget if study is not None else None
        if main_pair == "models":
            statement = assess(scenario, results, comparison, gates, budget, stepped, steps)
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

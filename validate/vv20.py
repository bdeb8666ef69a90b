"""The validation statement of ASME V&V 20-2009 (Sec. 1-5): E against u_val.

For one validation variable, the comparison error is E = S - D (simulation minus
reference) and the validation standard uncertainty combines the numerical, input and
reference-data standard uncertainties, u_val = sqrt(u_num^2 + u_input^2 + u_D^2). The
model error delta_model then lies in E +- k u_val; |E| <= k u_val (k = 2 here, about 95 %
for a normal error) says the model error is within the noise of the validation, and
|E| >> u_val says delta_model ~ E.

When the reference D is another model fed the same inputs, an input error moves S and D
alike: u_input is then the standard deviation of S - D over the samples (both models
run on each), which is much smaller than that of S alone. When D is measured data,
u_input is the standard deviation of S.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the coverage factor of the verdict |E| <= K u_val
K = 2.0
#: the three terms of u_val, in table order
TERMS = ("u_num", "u_input", "u_D")


@dataclass(frozen=True)
class Vv20Statement:
    """The V&V 20 statement of one validation variable.

    Attributes
    ----------
    quantity : str
        What is compared (e.g. "u1 rel_l2" or "peak_u1").
    error : float
        E = S - D, in the unit of the quantity.
    u_num, u_input, u_D : float
        Standard uncertainties, same unit; NaN when unknown.
    unit : str
        The unit of the quantity.
    pair : str
        The compared pair (a gate pair): "models", or "reference" for the Galerkin run
        against imported data.
    """

    quantity: str
    error: float
    u_num: float
    u_input: float
    u_D: float
    unit: str = "-"
    pair: str = "models"

    @property
    def missing(self) -> tuple[str, ...]:
        """The terms not estimated (NaN); u_val and the verdict take them as 0."""
        return tuple(t for t in TERMS if not np.isfinite(getattr(self, t)))

    @property
    def u_val(self) -> float:
        """sqrt(u_num^2 + u_input^2 + u_D^2), a term not estimated taken as 0: the
        verdict can then only be stricter than with it, never looser."""
        return float(np.sqrt(sum(np.nan_to_num(getattr(self, t)) ** 2 for t in TERMS)))

    @property
    def holds(self) -> bool:
        """|E| <= K u_val (False when E is not a number)."""
        return bool(abs(self.error) <= K * self.u_val)

    @property
    def dominant(self) -> str:
        """The largest of the estimated terms ("" when none is)."""
        terms = np.nan_to_num([getattr(self, t) for t in TERMS], nan=-1.0)
        return "" if terms.max() < 0 else TERMS[int(np.argmax(terms))]

    @property
    def model_error_interval(self) -> tuple[float, float]:
        """The interval E -+ K u_val that holds the model error delta_model."""
        return (self.error - K * self.u_val, self.error + K * self.u_val)

    @property
    def verdict(self) -> str:
        """One line: the relation of |E| to K u_val and the dominant term."""
        if not np.isfinite(self.error):
            return f"{self.quantity}: no verdict, E is not a number"
        relation = "<=" if self.holds else ">"
        share = f"; {self.dominant} dominates" if self.dominant else ""
        if self.missing:
            share += f" ({', '.join(self.missing)} not estimated, taken as 0)"
        judged = (
            "the model error is within the validation uncertainty"
            if self.holds
            else f"a model error of about {self.error:.4g} stands out of the noise"
        )
        return (
            f"{self.quantity}: |E| = {abs(self.error):.4g} {relation} {K:g} u_val = "
            f"{K * self.u_val:.4g}: {judged}{share}"
        )

    def as_dict(self) -> dict:
        """Plain data for the JSON summary."""
        return {
            "pair": self.pair,
            "quantity": self.quantity,
            "E": self.error,
            **{t: getattr(self, t) for t in TERMS},
            "u_val": self.u_val,
            "k": K,
            "unit": self.unit,
            "holds": self.holds,
            "dominant": self.dominant,
            "missing": list(self.missing),
        }


def input_uncertainty(simulated, reference=None) -> float:
    """u_input from paired samples: std of S - D when D is a model, else std of S.

    Parameters
    ----------
    simulated : array_like
        The quantity from the compared model, one value per input sample.
    reference : array_like, optional
        The same quantity from the reference model on the same samples; left out when
        the reference is data, which the inputs do not move.
    """
    s = np.asarray(simulated, dtype=float)
    diff = s if reference is None else s - np.asarray(reference, dtype=float)
    return float(np.std(diff, ddof=1)) if len(diff) > 1 else float("nan")


# --- the statement of one validation -------------------------------------------------------

#: how the validation's u_input is found
METHOD = (
    "sensitivity coefficients (V&V 20 Sec. 5): both models rerun with each independent "
    "input one standard deviation off its nominal value (against imported data only the "
    "simulation's changes count); u_input is the root sum of squares of the changes"
)


def input_steps(scenario) -> list[tuple[str, dict]]:
    """One step of one standard deviation per independent draw of ``scenario.uncertainty``.

    Returns
    -------
    list of (str, dict)
        Draw name -> the dotted-key values of that step. A step goes up by one standard
        deviation, or down where up would leave the distribution's range.
    """
    from hoist.core.scenario import uncertain_key

    steps = []
    for item in scenario.uncertainty.inputs:
        declared_setting, nominal = uncertain_key(item.key_of("key"), item.name, scenario)
        shifted = []
        for value, dist in zip(np.atleast_1d(nominal), item.distributions(scenario), strict=True):
            up = value + dist.std
            shifted.append(up if up <= dist.support[1] else value - dist.std)
        if not declared_setting.per_rope:
            steps.append((item.name, {item.name: shifted[0]}))
        elif not item.each:
            steps.append((item.name, {item.name: tuple(shifted)}))
        else:
            for rope in range(2):
                value = list(nominal)
                value[rope] = shifted[rope]
                steps.append((f"{item.name}[{rope}]", {item.name: tuple(value)}))
    return steps


@dataclass
class Vv20Study:
    """The V&V 20 statement of one validation.

    Attributes
    ----------
    statements : list of Vv20Statement
        The joint u1, u2 distance of the error budget, each max-bounded gate of the
        compared pair, and the scalar outputs (peak |u_i|, sheave tension, ...).
    steps : list of str
        The input draws stepped (see :func:`input_steps`).
    alone : dict of str to float
        u_input of each scalar output through the compared model alone.
    band : dict of str to numpy.ndarray
        ``t``, and per channel of :data:`BAND_CHANNELS` the compared model's nominal
        run and its u_input(t), for the overlay.
    notes : list of str
        What the reader must know (inputs cancelling, terms missing, ...).
    """

    statements: list[Vv20Statement]
    steps: list[str]
    alone: dict[str, float]
    band: dict[str, np.ndarray]
    notes: list[str]

    @property
    def holds(self) -> bool:
        """Every statement's |E| <= K u_val (False without any: nothing is stated)."""
        return bool(self.statements) and all(s.holds for s in self.statements)

    @property
    def failing(self) -> list[Vv20Statement]:
        return [s for s in self.statements if not s.holds]

    def as_dict(self) -> dict:
        return {
            "method": METHOD,
            "k": K,
            "steps": self.steps,
            "holds": self.holds,
            "statements": [s.as_dict() for s in self.statements],
            "u_input_simulation_alone": self.alone,
            "notes": self.notes,
        }


#: the channels whose input band the report draws
BAND_CHANNELS = ("u1", "u2")


def run_steps(per_model: dict, steps: list[tuple[str, dict]]) -> list[dict]:
    """Both models' histories at each step (``per_model``: model -> compared scenario)."""
    from hoist.core.models import MODEL_INFO
    from hoist.studies.uncertainty.design import applied

    out = []
    for _, values in steps:
        out.append(
            {
                model: MODEL_INFO[model].run(applied(scenario, values))
                for model, scenario in per_model.items()
            }
        )
    return out


def assess(scenario, histories: dict, comparison, gates, study, stepped: list[dict], steps):
    """The :class:`Vv20Study` of one validation.

    Parameters
    ----------
    scenario : Scenario
        The compared scenario (with its ``[uncertainty]``).
    histories : dict of str to TimeHistory
        The nominal runs of both models.
    comparison : Comparison
        Their comparison.
    gates : sequence of Gate
        The gates; each max-bounded one of the compared pair gets a statement.
    study : ConvergenceStudy or None
        The convergence study (u_num: its budget for u1, u2 together, its levels for
        every other quantity); None without it.
    stepped : list of dict
        :func:`run_steps` at ``steps`` (:func:`input_steps`).
    """
    from hoist.studies.uncertainty.statistics import SCALAR_OUTPUTS, scalar_outputs
    from hoist.validate.convergence import (
        STUDIED,
        STUDIED_METRIC,
        _distance,
        quantity_uncertainties,
    )
    from hoist.validate.metrics import compare, metric_values

    reference = comparison.reference_model
    simulation = comparison.other_model
    names = [name for name, _ in steps]
    shifted = [compare(h, scenario, (reference, simulation)) for h in stepped]
    gated = [g for g in gates if g.pair == "models" and g.max is not None]
    nominal = {m: scalar_outputs(histories[m], scenario) for m in (simulation, reference)}

    def evaluate(model: str, history) -> dict[str, float]:
        """Every stated quantity with ``model``'s run replaced by ``history``."""
        runs = {**{m: histories[m] for m in (simulation, reference)}, model: history}
        wanted = tuple(dict.fromkeys((g.channel, g.metric) for g in gated))
        values = metric_values(runs[reference], runs[simulation], scenario, wanted)
        found = {f"{ch} {m}": value for (ch, m), value in values.items()}
        outputs = {m: nominal[m] for m in nominal}
        outputs[model] = scalar_outputs(history, scenario)
        found |= {n: outputs[simulation][n] - outputs[reference][n] for n in nominal[simulation]}
        return found

    budget = study.budget if study is not None else None
    u_num = (
        quantity_uncertainties(study, {m: histories[m] for m in (simulation, reference)}, evaluate)
        if study is not None
        else {}
    )
    u_num_joint = float("nan")
    notes = []
    if budget is not None and budget.complete:
        # Roache's GCI-style terms are already widened by their factor of safety: taken
        # as standard uncertainties they overstate u_num, which loosens no verdict much
        u_num_joint = float(np.sqrt(sum(v**2 for v in budget.terms.values())))
    else:
        notes.append(
            "u_num not estimated (no convergence study, or a family with fewer than two "
            "levels): taken as 0, so the verdicts can only be stricter"
        )

    def rss(changes) -> float:
        return float(np.sqrt(np.sum(np.square(changes))))

    statements = []
    if budget is not None:
        moved = [
            _distance(
                {c: h[simulation][c] for c in STUDIED},
                {c: h[reference][c] for c in STUDIED},
            )
            - budget.distance
            for h in stepped
        ]
        joint = f"{'+'.join(STUDIED)} {STUDIED_METRIC}"
        statements.append(Vv20Statement(joint, budget.distance, u_num_joint, rss(moved), 0.0))
    for gate in gates:
        if gate.pair != "models" or gate.max is None:
            continue
        value = comparison.value(gate.channel, gate.metric)
        changes = [c.value(gate.channel, gate.metric) - value for c in shifted]
        quantity = f"{gate.channel} {gate.metric}"
        statements.append(
            Vv20Statement(quantity, value, u_num.get(quantity, float("nan")), rss(changes), 0.0)
        )
    moved = [{m: scalar_outputs(h[m], scenario) for m in (simulation, reference)} for h in stepped]
    alone, cancelled = {}, []
    for name in nominal[simulation]:
        error = nominal[simulation][name] - nominal[reference][name]
        paired = [
            (m[simulation][name] - nominal[simulation][name])
            - (m[reference][name] - nominal[reference][name])
            for m in moved
        ]
        alone[name] = rss([m[simulation][name] - nominal[simulation][name] for m in moved])
        statement = Vv20Statement(
            name, error, u_num.get(name, float("nan")), rss(paired), 0.0, SCALAR_OUTPUTS[name][0]
        )
        statements.append(statement)
        if statement.u_input < 0.5 * alone[name]:
            cancelled.append(name)
    notes.append(
        f"the reference D is the {reference} model, fed the same inputs as the simulation "
        f"S ({simulation}): an input error moves both, so u_input is that of S - D"
        + (
            f"; for {', '.join(cancelled)} it is less than half that of S alone "
            "(u_input_simulation_alone): the inputs largely cancel"
            if cancelled
            else ""
        )
    )
    if u_num:
        notes.append(
            "u_num of each gate and scalar output: from the study's levels, each quantity "
            "extrapolated with its family's order (hoist.validate.convergence.quantities)"
        )
    if not steps:
        notes.append("u_input = 0: the scenario has no [uncertainty] table (--uncertainty FILE)")
    notes.append("u_D = 0: the reference is a model, whose numerical uncertainty is in u_num")
    band = input_band(histories[simulation], [h[simulation] for h in stepped])
    return Vv20Study(statements, names, alone, band, notes)


def input_band(nominal, stepped: list) -> dict[str, np.ndarray]:
    """``t`` and, per channel of :data:`BAND_CHANNELS`, the ``nominal`` run and its
    u_input(t): the root sum of squares of the changes of the ``stepped`` runs."""
    band = {"t": nominal.t}
    for channel in BAND_CHANNELS:
        band[channel] = nominal[channel]
        band[f"{channel}_u_input"] = np.sqrt(
            np.sum([(h[channel] - band[channel]) ** 2 for h in stepped], axis=0)
        )
    return band


def reference_statements(
    scenario, data, comparison, gates, budget, stepped: list
) -> tuple[list[Vv20Statement], list[str]]:
    """The V&V 20 statements of a run against imported reference data.

    S is the compared run, D the data. The data do not move with the inputs, so u_input
    is that of S alone; u_D is the data's standard uncertainty from the mapping
    (``data.meta["uncertainty"]``, SI, per channel): for a relative L2 the relative noise
    it adds (:func:`~hoist.validate.convergence.relative_noise`, as in the pair's error
    budget), for a peak the channel's sigma itself; u_num holds only the run's own
    numerical terms (for the Galerkin run: modes).

    Parameters
    ----------
    scenario : Scenario
        The compared scenario.
    data : TimeHistory
        The imported reference.
    comparison : Comparison
        ``data`` (its reference side) against the nominal run.
    gates : sequence of Gate
        Each max-bounded gate of this comparison's pair gets a statement.
    budget : Budget or None
        The pair's error budget (:func:`~hoist.validate.convergence.reference_budgets`):
        the joint u1, u2 statement and its u_num; None without the convergence study.
    stepped : list of TimeHistory
        The compared run at each input step (:func:`input_steps`).

    Returns
    -------
    statements : list of Vv20Statement
        The joint u1, u2 distance (with a budget), the pair's gates and peak |u_i| of each
        of u1, u2 the data hold.
    notes : list of str
        For the reader, each naming the pair.
    """
    from hoist.core.scenario import REFERENCE_PAIR_OF
    from hoist.validate.convergence import STUDIED, STUDIED_METRIC, _distance, relative_noise
    from hoist.validate.metrics import compare_pair

    model = comparison.other_model
    pair = REFERENCE_PAIR_OF[model]
    names = (comparison.reference_model, model)
    shifted = [compare_pair(data, h, scenario, names) for h in stepped]
    sigma = data.meta.get("uncertainty") or {}
    unsure = sorted(
        {g.channel for g in gates if g.pair == pair and g.max is not None}
        | {c for c in STUDIED if c in comparison.reference}
    )
    zero = [c for c in unsure if not sigma.get(c)]
    notes = [
        f"{pair}: the reference D is imported data, which the inputs do not move: u_input "
        f"is that of the {model} run S alone; u_D is the mapping's standard uncertainty"
    ]
    if zero:
        notes.append(
            f"{pair}: u_D was taken as 0 for {', '.join(zero)}: the mapping gives no "
            "uncertainty there"
        )
    u_num = float("nan")
    if budget is not None and budget.complete:
        u_num = float(np.sqrt(sum(v**2 for k, v in budget.terms.items() if k != "data")))
    else:
        notes.append(f"{pair}: u_num of the {model} run not estimated: taken as 0")

    def rss(changes) -> float:
        return float(np.sqrt(np.sum(np.square(changes))))

    def statement(quantity, error, num, changes, u_d, unit="-") -> Vv20Statement:
        return Vv20Statement(quantity, error, num, rss(changes), u_d, unit, pair)

    def joint(c) -> float:
        return _distance(
            {ch: c.other[ch] for ch in STUDIED}, {ch: c.reference[ch] for ch in STUDIED}
        )

    statements = []
    if budget is not None and all(c in comparison.reference for c in STUDIED):
        nominal = joint(comparison)
        moved = [joint(c) - nominal for c in shifted]
        quantity = f"{'+'.join(STUDIED)} {STUDIED_METRIC}"
        statements.append(statement(quantity, budget.distance, u_num, moved, budget.terms["data"]))
    unconverted = []
    for gate in gates:
        if gate.pair != pair or gate.max is None:
            continue
        value = comparison.value(gate.channel, gate.metric)
        changes = [c.value(gate.channel, gate.metric) - value for c in shifted]
        studied = gate.channel in STUDIED and gate.metric == STUDIED_METRIC
        if not sigma.get(gate.channel):
            u_d = 0.0
        elif gate.metric == STUDIED_METRIC:  # the relative L2 of relative_noise
            u_d = relative_noise(sigma, {gate.channel: comparison.reference[gate.channel]})
        else:
            u_d = float("nan")
            unconverted.append(f"{gate.channel} {gate.metric}")
        num = u_num if studied else float("nan")
        statements.append(statement(f"{gate.channel} {gate.metric}", value, num, changes, u_d))
    if unconverted:
        notes.append(
            f"{pair}: u_D of {', '.join(unconverted)} not estimated (the mapping's sigma is "
            "converted for relative L2 and peaks only): taken as 0"
        )
    for channel in (c for c in STUDIED if c in comparison.reference):
        peak = float(np.max(np.abs(comparison.other[channel])))
        error = peak - float(np.max(np.abs(comparison.reference[channel])))
        changes = [float(np.max(np.abs(c.other[channel]))) - peak for c in shifted]
        u_d = float(sigma.get(channel) or 0.0)
        statements.append(statement(f"peak_{channel}", error, float("nan"), changes, u_d, "m"))
    notes.append(
        f"{pair}: peaks over the compared span of the data (from [validate] t_start); u_num "
        "of the peaks and of gates other than u1/u2 rel_l2 is not estimated: taken as 0"
    )
    return statements, notes


def _cell(value: float) -> str:
    return "n/a" if not np.isfinite(value) else f"{value:.4g}"


def vv20_rows(study: Vv20Study) -> list[list[str]]:
    """The V&V 20 table as text cells: pair, quantity, unit, E, u_num, u_input, u_D, u_val,
    abs(E) / u_val, verdict, dominant term."""
    rows = []
    for s in study.statements:
        ratio = abs(s.error) / s.u_val if s.u_val > 0 else float("inf")
        rows.append(
            [
                s.pair,
                s.quantity,
                s.unit,
                _cell(s.error),
                _cell(s.u_num),
                _cell(s.u_input),
                _cell(s.u_D),
                _cell(s.u_val),
                _cell(ratio),
                "holds" if s.holds else "EXCEEDS",
                s.dominant,
            ]
        )
    return rows


#: the header of :func:`vv20_rows`
VV20_COLUMNS = (
    "pair",
    "quantity",
    "unit",
    "E",
    "u_num",
    "u_input",
    "u_D",
    "u_val",
    "abs(E)/u_val",
    "verdict",
    "dominant",
)


def vv20_table(study: Vv20Study) -> str:
    """The V&V 20 table as Markdown."""
    lines = ["| " + " | ".join(VV20_COLUMNS) + " |", "|" + "---|" * len(VV20_COLUMNS)]
    lines += ["| " + " | ".join(row) + " |" for row in vv20_rows(study)]
    return "\n".join(lines)

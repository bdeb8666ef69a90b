"""The error budget: the compared runs' distance against their numerical uncertainties,
and each compared run against reference data with the data's uncertainty as a term."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hoist.core.results import TimeHistory
from hoist.core.scenario import REFERENCE_PAIR_OF
from hoist.validate.convergence.families import FAMILIES
from hoist.validate.convergence.numerics import STUDIED, _distance, relative_noise, uncertainty


def percent(value: float) -> str:
    """A fraction as a percentage with three significant digits, e.g. "0.0193 %"."""
    return f"{100.0 * value:.3g} %"


@dataclass(frozen=True)
class ModelForm:
    """The converged difference: how far apart the two models are once every refinement
    is extrapolated (the chain's dx and h, the Galerkin step), in the budget's measure.

    What remains of the compared distance when discretisation is taken out is a
    difference of formulation, not of resolution: a budget whose numerical terms hide it
    would call the whole distance discretisation.

    Attributes
    ----------
    difference : float
        Relative L2 of u1 and u2 together between the chain's limit and the Galerkin
        model's limit (nan: not estimated), normalised by the Galerkin limit.
    uncertainty : float
        Of ``difference``, from the fits: for each extrapolation its factor of safety
        less one times the finest level's distance to its estimate, summed, plus the
        Galerkin modes term.
    how : str
        Which families gave the limits, or why there is no estimate.
    limits : dict of str to dict
        The two limits on the comparison grid, by model (u1, u2).
    """

    difference: float
    uncertainty: float
    how: str
    limits: dict[str, dict[str, np.ndarray]] = field(
        default_factory=dict, compare=False, repr=False
    )

    @property
    def estimated(self) -> bool:
        return bool(np.isfinite(self.difference))

    @property
    def significant(self) -> bool:
        """Estimated and larger than its own uncertainty: the converged models differ."""
        return self.estimated and bool(self.difference > self.uncertainty)

    def sentence(self, distance: float) -> str:
        """The converged difference and what share of the compared distance it is."""
        if not self.estimated:
            return f"converged difference (model form) not estimated: {self.how}"
        found = (
            f"converged difference (model form) {percent(self.difference)} +- "
            f"{percent(self.uncertainty)} ({self.how})"
        )
        if not self.significant:
            return found + ": within its uncertainty, the compared distance is discretisation"
        share = min(self.difference / distance, 1.0) if distance > 0.0 else float("nan")
        return (
            found + f": LARGER than its uncertainty, about {100.0 * share:.0f} % of the "
            f"compared distance {percent(distance)} is a difference of the models' "
            "formulations, not of their discretisation"
        )


@dataclass(frozen=True)
class Budget:
    """Is the distance of the compared runs within their numerical uncertainties?

    Attributes
    ----------
    distance : float
        Relative L2 of u1 and u2 together between the two compared runs.
    terms : dict of str to float
        Uncertainty of the compared runs by term ("modes", "dx", "h"), same measure.
    missing : tuple of str
        Terms without an estimate (a family with fewer than two levels).
    distance_label : str
        What ``distance`` measures, for the verdict.
    sources : dict of str to str
        The family that gave each term.
    model_form : ModelForm or None
        The converged difference of the two models (None: a budget against data).
    """

    distance: float
    terms: dict[str, float]
    missing: tuple[str, ...] = ()
    distance_label: str = "model distance"
    sources: dict[str, str] = field(default_factory=dict)
    model_form: ModelForm | None = None

    @property
    def total(self) -> float:
        return float(sum(self.terms.values()))

    @property
    def dominant(self) -> str:
        return max(self.terms, key=self.terms.get) if self.terms else ""

    @property
    def complete(self) -> bool:
        """Every term estimated."""
        return not self.missing

    @property
    def holds(self) -> bool:
        """The distance lies within the sum (True while a term is missing: not judged)."""
        return not self.complete or bool(self.distance <= self.total)

    def headline(self) -> str:
        """The verdict in a few words, for a title page: the relation of the distance to
        the numerical terms, the largest term, and the converged difference."""
        if not self.complete:
            return f"not judged: no estimate of {', '.join(self.missing)}"
        relation = "within" if self.holds else "EXCEEDS"
        found = (
            f"{self.distance_label} {percent(self.distance)} {relation} "
            f"{percent(self.total)} ({self.dominant} largest)"
        )
        form = self.model_form
        if form is not None and form.estimated:
            found += f"; converged difference {percent(form.difference)} +- "
            found += f"{percent(form.uncertainty)}" + (" (LARGER)" if form.significant else "")
        return found

    def verdict(self) -> str:
        """One sentence: within or not, and the dominant term."""
        parts = ", ".join(
            f"{k} {percent(v)}" + (f" from {self.sources[k]}" if k in self.sources else "")
            for k, v in self.terms.items()
        )
        if not self.complete:
            return (
                f"not judged: no estimate of {', '.join(self.missing)} (fewer than two levels); "
                f"{self.distance_label} {percent(self.distance)}, estimated terms: "
                f"{parts or 'none'}"
            )
        relation = "lies within" if self.holds else "EXCEEDS"
        found = (
            f"{self.distance_label} {percent(self.distance)} {relation} the sum of the "
            f"numerical uncertainties {percent(self.total)} ({parts}); {self.dominant} "
            "is the largest of them"
        )
        if self.model_form is not None:
            found += "; " + self.model_form.sentence(self.distance)
        return found


def _budget(reference, estimates, runs, pair: tuple[str, str]) -> Budget:
    """Uncertainties of the two compared runs against their distance.

    Each family with a budget term that holds a compared run gives its term (missing
    without an estimate); the distance is normalised by the first model of ``pair``.
    """
    terms, missing, sources = {}, [], {}
    # the families that hold a compared run first; a family that only shares its limit
    # gives a term no such family gave
    for family in sorted(FAMILIES.values(), key=lambda f: f.limit_of_compared):
        if not family.term or family.term in terms or not runs.get(family.name):
            continue
        holds_compared = any(is_cmp for *_, is_cmp in runs[family.name])
        if not (holds_compared or family.limit_of_compared):
            continue
        est = estimates.get(family.name)
        if est is None:
            if holds_compared:
                missing.append(family.term)
            continue
        if holds_compared:
            arrays = next(u for _, u, _, is_cmp in runs[family.name] if is_cmp)
        else:
            arrays = reference[family.model]
        terms[family.term] = uncertainty(est, arrays)
        sources[family.term] = family.name
    missing = [term for term in missing if term not in terms]
    first, second = pair
    distance = _distance(reference[second], reference[first])
    form = _model_form(reference, estimates, runs, sources, terms)
    return Budget(distance, terms, tuple(missing), sources=sources, model_form=form)


def _limit_error(est, levels) -> float:
    """Uncertainty of a family's Richardson estimate itself: its factor of safety less
    one (the margin the grid convergence index adds beyond the estimate) times the
    finest level's distance to the estimate."""
    finest = min(levels, key=lambda lv: FAMILIES[est.family].size(lv[0]))[1]
    return (est.safety - 1.0) * _distance(finest, est.extrapolated)


def _model_form(reference, estimates, runs, sources, terms) -> ModelForm:
    """The chain's limit (its dx families' most certain estimate, moved by its h family's
    correction at the compared step) against the Galerkin model's step limit.

    Both dx families (whole segments and the exact top segment) converge to the same
    continuum; the limit with the smaller uncertainty of its own is taken (the exact top
    segment's, where both ran: the whole segments' first-order error is large). The
    chain's dx and h errors are taken as separable to leading order, so the h correction
    measured on the compared chain applies to that limit; the Galerkin model's modes
    error (spectral, the modes term) only widens the uncertainty.
    """

    def levels(est):
        return [(lv, u) for lv, u, *_ in runs[est.family]]

    dx_estimates = [est for est in estimates.values() if FAMILIES[est.family].term == "dx"]
    needed = {"dx": bool(dx_estimates), "h": "h" in sources, "galerkin h": "galerkin h" in sources}
    absent = [term for term, found in needed.items() if not found]
    if absent:
        return ModelForm(float("nan"), float("nan"), f"no estimate of {', '.join(absent)}")
    dx_est = min(dx_estimates, key=lambda est: _limit_error(est, levels(est)))
    h_est, galerkin_est = estimates[sources["h"]], estimates[sources["galerkin h"]]
    compared_chain = reference[FAMILIES[dx_est.family].model]
    chain = {
        ch: dx_est.extrapolated[ch] + h_est.extrapolated[ch] - compared_chain[ch] for ch in STUDIED
    }
    galerkin = galerkin_est.extrapolated
    error = sum(_limit_error(est, levels(est)) for est in (dx_est, h_est, galerkin_est))
    return ModelForm(
        _distance(chain, galerkin),
        error + terms.get("modes", 0.0),
        f"{dx_est.family} and {h_est.family} extrapolated against {galerkin_est.family} "
        "extrapolated",
        {"lumped": chain, "galerkin": galerkin},
    )


def reference_budgets(
    budget: Budget | None, data: TimeHistory, compared: dict[str, TimeHistory], grid: np.ndarray
) -> tuple[dict[str, Budget], list[str]]:
    """Each compared run against reference data, with the data's uncertainty as a term.

    The data are treated as a measurement: their standard uncertainty per channel
    (``meta["uncertainty"]``, SI, from the mapping) becomes the relative term
    ``sqrt(sum_ch N sigma_ch^2) / |data|`` over u1 and u2 together (the relative L2
    that white noise of that size would add), beside the run's numerical terms of the
    study (the terms of the families refining that model: ``modes`` for the Galerkin
    run, ``dx`` and ``h`` for the chain).

    Parameters
    ----------
    budget : Budget or None
        The budget of the compared runs' study (its terms are reused; None: no study).
    data : TimeHistory
        The reference; needs u1 and u2.
    compared : dict of str to TimeHistory
        The compared runs by model name.
    grid : numpy.ndarray
        The comparison grid, s; only its part inside the data's time range is used.

    Returns
    -------
    budgets : dict of str to Budget
        By pair, for each model in ``compared``.
    notes : list of str
        Why a budget is missing, or that the data's uncertainty was taken as zero.
    """
    missing = [ch for ch in STUDIED if ch not in data.channels]
    if missing:
        return {}, [f"reference budget: not made, the reference has no {', '.join(missing)}"]
    grid = grid[(grid >= data.t[0]) & (grid <= data.t[-1])]
    on_data = {ch: np.interp(grid, data.t, data[ch]) for ch in STUDIED}
    sigma = data.meta.get("uncertainty", {}) or {}
    notes = []
    if not any(sigma.get(ch) for ch in STUDIED):
        notes.append("reference budget: the data's uncertainty is taken as 0 (none given)")
    data_term = relative_noise(sigma, on_data)
    terms = budget.terms if budget is not None else {}
    budgets = {}
    for model, history in compared.items():
        pair = REFERENCE_PAIR_OF[model]
        numerical = tuple(
            dict.fromkeys(f.term for f in FAMILIES.values() if f.model == model and f.term)
        )
        run = {ch: np.interp(grid, history.t, history[ch]) for ch in STUDIED}
        found = {term: terms[term] for term in numerical if term in terms}
        budgets[pair] = Budget(
            _distance(run, on_data),  # normalised by the data
            {**found, "data": data_term},
            tuple(term for term in numerical if term not in terms),
            f"distance of the {model} run to the reference",
        )
    return budgets, notes

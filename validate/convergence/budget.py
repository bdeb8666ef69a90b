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
    """

    distance: float
    terms: dict[str, float]
    missing: tuple[str, ...] = ()
    distance_label: str = "model distance"
    sources: dict[str, str] = field(default_factory=dict)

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
        return (
            f"{self.distance_label} {percent(self.distance)} {relation} the sum of the "
            "uncertainties "
            f"{percent(self.total)} ({parts}); {self.dominant} dominates"
        )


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
    return Budget(distance, terms, tuple(missing), sources=sources)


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

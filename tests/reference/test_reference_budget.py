"""The error budget against reference data: the data's uncertainty is one of its terms."""

from __future__ import annotations

import numpy as np
import pytest

from hoist.core.results import TimeHistory
from hoist.validate.convergence import Budget, ConvergenceStudy, reference_budgets

T = np.linspace(0.0, 10.0, 1001)
U = {"u1": np.sin(T), "u2": 0.5 * np.cos(2 * T)}


def _history(gain: float, sigma: dict | None = None) -> TimeHistory:
    meta = {"model": "reference", "uncertainty": sigma or {}}
    return TimeHistory(T, {k: gain * v for k, v in U.items()}, meta)


def _study() -> ConvergenceStudy:
    return ConvergenceStudy([], 0.0, budget=Budget(0.0, {"modes": 0.002, "dx": 0.004, "h": 0.0}))


def test_data_uncertainty_term_is_the_relative_l2_of_its_noise():
    rms = np.sqrt(np.mean(np.concatenate(list(U.values())) ** 2))
    sigma = 0.02 * rms  # the same on both ropes: a relative L2 of 2 %
    data = _history(1.0, {"u1": sigma, "u2": sigma})
    runs = {"galerkin": _history(1.01), "lumped": _history(1.05)}
    budgets, notes = reference_budgets(_study().budget, data, runs, T)
    galerkin, lumped = budgets["reference"], budgets["reference-lumped"]
    assert galerkin.distance == pytest.approx(0.01, rel=1e-9)
    assert galerkin.terms == pytest.approx({"modes": 0.002, "data": 0.02}, rel=1e-9)
    assert galerkin.holds and "distance of the galerkin run to the reference" in galerkin.verdict()
    assert lumped.terms.keys() == {"dx", "h", "data"}
    assert lumped.distance == pytest.approx(0.05) and not lumped.holds  # 5 % > 2.4 %
    assert notes == []


def test_no_uncertainty_is_zero_and_said_so():
    budgets, notes = reference_budgets(
        _study().budget, _history(1.0), {"galerkin": _history(1.0)}, T
    )
    assert budgets["reference"].terms["data"] == 0.0
    assert notes == ["reference budget: the data's uncertainty is taken as 0 (none given)"]


def test_reference_without_the_studied_channels_has_no_budget():
    data = TimeHistory(T, {"T1": np.ones_like(T)}, {"model": "reference"})
    budgets, notes = reference_budgets(_study().budget, data, {"galerkin": _history(1.0)}, T)
    assert budgets == {} and "has no u1, u2" in notes[0]

"""The pure numerics of the convergence study (hoist.validate.convergence.numerics) on
synthetic levels whose exact limit, order and distances are known in closed form."""

import numpy as np
import pytest

from hoist.validate.convergence.families import FAMILIES
from hoist.validate.convergence.numerics import (
    ORDER_RANGE,
    SAFETY_ASSUMED,
    SAFETY_OBSERVED,
    _distance,
    _fit_order,
    estimate,
    relative_noise,
    uncertainty,
)

N = 2001
T = np.linspace(0.0, 20.0, N)
LIMIT = {"u1": 0.02 * np.sin(2 * np.pi * 0.4 * T), "u2": -0.03 * np.cos(2 * np.pi * 0.9 * T)}
SHAPE = {"u1": np.sin(2 * np.pi * 0.25 * T) ** 2, "u2": np.cos(2 * np.pi * 0.6 * T)}
ONES = {"u1": np.ones(N), "u2": np.ones(N)}


def level(h, p, c, limit=LIMIT, shape=SHAPE):
    """u(h) = u* + c h^p w: a level of refinement size h with an error of order p."""
    return {ch: limit[ch] + c * h**p * shape[ch] for ch in limit}


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
@pytest.mark.parametrize("sizes", [(4.0, 2.0, 1.0), (8.0, 5.0, 3.0, 2.0)])
def test_fit_order_recovers_p_from_differences_to_the_finest(p, sizes):
    """Differences C |h_j^p - h_N^p| on three levels (exact fit) and four uneven ones
    (least squares, ratios 1.6, 1.67, 1.5): the fitted order is p. Fails if the fit
    drops the h_N^p term (a plain log-log slope of differences is not p here)."""
    h = np.array(sizes)
    differences = 0.07 * np.abs(h[:-1] ** p - h[-1] ** p)
    assert _fit_order(h, differences) == pytest.approx(p, abs=1e-4)


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
def test_observed_order_agrees_with_a_log_log_fit_of_the_true_errors(p):
    """Four uneven levels of u* + c h^p w: the order the estimate fits to the levels
    alone (no u* known) equals np.polyfit's slope of log |u_j - u*| against log h_j,
    and the estimate is an observed one with Roache's 1.25."""
    sizes = [8.0, 5.0, 3.0, 2.0]
    levels = [(h, level(h, p, c=1e-4)) for h in sizes]
    est = estimate(FAMILIES["lumped-dx"], levels)
    errors = [_distance(u, LIMIT) for _, u in levels]
    slope = np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    assert slope == pytest.approx(p, abs=1e-9)  # the synthetic levels are what they claim
    assert est.observed and est.safety == SAFETY_OBSERVED
    assert est.order == pytest.approx(slope, abs=1e-4)


def test_richardson_limit_with_the_formal_order_is_exact_to_rounding():
    """Two steps h = 5 ms and 2 ms (ratio 2.5) of f0 + C h^2, given fine first: the
    lumped-dt family assumes its formal order 2, and f0 + C h^2 + (f(h) - f(r h)) /
    (r^2 - 1) is f0 up to rounding. Fails on a wrong ratio, a wrong power or levels
    taken in the order given instead of coarse to fine."""
    levels = [(h, level(h, 2.0, c=40.0)) for h in (0.002, 0.005)]
    est = estimate(FAMILIES["lumped-dt"], levels)
    assert est.order == 2.0 and not est.observed and est.safety == SAFETY_ASSUMED
    assert "formal order 2 assumed" in est.note
    for ch in LIMIT:
        np.testing.assert_allclose(est.extrapolated[ch], LIMIT[ch], rtol=0.0, atol=1e-15)


def test_spectral_two_levels_take_the_whole_difference():
    """Two levels of a basis without a formal order (n = 10, 20): no order, factor 3,
    and the estimate is the finer level plus the whole difference, 2 u(20) - u(10)."""
    coarse, fine = level(0.1, 1.0, c=0.01), level(0.05, 1.0, c=0.01)
    est = estimate(FAMILIES["galerkin-enriched"], [(20, fine), (10, coarse)])
    assert np.isnan(est.order) and not est.observed and est.safety == SAFETY_ASSUMED
    assert "spectral" in est.note
    for ch in LIMIT:
        np.testing.assert_allclose(est.extrapolated[ch], 2.0 * fine[ch] - coarse[ch], atol=1e-15)


def test_uncertainty_is_the_documented_safety_times_the_distance():
    """Constant fields u* = 1 with errors c h: a level's distance to u* is c h exactly.
    The finest of three levels (h = 4, 2, 1, c = 1 %) has uncertainty 1.25 x 1 % and of
    two levels (h = 2, 1) 3 x 1 %, the factors docs/theory/comparison.md states."""
    assert (SAFETY_OBSERVED, SAFETY_ASSUMED) == (1.25, 3.0)
    three = [(h, level(h, 1.0, c=0.01, limit=ONES, shape=ONES)) for h in (4.0, 2.0, 1.0)]
    two = three[1:]
    finest = three[-1][1]
    assert _distance(finest, ONES) == pytest.approx(0.01, rel=1e-12)
    observed = estimate(FAMILIES["lumped-dx"], three)
    assert uncertainty(observed, finest) == pytest.approx(0.0125, rel=1e-4)
    assumed = estimate(FAMILIES["lumped-dx"], two)
    assert uncertainty(assumed, finest) == pytest.approx(0.03, rel=1e-12)


def test_a_fit_below_the_order_range_falls_back_to_no_order():
    """Levels h = 4, 2, 1 of an order 0.1 error (below ORDER_RANGE, differences still
    falling): the fit sits at the lower bound, which the estimate reads as no asymptotic
    range: no order, factor 3, the finer level plus the whole last difference."""
    levels = [(h, level(h, 0.1, c=0.01)) for h in (4.0, 2.0, 1.0)]
    h = np.array([4.0, 2.0, 1.0])
    differences = np.abs(h[:-1] ** 0.1 - 1.0)
    assert _fit_order(h, differences) == pytest.approx(ORDER_RANGE[0], abs=1e-3)
    est = estimate(FAMILIES["lumped-dx"], levels)
    assert np.isnan(est.order) and not est.observed and est.safety == SAFETY_ASSUMED
    assert est.note.startswith("no asymptotic range")
    fine, next_fine = levels[-1][1], levels[-2][1]
    for ch in LIMIT:
        np.testing.assert_allclose(est.extrapolated[ch], 2.0 * fine[ch] - next_fine[ch])


def test_a_fit_above_the_order_range_is_held_at_its_upper_bound():
    """An order 12 error: the fitted order stops at ORDER_RANGE's upper bound, 8."""
    h = np.array([4.0, 2.0, 1.0])
    p = _fit_order(h, np.abs(h[:-1] ** 12.0 - 1.0))
    assert ORDER_RANGE[1] - 1e-3 < p <= ORDER_RANGE[1]


def test_distance_joins_the_channels_and_is_normalised_by_the_second():
    """u1 and u2 count together, normalised by b: a = 2 b gives 1, b against a 0.5; a
    change of u2 alone by 1 on fields of ones is 1 / sqrt(2); other channels are not
    read."""
    twice = {ch: 2.0 * ONES[ch] for ch in ONES}
    assert _distance(twice, ONES) == pytest.approx(1.0, rel=1e-12)
    assert _distance(ONES, twice) == pytest.approx(0.5, rel=1e-12)
    moved = {"u1": ONES["u1"], "u2": 2.0 * ONES["u2"], "ac": np.zeros(N)}
    assert _distance(moved, ONES) == pytest.approx(1.0 / np.sqrt(2.0), rel=1e-12)


def test_relative_noise_is_what_white_noise_of_that_size_adds():
    """sigma(u1) = 0.1 on fields of ones: sqrt(N 0.1^2) / sqrt(2 N) = 0.1 / sqrt(2); a
    missing or None sigma counts as 0. Drawn noise of that size adds that relative L2
    (within 1 % for 2 x 10^5 samples)."""
    assert relative_noise({"u1": 0.1}, ONES) == pytest.approx(0.1 / np.sqrt(2.0), rel=1e-12)
    assert relative_noise({"u1": 0.1, "u2": None}, ONES) == relative_noise({"u1": 0.1}, ONES)
    assert relative_noise({}, ONES) == 0.0
    rng = np.random.default_rng(26)
    data = {ch: np.sin(np.linspace(0.0, 50.0, 200_000) + k) for k, ch in enumerate(ONES)}
    sigma = {"u1": 0.02, "u2": 0.05}
    noisy = {ch: data[ch] + sigma[ch] * rng.standard_normal(data[ch].size) for ch in data}
    assert _distance(noisy, data) == pytest.approx(relative_noise(sigma, data), rel=0.01)

"""Frozen-length natural frequencies against the continuum's closed forms."""

import numpy as np
import pytest

from hoist.core.analytic import differential_frequencies, rope_frequencies
from hoist.core.scenario import load_scenario
from hoist.galerkin import natural_frequencies

EA = 4.894e8
RHO = 12.6


@pytest.fixture(scope="module")
def paper():
    # the paper's massless lever, so each rope end carries exactly m / 2
    return load_scenario("paper-fig6").replace("lever", mass=0.0)


def first_frequency_error(scenario, length, modes, basis):
    exact = rope_frequencies(RHO, EA, scenario.suspended_mass / 2, length)[0]
    computed = natural_frequencies(scenario, length, modes=modes, basis=basis).rope_hz[0][0]
    return (computed - exact) / exact


def test_analytic_values_match_the_notes():
    """The transcendental root itself: the notes' independent values (19.308 Hz at 1 m,
    2.695 Hz at 51 m, 0.837 Hz at 500 m, 0.4557 Hz at 1501 m, 1.038 Hz differential)."""
    values = [rope_frequencies(RHO, EA, 33250.0, length)[0] for length in (1, 51, 500, 1501)]
    np.testing.assert_allclose(values, [19.308, 2.695, 0.837, 0.4557], rtol=5e-4)
    np.testing.assert_allclose(differential_frequencies(RHO, EA, 1501.0), [1.038], rtol=5e-4)


@pytest.mark.parametrize("length", [1.0, 51.0, 500.0, 1501.0])
def test_enriched_basis_is_spectrally_accurate(paper, length):
    """With xi in the basis the end-mass mode is represented: n = 10 must reach the
    transcendental root to near rounding (the notes measured 2e-10 at 1500 m). A wrong
    end-mass coupling or a quadrature error would show at 1e-3 or worse."""
    error = first_frequency_error(paper, length, 10, "enriched")
    assert abs(error) < 1e-9, f"relative error {error:.3e} at l = {length} m"


@pytest.mark.parametrize("length", [1.0, 1501.0])
def test_paper_basis_converges_like_one_over_n(paper, length):
    """Every sine has zero slope at the rope end, so the end-mass mode converges only
    like 1/n (7 %/n at 1501 m, about 10 %/n at short lengths). The observed rate from a
    log-log fit over n = 5..40 must be -1; an error in the sine integrals changes it."""
    modes = np.array([5, 10, 20, 40])
    errors = np.array([first_frequency_error(paper, length, n, "paper") for n in modes])
    assert np.all(errors > 0), "a Galerkin (Rayleigh-Ritz) frequency bounds from above"
    slope = np.polyfit(np.log(modes), np.log(errors), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.1), f"observed rate n^{slope:.2f}"
    coefficient = errors[1] * 10
    assert 0.06 < coefficient < 0.11, f"error x n = {coefficient:.3f}"


@pytest.mark.parametrize("basis", ["paper", "enriched"])
def test_differential_mode(paper, basis):
    """u1 = -u2 keeps the conveyance still, so the ends are free: f_k = (2k-1) c / 4l.
    Both bases must contain it among the coupled frequencies; the rope-alone spectrum
    (end mass m/2) must not."""
    coupled = natural_frequencies(paper, 1501.0, modes=10, basis=basis).coupled_hz
    expected = differential_frequencies(RHO, EA, 1501.0, count=2)
    for f in expected:
        assert np.min(np.abs(coupled - f)) / f < 1e-9
    rope = natural_frequencies(paper, 1501.0, modes=10, basis=basis).rope_hz[0]
    assert np.min(np.abs(rope - expected[0])) / expected[0] > 0.01


def test_softer_rope_has_lower_frequency():
    """Fig. 14 halves EA1: rope 1 alone must drop by sqrt(2) exactly at any length
    (f scales with sqrt(EA) at fixed rho and end mass)."""
    fig14 = load_scenario("paper-fig14")
    freqs = natural_frequencies(fig14, 800.0, modes=10, basis="enriched")
    ratio = freqs.rope_hz[1][0] / freqs.rope_hz[0][0]
    assert ratio == pytest.approx(np.sqrt(2.0), rel=1e-9)

"""Input uncertainty: the [uncertainty] schema, the designs, the statistics, the Sobol
indices (Ishigami), and a propagated standard deviation against its closed form."""

from __future__ import annotations

import time
import warnings

import numpy as np
import pytest
from scipy import integrate

import hoist
from hoist.core.analytic import quasi_static_end_offset
from hoist.core.errors import ScenarioError
from hoist.core.scenario import Excitation, load_scenario, scenario_from_dict
from hoist.studies.uncertainty.design import make_design, unit_points
from hoist.studies.uncertainty.statistics import (
    band,
    scalar_outputs,
    sobol_indices,
    summary,
)

EA = 4.894e8


def with_inputs(*inputs, **settings):
    """paper-fig6 with an [uncertainty] table of ``inputs``."""
    data = load_scenario("paper-fig6").to_dict()
    entries = [{k: v for k, v in item.items() if v is not None} for item in inputs]
    data["uncertainty"] = {"samples": 64, "seed": 3, **settings, "input": entries}
    return scenario_from_dict(data)


EA_NORMAL = {"key": "rope.axial_stiffness", "distribution": "normal", "relative_std": 0.03}
UNIFORM_MU = {"key": "rope.damping", "distribution": "uniform", "low": 0.005, "high": 0.015}


# --- the schema ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("entry", "settings", "key", "reason"),
    [
        ({**EA_NORMAL, "key": "rope.stiffness"}, {}, "input[0].key", "did you mean"),
        ({**EA_NORMAL, "key": "galerkin.time_step"}, {}, "input[0].key", "u_num"),
        ({**EA_NORMAL, "std": 1e7}, {}, "input[0].std", "not both"),
        ({**EA_NORMAL, "low": 1e8}, {}, "input[0].low", "not low"),
        ({**UNIFORM_MU, "high": None}, {}, "input[0].low", "low and high"),
        ({**EA_NORMAL, "relative_std": 0.3}, {}, "input[0].distribution", "truncate = true"),
        (
            {"key": "conveyance.mass", "distribution": "uniform", "low": -1.0, "high": 1e5},
            {},
            "input[0].distribution",
            "must be positive",
        ),
        ({**EA_NORMAL, "key": "conveyance.mass", "each": True}, {}, "input[0].each", "one value"),
        (EA_NORMAL, {"samples": 100}, "samples", "power of 2"),
        (
            {"key": "motion.travel", "distribution": "uniform", "low": -10.0, "high": 10.0},
            {},
            "input[0].distribution",
            "rope length",
        ),
    ],
)
def test_bad_inputs_are_refused_by_key(entry, settings, key, reason):
    with pytest.raises(ScenarioError, match=reason) as info:
        make_design(with_inputs(entry, **settings))
    assert info.value.key == f"uncertainty.{key}"


@pytest.mark.parametrize(
    ("motion", "key", "reason"),
    [
        ("table", "motion.initial_length", '[motion] kind = "table" does not read it'),
        ("table", "motion.travel", '[motion] kind = "table" does not read it'),
        ("trapezoid", "motion.jerk", '[motion] kind = "trapezoid" does not read it'),
        ("trapezoid", "motion.smoothing", '[motion] kind = "trapezoid" does not read it'),
        ("trapezoid", "rope.breaking_load", "the scenario does not set it"),
    ],
)
def test_an_input_the_run_does_not_read_is_refused(tmp_path, motion, key, reason):
    """Issue 28, item 8: the drive log's own start and travel replaced every sample's
    (std 0, exit 0); a key of another motion kind was an internal error or ran alike."""
    data = load_scenario("paper-fig6").to_dict()
    if motion == "table":
        log = tmp_path / "log.csv"
        log.write_text("t,l\n" + "".join(f"{t},{100.0 + t}\n" for t in range(6)))
        data["motion"] = {"kind": "table", "file": str(log)}
    spread = {"distribution": "normal", "relative_std": 0.05}
    data["uncertainty"] = {"samples": 4, "method": "lhs", "input": [{"key": key, **spread}]}
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict(data)
    assert info.value.key == "uncertainty.input[0].key"
    assert info.value.reason.startswith(f"'{key}' does not change this run: {reason}")


@pytest.mark.parametrize(
    ("settings", "reason"),
    [
        ({"samples": 1_000_000, "method": "lhs"}, "1000000 runs; at most 10000"),
        (
            {"samples": 4096, "method": "saltelli"},
            "4096 samples x (2 draws + 2) is 16384 runs with method 'saltelli'; at most 10000",
        ),
    ],
)
def test_a_study_too_large_is_refused_before_its_design(settings, reason):
    """Issue 28, item 15: samples = 1000000 (then the maximum) built no design, gave no
    estimate and ran nothing for minutes; the runs are counted from the table."""
    started = time.perf_counter()
    with pytest.raises(ScenarioError) as info:
        with_inputs(EA_NORMAL, UNIFORM_MU, **settings)
    assert (info.value.key, info.value.reason) == ("uncertainty.samples", reason)
    assert time.perf_counter() - started < 2.0


def test_truncated_normal_stays_positive_and_says_so():
    s = with_inputs({**EA_NORMAL, "key": "conveyance.mass", "relative_std": 0.4, "truncate": True})
    design = make_design(s)
    assert design.truncated == ("conveyance.mass",)
    assert design.values["conveyance.mass"].min() > 0.0


def test_round_trip_and_reference_page():
    s = with_inputs(EA_NORMAL, UNIFORM_MU)
    assert scenario_from_dict(s.to_dict()) == s
    assert "uncertainty" not in load_scenario("paper-fig6").to_dict()


# --- the designs ---------------------------------------------------------------------


@pytest.mark.parametrize("method", ["sobol", "lhs", "random", "saltelli"])
def test_designs_are_reproducible_by_seed(method):
    a = unit_points(method, 16, 3, seed=5)
    assert np.array_equal(a, unit_points(method, 16, 3, seed=5))
    assert not np.array_equal(a, unit_points(method, 16, 3, seed=6))
    assert a.shape == (16 * 5 if method == "saltelli" else 16, 3)
    assert 0.0 <= a.min() and a.max() <= 1.0


def test_one_draw_for_both_ropes_or_one_each():
    both = make_design(with_inputs(EA_NORMAL)).values["rope.axial_stiffness"]
    assert np.array_equal(both[:, 0], both[:, 1])
    fig14 = load_scenario("paper-fig14").to_dict()
    fig14["uncertainty"] = {"samples": 64, "input": [{**EA_NORMAL, "each": True}]}
    each = make_design(scenario_from_dict(fig14))
    values = each.values["rope.axial_stiffness"]
    assert each.names == ("rope.axial_stiffness[0]", "rope.axial_stiffness[1]")
    # about each rope's own nominal value (Fig. 14: EA_1 is half EA_2), independently
    assert values.mean(axis=0) == pytest.approx([2.447e8, 4.894e8], rel=0.01)
    assert abs(np.corrcoef(values.T)[0, 1]) < 0.3


def test_distributions_have_the_declared_moments():
    inputs = [
        UNIFORM_MU,
        {"key": "conveyance.mass", "distribution": "lognormal", "relative_std": 0.05},
        {
            "key": "lever.length",
            "distribution": "triangular",
            "low": 9.0,
            "high": 12.0,
            "mode": 10.0,
        },
        {"key": "rope.density", "distribution": "normal", "std": 0.2},
    ]
    design = make_design(with_inputs(*inputs, samples=4096))
    v = design.values
    assert v["rope.damping"].std() == pytest.approx(0.01 / np.sqrt(12), rel=0.01)
    assert v["conveyance.mass"].mean() == pytest.approx(66500.0, rel=1e-3)
    assert v["conveyance.mass"].std() == pytest.approx(0.05 * 66500.0, rel=0.02)
    assert v["lever.length"].mean() == pytest.approx((9 + 12 + 10) / 3, rel=1e-3)
    assert v["rope.density"].std() == pytest.approx(0.2, rel=0.01)


# --- the statistics -------------------------------------------------------------------


def test_band_of_one_run_has_no_spread_and_warns_nothing():
    """One completed sample gave numpy's RuntimeWarning lines on standard error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        one = band(np.array([[1.0, 2.0, 3.0]]))
    assert np.array_equal(one.mean, [1.0, 2.0, 3.0]) and np.isnan(one.std).all()


def test_band_and_summary_of_known_samples():
    rng = np.random.default_rng(0)
    runs = rng.normal(2.0, 0.5, size=(20000, 3))
    b = band(runs)
    assert b.mean == pytest.approx(2.0, abs=0.02)
    assert b.std == pytest.approx(0.5, rel=0.02)
    assert b.low == pytest.approx(2.0 - 1.96 * 0.5, abs=0.03)
    s = summary(runs[:, 0])
    assert s["p97.5"] == pytest.approx(2.0 + 1.96 * 0.5, abs=0.03)


ISHIGAMI_S1 = (0.3139, 0.4424, 0.0, 0.0)
ISHIGAMI_ST = (0.5576, 0.4424, 0.2437, 0.0)


def test_sobol_indices_of_ishigami_and_a_dummy_input():
    """Ishigami (a = 7, b = 0.1) on [-pi, pi]^3 plus a fourth input it ignores.

    Known values: S1 = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437 (Saltelli et al.,
    Global Sensitivity Analysis: The Primer, 2008); the dummy's indices are 0.
    """
    names = ("x1", "x2", "x3", "dummy")
    x = -np.pi + 2 * np.pi * unit_points("saltelli", 2048, 4, seed=2)
    y = np.sin(x[:, 0]) + 7 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])
    indices = sobol_indices(names, y, seed=2)
    for name, s1, st in zip(names, ISHIGAMI_S1, ISHIGAMI_ST, strict=True):
        got = indices[name]
        assert got["S1"] == pytest.approx(s1, abs=max(3 * got["S1_conf"], 0.02)), name
        assert got["ST"] == pytest.approx(st, abs=max(3 * got["ST_conf"], 0.02)), name
        assert 0.0 <= got["S1_conf"] < 0.1
    assert abs(indices["dummy"]["ST"]) < 1e-9  # y does not depend on it at all


# --- propagation against a closed form ------------------------------------------------


def accelerating(t_end=5.0):
    """paper-fig6 without excitation, for its first ``t_end`` s: constant acceleration."""
    s = load_scenario("paper-fig6")
    none = (Excitation(kind="none", index=0), Excitation(kind="none", index=1))
    s = s.replace(None, excitation=none).replace("output", t_end=t_end)
    return s.replace("galerkin", basis="enriched", modes=5, damping_model="material")


def exact_moments_of_inverse(dist):
    """E[1/X] and std(1/X) of a distribution, by quadrature over its support."""
    lo, hi = dist.support
    m1 = integrate.quad(lambda x: dist.frozen.pdf(x) / x, lo, hi, epsabs=0, epsrel=1e-12)[0]
    m2 = integrate.quad(lambda x: dist.frozen.pdf(x) / x**2, lo, hi, epsabs=0, epsrel=1e-12)[0]
    norm = dist.frozen.cdf(hi) - dist.frozen.cdf(lo)
    m1, m2 = m1 / norm, m2 / norm
    return m1, np.sqrt(m2 - m1**2)


def test_propagated_std_of_the_quasi_static_offset():
    """u(l) = -a l (m/2 + rho l / 2) / EA with EA normal, 3 %: the delta method, the exact
    std (quadrature of 1/EA) and the sampled one agree; the Galerkin model, run on each
    sample, gives that std too."""
    base = accelerating()
    data = base.to_dict()
    data["uncertainty"] = {"samples": 32, "method": "sobol", "seed": 4, "input": [EA_NORMAL]}
    design = make_design(scenario_from_dict(data))
    (dist,) = design.settings.inputs[0].distributions(base)[:1]
    length = base.motion.initial_length + 0.5 * 5.0**2
    offset = quasi_static_end_offset(12.6, EA, base.suspended_mass / 2, length, 1.0)
    # 1/EA: delta method std(1/X) = std(X) / mean^2; exact by quadrature
    delta = abs(offset) * 0.03
    mean_inv, std_inv = exact_moments_of_inverse(dist)
    exact = abs(offset) * EA * std_inv
    # the next order of the series of 1/X: std(1/X) = delta (1 + 4 cv^2 + O(cv^4))
    assert exact == pytest.approx(delta * (1 + 4 * 0.03**2), rel=1e-4)
    ea = design.values["rope.axial_stiffness"][:, 0]
    sampled = np.std(offset * EA / ea, ddof=1)
    # a Monte Carlo std of n samples has a relative standard error 1 / sqrt(2 (n - 1))
    assert sampled == pytest.approx(exact, rel=3 / np.sqrt(2 * (design.runs - 1)))
    model = [hoist.simulate(design.scenario(i), model="galerkin")["u1"][-1] for i in range(32)]
    assert np.std(model, ddof=1) == pytest.approx(sampled, rel=1e-3)
    assert np.mean(model) == pytest.approx(offset * EA * mean_inv, rel=1e-3)


def test_scalar_outputs_of_a_run():
    """Hoisting up from 100 m at 1 m/s^2: the sheave tension steps from its static value
    to (1 + a/g) times it; a damped step response overshoots by less than the step."""
    s = accelerating(2.0).replace("motion", initial_length=100.0, travel=-50.0)
    s = s.replace("rope", breaking_load=(2.0e6, 2.0e6))
    history = hoist.simulate(s, model="galerkin")
    out = scalar_outputs(history, s)
    assert out["peak_u1"] == pytest.approx(np.max(np.abs(history["u1"])))
    step = 1.0 / s.gravity
    assert 1.0 + step < out["dynamic_factor"] < 1.0 + 2.0 * step
    assert out["peak_sheave_tension"] == pytest.approx(
        max(history["Ttop1"].max(), history["Ttop2"].max())
    )
    assert out["safety_factor"] == pytest.approx(2.0e6 / out["peak_sheave_tension"])

"""Time histories of the Galerkin solver: static, quasi-static, symmetry, convergence."""

import dataclasses

import numpy as np
import pytest

from hoist.core.analytic import quasi_static_end_offset
from hoist.core.errors import ScenarioError
from hoist.core.scenario import Excitation, load_scenario
from hoist.galerkin import simulate

NONE = Excitation("none")


def rel_l2(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper-fig6")


def test_static_hang_reports_zero(paper):
    """No motion and no excitation: the system sits in its quasi-static state, so the
    dynamic displacement is zero and each end carries half the suspended weight."""
    still = paper.replace(
        None,
        motion=dataclasses.replace(paper.motion, travel=0.0, initial_length=300.0),
        output=dataclasses.replace(paper.output, t_end=2.0),
        excitation=(NONE, Excitation("none", index=1)),
    ).replace("galerkin", basis="enriched")
    result = simulate(still)
    assert np.abs(result["u1"]).max() == 0.0
    half_weight = still.suspended_mass / 2 * still.gravity
    np.testing.assert_allclose(result["T1"], half_weight, rtol=1e-12)
    np.testing.assert_allclose(result["T2"], half_weight, rtol=1e-12)
    # the sheave carries the rope too: 300 m of 12.6 kg/m
    rope_weight = still.rope.density * 300.0 * still.gravity
    np.testing.assert_allclose(result["Ttop1"], half_weight + rope_weight, rtol=1e-12)


@pytest.mark.parametrize("basis, tolerance", [("enriched", 2e-3), ("paper", 3e-2)])
def test_quasi_static_offset_under_constant_acceleration(paper, basis, tolerance):
    """A slow, long, constant acceleration with heavy damping leaves only the
    quasi-static stretch u(l) = -a l (m/2 + rho l/2) / EA. The sines cannot represent
    the end slope of that shape, so the paper basis is only near it at n = 10."""
    accel = 0.05
    slow = paper.replace(
        "motion", initial_length=500.0, travel=5.0, max_speed=0.5, acceleration=accel
    )
    slow = slow.replace(None, excitation=(NONE, Excitation("none", index=1)))
    slow = slow.replace("rope", damping=0.1).replace("output", t_end=9.0)
    slow = slow.replace("galerkin", basis=basis, damping_model="material")
    result = simulate(slow)
    length = slow.rope_kinematics(0, result.t[-1]).position
    expected = quasi_static_end_offset(
        slow.rope.density, slow.rope.axial_stiffness[0], slow.suspended_mass / 2, length, accel
    )
    assert result["u1"][-1] == pytest.approx(expected, rel=tolerance)
    assert result["u2"][-1] == pytest.approx(expected, rel=tolerance)
    # at the sheave the whole suspended load decelerates with the rope: the dynamic part
    # of the tension is -a (m/2 + rho l); its strain is the series slope at x = 0
    load = slow.suspended_mass / 2 + slow.rope.density * length
    dynamic = result["Ttop1"][-1] - load * slow.gravity
    assert dynamic == pytest.approx(-accel * load, rel=tolerance)


def test_identical_ropes_and_excitations_are_symmetric(paper):
    """Equal EA and equal excitations: nothing distinguishes the ropes, so u1 = u2 and
    T1 = T2 to rounding, and the lever does not turn."""
    same = paper.replace(None, excitation=(paper.excitation[1], paper.excitation[1]))
    same = same.replace("output", t_end=20.0).replace("galerkin", basis="enriched")
    result = simulate(same)
    scale = np.abs(result["u1"]).max()
    assert np.abs(result["u1"] - result["u2"]).max() < 1e-12 * scale
    np.testing.assert_allclose(result["T1"], result["T2"], rtol=1e-12)


def test_time_step_convergence_is_second_order(paper):
    """Generalized-alpha is second order: halving the step must cut the error of u1
    fourfold (observed rate 2 from a log-log fit). The acceleration jumps of the
    motion profile would make it first order if they were sampled one-sidedly."""
    window = paper.replace("output", t_end=20.0).replace("galerkin", basis="enriched")
    reference = simulate(window.replace("galerkin", time_step=0.0003125))["u1"]
    steps = np.array([0.01, 0.005, 0.0025])
    errors = [
        rel_l2(simulate(window.replace("galerkin", time_step=h))["u1"], reference) for h in steps
    ]
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.25), f"observed order {slope:.2f}, errors {errors}"


def test_paper_window_against_tightly_converged_run(paper):
    """The project's reference settings (enriched, n = 10, default 5 ms step) over the
    first 60 s of Fig. 6 against n = 16 at a quarter of the step. Spatial convergence is
    spectral (n = 10 and 16 agree to 1e-7), so what remains is the second-order time
    error: about 2e-3 relative over this window, where the response is still small
    (7e-4 at 2.5 ms, 4x less). This bounds the discretization error of the reference
    settings only: both runs share the equations, so a wrong matrix term cannot show
    here (test_galerkin_manufactured.py checks the equations)."""
    window = paper.replace("output", t_end=60.0)
    window = window.replace("galerkin", basis="enriched", damping_model="material")
    result = simulate(window)
    tight = simulate(window.replace("galerkin", modes=16, time_step=0.00125))
    for channel in ("u1", "u2", "ac"):
        assert rel_l2(result[channel], tight[channel]) < 3e-3, channel


def test_paper_basis_overestimates_the_peaks(paper):
    """The notes' finding on the whole Fig. 6 run: the sine basis stiffens the end-mass
    mode (first frequency 0.7 % high at n = 10), which accumulates phase over 160 s, so
    the paper's n = 10 misses the converged history by about 14 % and overestimates both
    resonance peaks (|u1| 0.334 against 0.331 m, |u2| 0.370 against 0.356 m)."""
    sines = simulate(paper)
    converged = simulate(paper.replace("galerkin", basis="enriched", damping_model="material"))
    for channel in ("u1", "u2"):
        assert 0.10 < rel_l2(sines[channel], converged[channel]) < 0.20, channel
        assert np.abs(sines[channel]).max() > 1.005 * np.abs(converged[channel]).max(), channel


def test_conveyance_channels_follow_from_the_rope_ends(paper):
    """uc is the lever midpoint, (u1 + u2)/2; the end tensions must balance the
    suspended mass: T1 + T2 = M (g - ac) (the lever mass moves with the midpoint)."""
    result = simulate(paper.replace("output", t_end=20.0))
    np.testing.assert_allclose(result["uc"], (result["u1"] + result["u2"]) / 2)
    weight = paper.suspended_mass * (paper.gravity - result["ac"])
    np.testing.assert_allclose(result["T1"] + result["T2"], weight, rtol=1e-9)


def test_field_output_matches_end_value(paper):
    """The displacement field at xi = 1 is the end displacement and vanishes at the sheave."""
    short = paper.replace("output", t_end=5.0, field_points=11)
    result = simulate(short.replace("galerkin", basis="enriched"))
    np.testing.assert_allclose(result.fields["u1"][:, -1], result["u1"], atol=1e-15)
    assert np.abs(result.fields["u2"][:, 0]).max() == 0.0
    np.testing.assert_allclose(
        result.fields["x1"][:, -1], short.rope_kinematics(0, result.t).position
    )


def test_time_step_must_divide_output_interval(paper):
    """A step that does not divide dt would sample off the grid: refuse it by key."""
    with pytest.raises(ScenarioError, match="galerkin.time_step"):
        simulate(paper.replace("galerkin", time_step=0.003))


def test_table_excitation_reproduces_the_sine(paper, tmp_path):
    """A CSV table sampled from e_2 = 0.01 sin(2 pi t) every 10 ms must drive the model
    like the sine itself: the spline's acceleration error is O(dt^2), about 1e-3."""
    t = np.arange(0.0, 30.001, 0.01)
    table = tmp_path / "e2.csv"
    np.savetxt(table, np.column_stack([t, 0.01 * np.sin(2 * np.pi * t)]), delimiter=",")
    window = paper.replace("output", t_end=30.0).replace("galerkin", basis="enriched")
    tabled = window.replace(
        None, excitation=(window.excitation[0], Excitation("table", file=table, index=1))
    )
    sine, from_table = simulate(window), simulate(tabled)
    for channel in ("u1", "u2"):
        assert rel_l2(from_table[channel], sine[channel]) < 5e-3, channel

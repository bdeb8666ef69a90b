"""The solver's step recurrence against the generalized-alpha method written out plainly.

The solver folds each step into a right-hand-side product, one solve and a constant
update (:func:`hoist.galerkin.solver._simulate`). Here the same method (Chung-Hulbert
coefficients from the spectral radius, the Arnold-Bruls form that enforces the equation
of motion at t_(n+1)) is stepped from the dense M, C, K, F of
:meth:`~hoist.galerkin.model.ParallelRopes.system`, solving for the new acceleration
with numpy.linalg.solve at every step. The two differ only in the order of the floating-
point operations, so they must agree to round-off: 1e-12 relative (measured: 4e-16 to
1e-15), where halving the time step moves u1 by 0.9e-3 to 2.6e-3 in these runs.
"""

import numpy as np
import pytest

from hoist.core.scenario import load_scenario
from hoist.galerkin import simulate
from hoist.galerkin.model import ParallelRopes
from hoist.galerkin.solver import SPECTRAL_RADIUS

ROUND_OFF = 1e-12


def plain_generalized_alpha(scenario):
    """End values of the displacement and acceleration (samples, 2) and the field
    coefficients q (samples, 2n), stepped one dense solve at a time."""
    system = ParallelRopes.from_scenario(scenario)
    h = scenario.galerkin.time_step
    per_sample = round(scenario.output.dt / h)
    steps = per_sample * (len(scenario.times()) - 1)
    t = np.arange(steps + 1) * h
    kin = [scenario.rope_kinematics(i, t) for i in range(2)]
    length, speed, accel = (
        np.stack([getattr(k, f) for k in kin]) for f in ("position", "velocity", "acceleration")
    )
    mass, damping, stiffness, load = system.system(length, speed, accel)
    rho = SPECTRAL_RADIUS
    alpha_m, alpha_f = (2 * rho - 1) / (rho + 1), rho / (rho + 1)
    gamma = 0.5 + alpha_f - alpha_m
    beta = (gamma + 0.5) ** 2 / 4
    x = np.zeros(2 * system.modes)
    v = np.zeros_like(x)
    a = pseudo = np.linalg.solve(mass[0], load[0])
    q, qdd = [x], [a]
    for k in range(1, steps + 1):
        # x, v at t_(k+1) as functions of the new acceleration a_new:
        # pseudo_new = (af a + (1 - af) a_new - am pseudo) / (1 - am)
        base = (alpha_f * a - alpha_m * pseudo) / (1 - alpha_m)
        weight = (1 - alpha_f) / (1 - alpha_m)
        x_known = x + h * v + h**2 * ((0.5 - beta) * pseudo + beta * base)
        v_known = v + h * ((1 - gamma) * pseudo + gamma * base)
        matrix = mass[k] + gamma * h * weight * damping[k] + beta * h**2 * weight * stiffness[k]
        a_new = np.linalg.solve(matrix, load[k] - damping[k] @ v_known - stiffness[k] @ x_known)
        pseudo_new = base + weight * a_new
        x = x_known + beta * h**2 * weight * a_new
        v = v_known + gamma * h * weight * a_new
        a, pseudo = a_new, pseudo_new
        if k % per_sample == 0:
            q.append(x)
            qdd.append(a)
    q, qdd = np.array(q), np.array(qdd)
    samples = np.arange(len(q)) * per_sample
    end_accel = accel[:, samples].T + system.end_values(qdd)
    return system.end_values(q), end_accel, q


def relative(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


@pytest.mark.parametrize(
    "basis, damping_model, travel",
    [("paper", "paper", 1500.0), ("enriched", "material", 1500.0), ("enriched", "paper", -50.0)],
)
def test_recurrence_equals_the_plain_method_to_round_off(basis, damping_model, travel):
    """Lowering from 1 m (the stiffest start: decay rates near 1e9 1/s) and hoisting up,
    each basis and damping form, 3 s of the Fig. 6 excitations."""
    paper = load_scenario("paper-fig6")
    start = 1.0 if travel > 0 else 60.0
    scenario = (
        paper.replace("motion", travel=travel, initial_length=start)
        .replace("galerkin", basis=basis, damping_model=damping_model)
        .replace("output", t_end=3.0, field_points=7)
    )
    result = simulate(scenario)
    ends, end_accel, q = plain_generalized_alpha(scenario)
    system = ParallelRopes.from_scenario(scenario)
    tension = scenario.suspended_mass / 2 * scenario.gravity - end_accel @ system.end_mass.T
    assert relative(result["u1"], ends[:, 0]) < ROUND_OFF
    assert relative(result["u2"], ends[:, 1]) < ROUND_OFF
    assert relative(result["T1"] - tension[0, 0], tension[:, 0] - tension[0, 0]) < ROUND_OFF
    assert relative(result["T2"] - tension[0, 1], tension[:, 1] - tension[0, 1]) < ROUND_OFF
    # the whole field, not only the rope ends
    n = system.modes
    shapes = system.integrals.evaluate(np.linspace(0.0, 1.0, 7))
    for i in range(2):
        field = q[:, i * n : (i + 1) * n] @ shapes.T
        assert relative(result.fields[f"u{i + 1}"], field) < ROUND_OFF

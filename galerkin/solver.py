"""Time integration of the Galerkin model and its frozen-length natural frequencies."""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cache

import numpy as np

# LAPACK's gesv on one right-hand side, the gufunc behind numpy.linalg.solve without its
# Python wrapper (about half the per-call cost), and without importing scipy.linalg
# (about 0.2 s of the start-up of `hoist run galerkin`); a singular matrix gives NaN,
# which the finiteness check of every chunk turns into a SimulationError
from numpy.linalg._umath_linalg import solve1 as _solve
from threadpoolctl import ThreadpoolController

from hoist.core.errors import ScenarioError, SimulationError
from hoist.core.provenance import RECORD, run_record
from hoist.core.results import Progress, TimeHistory
from hoist.core.scenario import Scenario, whole_multiple
from hoist.core.validity import annotate, check_run
from hoist.galerkin.model import AppliedLoad, ParallelRopes

#: Spectral radius at infinite step of the generalized-alpha scheme. Below 1 so the
#: stiff, heavily damped short-rope modes (decay rates up to ~1e9 1/s) are damped out
#: in a few steps instead of ringing; second-order accuracy is kept.
SPECTRAL_RADIUS = 0.8
#: Bytes of effective matrices assembled at once (their right-hand-side rows take about
#: twice that again): small enough to stay in cache, large enough that the vectorised
#: assembly outweighs its Python overhead.
CHUNK_BYTES = 2**20


@dataclass(frozen=True)
class GeneralizedAlpha:
    """Chung-Hulbert coefficients, in the Arnold-Bruls form that enforces the equation
    of motion at t_{n+1} (second order also for time-varying matrices)."""

    alpha_m: float
    alpha_f: float
    beta: float
    gamma: float

    @classmethod
    def from_spectral_radius(cls, rho_inf: float) -> GeneralizedAlpha:
        alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
        alpha_f = rho_inf / (rho_inf + 1.0)
        gamma = 0.5 + alpha_f - alpha_m
        return cls(alpha_m, alpha_f, 0.25 * (gamma + 0.5) ** 2, gamma)

    @property
    def beta_eff(self) -> float:
        """Weight of the new true acceleration in the displacement update."""
        return self.beta * (1.0 - self.alpha_f) / (1.0 - self.alpha_m)

    @property
    def gamma_eff(self) -> float:
        """Weight of the new true acceleration in the velocity update."""
        return self.gamma * (1.0 - self.alpha_f) / (1.0 - self.alpha_m)

    def step_operators(self, h: float):
        """Constant operators of one step of size h on the state rows (x, v, a_pseudo, a).

        Returns ``predict`` (4 x 4), the new state without the contribution of the new
        acceleration (its first two rows, x and v, enter the equation of motion), and
        ``gain`` (4,), so that new state = predict @ state + outer(gain, new acceleration).
        """
        am, af, b, g = self.alpha_m, self.alpha_f, self.beta, self.gamma
        # shift: the part of the new pseudo-acceleration known before the solve
        shift = np.array([0.0, 0.0, -am, af]) / (1.0 - am)
        predict = np.array(
            [
                [1.0, h, h**2 * (0.5 - b), 0.0] + h**2 * b * shift,
                [0.0, 1.0, h * (1.0 - g), 0.0] + h * g * shift,
                shift,
                [0.0, 0.0, 0.0, 0.0],
            ]
        )
        ratio = (1.0 - af) / (1.0 - am)
        gain = np.array([self.beta_eff * h**2, self.gamma_eff * h, ratio, 1.0])
        return predict, gain


@cache
def _blas() -> ThreadpoolController:
    """The thread pools of the loaded libraries, found once per process (the search costs
    a few ms, more than a short sweep case's solve; numpy's BLAS, the only one the solver
    uses, is loaded by then)."""
    return ThreadpoolController()


def _step_count(scenario: Scenario) -> tuple[int, int]:
    """(integrator steps per output sample, number of output samples - 1)."""
    h, dt = scenario.galerkin.time_step, scenario.output.dt
    per_sample = whole_multiple(dt, h)
    if per_sample is None:
        raise ScenarioError(
            "galerkin.time_step",
            f"must divide output.dt = {dt:g} s into a whole number of steps (got {h:g} s)",
        )
    return per_sample, len(scenario.times()) - 1


def simulate(
    scenario: Scenario,
    progress: Progress | None = None,
    *,
    applied_load: AppliedLoad | None = None,
) -> TimeHistory:
    """Run the Galerkin model over the scenario and sample the shared channels.

    Parameters
    ----------
    scenario : Scenario
        Model, motion, excitations and solver settings (``scenario.galerkin``).
    progress : callable, optional
        Called now and then with the simulated time reached, s.
    applied_load : AppliedLoad, optional
        An external load beyond gravity (:data:`hoist.galerkin.model.AppliedLoad`), evaluated
        where the equation is enforced, t_(k+1) of each step. It is there to verify the
        solver against manufactured solutions: the tension channels T1, T2, Ttop1,
        Ttop2 do not include its end force. Costs nothing when None.

    Returns
    -------
    TimeHistory
        Channels u1, u2, uc (m), ac (m/s^2), T1, T2 (N, at the rope ends), Ttop1,
        Ttop2 (N, at the sheaves) on ``scenario.times()``; with
        ``output.field_points > 0`` also the fields ``x1``, ``x2`` (m, positions along
        each rope) and ``u1``, ``u2`` (m, displacement there), each (samples, points).
        ``meta["warnings"]`` lists where the run left the model's validity (slack rope,
        strain limit; see :mod:`hoist.core.validity`), empty when it did not;
        ``meta["motion"]`` the travel driven and ``meta["criteria"]`` the rope safety
        numbers (:func:`hoist.core.validity.annotate`).

    Raises
    ------
    hoist.core.errors.ScenarioError
        If the run is too big or the step cannot resolve an excitation
        (:func:`hoist.core.validity.check_run`).
    """
    check(scenario)
    # BLAS threads only contend on these small matrices (3-5x slower on 2 cores)
    with _blas().limit(limits=1, user_api="blas"):
        history = _simulate(scenario, progress, applied_load)
    annotate(scenario, history)
    return history


def check(scenario: Scenario) -> None:
    """Refuse a Galerkin run too big or with an excitation its step cannot resolve
    (:func:`hoist.core.validity.check_run`), before anything is allocated."""
    check_run(scenario, scenario.galerkin.time_step, "galerkin.time_step")


def _simulate(
    scenario: Scenario, progress: Progress | None, applied_load: AppliedLoad | None
) -> TimeHistory:
    started = time.perf_counter()
    system = ParallelRopes.from_scenario(scenario)
    per_sample, samples = _step_count(scenario)
    h = scenario.galerkin.time_step
    steps = per_sample * samples
    t_steps = np.arange(steps + 1) * h
    kin = [scenario.rope_kinematics(i, t_steps) for i in range(2)]
    length = np.stack([k.position for k in kin])
    speed = np.stack([k.velocity for k in kin])
    accel = np.stack([k.acceleration for k in kin])

    ga = GeneralizedAlpha.from_spectral_radius(SPECTRAL_RADIUS)
    dof = 2 * system.modes
    predict, gain = ga.step_operators(h)
    # One buffer per step: [1, x_p, v_p | x, v, a_pseudo, a | a_new], each row 2n long;
    # (x_p, v_p) is where the next step evaluates the elastic and damping force, and
    # a_new the acceleration it solves for. The step is linear in the state, so it
    # takes three calls: the right-hand side rows @ [1, x_p, v_p], the solve, and
    # advance @ [state; a_new], which gives the next state and its (x_p, v_p).
    advance = np.column_stack([predict, gain])
    advance = np.vstack([predict[:2] @ advance, advance])
    buffers = np.zeros((2, 1 + 7 * dof))
    buffers[:, 0] = 1.0
    force_at = [b[: 1 + 2 * dof] for b in buffers]
    moved = [b[1 + 2 * dof :].reshape(5, dof) for b in buffers]
    solved = [b[1 + 6 * dof :] for b in buffers]
    result = [b[1 : 1 + 6 * dof].reshape(6, dof) for b in buffers]
    # the run starts from static equilibrium, u = u_t = 0, and the acceleration follows
    # from the load
    m0, _, _, f0 = system.system(length[:, :1], speed[:, :1], accel[:, :1])
    if applied_load is not None:
        f0 += system.applied_load(applied_load, t_steps[:1], length[:, :1])
    state = np.zeros((4, dof))
    state[2] = state[3] = np.linalg.solve(m0[0], f0[0])
    result[0][:] = np.vstack([predict[:2] @ state, state])
    # x, v, a_pseudo, a at the output samples
    record = np.empty((samples + 1, 4, dof))
    record[0] = state

    chunk = int(np.clip(CHUNK_BYTES // (8 * dof**2), 16, 256))
    now = 0  # which buffer holds the state of step k - 1
    for start in range(1, steps + 1, chunk):
        stop = min(start + chunk, steps + 1)
        effective_t, rows = system.step_matrices(
            length[:, start:stop],
            speed[:, start:stop],
            accel[:, start:stop],
            ga.gamma_eff * h,
            ga.beta_eff * h**2,
        )
        if applied_load is not None:
            rows[:, :, 0] += system.applied_load(
                applied_load, t_steps[start:stop], length[:, start:stop]
            )
        effective = effective_t.transpose(0, 2, 1)
        for k, matrix, row in zip(range(start, stop), effective, rows, strict=True):
            # ndarray.dot: a third of the call overhead of the @ operator on these sizes
            _solve(matrix, row.dot(force_at[now]), out=solved[now])
            advance.dot(moved[now], out=result[1 - now])
            now = 1 - now
            if k % per_sample == 0:
                record[k // per_sample] = moved[now][:4]
        if not np.all(np.isfinite(buffers[now])):
            raise SimulationError(f"Galerkin solution not finite at t = {t_steps[stop - 1]:.3f} s")
        if progress is not None:
            progress(float(t_steps[stop - 1]))
    q, qd, qdd = record[:, 0], record[:, 1], record[:, 3]

    t = scenario.times()
    out_idx = np.arange(samples + 1) * per_sample
    rigid_accel = accel[:, out_idx].T  # (samples, 2)
    ends = system.end_values(q)
    end_accel = rigid_accel + system.end_values(qdd)
    tension = scenario.suspended_mass / 2.0 * scenario.gravity - end_accel @ system.end_mass.T
    kinematics = (length[:, out_idx], speed[:, out_idx], accel[:, out_idx])
    top = np.column_stack(list(_sheave_tension(scenario, system, q, qd, qdd, tension, *kinematics)))
    fields = {}
    points = scenario.output.field_points
    if points:
        xi = np.linspace(0.0, 1.0, points)
        shapes = system.integrals.evaluate(xi)
        n = system.modes
        for i in range(2):
            fields[f"x{i + 1}"] = np.outer(length[i, out_idx], xi)
            fields[f"u{i + 1}"] = q[:, i * n : (i + 1) * n] @ shapes.T
    settings = scenario.galerkin
    meta = {
        "model": "galerkin",
        "scenario": scenario.name,
        RECORD: run_record(scenario),
        "basis": settings.basis,
        "modes": settings.modes,
        "damping_model": settings.damping_model,
        "time_step": h,
        "spectral_radius": SPECTRAL_RADIUS,
        "wall_time_s": time.perf_counter() - started,
        "partial": False,
    }
    return TimeHistory.from_ends(
        t,
        end_displacement=ends,
        end_acceleration=end_accel,
        end_tension=tension,
        sheave_tension=top,
        meta=meta,
        fields=fields,
    )


def _sheave_tension(scenario, system, q, qd, qdd, tension, length, speed, accel):
    """Rope tension at the sheave (x = 0) of each rope, N, at the output samples.

    From the momentum balance of the whole rope: the end tension plus the rope's weight
    less its inertia, T(0) = T(l) + rho l g - rho int_0^l (D2u/Dt2 + a) dx. Unlike the
    series slope at x = 0, which converges like 1/n, this converges as fast as the
    accelerations do, and it holds for either damping form.
    """
    b = system.integrals
    n = system.modes
    rho = scenario.rope.density
    for i in range(2):
        l, v, a = length[i], speed[i], accel[i]
        rope = slice(i * n, (i + 1) * n)
        # int_0^1 of the material acceleration of the rope, per unit length, m/s^2
        relative = (
            qdd[:, rope] @ b.load
            + 2.0 * v / l * (qd[:, rope] @ b.convection_load)
            + (v / l) ** 2 * (q[:, rope] @ b.convection2_load)
            + (a / l - 2.0 * v**2 / l**2) * (q[:, rope] @ b.convection_load)
        )
        yield tension[:, i] + rho * l * (scenario.gravity - a - relative)


@dataclass(frozen=True)
class FrozenFrequencies:
    """Natural frequencies at a frozen rope length, Hz, ascending.

    Attributes
    ----------
    length : float
        Rope length, m (both ropes).
    coupled_hz : numpy.ndarray
        Of the whole system (both ropes, lever, conveyance).
    rope_hz : tuple of numpy.ndarray
        Of each rope alone carrying half the suspended mass (the paper's Figs. 8, 10).
    """

    length: float
    coupled_hz: np.ndarray
    rope_hz: tuple[np.ndarray, np.ndarray]


def natural_frequencies(
    scenario: Scenario, length: float, modes: int | None = None, basis: str | None = None
) -> FrozenFrequencies:
    """Frozen-length (v = a = 0) natural frequencies of the Galerkin model.

    Parameters
    ----------
    scenario : Scenario
        Rope, lever and conveyance data; ``modes`` and ``basis`` default to its
        ``galerkin`` settings.
    length : float
        Length of both ropes, m.
    """
    if not (np.isfinite(length) and length > 0.0):
        raise ScenarioError("length", f"must be positive and finite (got {length!r})")
    try:
        with np.errstate(over="raise", under="ignore", invalid="raise", divide="raise"):
            return _frozen(scenario, float(length), modes, basis)
    except (FloatingPointError, np.linalg.LinAlgError) as exc:  # scipy's is numpy's
        raise ScenarioError(
            "length", f"{length:g} m is outside what the model can evaluate ({exc})"
        ) from None


def _frozen(scenario: Scenario, length: float, modes, basis) -> FrozenFrequencies:
    """The spectrum of :func:`natural_frequencies`, floating-point errors raised."""
    system = ParallelRopes.from_scenario(scenario, modes=modes, basis=basis)
    lengths = np.full((2, 1), length)
    zeros = np.zeros((2, 1))
    mass, _, stiffness, _ = system.system(lengths, zeros, zeros)

    import scipy.linalg

    def hz(k, m):
        omega2 = scipy.linalg.eigh(k, m, eigvals_only=True)
        return np.sqrt(np.abs(omega2)) / (2.0 * np.pi)

    p = system.integrals.end
    half = scenario.suspended_mass / 2.0
    ropes = []
    for i in range(2):
        m_i, _, k_i, _ = system.rope_matrices(i, [length], [0.0], [0.0])
        ropes.append(hz(k_i[0], m_i[0] + half * np.outer(p, p)))
    frequencies = FrozenFrequencies(length, hz(stiffness[0], mass[0]), tuple(ropes))
    if not frequencies.coupled_hz[0] > 0.0:
        raise FloatingPointError("the lowest frequency underflows to zero")
    return frequencies

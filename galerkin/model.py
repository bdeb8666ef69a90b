"""The paper's two-rope system (Eqs. 11-20) in Galerkin form, derived from the weak form.

For rope i of length l_i(t), speed v_i, acceleration a_i, with u_i = sum_k q_ik phi_k(xi):

* inertia, from D2u/Dt2 = w_tt + 2c w_xit + c^2 w_xixi + (1 - xi)(a/l - 2 v^2/l^2) w_xi
  with c = (v / l)(1 - xi), plus the rigid acceleration a;
* elasticity EA u_x integrated by parts; the boundary term at the rope end is replaced
  through the end condition by the lever and conveyance inertia, which couples the two
  ropes through the 2 x 2 end-mass matrix;
* damping, either the paper's mu EA u_txx (partial t at fixed x) or Kelvin-Voigt on the
  material strain rate, N = EA (u_x + mu D u_x / Dt), in the weak form with the end
  force including it. With the paper's sines the paper's damping is kept in its strong
  form, as the paper does (no damping force in the end condition); the enriched basis
  takes it in weak form, because the strong form leaves the end-strain function xi
  undamped.

The result is M(t) q'' + C(t) q' + K(t) q = F(t), linear in q, with coefficients that
are scalar functions of (l_i, v_i, a_i) times the constant integrals of
:mod:`hoist.galerkin.basis`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from hoist.core.scenario import Scenario
from hoist.galerkin.basis import BasisIntegrals, basis_integrals, quadrature

#: An external load on the ropes beyond gravity, for verification (manufactured
#: solutions). Called as ``load(t, x)`` with the times t, shape (N,), s, and positions
#: x along each rope, shape (2, N, Q), m (from the sheave, in the rope's own 0 < x < l_i);
#: returns the distributed load per unit length on each rope, shape (2, N, Q), N/m, and
#: the force on each rope end (applied to the lever at that rope's attachment), shape
#: (2, N), N, both downward positive.
AppliedLoad = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def end_mass_matrix(suspended_mass: float, lever_mass: float) -> np.ndarray:
    """Inertia that the two rope ends see, 2 x 2, kg.

    The lever (a uniform bar) and conveyance move rigidly with the end points y_1, y_2:
    the midpoint moves with (y_1 + y_2) / 2 carrying the whole suspended mass, and the
    lever turns with (y_1 - y_2) / L, with inertia m_L L^2 / 12.
    """
    together = np.ones((2, 2))
    apart = np.array([[1.0, -1.0], [-1.0, 1.0]])
    return suspended_mass / 4.0 * together + lever_mass / 12.0 * apart


@dataclass(frozen=True)
class ParallelRopes:
    """Galerkin matrices of the two ropes, the lever and the conveyance.

    Parameters
    ----------
    integrals : BasisIntegrals
        Constant weak-form integrals of the trial functions.
    density : float
        Rope mass per length, kg/m.
    damping : float
        Kelvin-Voigt coefficient mu, s.
    axial_stiffness : tuple of float
        EA of each rope, N.
    end_mass : numpy.ndarray
        2 x 2 inertia at the rope ends, kg (:func:`end_mass_matrix`).
    damping_model : str
        "paper" or "material".
    """

    integrals: BasisIntegrals
    density: float
    damping: float
    axial_stiffness: tuple[float, float]
    end_mass: np.ndarray
    damping_model: str

    @classmethod
    def from_scenario(cls, scenario: Scenario, modes: int | None = None, basis: str | None = None):
        settings = scenario.galerkin
        return cls(
            integrals=basis_integrals(basis or settings.basis, modes or settings.modes),
            density=scenario.rope.density,
            damping=scenario.rope.damping,
            axial_stiffness=scenario.rope.axial_stiffness,
            end_mass=end_mass_matrix(scenario.suspended_mass, scenario.lever.mass),
            damping_model=settings.damping_model,
        )

    @property
    def modes(self) -> int:
        return self.integrals.modes

    def rope_coefficients(self, rope: int, length, speed, accel):
        """Weights of the constant integrals in one rope's mass, damping and stiffness.

        Parameters
        ----------
        rope : int
            0 or 1.
        length, speed, accel : numpy.ndarray
            l_i (m), v_i (m/s), a_i (m/s^2) at N instants.

        Returns
        -------
        mass, damping, stiffness : numpy.ndarray
            Shape (N, 8): weights of the integrals in the order of
            :attr:`integral_names`.
        load : numpy.ndarray
            Shape (N, n): the distributed inertial load -rho l a int phi, N.
        """
        rho, mu, ea = self.density, self.damping, self.axial_stiffness[rope]
        l, v, a = (np.asarray(z, dtype=float) for z in (length, speed, accel))
        zero = np.zeros_like(l)
        viscous, rate = mu * ea / l, mu * ea * v / l**2
        if self.damping_model == "material":
            # N = EA (u_x + mu Du_x/Dt), Du_x/Dt = (w_xit - v w_xi / l + c w_xixi) / l
            damping_extra = (viscous, zero, zero, zero, zero)
            stiffness_extra = (ea / l - rate, rate, zero, zero, zero)
        elif self.integrals.basis == "paper":
            # the paper's strong form -mu EA u_txx with
            # u_txx = (w_xixit - 2 v w_xixi / l - xi v w_xixixi / l) / l^2
            damping_extra = (zero, zero, zero, -viscous, zero)
            stiffness_extra = (ea / l, zero, zero, 2.0 * rate, rate)
        else:
            # a basis that represents the end strain takes the same partial-t damping in
            # weak form, the damping force in the end condition (physics notes):
            # u_xt = (w_xit - v w_xi / l - xi v w_xixi / l) / l
            damping_extra = (viscous, zero, zero, zero, zero)
            stiffness_extra = (ea / l - rate, zero, -rate, zero, zero)
        mass = (rho * l, zero, zero, zero, zero, zero, zero, zero)
        damping = (zero, 2.0 * rho * v, zero, *damping_extra)
        stiffness = (zero, rho * (a - 2.0 * v**2 / l), rho * v**2 / l, *stiffness_extra)
        load = -(rho * l * a)[:, None] * self.integrals.load
        return (*(np.stack(c, axis=1) for c in (mass, damping, stiffness)), load)

    integral_names = (
        "mass",
        "convection",
        "convection2",
        "stiffness",
        "material_rate",
        "fixed_point_rate",
        "strong2",
        "strong3",
    )

    @cached_property
    def _integral_stack(self) -> np.ndarray:
        """The constant integrals of :attr:`integral_names`, flattened, shape (8, n^2)."""
        stack = np.stack([getattr(self.integrals, k) for k in self.integral_names])
        return stack.reshape(len(self.integral_names), -1)

    @cached_property
    def _integral_stack_t(self) -> np.ndarray:
        """The same with each integral transposed, for the transposed effective matrix."""
        n = self.modes
        stack = self._integral_stack.reshape(-1, n, n).transpose(0, 2, 1)
        return np.ascontiguousarray(stack).reshape(len(self.integral_names), -1)

    @cached_property
    def _end_coupling(self) -> np.ndarray:
        """Inertia of the end masses seen through the end values p^T q_i, (2n, 2n), kg."""
        p = self.integrals.end
        return np.kron(self.end_mass, np.outer(p, p))

    def _contract(self, weights: np.ndarray, stack: np.ndarray | None = None) -> np.ndarray:
        """sum_m weights[:, m] integral_m, shape (N, n, n), from weights (N, 8)."""
        product = weights @ (self._integral_stack if stack is None else stack)
        return product.reshape(-1, self.modes, self.modes)

    def rope_matrices(self, rope: int, length, speed, accel):
        """Mass, damping, stiffness (N, n, n) of one rope without the end masses, and its
        load (N, n); arguments as in :meth:`rope_coefficients`."""
        mass, damping, stiffness, load = self.rope_coefficients(rope, length, speed, accel)
        return self._contract(mass), self._contract(damping), self._contract(stiffness), load

    def end_load(self, accel) -> np.ndarray:
        """Rigid acceleration of the end masses, -(M_end a)_i, acting through p, (N, 2n)."""
        force = -np.asarray(accel).T @ self.end_mass.T
        # np.kron(force, p) without its general-purpose overhead
        return (force[:, :, None] * self.integrals.end).reshape(len(force), -1)

    def system(self, length, speed, accel):
        """Dense M, C, K (N, 2n, 2n) and F (N, 2n) at N instants.

        Parameters
        ----------
        length, speed, accel : numpy.ndarray
            Shape (2, N): l_i, v_i, a_i of both ropes, m, m/s, m/s^2.
        """
        n = self.modes
        count = np.asarray(length).shape[1]
        dense = np.zeros((3, count, 2 * n, 2 * n))
        load = self.end_load(accel)
        for i in range(2):
            rows = slice(i * n, (i + 1) * n)
            *matrices, load_i = self.rope_matrices(i, length[i], speed[i], accel[i])
            for full, block in zip(dense, matrices, strict=True):
                full[:, rows, rows] = block
            load[:, rows] += load_i
        mass, damping, stiffness = dense
        return mass + self._end_coupling, damping, stiffness, load

    def step_matrices(self, length, speed, accel, damping_weight: float, stiffness_weight: float):
        """What one implicit step needs at N instants, assembled with few array passes.

        Parameters
        ----------
        length, speed, accel : numpy.ndarray
            Shape (2, N), as in :meth:`system`.
        damping_weight, stiffness_weight : float
            The effective matrix is M + damping_weight C + stiffness_weight K.

        Returns
        -------
        effective_t : numpy.ndarray
            (N, 2n, 2n), the transposed effective matrices, C-ordered: the transpose of
            each is column-major, the order LAPACK works in (its copy is then contiguous).
        rows : numpy.ndarray
            (N, 2n, 1 + 4n), [F | -K | -C], so that rows @ [1, x, v] is the load less
            the elastic and damping force at the state (x, v), N.
        """
        n = self.modes
        count = np.asarray(length).shape[1]
        effective_t = np.empty((count, 2 * n, 2 * n))
        rows = np.zeros((count, 2 * n, 1 + 4 * n))
        rows[:, :, 0] = self.end_load(accel)
        coupling = self._end_coupling  # symmetric, so already transposed
        for i in range(2):
            own, other = slice(i * n, (i + 1) * n), slice((1 - i) * n, (2 - i) * n)
            mass, damping, stiffness, load_i = self.rope_coefficients(
                i, length[i], speed[i], accel[i]
            )
            combined = mass + damping_weight * damping + stiffness_weight * stiffness
            np.add(
                self._contract(combined, self._integral_stack_t),
                coupling[own, own],
                out=effective_t[:, own, own],
            )
            effective_t[:, own, other] = coupling[own, other]
            rows[:, own, 1 + i * n : 1 + (i + 1) * n] = self._contract(-stiffness)
            rows[:, own, 1 + (2 + i) * n : 1 + (3 + i) * n] = self._contract(-damping)
            rows[:, own, 0] += load_i
        return effective_t, rows

    @cached_property
    def _load_quadrature(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points xi, weights and trial-function values (Q, n) to project applied loads."""
        xi, weights = quadrature(self.modes)
        return xi, weights, self.integrals.evaluate(xi)

    def applied_load(self, load: AppliedLoad, t, length) -> np.ndarray:
        """Generalized force of an :data:`AppliedLoad`, shape (N, 2n), N.

        Row j of rope i is int_0^l_i f_i phi_j(x / l_i) dx + P_i phi_j(1): the virtual
        work of the distributed load f_i and the end force P_i.

        Parameters
        ----------
        load : AppliedLoad
            The load.
        t : numpy.ndarray
            Times, shape (N,), s.
        length : numpy.ndarray
            l_i at those times, shape (2, N), m.
        """
        xi, weights, shapes = self._load_quadrature
        length = np.asarray(length, dtype=float)
        distributed, end = load(np.asarray(t, dtype=float), length[:, :, None] * xi)
        per_rope = [
            length[i][:, None] * ((distributed[i] * weights) @ shapes)
            + np.outer(end[i], self.integrals.end)
            for i in range(2)
        ]
        return np.concatenate(per_rope, axis=1)

    def end_values(self, q: np.ndarray) -> np.ndarray:
        """Rope-end values p^T q_i for states q of shape (..., 2n), shape (..., 2)."""
        n = self.modes
        p = self.integrals.end
        return np.stack([q[..., :n] @ p, q[..., n:] @ p], axis=-1)

"""The linearly-implicit bushing forces of each step (the scheme: the backend's docstring)."""

from __future__ import annotations

import numpy as np

from hoist.lumped.model import ChainModel
from hoist.lumped.pybullet.layout import COMPONENTS, STIFFNESS_WEIGHT, Layout
from hoist.lumped.pybullet.solve import ChainSolver
from hoist.lumped.pybullet.state import BodyTable


class TopSprings:
    """The top springs of every step of a run, as PyBullet's leapfrog needs them.

    Plain lists, read every step, indexed by step k then rope. PyBullet's update
    x_(k+1) = x_k + h v_(k+1) is a leapfrog: positions at t_k, velocities at the half
    steps t_(k+1/2), and the force applied over the step from t_k acts at t_k. So the
    top spring of that step is the one after the switches due at t_k, with its anchor,
    rest length, stiffness and damping of t_k; ``model.top`` (the spring of the step
    ending at t_(k+1), at t_(k+1), as an implicit solver wants it) would shift the exact
    span's stiffness EA / f by one step, an error first order in h.

    Attributes
    ----------
    point : list of list of float
        A + R of t_k, m.
    stiffness, damping : list of list of float
        K (N/m) and C (N s/m) of t_k.
    rate : list of list of float
        The rates V at the half steps, where the velocities are, m/s: entry k is that of
        t_(k-1/2); entry 0 that of the start (see ``World._initial_state``).
    """

    def __init__(self, model: ChainModel):
        now = [
            model.ropes[i].top_spring(model.pay_out[i], model.pay_out_rate[i], model.released[i])
            for i in range(2)
        ]
        self.point = np.array([spring.anchor + spring.rest for spring in now]).T.tolist()
        self.stiffness = np.array([spring.stiffness for spring in now]).T.tolist()
        self.damping = np.array([spring.damping for spring in now]).T.tolist()
        rates = np.array([spring.rate for spring in now])
        step_rate = 0.5 * (rates[:, :-1] + model.top.rate[:, 1:])
        self.rate = np.concatenate((rates[:, :1], step_rate), axis=1).T.tolist()


class ImplicitForces:
    """The bushing forces of each step while one layout lasts.

    It keeps what the next step needs: the axial rates of the step before (the damping's
    correction, so it needs two steps of one layout) and the axial forces (the pendulum's
    tension: the static one until a step has computed them).
    """

    def __init__(self, layout: Layout, table: BodyTable, springs: TopSprings, h: float):
        self.layout, self.table, self.springs, self.h = layout, table, springs, h
        self.solver = ChainSolver(layout, h)
        # the top rows' entries change every step
        self.stiffness = layout.stiffness.copy()
        self.damping = layout.damping.copy()
        self.gain = layout.gain.copy()
        self.previous_rate = None
        self.tension = layout.static_tension

    def step(
        self, k: int, v0: np.ndarray, s0: np.ndarray, axis: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Linearly-implicit bushing forces over the step t_k -> t_(k+1), per deflection.

        Centred at t_k: the stiffness on (s_(k-1) + 2 s_k + s_(k+1)) / 4, the damping on
        the rate of t_k, r_(k+1/2) - (r_(k-1/2) - r_(k-3/2)) / 2 (implicit in v1, the
        correction from the last two steps' rates). Damping on r_(k+1/2) alone lags
        by h / 2: an added mass C h / 2, a first-order frequency error mu omega^2 h / 4.

        Returns the forces (N, N m) and the implicit pendulum torques per dof (N m).
        """
        layout, springs = self.layout, self.springs
        h, B, K, C, gain = self.h, layout.B, self.stiffness, self.damping, self.gain
        top = layout.top_row
        K[top] = springs.stiffness[k]
        C[top] = springs.damping[k]
        gain[top] = h * STIFFNESS_WEIGHT * K[top] + C[top]
        # v0 is the mean velocity of the step to t_k, v1 that of the step from it; the
        # top springs' rates V enter the top rows only (rate = B v - V)
        rate0 = B @ v0
        rate0[top] -= springs.rate[k]
        known = K * (s0 - h * STIFFNESS_WEIGHT * rate0)
        known[top] -= gain[top] * springs.rate[k + 1]
        axial = rate0[::COMPONENTS]
        if self.previous_rate is not None:
            known[::COMPONENTS] -= 0.5 * C[::COMPONENTS] * (axial - self.previous_rate)
        self.previous_rate = axial
        geometric = layout.geometric_step
        tilt_dofs = self.table.tilt_dofs
        momentum = layout.mass_diagonal * v0
        momentum[:2] += layout.lever_coupling * v0[1::-1]
        rhs = momentum + h * (layout.gravity - layout.transpose @ known + geometric * v0)
        # the pendulum torques PyBullet will apply through the axial forces at the end
        # points, with the axial forces of the step before: without them the implicit
        # forces are computed for a motion PyBullet does not make (see _pendulum)
        rhs[tilt_dofs] += h * self._pendulum(self.tension, axis)
        v1 = self.solver.solve(rhs, gain[top])
        forces = known + gain * (B @ v1)
        correction = -geometric * (v1 - v0)
        # PyBullet's pendulum torques from the forces at the end points, made those of
        # the tension the solve assumed (the rest of the forces' torque removed)
        tension = forces[::COMPONENTS]
        correction[tilt_dofs] += self._pendulum(self.tension - tension, axis)
        self.tension = tension
        return forces, correction

    def _pendulum(self, tension: np.ndarray, axis: np.ndarray) -> np.ndarray:
        """Generalized tilt torques of the bushings' axial forces, N m, (bodies, 2).

        PyBullet applies the axial forces (vertical) at the segments' tilted end points:
        a torque -(arm * tension) * axis_xy on each body's tilts (arm dx about an end
        segment's pivot, dx / 2 about a free segment's centre from either end).
        """
        table = self.table
        load = tension[table.top_of]
        load[2:] += tension[table.bottom_of]
        return -(table.pendulum_arm * load)[:, None] * axis[:, :2]

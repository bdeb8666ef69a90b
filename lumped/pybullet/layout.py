"""Degree-of-freedom numbering and the constant matrices of the hanging chain.

One :class:`Layout` per set of hanging segments: a release or a capture makes a new one.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from hoist.lumped.model import ChainModel
from hoist.lumped.pybullet.bodies import Cylinder

#: weights of the linearly-implicit force: stiffness on the step-mean rate, damping on v1
STIFFNESS_WEIGHT = 0.25
#: deflection components of one bushing: axial, lateral x, lateral y, bending x, bending y
COMPONENTS = 5


class Layout:
    """The linearized chain when ``released`` segments hang from each rope.

    Per rope: the lever end depth (shared lever block), the end segment's two tilts
    about its pivot, then per free segment its lower-end depth, centre lateral x, y and
    tilts x, y. Deflections: COMPONENTS per bushing, the top one to the anchor.

    Attributes
    ----------
    index : list of tuple of numpy.ndarray
        Per rope, the end segment's two tilt dofs and the free segments' dofs, (n - 1, 5).
    M : scipy.sparse.csr_matrix
        Mass matrix, kg and kg m^2 (``mass_diagonal`` its diagonal, ``lever_coupling``
        the lever block's off-diagonal entry).
    B : scipy.sparse.csr_matrix
        Bushing deflection rates from the generalized velocities (``transpose`` its
        transpose).
    stiffness, damping, gain : numpy.ndarray
        Per deflection K (N/m, N m/rad), C (N s/m, N m s/rad) and h w K + C, w =
        STIFFNESS_WEIGHT.
    geometric, geometric_step : numpy.ndarray
        Per dof the static tension's pendulum stiffness G (N m/rad) and h w G.
    static_tension : numpy.ndarray
        Per bushing its static tension, N.
    gravity : numpy.ndarray
        Per dof the weight it carries, N.
    top_row, top_dof : numpy.ndarray, list of int
        Per rope the top bushing's axial deflection and the top segment's axial dof.
    """

    def __init__(self, model: ChainModel, cylinder: Cylinder, released: list[int], h: float):
        self.released = released
        self.index, self.dofs = _number(released)
        lever_block, masses = _masses(model, cylinder, released)
        self.M = sp.block_diag([lever_block, sp.diags(masses)], format="csr")
        # M v by its diagonal and the lever block's one coupling (a sparse product costs
        # more in call overhead than the arithmetic)
        self.mass_diagonal, self.lever_coupling = self.M.diagonal(), lever_block[0, 1]
        self._bushings(model, cylinder.length)
        self.gain = h * STIFFNESS_WEIGHT * self.stiffness + self.damping
        self.transpose = self.B.T.tocsr()
        # the tension's pendulum stiffness on the tilts (static tension times the lever arm
        # of each end); PyBullet applies it explicitly, this makes it implicit like the rest
        self.geometric = self._pendulum_stiffness(model, cylinder.length)
        # its Newmark correction's gain h / 4 G, per dof
        self.geometric_step = h * STIFFNESS_WEIGHT * self.geometric
        self.static_tension = np.concatenate(
            [model.ropes[i].static_tension[: released[i]] for i in range(2)]
        )
        gravity = np.zeros(self.dofs)
        gravity[:2] = model.lever.weight + cylinder.end_mass * model.gravity
        for i in range(2):
            gravity[self.index[i][1][:, 0]] = cylinder.mass * model.gravity
        self.gravity = gravity

    def _bushings(self, model: ChainModel, dx: float) -> None:
        """The map B from velocities to deflection rates, and each deflection's K and C."""
        strain = 0
        rows, cols, vals = [], [], []
        gains_k, gains_c = [], []
        top_row, top_dof = [], []
        half = 0.5 * dx
        for i in range(2):
            tilt0, free = self.index[i]
            n = self.released[i]
            ch = model.ropes[i]
            k = [ch.axial_stiffness, ch.lateral_stiffness, ch.lateral_stiffness]
            k += [ch.bending_stiffness, ch.bending_stiffness]
            damping = ch.bushing_damping / ch.axial_stiffness
            top_row.append(strain + COMPONENTS * (n - 1))
            top_dof.append(i if n == 1 else int(free[n - 2, 0]))
            for j in range(n):
                # lower segment j (0: on the lever), upper j + 1 (n: the anchor, no dofs)
                lower_axial = i if j == 0 else free[j - 1, 0]
                rows.append(strain)
                cols.append(lower_axial)
                vals.append(1.0)
                if j + 1 < n:
                    rows.append(strain)
                    cols.append(free[j, 0])
                    vals.append(-1.0)
                for d in range(2):
                    lat, bend = strain + 1 + d, strain + 3 + d
                    if j == 0:
                        # top end of the pivoted segment: dx * tilt
                        rows += [lat, bend]
                        cols += [tilt0[d], tilt0[d]]
                        vals += [dx, 1.0]
                    else:
                        rows += [lat, lat, bend]
                        cols += [free[j - 1, 1 + d], free[j - 1, 3 + d], free[j - 1, 3 + d]]
                        vals += [1.0, half, 1.0]
                    if j + 1 < n:
                        rows += [lat, lat, bend]
                        cols += [free[j, 1 + d], free[j, 3 + d], free[j, 3 + d]]
                        vals += [-1.0, half, -1.0]
                gains_k += k
                gains_c += [damping * g for g in k]
                strain += COMPONENTS
        self.B = sp.csr_matrix((vals, (rows, cols)), shape=(strain, self.dofs))
        self.stiffness, self.damping = np.array(gains_k), np.array(gains_c)
        self.top_row, self.top_dof = np.array(top_row), top_dof

    def _pendulum_stiffness(self, model: ChainModel, dx: float) -> np.ndarray:
        """Per dof the static tension times the lever arm of each end on the tilts, N m/rad."""
        geometric = np.zeros(self.dofs)
        half = 0.5 * dx
        for i in range(2):
            tilt0, free = self.index[i]
            tension = model.ropes[i].static_tension[: self.released[i]]
            geometric[tilt0] += tension[0] * dx
            if len(free):
                geometric[free[:, 3]] += (tension[:-1] + tension[1:]) * half
                geometric[free[:, 4]] += (tension[:-1] + tension[1:]) * half
        return geometric


def _number(released: list[int]) -> tuple[list[tuple[np.ndarray, np.ndarray]], int]:
    """Per rope the end segment's tilt dofs and its free segments' dofs; the dof count."""
    dof = 2  # the two lever end depths
    index = []
    for i in range(2):
        n = released[i]
        tilt0 = dof + np.arange(2)
        dof += 2
        free = dof + np.arange(5 * (n - 1)).reshape(-1, 5)
        dof += 5 * (n - 1)
        index.append((tilt0, free))
    return index, dof


def _masses(
    model: ChainModel, cylinder: Cylinder, released: list[int]
) -> tuple[np.ndarray, list[float]]:
    """The lever block's 2 x 2 mass matrix (kg) and the diagonal of the rest, in dof order."""
    mass, tilt_inertia = cylinder.mass, cylinder.tilt_inertia
    lever_block = model.lever.mass_matrix + np.diag([cylinder.end_mass, cylinder.end_mass])
    masses = []
    for i in range(2):
        # PyBullet gives the end cylinder the inertia of its shape at its own mass
        pivot = cylinder.end_mass * (tilt_inertia / mass + cylinder.length**2 / 4)
        masses += [pivot, pivot]
        masses += [mass, mass, mass, tilt_inertia, tilt_inertia] * (released[i] - 1)
    return lever_block, masses

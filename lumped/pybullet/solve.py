"""The linearly-implicit system of one layout: M + h B^T diag(h w K + C) B + h^2 w G."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.linalg import cholesky_banded
from scipy.linalg.lapack import dpbtrs
from scipy.sparse.csgraph import reverse_cuthill_mckee

from hoist.lumped.pybullet.layout import STIFFNESS_WEIGHT, Layout


class BandedCholesky:
    """Solves with a sparse symmetric positive definite matrix by banded Cholesky.

    The chain's matrix is banded once its dofs are renumbered by reverse Cuthill-McKee
    (the two ropes hang from the lever as one path of segments), so LAPACK's band
    solve (dpbtrs, about 4 n kd flops) replaces a general sparse LU solve.
    """

    def __init__(self, A: sp.spmatrix):
        A = sp.csr_matrix(A)
        self.order = reverse_cuthill_mckee(A, symmetric_mode=True)
        P = A[self.order][:, self.order].tocoo()
        upper = P.row <= P.col
        rows, cols, vals = P.row[upper], P.col[upper], P.data[upper]
        width = int((cols - rows).max())
        band = np.zeros((width + 1, A.shape[0]))
        band[width + rows - cols, cols] = vals
        self.band = cholesky_banded(band, lower=False)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        x = dpbtrs(self.band, rhs[self.order], lower=0)[0]
        out = np.empty_like(x)
        out[self.order] = x
        return out


class ChainSolver:
    """Solves the layout's system for the end-of-step velocities, factorized once.

    The top span's axial gain changes every step with "exact": its row of B is the unit
    vector of the top segment's axial dof, so the change is a diagonal term h (gain -
    base) there, one per rope, solved by the Woodbury identity with the two columns of
    A^-1 below instead of a factorization per step.
    """

    def __init__(self, layout: Layout, h: float):
        B, gain = layout.B, layout.gain
        A = layout.M + h * B.T @ sp.diags(gain) @ B
        A = (A + sp.diags(h**2 * STIFFNESS_WEIGHT * layout.geometric)).tocsc()
        self.h = h
        self.factor = BandedCholesky(A)
        self.base_gain = gain[layout.top_row].copy()
        self.top_dof = layout.top_dof
        unit = np.zeros((layout.dofs, 2))
        unit[self.top_dof, [0, 1]] = 1.0
        self.top_columns = self.factor.solve(unit)
        self.top_block = self.top_columns[self.top_dof]

    def solve(self, rhs: np.ndarray, top_gain: np.ndarray) -> np.ndarray:
        """(A + sum_i change_i e_i e_i^T)^-1 rhs, e_i the top segments' axial dofs.

        ``top_gain`` is each rope's top span gain h w K + C of this step; change_i =
        h (top_gain_i - the gain A was made with).
        """
        change = self.h * (top_gain - self.base_gain)
        z = self.factor.solve(rhs)
        if not change.any():
            return z
        # the 2 x 2 capacitance system I + diag(change) A^-1[top, top], by Cramer's rule
        (a, b), (c, d) = change[:, None] * self.top_block
        a, d = a + 1.0, d + 1.0
        y0, y1 = change * z[self.top_dof]
        det = a * d - b * c
        return z - self.top_columns @ np.array([(d * y0 - b * y1) / det, (a * y1 - c * y0) / det])

"""Richardson extrapolation, the observed order and the GCI-style uncertainty.

Functions of the levels' arrays (u1, u2 on the comparison grid) and, for the estimate,
of a family's refinement sizes and formal order: no scenario and no model run. The
measure throughout is the relative L2 of u1 and u2 together.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from hoist.validate.metrics import rel_l2

if TYPE_CHECKING:
    from hoist.validate.convergence.families import Family

#: the channels the study compares
STUDIED = ("u1", "u2")
#: the agreement metric its levels, uncertainties and budget are measured in
STUDIED_METRIC = "rel_l2"
#: Roache's factor of safety with an order observed from three or more levels
SAFETY_OBSERVED = 1.25
#: and with two levels, the formal order assumed
SAFETY_ASSUMED = 3.0
#: bounds of the fitted order; a fit at the lower bound means no asymptotic range
ORDER_RANGE = (0.25, 8.0)


@dataclass(frozen=True)
class FamilyEstimate:
    """What the levels of one family say about its error.

    Attributes
    ----------
    family : str
        A name of :data:`~hoist.validate.convergence.families.FAMILIES`.
    order : float
        Observed order (or the formal order assumed with two levels; nan: none).
    observed : bool
        The order was fitted to three or more levels.
    safety : float
        The factor of safety used.
    extrapolated : dict of str to numpy.ndarray or None
        Richardson estimate of u1, u2 on the comparison grid.
    note : str
        How the order was found, or why there is none.
    """

    family: str
    order: float
    observed: bool
    safety: float
    extrapolated: dict[str, np.ndarray] | None
    note: str


def _joint(arrays: dict[str, np.ndarray]) -> np.ndarray:
    return np.concatenate([arrays[ch] for ch in STUDIED])


def _distance(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> float:
    """Relative L2 of u1 and u2 together, normalised by ``b``."""
    return rel_l2(_joint(b), _joint(a))


def _fit_order(sizes: np.ndarray, differences: np.ndarray) -> float:
    """Order p of ``differences[j] = C |sizes[j]^p - sizes[-1]^p|`` by least squares in log.

    ``sizes`` are coarse to fine with the finest last; ``differences`` are those of the
    coarser levels to the finest (one fewer). With two differences the fit is exact.
    """
    from scipy.optimize import minimize_scalar

    logs = np.log(differences)

    def misfit(p: float) -> float:
        shape = np.log(np.abs(sizes[:-1] ** p - sizes[-1] ** p))
        residual = logs - shape
        return float(np.sum((residual - residual.mean()) ** 2))

    return float(minimize_scalar(misfit, bounds=ORDER_RANGE, method="bounded").x)


def estimate(
    family: Family, levels: list[tuple[float, dict[str, np.ndarray]]]
) -> FamilyEstimate | None:
    """Observed order, factor of safety and Richardson estimate from a family's levels.

    Parameters
    ----------
    family : Family
        Supplies the refinement size of a level and the formal order.
    levels : list of (level, arrays)
        u1, u2 on the comparison grid, in any order; at least two levels.

    Returns
    -------
    FamilyEstimate or None
        None with fewer than two levels.
    """
    if len(levels) < 2:
        return None
    levels = sorted(levels, key=lambda lv: -family.size(lv[0]))  # coarse to fine
    sizes = np.array([family.size(level) for level, _ in levels])
    finest, next_finest = levels[-1][1], levels[-2][1]
    ratio = sizes[-2] / sizes[-1]
    if len(levels) >= 3:
        differences = np.array([_distance(u, finest) for _, u in levels[:-1]])
        order = _fit_order(sizes, differences)
        observed, safety = True, SAFETY_OBSERVED
        note = f"order fitted to {len(levels)} levels"
        if order <= ORDER_RANGE[0] * 1.01 or not np.all(np.diff(differences) < 0.0):
            note = (
                f"no asymptotic range: the differences to the finest level "
                f"({', '.join(f'{d:.3g}' for d in differences)}) do not fall with the level"
            )
            order, observed, safety = float("nan"), False, SAFETY_ASSUMED
    else:
        order, observed, safety = (
            float("nan") if family.formal_order is None else family.formal_order,
            False,
            SAFETY_ASSUMED,
        )
        note = (
            f"two levels: formal order {family.formal_order:g} assumed"
            if family.formal_order is not None
            else "two levels of a spectral basis: the finer level's error taken as at most "
            "their difference"
        )
    # the factor the last difference is divided by; 1 where no order is known (the
    # whole difference is taken as the finer level's error, an upper bound when the
    # levels converge at all)
    divisor = ratio**order - 1.0 if np.isfinite(order) else 1.0
    extrapolated = {ch: finest[ch] + (finest[ch] - next_finest[ch]) / divisor for ch in STUDIED}
    return FamilyEstimate(family.name, order, observed, safety, extrapolated, note)


def uncertainty(est: FamilyEstimate, arrays: dict[str, np.ndarray]) -> float:
    """Numerical uncertainty of one level: safety times its distance to the estimate."""
    return est.safety * _distance(arrays, est.extrapolated)


def relative_noise(sigma: dict[str, float], on_data: dict[str, np.ndarray]) -> float:
    """The relative L2 that white noise of standard deviation ``sigma[ch]`` adds to the
    signals ``on_data`` (channel -> samples on one grid): ``sqrt(sum_ch N sigma_ch^2) /
    |data|`` over the channels of ``on_data``; a channel without a sigma counts as 0."""
    n = next(iter(on_data.values())).size
    noise = np.sqrt(sum(n * float(sigma.get(ch) or 0.0) ** 2 for ch in on_data))
    return float(noise / np.linalg.norm(np.concatenate(list(on_data.values()))))

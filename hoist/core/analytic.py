"""Closed-form frequencies and offsets of the continuum rope (physics notes, "Independent
checks"): what the passages of a scenario follow, and what both models are tested against."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def rope_frequencies(density, axial_stiffness, end_mass, length, count=1) -> np.ndarray:
    """Natural frequencies of a fixed-top rope carrying ``end_mass`` at its free end, Hz.

    Roots of beta l tan(beta l) = rho l / m_end; f = beta sqrt(EA / rho) / (2 pi).

    Parameters
    ----------
    density : float
        Rope mass per length rho, kg/m.
    axial_stiffness : float
        EA, N.
    end_mass : float
        Mass at the lower end, kg (half the suspended mass for one rope of the pair).
    length : float
        Rope length, m.
    count : int
        How many frequencies, ascending.
    """
    ratio = density * length / end_mass
    roots = []
    for k in range(count):
        lo, hi = k * np.pi + 1e-12, k * np.pi + np.pi / 2.0 - 1e-12
        roots.append(brentq(lambda z: z * np.sin(z) - ratio * np.cos(z), lo, hi, xtol=1e-15))
    wave_speed = np.sqrt(axial_stiffness / density)
    return np.array(roots) / length * wave_speed / (2.0 * np.pi)


def rope_first_frequency(density, axial_stiffness, end_mass, length):
    """First natural frequency of a fixed-top rope with an end mass, Hz, vectorised.

    Parameters as in :func:`rope_frequencies`; ``length`` may be an array, m.
    """
    lengths = np.atleast_1d(np.asarray(length, dtype=float))
    out = np.array([rope_frequencies(density, axial_stiffness, end_mass, l_)[0] for l_ in lengths])
    return out.reshape(np.shape(length))


def differential_frequencies(density, axial_stiffness, length, count=1) -> np.ndarray:
    """Anti-phase mode u1 = -u2 of two equal ropes: the conveyance stays still and the
    rope ends are free, f_k = (2k - 1) c / (4 l), Hz."""
    k = np.arange(1, count + 1)
    return (2 * k - 1) * np.sqrt(axial_stiffness / density) / (4.0 * length)


def quasi_static_end_offset(density, axial_stiffness, end_mass, length, acceleration):
    """Rope-end dynamic displacement under a constant downward acceleration, m.

    u(l) = -a l (m_end + rho l / 2) / EA: a downward acceleration unloads the rope.
    """
    return -acceleration * length * (end_mass + density * length / 2.0) / axial_stiffness

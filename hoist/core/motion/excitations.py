"""Top pay-out excitations e_i(t) of the head sheave: :class:`NoExcitation`,
:class:`SineSum`, :class:`SheaveExcitation` (turning with the travel),
:class:`TableExcitation` and :class:`WeightedSum` of other signals."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hoist.core.motion.kinematics import ArrayLike, Kinematics


@dataclass(frozen=True)
class NoExcitation:
    """e(t) = 0."""

    def __call__(self, t: ArrayLike) -> Kinematics:
        zero = np.zeros_like(np.asarray(t, dtype=float))
        return Kinematics(zero, zero.copy(), zero.copy())


@dataclass(frozen=True)
class SineSum:
    """e(t) = sum_j A_j sin(2 pi f_j t + phi_j).

    Parameters
    ----------
    amplitude : tuple of float
        Amplitudes A_j, m.
    frequency : tuple of float
        Frequencies f_j, Hz.
    phase : tuple of float
        Phases phi_j, rad.
    """

    amplitude: tuple[float, ...]
    frequency: tuple[float, ...]
    phase: tuple[float, ...]

    def __call__(self, t: ArrayLike) -> Kinematics:
        t = np.asarray(t, dtype=float)[..., None]
        amp = np.asarray(self.amplitude)
        omega = 2.0 * np.pi * np.asarray(self.frequency)
        arg = omega * t + np.asarray(self.phase)
        return Kinematics(
            (amp * np.sin(arg)).sum(-1),
            (amp * omega * np.cos(arg)).sum(-1),
            (-amp * omega**2 * np.sin(arg)).sum(-1),
        )


@dataclass(frozen=True)
class SheaveExcitation:
    """Pay-out of an eccentric, out-of-round head sheave turning with the travel.

    e(t) = sum_k eps_k sin(n_k theta(t) + phi_k), theta = (l(t) - l(0)) / R: the sheave
    turns by the conveyance travel over its radius (the excitation's own effect on the
    rotation, of order eps / R, is left out). Its frequency n_k v(t) / (2 pi R) follows
    the speed; the rates are the analytic derivatives.

    Parameters
    ----------
    radius : float
        Sheave radius R, m.
    eccentricity : tuple of float
        Amplitudes eps_k, m.
    order : tuple of int
        Harmonic orders n_k (1: eccentricity, 2: ovality, ...), -.
    phase : tuple of float
        Phases phi_k, rad.
    travel : callable
        The conveyance travel l(t), returning :class:`Kinematics`.
    """

    radius: float
    eccentricity: tuple[float, ...]
    order: tuple[int, ...]
    phase: tuple[float, ...]
    travel: Callable[[ArrayLike], Kinematics]

    def frequency(self, t: ArrayLike) -> np.ndarray:
        """Frequency n_k |v(t)| / (2 pi R) of each component, Hz, shape (len(t), K)."""
        speed = np.abs(self.travel(np.asarray(t, dtype=float)).velocity)[..., None]
        return np.asarray(self.order) * speed / (2.0 * np.pi * self.radius)

    def __call__(self, t: ArrayLike) -> Kinematics:
        t = np.asarray(t, dtype=float)
        move = self.travel(t)
        start = float(self.travel(0.0).position)
        r, n, eps = self.radius, np.asarray(self.order), np.asarray(self.eccentricity)
        theta = ((move.position - start) / r)[..., None]
        rate = (move.velocity / r)[..., None]
        arg = n * theta + np.asarray(self.phase)
        sin, cos = np.sin(arg), np.cos(arg)
        alpha = (move.acceleration / r)[..., None]
        return Kinematics(
            (eps * sin).sum(-1),
            (eps * n * rate * cos).sum(-1),
            (eps * (n * alpha * cos - (n * rate) ** 2 * sin)).sum(-1),
        )


@dataclass(frozen=True)
class TableExcitation:
    """e(t) interpolated from a table by a C2 cubic spline, held constant outside it.

    Parameters
    ----------
    file : pathlib.Path
        CSV file with two columns, t in s and e in m (a header row is allowed).
    time : tuple of float
        Sample times, s, strictly increasing.
    value : tuple of float
        Samples of e, m.
    """

    file: Path
    time: tuple[float, ...]
    value: tuple[float, ...]

    def __call__(self, t: ArrayLike) -> Kinematics:
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(self.time, self.value, bc_type="natural")
        t = np.asarray(t, dtype=float)
        inside = (t >= self.time[0]) & (t <= self.time[-1])
        tc = np.clip(t, self.time[0], self.time[-1])
        return Kinematics(
            spline(tc),
            np.where(inside, spline(tc, 1), 0.0),
            np.where(inside, spline(tc, 2), 0.0),
        )


@dataclass(frozen=True)
class WeightedSum:
    """e(t) = weight * sum_j s_j(t) of other signals (an actuator law built on e_i).

    Parameters
    ----------
    signals : tuple of callable
        Signals returning :class:`Kinematics`.
    weight : float
        Factor applied to their sum, -.
    """

    signals: tuple
    weight: float

    def __call__(self, t: ArrayLike) -> Kinematics:
        total = self.signals[0](t)
        for signal in self.signals[1:]:
            total = total + signal(t)
        return total.scaled(self.weight)

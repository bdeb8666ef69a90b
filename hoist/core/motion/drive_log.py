"""Travel from a drive log: :class:`DriveLog`, a smoothing spline through the logged
lengths (and speeds)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from hoist.core.motion.kinematics import ArrayLike, Kinematics
from hoist.core.motion.profiles import Phase, _phases, motion_summary


@dataclass(frozen=True)
class DriveLog:
    """Travel from a drive log: a smoothing spline through the logged lengths (and speeds).

    The run's t = 0 is the log's first row; after its last row the rope holds its last
    length. The spline minimises sum (l_k - l(t_k))^2 + lambda int l''^2 dt with
    lambda = tau^4 / dt_mean, which on evenly spaced samples passes a component of
    frequency f with the gain 1 / (1 + (2 pi f tau)^4): ``smoothing`` tau is the time
    scale below which the log's detail (quantisation steps) is smoothed away. With a
    logged speed, the same spline is fitted to the speed and integrated, the start
    length fitted to the logged lengths in the least-squares sense. Either way the
    acceleration is continuous (cubic spline of l, or the derivative of a cubic spline
    of v). The spline's natural ends (zero second derivative) suit a log of l that starts
    and ends at rest (a = 0); a speed log's jerk is not zero there, which biases the speed
    within about 2 tau of the ends (by about jerk tau^2).

    Parameters
    ----------
    file : pathlib.Path
        The log (for messages and reports).
    time : tuple of float
        Logged times, s, strictly increasing.
    length : tuple of float
        Logged rope lengths l, m.
    speed : tuple of float
        Logged speeds dl/dt, m/s, or empty.
    smoothing : float
        tau, s (0: the interpolating cubic spline).
    """

    file: Path
    time: tuple[float, ...]
    length: tuple[float, ...]
    speed: tuple[float, ...]
    smoothing: float

    @cached_property
    def _spline(self):
        from scipy.interpolate import make_smoothing_spline

        t = np.asarray(self.time) - self.time[0]
        lam = self.smoothing**4 / (t[-1] / (len(t) - 1))
        if not self.speed:
            return make_smoothing_spline(t, np.asarray(self.length), lam=lam)
        travel = make_smoothing_spline(t, np.asarray(self.speed), lam=lam).antiderivative()
        # B-splines sum to one: adding to every coefficient shifts the curve
        travel.c += np.mean(np.asarray(self.length) - travel(t))
        return travel

    @property
    def duration(self) -> float:
        """Length of the log, s."""
        return self.time[-1] - self.time[0]

    @property
    def sample_times(self) -> np.ndarray:
        """The logged times on the run's clock (first row at t = 0), s."""
        return np.asarray(self.time) - self.time[0]

    @property
    def initial_length(self) -> float:
        """Driven rope length at t = 0, m."""
        return float(self._spline(0.0))

    @property
    def travel(self) -> float:
        """Driven travel over the log, m."""
        return float(self._spline(self.duration)) - self.initial_length

    @cached_property
    def _extremes(self) -> tuple[float, float]:
        # the acceleration is piecewise linear or quadratic: 8 points per sample interval
        t = np.linspace(0.0, self.duration, 8 * len(self.time) + 1)
        return float(np.abs(self._spline(t, 1)).max()), float(np.abs(self._spline(t, 2)).max())

    @property
    def peak_speed(self) -> float:
        """Largest driven speed, m/s."""
        return self._extremes[0]

    @property
    def peak_acceleration(self) -> float:
        """Largest driven acceleration magnitude, m/s^2."""
        return self._extremes[1]

    @property
    def phases(self) -> tuple[Phase, ...]:
        """One phase, the log."""
        return _phases(("drive log", self.duration))

    def summary(self) -> dict:
        """:func:`motion_summary` and how far the driven travel is from the samples.

        Adds ``log_samples``, ``smoothing_s``, ``length_deviation_max_m`` and
        ``length_deviation_rms_m`` (driven minus logged length at the logged times) and,
        with a logged speed, ``speed_deviation_max_m_s``.
        """
        t = self.sample_times
        deviation = self._spline(t) - np.asarray(self.length)
        out = motion_summary(self) | {
            "log_samples": len(t),
            "smoothing_s": self.smoothing,
            "length_deviation_max_m": float(np.abs(deviation).max()),
            "length_deviation_rms_m": float(np.sqrt(np.mean(deviation**2))),
        }
        if self.speed:
            speed = self._spline(t, 1) - np.asarray(self.speed)
            out["speed_deviation_max_m_s"] = float(np.abs(speed).max())
        return out

    def __call__(self, t: ArrayLike) -> Kinematics:
        t = np.asarray(t, dtype=float)
        inside = (t >= 0.0) & (t <= self.duration)
        tc = np.clip(t, 0.0, self.duration)
        return Kinematics(
            self._spline(tc),
            np.where(inside, self._spline(tc, 1), 0.0),
            np.where(inside, self._spline(tc, 2), 0.0),
        )

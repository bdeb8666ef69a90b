"""Planned rest-to-rest travel: :class:`TrapezoidProfile`, the jerk-limited
:class:`SCurveProfile`, their :class:`Phase` spans and :func:`motion_summary`, what a run's
metadata says about the travel."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from hoist.core.motion.kinematics import ArrayLike, Kinematics


@dataclass(frozen=True)
class TrapezoidProfile:
    """Rest-to-rest travel with constant acceleration, cruise and deceleration.

    Parameters
    ----------
    initial_length : float
        Rope length at t = 0, m.
    travel : float
        Signed travel, m (positive: lowering, rope pays out; negative: hoisting up).
    max_speed : float
        Cruise speed, m/s. Not reached when the travel is too short (triangular profile).
    acceleration : float
        Magnitude of acceleration and deceleration, m/s^2.
    """

    initial_length: float
    travel: float
    max_speed: float
    acceleration: float

    @property
    def ramp_time(self) -> float:
        """Duration of the acceleration phase, s."""
        full_ramp = self.max_speed / self.acceleration
        if abs(self.travel) >= self.max_speed * full_ramp:
            return full_ramp
        return float(np.sqrt(abs(self.travel) / self.acceleration))

    @property
    def peak_speed(self) -> float:
        """Highest speed reached, m/s."""
        return self.acceleration * self.ramp_time

    @property
    def duration(self) -> float:
        """Time from start to rest, s."""
        if self.travel == 0.0:
            return 0.0
        ramp = self.ramp_time
        cruise = (abs(self.travel) - self.acceleration * ramp**2) / self.peak_speed
        return 2.0 * ramp + cruise

    @property
    def peak_acceleration(self) -> float:
        """Largest magnitude of the acceleration, m/s^2."""
        return self.acceleration if self.travel else 0.0

    @property
    def phases(self) -> tuple[Phase, ...]:
        """The phases the travel has: acceleration, cruise (if reached), deceleration."""
        ramp, total = self.ramp_time, self.duration
        return _phases(
            ("acceleration", ramp), ("cruise", total - 2.0 * ramp), ("deceleration", ramp)
        )

    def summary(self) -> dict:
        """What a run's metadata says about the travel (see :func:`motion_summary`)."""
        return motion_summary(self)

    def __call__(self, t: ArrayLike) -> Kinematics:
        t = np.asarray(t, dtype=float)
        a, ramp, total = self.acceleration, self.ramp_time, self.duration
        vp = self.peak_speed
        sign = np.sign(self.travel)
        tc = np.clip(t, 0.0, total)
        t_dec = total - ramp
        accel = np.where(tc < ramp, a, np.where(tc < t_dec, 0.0, -a))
        accel = np.where((t < 0.0) | (t > total), 0.0, accel)
        # At a switch the acceleration jumps; sampling it there at the mean of its one-sided
        # limits keeps the impulse of a time-stepping scheme exact to second order (a
        # one-sided sample costs O(h) in velocity). t = 0 starts every run, so it keeps the
        # value of the first phase.
        if ramp < t_dec:
            jumps = ((ramp, 0.5 * a), (t_dec, -0.5 * a), (total, -0.5 * a))
        else:
            jumps = ((ramp, 0.0), (total, -0.5 * a))
        for switch, mean in jumps:
            accel = np.where(np.abs(t - switch) <= 1e-9 * max(1.0, total), mean, accel)
        speed = np.where(
            tc < ramp, a * tc, np.where(tc < t_dec, vp, np.maximum(vp - a * (tc - t_dec), 0.0))
        )
        speed = np.where((t < 0.0) | (t > total), 0.0, speed)
        s_ramp = 0.5 * a * ramp**2
        dist = np.where(
            tc < ramp,
            0.5 * a * tc**2,
            np.where(
                tc < t_dec,
                s_ramp + vp * (tc - ramp),
                abs(self.travel) - 0.5 * a * np.maximum(total - tc, 0.0) ** 2,
            ),
        )
        return Kinematics(self.initial_length + sign * dist, sign * speed, sign * accel)


@dataclass(frozen=True)
class Phase:
    """One phase of a travel profile: its name and its span, s."""

    name: str
    start: float
    end: float


def _phases(*spans: tuple[str, float]) -> tuple[Phase, ...]:
    """The phases of consecutive (name, duration) spans, those of zero duration left out."""
    total = sum(d for _, d in spans)
    out, start = [], 0.0
    for name, duration in spans:
        if duration > 1e-12 * max(total, 1.0):
            out.append(Phase(name, start, start + duration))
        start += duration
    return tuple(out)


def motion_summary(profile) -> dict:
    """The travel actually driven, for a run's metadata.

    Parameters
    ----------
    profile
        A travel profile with ``duration``, ``initial_length``, ``travel``, ``peak_speed``,
        ``peak_acceleration`` and ``phases``.

    Returns
    -------
    dict
        ``duration_s``, ``initial_length_m``, ``travel_m``, ``peak_speed_m_s``,
        ``peak_acceleration_m_s2`` and ``phases`` (name, start, end in s).
    """
    return {
        "duration_s": profile.duration,
        "initial_length_m": profile.initial_length,
        "travel_m": profile.travel,
        "peak_speed_m_s": profile.peak_speed,
        "peak_acceleration_m_s2": profile.peak_acceleration,
        "phases": [{"name": p.name, "start_s": p.start, "end_s": p.end} for p in profile.phases],
    }


@dataclass(frozen=True)
class SCurveProfile:
    """Jerk-limited rest-to-rest travel: seven phases of constant jerk +J, 0, -J, 0, -J, 0, +J.

    The acceleration rises at the jerk J to its peak, stays there, and falls at J into
    the cruise; the deceleration mirrors it. The peak acceleration is ``acceleration``
    when ``max_speed`` > acceleration^2 / J, else sqrt(max_speed J) (no constant-acceleration
    phase); when the travel is too short for a cruise the peak speed is solved for. Every
    piece is an exact polynomial in t (cubic position, quadratic speed, linear acceleration).

    Parameters
    ----------
    initial_length : float
        Rope length at t = 0, m.
    travel : float
        Signed travel, m (positive: lowering; negative: hoisting up).
    max_speed : float
        Cruise speed, m/s.
    acceleration : float
        Largest magnitude of acceleration and deceleration, m/s^2.
    jerk : float
        Magnitude of the rate of change of acceleration, m/s^3.
    """

    initial_length: float
    travel: float
    max_speed: float
    acceleration: float
    jerk: float

    @cached_property
    def _plan(self) -> tuple[float, float, float, float, float]:
        """Peak acceleration (m/s^2), peak speed (m/s), jerk, constant-acceleration and
        cruise phase durations (s)."""
        d, v_max, a, j = abs(self.travel), self.max_speed, self.acceleration, self.jerk
        if d == 0.0:
            return 0.0, 0.0, 0.0, 0.0, 0.0
        # plain float products and math.sqrt: extreme inputs give inf (a run too long,
        # refused by the scenario), where ** and numpy raise or warn

        def half(v: float) -> tuple[float, float]:
            # jerk time and constant-acceleration time of a rise from rest to v
            if v * j >= a * a:
                return a / j, max(v / a - a / j, 0.0)
            return math.sqrt(v / j), 0.0

        t_j, t_a = half(v_max)
        if d >= v_max * (2.0 * t_j + t_a):
            return j * t_j if t_a == 0.0 else a, v_max, t_j, t_a, d / v_max - 2.0 * t_j - t_a
        # no cruise: each half covers d / 2 = v (2 t_j + t_a) / 2
        if d * j * j >= 2.0 * a * a * a:  # d >= 2 a^3 / j^2, also where j^2 is 0
            peak = 0.5 * a * (math.sqrt((a / j) * (a / j) + 4.0 * d / a) - a / j)
        else:
            peak = (0.5 * d * math.sqrt(j)) ** (2.0 / 3.0)
        t_j, t_a = half(float(peak))
        return (j * t_j if t_a == 0.0 else a), float(peak), t_j, t_a, 0.0

    @property
    def peak_acceleration(self) -> float:
        """Largest magnitude of the acceleration, m/s^2."""
        return self._plan[0]

    @property
    def peak_speed(self) -> float:
        """Highest speed reached, m/s."""
        return self._plan[1]

    @property
    def duration(self) -> float:
        """Time from start to rest, s."""
        _, _, t_j, t_a, t_v = self._plan
        return 4.0 * t_j + 2.0 * t_a + t_v

    @property
    def phases(self) -> tuple[Phase, ...]:
        """The phases the travel has (a phase of zero duration is left out)."""
        _, _, t_j, t_a, t_v = self._plan
        return _phases(
            ("jerk into acceleration", t_j),
            ("constant acceleration", t_a),
            ("jerk into cruise", t_j),
            ("cruise", t_v),
            ("jerk into deceleration", t_j),
            ("constant deceleration", t_a),
            ("jerk to rest", t_j),
        )

    def summary(self) -> dict:
        """What a run's metadata says about the travel (see :func:`motion_summary`)."""
        return motion_summary(self)

    def _rise(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Distance, speed, acceleration and jerk ``r`` s into the rise from rest to the peak
        speed (0 <= r <= 2 t_j + t_a)."""
        a_p, v_p, t_j, t_a, _ = self._plan
        j = self.jerk
        rise = 2.0 * t_j + t_a
        v1, s1 = 0.5 * j * t_j**2, j * t_j**3 / 6.0
        c = r - t_j  # into the constant-acceleration phase
        q = rise - r  # before the cruise: the mirror image of the first phase
        first, middle = r < t_j, r < t_j + t_a
        accel = np.where(first, j * r, np.where(middle, a_p, j * q))
        speed = np.where(
            first, 0.5 * j * r**2, np.where(middle, v1 + a_p * c, v_p - 0.5 * j * q**2)
        )
        dist = np.where(
            first,
            j * r**3 / 6.0,
            np.where(
                middle, s1 + v1 * c + 0.5 * a_p * c**2, 0.5 * v_p * rise - v_p * q + j * q**3 / 6.0
            ),
        )
        jerk = np.where(first, j, np.where(middle, 0.0, -j))
        return dist, speed, accel, jerk

    def _pieces(self, t: ArrayLike) -> tuple[np.ndarray, ...]:
        t = np.asarray(t, dtype=float)
        _, v_p, t_j, t_a, _ = self._plan
        total, rise, d = self.duration, 2.0 * t_j + t_a, abs(self.travel)
        tc = np.clip(t, 0.0, total)
        up = self._rise(np.minimum(tc, rise))
        down = self._rise(np.clip(total - tc, 0.0, rise))
        accelerating, braking = tc < rise, tc > total - rise
        cruise = (0.5 * v_p * rise + v_p * (tc - rise), v_p, 0.0, 0.0)
        mirrored = (d - down[0], down[1], -down[2], down[3])
        outside = (t < 0.0) | (t > total)
        out = []
        for k, (u, c, m) in enumerate(zip(up, cruise, mirrored, strict=True)):
            value = np.where(accelerating, u, np.where(braking, m, c))
            out.append(value if k == 0 else np.where(outside, 0.0, value))
        sign = np.sign(self.travel)
        return self.initial_length + sign * out[0], sign * out[1], sign * out[2], sign * out[3]

    def __call__(self, t: ArrayLike) -> Kinematics:
        return Kinematics(*self._pieces(t)[:3])

    def jerk_at(self, t: ArrayLike) -> np.ndarray:
        """Rate of change of the acceleration at times ``t``, m/s^3."""
        return self._pieces(t)[3]

"""Prescribed conveyance travel l(t) and top pay-out excitations e_i(t).

Every kinematic object returns position, velocity and acceleration as arrays for an
array of times, in m, m/s and m/s^2. Lengths grow downward (pay-out positive).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

ArrayLike = float | np.ndarray


@dataclass(frozen=True)
class Kinematics:
    """Position, velocity and acceleration sampled at times ``t``."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def __add__(self, other: Kinematics) -> Kinematics:
        return Kinematics(
            self.position + other.position,
            self.velocity + other.velocity,
            self.acceleration + other.acceleration,
        )

    def scaled(self, factor: float) -> Kinematics:
        """Position, velocity and acceleration each multiplied by ``factor``."""
        return Kinematics(
            factor * self.position, factor * self.velocity, factor * self.acceleration
        )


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


#: fewest rows of an excitation or actuator table: through two a natural spline is a
#: straight line, whose rate jumps at both ends, not a signal
MIN_TABLE_ROWS = 3
#: most rows of a table (a drive log of 1000 s at 1 kHz), and most bytes of its file,
#: checked before it is parsed: a spline through more takes minutes and gigabytes
MAX_TABLE_ROWS = 1_000_000
MAX_TABLE_BYTES = 64 * 2**20
_ROW_WORDS = {2: "two", 3: "three"}


def read_table(
    path: Path, columns: int | tuple[int, ...] = 2, names: str = "", min_rows: int = 2
) -> tuple[np.ndarray, ...]:
    """Read a CSV table of t and further columns, skipping one header row if present.

    Parameters
    ----------
    path : pathlib.Path
        The CSV file (``,`` or ``;`` separated, ``#`` comment lines skipped).
    columns : int or tuple of int
        How many columns the table has, t included, or the allowed counts (the first data
        row decides; every other row must have as many cells).
    names : str
        The columns as named in messages ("": t, e or t, e1, e2, ...).
    min_rows : int
        Fewest data rows (:data:`MIN_TABLE_ROWS` for a signal the models interpolate).

    Returns
    -------
    tuple of numpy.ndarray
        t (s) and each further column, in file order.

    Raises
    ------
    ValueError
        If the file cannot be read or parsed, is larger than :data:`MAX_TABLE_BYTES` or
        :data:`MAX_TABLE_ROWS`, has fewer than ``min_rows`` rows, a row with another
        number of cells or both separators (a decimal comma), holds a non-finite value or
        t is not strictly increasing. The message names the line.
    """
    allowed = (columns,) if isinstance(columns, int) else tuple(columns)
    try:
        size = path.stat().st_size
        if size > MAX_TABLE_BYTES:
            raise ValueError(
                f"{path} is {size / 2**20:.3g} MiB; a table may have at most "
                f"{MAX_TABLE_BYTES / 2**20:g} MiB ({MAX_TABLE_ROWS:,} rows): thin it"
            )
        text = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise ValueError(f"cannot read {path}: {reason}") from None
    rows = [
        (number, line)
        for number, line in enumerate(text, start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if len(rows) > MAX_TABLE_ROWS + 1:  # and a header
        raise ValueError(f"{path} has {len(rows):,} rows; at most {MAX_TABLE_ROWS:,}: thin it")
    for number, line in rows:
        if ";" in line and "," in line:
            # "0,5;100" would read as the three cells 0, 5, 100
            raise ValueError(
                f"{path} line {number}: both ';' and ',': a decimal comma? Write numbers "
                "with a decimal point (0.5), cells separated by ',' or ';'"
            )
    rows = [(number, line.replace(";", ",").split(",")) for number, line in rows]
    try:
        float(rows[0][1][0])
    except (ValueError, IndexError):
        rows = rows[1:]
    width = len(rows[0][1]) if rows else 0
    counts = " or ".join(str(c) for c in allowed)
    names = names or (
        "t, e"
        if allowed == (2,)
        else "t, " + ", ".join(f"e{k}" for k in range(1, max(min(width, max(allowed)), 2)))
    )
    for number, values in rows:
        if len(values) != width or width > max(allowed):
            raise ValueError(
                f"{path} line {number}: {len(values)} cells, but the table has {counts} "
                f"columns ({names})"
            )
    many = _ROW_WORDS.get(min_rows, str(min_rows))
    needs = f"{path} needs at least {many} rows of {counts} columns ({names})"
    if width not in allowed:
        raise ValueError(needs)
    data = np.empty((len(rows), width))
    for i, (number, values) in enumerate(rows):
        try:
            data[i] = [float(v) for v in values]
        except ValueError as exc:
            raise ValueError(f"cannot parse {path} line {number}: {exc}") from None
        if not np.all(np.isfinite(data[i])):
            raise ValueError(f"{path} line {number}: contains non-finite values")
        if i and not data[i, 0] > data[i - 1, 0]:
            raise ValueError(
                f"{path} line {number}: t is not strictly increasing "
                f"({data[i, 0]:g} s after {data[i - 1, 0]:g} s)"
            )
    if len(rows) < min_rows:
        raise ValueError(needs)
    return tuple(data.T)

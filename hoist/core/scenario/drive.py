"""What drives the ropes: the prescribed travel (planned or a drive log), the head-sheave
excitations of each rope and the head-sheave actuators."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from hoist.core.errors import ScenarioError
from hoist.core.motion import (
    MIN_TABLE_ROWS,
    DriveLog,
    NoExcitation,
    SCurveProfile,
    SheaveExcitation,
    SineSum,
    TableExcitation,
    TrapezoidProfile,
    WeightedSum,
    read_table,
)
from hoist.core.schema import Section, setting

#: motion kinds given by their parameters (the others by a drive log)
_PLANNED = ("trapezoid", "s-curve")


def _readable_log(key: str, path: Path) -> None:
    try:
        t, *_ = read_table(path, columns=(2, 3), names="t, l[, v]")
    except ValueError as exc:
        raise ScenarioError(key, str(exc)) from None
    if len(t) < 5:
        raise ScenarioError(
            key, f"{path}: the smoothing spline needs at least 5 rows (got {len(t)})"
        )


@dataclass(frozen=True)
class Motion(Section):
    """Prescribed conveyance travel l(t): a planned profile
    (:class:`~hoist.core.motion.TrapezoidProfile`, :class:`~hoist.core.motion.SCurveProfile`)
    or a drive log (:class:`~hoist.core.motion.DriveLog`).

    A drive log's first row is the run's t = 0, its duration the motion's; after its last
    row the rope holds its last length (a log should end at rest).
    """

    kind: str = setting(
        "string",
        "Shape of the travel",
        choices={
            "trapezoid": "rest to rest: constant acceleration, cruise, deceleration",
            "s-curve": "rest to rest, jerk-limited: seven phases of constant jerk +J, 0, -J, "
            "cruise, -J, 0, +J",
            "table": "a drive log: CSV of t (s), l (m) and optionally v (m/s), through a "
            "smoothing spline",
        },
    )
    initial_length: float = setting(
        "number",
        "Rope length at t = 0",
        None,
        unit="m",
        bound="positive",
        required=True,
        kinds=_PLANNED,
    )
    travel: float = setting(
        "number",
        "Signed travel; the rope length l + travel must stay positive",
        None,
        unit="m",
        required=True,
        kinds=_PLANNED,
        placeholder="negative: hoisting up; 0 needs output.t_end",
    )
    max_speed: float = setting(
        "number",
        "Cruise speed (not reached when the travel is too short)",
        None,
        unit="m/s",
        bound="positive",
        required=True,
        kinds=_PLANNED,
    )
    acceleration: float = setting(
        "number",
        "Magnitude of acceleration and deceleration (the peak; an s-curve whose max_speed "
        "is below acceleration^2 / jerk peaks at sqrt(max_speed jerk))",
        None,
        unit="m/s^2",
        bound="positive",
        required=True,
        kinds=_PLANNED,
    )
    jerk: float = setting(
        "number",
        "Magnitude of the rate of change of acceleration",
        None,
        unit="m/s^3",
        bound="positive",
        required=True,
        kinds=("s-curve",),
    )
    file: Path | None = setting(
        "path",
        "Drive log: CSV of t (s), l (m) and optionally v (m/s), t strictly increasing (a "
        "header row and # comments are skipped); a relative path is relative to the "
        "scenario file",
        None,
        required=True,
        kinds=("table",),
        check=_readable_log,
    )
    smoothing: float = setting(
        "number",
        "Time scale tau of the smoothing spline through the log: a component of frequency f "
        "passes with the gain 1 / (1 + (2 pi f tau)^4), so 0.1 s keeps the rope's first "
        "frequencies of deep shafts (0.99 at 0.5 Hz) and removes quantisation steps",
        0.1,
        unit="s",
        bound="non-negative",
        kinds=("table",),
        placeholder="0: the interpolating cubic spline",
    )

    def _check(self) -> None:
        if self.kind == "table":
            # the log's own start and travel, for the checks and messages that use them
            object.__setattr__(self, "initial_length", self.profile.initial_length)
            object.__setattr__(self, "travel", self.profile.travel)
            if self.initial_length <= 0.0:
                raise ScenarioError(
                    self.key_of("file"),
                    f"the driven rope length starts at {self.initial_length:g} m; it must "
                    "be positive",
                )
        if self.initial_length + self.travel <= 0.0:
            raise ScenarioError(
                self.key_of("travel" if self.kind in _PLANNED else "file"),
                f"the rope length would reach {self.initial_length + self.travel:g} m; "
                "it must stay positive",
            )

    @cached_property
    def profile(self) -> TrapezoidProfile | SCurveProfile | DriveLog:
        """The travel l(t), a callable returning :class:`~hoist.core.motion.Kinematics`."""
        if self.kind == "s-curve":
            return SCurveProfile(
                self.initial_length, self.travel, self.max_speed, self.acceleration, self.jerk
            )
        if self.kind == "table":
            t, length, *speed = read_table(self.file, columns=(2, 3), names="t, l[, v]")
            return DriveLog(
                self.file,
                tuple(t),
                tuple(length),
                tuple(speed[0]) if speed else (),
                self.smoothing,
            )
        return TrapezoidProfile(self.initial_length, self.travel, self.max_speed, self.acceleration)

    @property
    def duration(self) -> float:
        """Time from start to rest, s."""
        return self.profile.duration


def _readable_table(key: str, path: Path, columns: int = 2) -> None:
    try:
        read_table(path, columns=columns, min_rows=MIN_TABLE_ROWS)
    except ValueError as exc:
        raise ScenarioError(key, str(exc)) from None


_SINES = ("sine", "sines")


@dataclass(frozen=True)
class Excitation(Section):
    """Extra top pay-out e_i(t) of one rope (head-sheave eccentricity), m.

    For "sine" and "sines", ``amplitude``, ``frequency`` and ``phase`` hold one value
    per component: e(t) = sum amplitude sin(2 pi frequency t + phase). For "sheave",
    ``eccentricity``, ``order`` and ``phase`` hold one value per component:
    e(t) = sum eccentricity sin(order theta(t) + phase), with the sheave angle
    theta(t) = (l(t) - l(0)) / radius turning with the conveyance travel, so that the
    frequency order v(t) / (2 pi radius) follows the speed (paper Sec. 4.3). The
    excitation's own effect on the rotation, of order eccentricity / radius, is left out.

    For "table", e(t) is the natural cubic spline (C2: e, e' and e'' continuous, e'' = 0
    at the first and last row) through the rows of ``file``, at least three of them
    with strictly increasing t, each row two cells. The table must cover the run, from
    t = 0 to ``output.t_end`` (outside its rows e would be held at the end value with
    zero rate; such a run is refused), and its spectrum obeys the Nyquist rule of a
    sine: no component of at least 1 % of the largest above
    ``validity.nyquist_fraction`` / (2 h) of either model's step h.
    """

    kind: str = setting(
        "string",
        "Form of the pay-out e(t)",
        choices={
            "none": "no extra pay-out",
            "sine": "one sine component; amplitude, frequency and phase are numbers",
            "sines": "several sine components; amplitude, frequency, phase are lists of one length",
            "table": "e(t) interpolated from a CSV file of two columns t (s), e (m)",
            "sheave": "an eccentric, out-of-round head sheave turning with the travel: "
            "components of eccentricity, order and phase",
        },
    )
    amplitude: tuple[float, ...] = setting(
        "numbers",
        "Amplitude of each component",
        (),
        unit="m",
        required=True,
        kinds=_SINES,
        scalar_kinds=("sine",),
    )
    frequency: tuple[float, ...] = setting(
        "numbers",
        "Frequency of each component",
        (),
        unit="Hz",
        bound="non-negative",
        required=True,
        kinds=_SINES,
        scalar_kinds=("sine",),
    )
    phase: tuple[float, ...] = setting(
        "numbers",
        "Phase of each component",
        (),
        unit="rad",
        kinds=(*_SINES, "sheave"),
        scalar_kinds=("sine",),
        placeholder="left out: 0 for every component",
    )
    file: Path | None = setting(
        "path",
        "CSV table of t, e (a header row and # comments are skipped); a relative path is "
        "relative to the scenario file",
        None,
        required=True,
        kinds=("table",),
        check=_readable_table,
    )
    radius: float | None = setting(
        "number",
        "Head-sheave radius R (to the rope axis)",
        None,
        unit="m",
        bound="positive",
        required=True,
        kinds=("sheave",),
    )
    eccentricity: tuple[float, ...] = setting(
        "numbers",
        "Pay-out amplitude of each component (the eccentricity for order 1, the "
        "out-of-roundness for higher orders)",
        (),
        unit="m",
        required=True,
        kinds=("sheave",),
    )
    order: tuple[int, ...] = setting(
        "integers",
        "Harmonic order of each component per sheave turn (1: eccentricity, 2: ovality)",
        (1,),
        bound="positive",
        kinds=("sheave",),
    )
    index: int = 0  # position among the [[excitation]] tables: which rope, for messages
    #: the conveyance travel a sheave turns with, set by the Scenario holding it
    travel: Any = dataclasses.field(default=None, compare=False, repr=False)

    def _check(self) -> None:
        if self.kind in (*_SINES, "sheave"):
            values = self.eccentricity if self.kind == "sheave" else self.amplitude
            n = len(values)
            if not self.phase:
                object.__setattr__(self, "phase", (0.0,) * n)
        if self.kind in _SINES:
            if self.kind == "sine" and n != 1:
                raise ScenarioError(self.key_of("amplitude"), "kind 'sine' takes one value")
            if n == 0 or len(self.frequency) != n or len(self.phase) != n:
                raise ScenarioError(
                    self.key_of("frequency"),
                    "amplitude, frequency and phase need the same number of values",
                )
        if self.kind == "sheave":
            if n == 0:
                raise ScenarioError(self.key_of("eccentricity"), "needs at least one component")
            for name in ("order", "phase"):
                if len(getattr(self, name)) != n:
                    raise ScenarioError(
                        self.key_of(name),
                        f"needs one value per eccentricity component ({n}), got "
                        f"{len(getattr(self, name))}",
                    )
            if sum(abs(e) * k for e, k in zip(self.eccentricity, self.order, strict=True)) >= (
                self.radius
            ):
                # beyond it the rope would run backwards over the sheave at any speed
                raise ScenarioError(
                    self.key_of("eccentricity"),
                    f"sum of |eccentricity| x order must be below the radius {self.radius:g} m",
                )

    @property
    def signal(self):
        """The callable e(t) returning :class:`~hoist.core.motion.Kinematics`."""
        if self.kind == "none":
            return NoExcitation()
        if self.kind == "table":
            t, e = read_table(self.file)
            return TableExcitation(self.file, tuple(t), tuple(e))
        if self.kind == "sheave":
            if self.travel is None:
                raise ScenarioError(
                    self.key, "a sheave turns with the travel: use it through its Scenario"
                )
            return SheaveExcitation(
                self.radius, self.eccentricity, self.order, self.phase, self.travel
            )
        return SineSum(self.amplitude, self.frequency, self.phase)

    @property
    def frequencies(self) -> tuple[float, ...]:
        """Constant excitation frequencies, Hz (empty for "none", "table" and "sheave")."""
        return self.frequency if self.kind in _SINES else ()

    @property
    def peak_frequencies(self) -> tuple[float, ...]:
        """Highest frequency of each component over the run, Hz: a sine's own, a sheave's
        order x peak speed / (2 pi radius); empty for "none" and "table"."""
        if self.kind == "sheave":
            speed = self.signal.travel.peak_speed
            return tuple(n * speed / (2.0 * np.pi * self.radius) for n in self.order)
        return self.frequencies

    def frequency_curves(self, t) -> np.ndarray:
        """Frequency of each component at times ``t``, Hz, shape (len(t), components).

        A sine's is constant; a sheave's follows the speed. "none" and "table" have none
        (zero columns).
        """
        t = np.asarray(t, dtype=float)
        if self.kind == "sheave":
            return self.signal.frequency(t)
        return np.broadcast_to(np.asarray(self.frequencies), (*t.shape, len(self.frequencies)))


ACTUATOR_LAWS = {
    "none": "no actuator, e'_i = 0",
    "cancel": "e'_i = -e_i for each rope: the ropes see no excitation",
    "balance": "e'_1 = e'_2 = -(e_1 + e_2) / 2, the least-stroke solution of "
    "e_1 + e'_1 + e_2 + e'_2 = 0: the conveyance sees no excitation, the lever still tilts",
    "table": "e'_1, e'_2 interpolated from actuator.file by the spline of table excitations",
}


@dataclass(frozen=True)
class Actuator(Section):
    """Head-sheave displacement actuators e'_i(t) of the paper's Sec. 4.3 (Fig. 12), m.

    Each sheave moves so that its rope pays out e'_i on top of the excitation: both
    models see the head-end excitation e_i + e'_i, so the rope length is
    l_i = l + e_i + e'_i (downward positive, like e_i).
    """

    law: str = setting("string", "Control law of the two actuators", "none", choices=ACTUATOR_LAWS)
    file: Path | None = setting(
        "path",
        "CSV table of t (s), e'_1, e'_2 (m) for law \"table\" (a header row and # comments "
        "are skipped); a relative path is relative to the scenario file",
        None,
        optional=True,
        check=lambda key, path: _readable_table(key, path, columns=3),
        placeholder='left out: none (required by law "table", refused by the others)',
    )

    def _check(self) -> None:
        if self.law == "table" and self.file is None:
            raise ScenarioError(
                self.key_of("file"), "missing: law \"table\" reads e'_1, e'_2 from it"
            )
        if self.law != "table" and self.file is not None:
            raise ScenarioError(
                self.key_of("file"), f'only law "table" reads a file (law is "{self.law}")'
            )

    def signal(self, rope: int, excitation: tuple[Excitation, Excitation]):
        """The callable e'_i(t) of rope ``rope`` (0 or 1) returning Kinematics.

        Parameters
        ----------
        rope : int
            0 or 1.
        excitation : tuple of Excitation
            The excitations e_1, e_2 that ``cancel`` and ``balance`` act on.
        """
        if self.law == "cancel":
            return WeightedSum((excitation[rope].signal,), -1.0)
        if self.law == "balance":
            return WeightedSum(tuple(e.signal for e in excitation), -0.5)
        if self.law == "table":
            t, *columns = read_table(self.file, columns=3)
            return TableExcitation(self.file, tuple(t), tuple(columns[rope]))
        return NoExcitation()

"""The scenario description: one frozen, typed description of a shaft run, in SI units.

Each table of a scenario file is a frozen dataclass here, and each of its keys is
declared once with :func:`~hoist.core.schema.setting` (type, unit, default, bounds or
choices, meaning). The checks, the TOML reader and writer, the docstrings'
``Parameters`` sections and ``docs/scenario.md`` all follow from those declarations
(:mod:`hoist.core.schema`); checks that relate several keys are the ``_check`` methods.
Every value is checked when an object is built, so a solver never sees an impossible
input; a bad value raises :class:`~hoist.core.errors.ScenarioError` naming the key.

Adding a key is one declaration plus its use, for example in :class:`LumpedSettings`::

    top_segment: str = setting(
        "string", "Length of the segment nearest the sheave", "exact",
        choices={"exact": "...", "whole": "..."},
    )

then ``python scripts/reference_pages.py`` to rewrite ``docs/scenario.md``. A
sub-table such as ``[lumped.pybullet]`` is a :class:`~hoist.core.schema.Section`
dataclass of its own, declared in its parent as
``pybullet: PybulletSettings = setting("table", "...", table=PybulletSettings)``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from hoist.core.channels import CHANNEL_CHOICES, METRIC_INFO
from hoist.core.distributions import DISTRIBUTIONS, Distribution
from hoist.core.distributions import build as _distribution
from hoist.core.errors import ScenarioError
from hoist.core.models import BACKEND_INFO, MODEL_INFO
from hoist.core.motion import (
    MIN_TABLE_ROWS,
    DriveLog,
    Kinematics,
    NoExcitation,
    SCurveProfile,
    SheaveExcitation,
    SineSum,
    TableExcitation,
    TrapezoidProfile,
    WeightedSum,
    read_table,
)
from hoist.core.schema import Section, bind, setting, to_plain

GRAVITY = 9.81  # m/s^2, the value the paper's static tensions imply
#: output samples a scenario may ask for (16 columns of 1e7 samples take 1.3 GB)
MAX_SAMPLES = 10_000_000
#: (inputs, result) of the last :meth:`Scenario._shortest_lengths`, replaced as a whole
_LAST_SHORTEST: list[tuple] = [((), ())]
#: Galerkin trial functions per rope beyond which the dense matrices cost more memory
#: and time than any study needs
MAX_MODES = 400

BASES = {
    "paper": "the paper's sines (to reproduce the paper)",
    "enriched": "xi ahead of the sines; converges spectrally, the project's reference",
}
DAMPING_MODELS = {
    "paper": "mu EA u_txx, Eq. 11: strong form with the paper's basis, weak form with the "
    "enriched one",
    "material": "Kelvin-Voigt on the material strain rate, with the damping force in the end "
    "condition, like the lumped model's bushings",
}
_KEEP = "keep the [{0}] value"


def whole_multiple(whole: float, part: float) -> int | None:
    """How many times ``part`` fits in ``whole`` when that is a whole number >= 1, else None.

    Used wherever a step or a segment must tile an interval or a length exactly (an
    integrator step the output interval, a segment the initial rope length); the
    relative tolerance 1e-6 absorbs decimal-to-binary rounding such as 0.01 / 0.002.
    """
    ratio = whole / part
    count = round(ratio)
    if count < 1 or abs(ratio - count) > 1e-6 * ratio:
        return None
    return int(count)


@dataclass(frozen=True)
class Rope(Section):
    """The hoisting ropes."""

    density: float = setting("number", "Mass per unit length rho", unit="kg/m", bound="positive")
    damping: float = setting(
        "number",
        "Kelvin-Voigt coefficient mu: axial force EA (eps + mu d eps/dt)",
        unit="s",
        bound="non-negative",
    )
    axial_stiffness: tuple[float, float] = setting(
        "numbers", "Axial stiffness EA of each rope", unit="N", bound="positive", per_rope=True
    )
    breaking_load: tuple[float, float] | None = setting(
        "numbers",
        "Minimum breaking load of each rope (the maker's figure), for the safety factors",
        None,
        unit="N",
        bound="positive",
        per_rope=True,
        optional=True,
        placeholder="left out: no safety factor",
    )

    @property
    def wave_speed(self) -> tuple[float, float]:
        """Longitudinal wave speed sqrt(EA / rho) of each rope, m/s."""
        return tuple(float(np.sqrt(ea / self.density)) for ea in self.axial_stiffness)


@dataclass(frozen=True)
class Conveyance(Section):
    """The conveyance (cage or skip) hanging from the lever midpoint."""

    mass: float = setting("number", "Conveyance mass", unit="kg", bound="positive")


@dataclass(frozen=True)
class Lever(Section):
    """The balance lever (tension auto-balance device), a uniform bar."""

    length: float = setting(
        "number", "Distance between the two rope attachment points", unit="m", bound="positive"
    )
    mass: float = setting(
        "number",
        "Lever mass",
        unit="kg",
        bound="non-negative",
        placeholder="0: the paper's massless lever",
    )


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


@dataclass(frozen=True)
class GalerkinSettings(Section):
    """Settings of the moving-domain Galerkin solver."""

    modes: int = setting(
        "integer",
        "Trial functions per rope",
        10,
        bound="positive",
        maximum=MAX_MODES,
        too_large="at most {maximum} per rope (got {value}); the enriched basis is converged at 5",
    )
    basis: str = setting("string", "Trial functions", "paper", choices=BASES)
    damping_model: str = setting(
        "string", "Form of the rope damping", "paper", choices=DAMPING_MODELS
    )
    time_step: float = setting(
        "number", "Integrator step; must divide output.dt", 0.005, unit="s", bound="positive"
    )


#: the choices of ``lumped.top_segment``
TOP_SEGMENTS = {
    "whole": "the paper's strategy: a whole segment's bushing to the first wound "
    "segment (first order in dx)",
    "exact": "the actual free length f, stiffness EA / f, damping mu EA / f "
    "(motion.initial_length need not be whole segments)",
}


@dataclass(frozen=True)
class PybulletSettings(Section):
    """Segment length, step and top segment of the PyBullet backend, unless ``[lumped]``
    sets them.

    Long exact segments: the exact top span makes the error independent of dx (it need
    not divide the 1 m start), and PyBullet's step cost grows with the bodies. A 2 ms
    step: the backend's time error is second order in h, and 5 ms, which holds with
    10 m segments, diverged with 2 m ones (whole or exact) near full speed, in the
    segments' lateral tilt. Their measured cost and error: ``docs/performance.md``.
    """

    segment_length: float = setting(
        "number", "Segment length dx with PyBullet", 10.0, unit="m", bound="positive"
    )
    time_step: float = setting(
        "number", "Integrator step with PyBullet", 0.002, unit="s", bound="positive"
    )
    top_segment: str = setting("string", "Top segment with PyBullet", "exact", choices=TOP_SEGMENTS)


@dataclass(frozen=True)
class ExudynSettings(Section):
    """The Exudyn backend's step with the exact top segment, unless ``[lumped]`` sets
    ``time_step``; with whole top segments its step is ``lumped.time_step``'s default.

    5 ms, chosen by measurement: the exact top span must stay within 0.5 % of the
    converged Galerkin model at it on the paper presets and the CI cases
    (``benchmarks/bench_exact_step.py``), which whole segments do not at 5 ms; the
    measured cost and error: ``docs/performance.md``.
    """

    exact_time_step: float = setting(
        "number",
        "Integrator step with Exudyn and the exact top segment",
        0.005,
        unit="s",
        bound="positive",
    )


@dataclass(frozen=True)
class LumpedSettings(Section):
    """Settings of the lumped-mass multibody model (the ADAMS replacement)."""

    segment_length: float = setting(
        "number",
        "Length dx of one rigid segment; must divide motion.initial_length with whole top segments",
        1.0,
        unit="m",
        bound="positive",
    )
    time_step: float = setting(
        "number",
        "Integrator step; must divide output.dt (its error against a shorter step: "
        "docs/performance.md). Left out, the backend's own where it has one: "
        "lumped.exudyn.exact_time_step with the exact top segment, lumped.pybullet.time_step",
        0.002,
        unit="s",
        bound="positive",
    )
    backend: str = setting(
        "string",
        "Multibody engine",
        "exudyn",
        choices={b.name: b.label for b in BACKEND_INFO.values()},
    )
    prestrain: bool = setting(
        "boolean",
        "Pre-strain wound segments to the tension they carry when released, so a release "
        "changes no force (false: released unstrained, the ADAMS-style jolt); whole top "
        "segments only",
        True,
    )
    top_segment: str = setting(
        "string",
        "How the rope between the top hanging segment and the sheave is held",
        "whole",
        choices=TOP_SEGMENTS,
    )
    lateral_stiffness: float = setting(
        "number",
        "Shear rigidity kGA of the rope (bushing lateral stiffness kGA / dx; 3D backends). "
        "1.9e8 N is G / E = 0.385 of steel times the paper's EA; a hanging rope's lateral "
        "stiffness is its tension, so this only keeps the joints together",
        1.9e8,
        unit="N",
        bound="positive",
    )
    bending_stiffness: float = setting(
        "number",
        "Bending rigidity EI of the rope (bushing EI / dx per radian; 3D backends). 5e3 N m^2 "
        "is about 5 % of the solid section of a 56 mm rope of 12.6 kg/m, as once the wires "
        "slip; its bending length sqrt(EI / T) stays below 0.2 m at the paper's tensions",
        5.0e3,
        unit="N m^2",
        bound="non-negative",
    )
    exudyn: ExudynSettings = setting(
        "table", "Defaults of the Exudyn backend", table=ExudynSettings
    )
    pybullet: PybulletSettings = setting(
        "table", "Defaults of the PyBullet backend", table=PybulletSettings
    )

    #: the keys of ``[lumped]`` its file (or :meth:`Scenario.replace`) set, which a
    #: backend's own defaults leave alone
    given: frozenset[str] = dataclasses.field(default=frozenset(), compare=False, repr=False)

    def for_backend(self, backend: str) -> LumpedSettings:
        """These settings switched to ``backend``, at that backend's own dx, step and top
        segment where the file did not set them (:attr:`given`).

        The one place backend defaults are resolved: when a file is read, for
        ``--backend`` and for the compared run of a validation. The step the file left
        out follows the top segment then chosen: the backend's ``exact_time_step`` with
        the exact one where it declares it, else its ``time_step``, else the declared
        default of ``lumped.time_step``.
        """
        own = getattr(self, backend, None)
        defaults = {} if own is None else dataclasses.asdict(own)
        exact_step = defaults.pop("exact_time_step", None)
        keep = {k: v for k, v in defaults.items() if k not in self.given}
        if "time_step" not in self.given:
            top = keep.get("top_segment", self.top_segment)
            step = defaults.get("time_step", LumpedSettings().time_step)
            keep["time_step"] = exact_step if top == "exact" and exact_step else step
        return dataclasses.replace(self, backend=backend, **keep)


@dataclass(frozen=True)
class Output(Section):
    """Result sampling."""

    dt: float = setting(
        "number", "Sample interval of all results", 0.01, unit="s", bound="positive"
    )
    t_end: float | None = setting(
        "number",
        "End time; at least dt",
        None,
        unit="s",
        bound="positive",
        optional=True,
        placeholder="left out: the end of the motion",
    )
    field_points: int = setting(
        "integer",
        "Points along each rope at which u_i(x, t) is also returned (.npz output only)",
        0,
        bound="non-negative",
        placeholder="0: none",
    )

    def _check(self) -> None:
        if self.t_end is not None and self.t_end < self.dt:
            raise ScenarioError(
                self.key_of("t_end"), f"must be at least one sample interval dt = {self.dt:g} s"
            )


_UNCHECKED = "left out: not checked"


@dataclass(frozen=True)
class Criteria(Section):
    """Rope safety criteria, checked on every model's result (:mod:`hoist.core.criteria`).

    Statutory factors differ by country and rope length (and between winding and friction
    hoists): give your own; none is checked unless given. A violated criterion fails a
    validation case with its own reason, apart from the models' agreement.
    """

    min_safety_factor: float | None = setting(
        "number",
        "Smallest breaking load over the largest sheave tension, both statically (rope "
        "and conveyance hanging still) and with the dynamic response; needs "
        "rope.breaking_load",
        None,
        bound="positive",
        optional=True,
        placeholder=_UNCHECKED,
    )
    max_dynamic_factor: float | None = setting(
        "number",
        "Largest sheave tension over the static one at the same instant",
        None,
        bound="positive",
        optional=True,
        placeholder=_UNCHECKED,
    )
    min_tension: float | None = setting(
        "number",
        "Smallest rope tension at either end (lever or sheave): the margin against slack",
        None,
        unit="N",
        optional=True,
        placeholder=_UNCHECKED,
    )

    @property
    def limits(self) -> dict[str, float]:
        """The criteria given, by key."""
        names = ("min_safety_factor", "max_dynamic_factor", "min_tension")
        return {n: getattr(self, n) for n in names if getattr(self, n) is not None}


#: the comparisons of one validation a gate may name
COMPARED_PAIRS = {
    "models": "the compared Galerkin model against the lumped model",
    "paper-model": "the paper's formulation (sine basis, n = 10, its damping form) against "
    "the compared Galerkin model",
    "reference": "the compared Galerkin model against the reference of --reference (a "
    "foreign result, docs/mapping.md), which normalises",
    "reference-lumped": "the lumped model against the reference",
}
#: the foreign result of ``--reference`` (docs/mapping.md) as a side of the comparison:
#: its name in histories, exports (``reference.csv``) and ``--models``; never run
REFERENCE = "reference"
#: the sides ``--models`` can name
SIDES = (*MODEL_INFO, REFERENCE)
#: the pair each model forms with the reference
REFERENCE_PAIR_OF = {"galerkin": "reference", "lumped": "reference-lumped"}
REFERENCE_PAIRS = tuple(REFERENCE_PAIR_OF.values())


@dataclass(frozen=True)
class Validity(Section):
    """Limits of the models' assumptions, checked on every run.

    Both models assume taut, linearly elastic ropes and an excitation their time step
    resolves. A result past a limit is kept, with a sentence per finding in its
    ``meta["warnings"]``; an unresolved excitation is refused before the run.
    """

    max_strain: float = setting(
        "number",
        "Largest rope strain T / EA a run may reach (steel wire ropes leave their linear "
        "range at about 0.5-1 %)",
        0.01,
        bound="positive",
    )
    nyquist_fraction: float = setting(
        "number",
        "Largest excitation frequency as a fraction of the Nyquist frequency 1 / (2 h) of "
        "each model's time step h (0.1: at least 20 steps per period)",
        0.1,
        bound="positive",
        maximum=1.0,
    )
    max_acceleration: float = setting(
        "number",
        "Largest magnitude of the driven acceleration (mine hoists drive at 0.5-1.5 m/s^2; "
        "a drive log's spline past it usually shows noise the smoothing left in)",
        2.0,
        unit="m/s^2",
        bound="positive",
    )


@dataclass(frozen=True)
class Gate(Section):
    """One gated agreement metric: ``channel``'s ``metric`` must be <= ``max`` or >= ``min``.

    A ``max`` bound applies to the magnitude of the value (``russell_magnitude`` is
    signed, positive when the compared model is the larger), a ``min`` bound to the value
    itself (``correlation``). A value that is not a number never passes. Give exactly one
    of ``max`` and ``min``.
    """

    channel: str = setting("string", "Compared output channel", choices=CHANNEL_CHOICES)
    metric: str = setting(
        "string",
        "Agreement metric",
        choices={
            m.name: f"{m.meaning}" + ("" if m.unit == "-" else f", {m.unit}")
            for m in METRIC_INFO.values()
        },
    )
    pair: str = setting(
        "string",
        "Which comparison the gate applies to",
        "models",
        choices=COMPARED_PAIRS,
    )
    max: float | None = setting(
        "number",
        "Upper bound of the metric's magnitude",
        None,
        unit="as metric",
        optional=True,
    )
    min: float | None = setting(
        "number", "Lower bound of the metric", None, unit="as metric", optional=True
    )
    reason: str = setting(
        "string",
        "Why this tolerance (printed with the verdict)",
        "",
        nonempty="say why this tolerance",
    )
    index: int = 0  # position among the [[validate.gate]] tables, for messages

    def _check(self) -> None:
        if (self.max is None) == (self.min is None):
            raise ScenarioError(self.key_of("max"), "give exactly one of max or min")
        if self.max is not None and not self.max >= 0.0:
            raise ScenarioError(
                self.key_of("max"),
                f"{self.max:g} bounds the metric's magnitude, which is never below 0: "
                "no value could pass",
            )

    @property
    def tolerance(self) -> str:
        """The bound as text, e.g. "<= 0.03" or ">= 0.999"."""
        return f"<= {self.max:g}" if self.max is not None else f">= {self.min:g}"

    def passes(self, value: float) -> bool:
        """True when ``value`` satisfies the bound."""
        if self.max is not None:
            return bool(abs(value) <= self.max)
        return bool(value >= self.min)


@dataclass(frozen=True)
class ValidateSettings(Section):
    """How ``hoist validate`` compares the two models.

    The ``galerkin_*`` and ``lumped_*`` keys set the models as compared. Left out, the
    Galerkin model is compared converged (enriched basis, n = 10, material damping: what
    a chain of bushings represents), whatever ``[galerkin]`` says, and the lumped model
    with its ``[lumped]`` settings. ``[galerkin]`` keeps the paper's own settings for
    reproducing its figures; the paper's formulation is run beside the compared pair
    (``paper_model``).
    """

    reference: str = setting(
        "string",
        "Model taken as the reference by asymmetric metrics",
        "galerkin",
        choices={m.name: m.label for m in MODEL_INFO.values()},
    )
    lowpass_hz: float = setting(
        "number",
        "Cut-off of the zero-phase low-pass applied to ac, T1, T2, Ttop1, Ttop2 before comparison "
        "(removes the lumped release ripple)",
        3.0,
        unit="Hz",
        bound="positive",
    )
    t_start: float = setting(
        "number", "Start of the comparison window", 0.0, unit="s", bound="non-negative"
    )
    window_s: float = setting(
        "number",
        "Length of the sliding windows of the dominant-frequency metric",
        10.0,
        unit="s",
        bound="positive",
    )
    galerkin_modes: int = setting(
        "integer",
        "Galerkin trial functions per rope as compared",
        0,
        bound="non-negative",
        placeholder="0: 10, where the enriched basis is converged (to 1e-5 at 5)",
    )
    galerkin_basis: str = setting(
        "string",
        "Galerkin basis as compared",
        "",
        choices={"": "", **dict.fromkeys(BASES, "")},
        placeholder='"": "enriched", the converged basis',
    )
    galerkin_damping_model: str = setting(
        "string",
        "Galerkin damping model as compared",
        "",
        choices={"": "", **dict.fromkeys(DAMPING_MODELS, "")},
        placeholder='"": "material", the strain-rate damping a chain of bushings has',
    )
    lumped_segment_length: float = setting(
        "number",
        "Lumped segment length as compared",
        0.0,
        unit="m",
        bound="non-negative",
        placeholder="0: " + _KEEP.format("lumped"),
    )
    lumped_time_step: float = setting(
        "number",
        "Lumped time step as compared",
        0.0,
        unit="s",
        bound="non-negative",
        placeholder="0: " + _KEEP.format("lumped"),
    )
    paper_model: bool = setting(
        "boolean",
        "Run the paper's own formulation (sine basis, n = 10, its damping form) beside the "
        "compared pair, as a third curve with its distance to the compared Galerkin model",
        True,
    )
    convergence: bool = setting("boolean", "Run the convergence study with the report", True)
    convergence_paper_modes: tuple[int, ...] = setting(
        "integers",
        "Galerkin trial functions per rope of the study, paper basis",
        (5, 10, 20, 40),
        bound="positive",
    )
    convergence_enriched_modes: tuple[int, ...] = setting(
        "integers",
        "Galerkin trial functions per rope of the study, enriched basis",
        (5, 10),
        bound="positive",
    )
    convergence_segment_lengths: tuple[float, ...] = setting(
        "numbers",
        "Coarser lumped segment lengths of the study; each must fit the initial rope length",
        (),
        unit="m",
        bound="positive",
        placeholder="[]: none",
    )
    convergence_exact_segment_lengths: tuple[float, ...] = setting(
        "numbers",
        "Segment lengths of a second dx family of the study, with the exact top segment "
        "(tiles any start); when the compared chain has whole segments, its dx error is its "
        "distance to this family's Richardson limit, and whole-segment levels finer than "
        "the compared run are run only with convergence_thorough",
        (),
        unit="m",
        bound="positive",
        placeholder="[]: none",
    )
    convergence_thorough: bool = setting(
        "boolean",
        "Also run the whole-segment dx levels finer than the compared run when the "
        "exact-top-segment family gives the dx estimate (`hoist validate --thorough`)",
        False,
    )
    convergence_time_steps: tuple[float, ...] = setting(
        "numbers",
        "Coarser lumped time steps of the study; each must divide output.dt",
        (),
        unit="s",
        bound="positive",
        placeholder="[]: none",
    )
    convergence_slack: float = setting(
        "number",
        "How much a refinement may worsen the relative L2 error of u1 and u2 (absolute) "
        "before the study counts as not converging; models already at their limit differ "
        "only by noise",
        0.005,
        bound="non-negative",
    )
    require_vv20: bool = setting(
        "boolean",
        "Make the V&V 20 statement a gate: with [uncertainty], the check also fails when a "
        "comparison error exceeds twice its validation uncertainty (|E| > 2 u_val)",
        False,
    )
    expect_warnings: bool = setting(
        "boolean",
        "The case is expected to leave the models' validity (see [validity]); otherwise "
        "a run with validity warnings fails the check whatever its agreement",
        False,
    )
    gates: tuple[Gate, ...] = setting(
        "tables",
        "The tolerances; the check fails when any is exceeded",
        (),
        toml="gate",
        table=Gate,
        placeholder="none: the symmetric defaults of validate/suites/default-gates.toml",
    )


#: the sampling designs of ``uncertainty.method``
SAMPLING_METHODS = {
    "sobol": "scrambled Sobol points (scipy.stats.qmc): samples must be a power of 2",
    "lhs": "Latin hypercube (scipy.stats.qmc)",
    "random": "independent uniform random points",
    "saltelli": "Saltelli's scheme for Sobol indices (SALib): samples x (inputs + 2) runs; "
    "samples must be a power of 2",
}
#: the tables whose numbers are physical inputs a [[uncertainty.input]] may name; the
#: solver and comparison settings are numerical (their effect is the convergence study's)
UNCERTAIN_SECTIONS = ("", "rope", "conveyance", "lever", "motion")
#: samples x inputs beyond which a study is certainly a mistake (each sample is a run)
MAX_UNCERTAINTY_SAMPLES = 1_000_000


def _is_power_of_two(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


@dataclass(frozen=True)
class UncertainInput(Section):
    """One uncertain input: a dotted scenario key and its distribution.

    The nominal value is the scenario's own; ``std`` and ``relative_std`` are about it.
    For a per-rope key (``rope.axial_stiffness``) the distribution is taken about each
    rope's nominal value, with one draw for both ropes (``each = false``: a relative
    spread then scales both alike) or one draw each (``each = true``).
    """

    name: str = setting(
        "string",
        "Dotted scenario key of a physical input, as in --perturb (e.g. rope.axial_stiffness); "
        "a key of [rope], [conveyance], [lever], [motion] or gravity",
        nonempty="name a scenario key",
        toml="key",  # the field cannot be "key": that is every table's own dotted key
    )
    distribution: str = setting("string", "Distribution of the value", choices=DISTRIBUTIONS)
    relative_std: float | None = setting(
        "number",
        "Standard deviation as a fraction of the nominal value",
        None,
        bound="positive",
        optional=True,
    )
    std: float | None = setting(
        "number", "Standard deviation", None, unit="as key", bound="positive", optional=True
    )
    low: float | None = setting(
        "number", "Lower limit (uniform, triangular)", None, unit="as key", optional=True
    )
    high: float | None = setting(
        "number", "Upper limit (uniform, triangular)", None, unit="as key", optional=True
    )
    mode: float | None = setting(
        "number",
        "Most likely value (triangular with low and high)",
        None,
        unit="as key",
        optional=True,
        placeholder="left out: the nominal value",
    )
    each: bool = setting(
        "boolean",
        "For a per-rope key: one independent draw per rope (true) or one for both (false)",
        False,
    )
    truncate: bool = setting(
        "boolean",
        "Cut a normal distribution at the key's lower bound instead of refusing one that "
        "reaches it within 5 std (the summary then says it was truncated)",
        False,
    )
    index: int = 0  # position among the [[uncertainty.input]] tables, for messages

    def _check(self) -> None:
        spread = [n for n in ("relative_std", "std") if getattr(self, n) is not None]
        limits = [n for n in ("low", "high") if getattr(self, n) is not None]
        if len(spread) > 1:
            raise ScenarioError(self.key_of("std"), "give std or relative_std, not both")
        symmetric = self.distribution in ("normal", "lognormal")
        if symmetric and (limits or self.mode is not None):
            name = limits[0] if limits else "mode"
            raise ScenarioError(
                self.key_of(name),
                f"a {self.distribution} distribution takes std or relative_std, not {name}",
            )
        if not symmetric and spread and (limits or self.mode is not None):
            raise ScenarioError(
                self.key_of(limits[0] if limits else "mode"),
                f"give either {spread[0]} or low and high, not both",
            )
        if not spread and (symmetric or len(limits) < 2):
            wanted = "std or relative_std" + ("" if symmetric else ", or low and high")
            raise ScenarioError(self.key_of("std" if symmetric else "low"), f"missing: {wanted}")
        if self.mode is not None and self.distribution != "triangular":
            raise ScenarioError(self.key_of("mode"), "only a triangular distribution has a mode")
        if self.truncate and self.distribution != "normal":
            raise ScenarioError(
                self.key_of("truncate"), "only a normal distribution is truncated at a bound"
            )

    def distributions(self, scenario: Scenario) -> tuple[Distribution, ...]:
        """The distribution of each value this input sets (one, or one per rope).

        Raises
        ------
        ScenarioError
            For a key that is no physical input, or a distribution that can give a
            value the key refuses (unless truncated).
        """
        declared_setting, nominal = uncertain_key(self.key_of("key"), self.name, scenario)
        if self.each and not declared_setting.per_rope:
            raise ScenarioError(
                self.key_of("each"), f"'{self.name}' is one value, not one per rope"
            )
        nominals = nominal if declared_setting.per_rope else (nominal,)
        if declared_setting.per_rope and nominals[0] != nominals[1] and self.low is not None:
            raise ScenarioError(
                self.key_of("low"),
                f"the ropes' nominal values differ ({nominals[0]:g}, {nominals[1]:g}): give "
                "relative_std, so that each rope's spread is about its own value",
            )
        floor = {"positive": 0.0, "non-negative": 0.0}.get(declared_setting.bound)
        out = []
        for value in nominals:
            std = self.std if self.relative_std is None else self.relative_std * abs(value)
            try:
                dist = _distribution(
                    self.distribution,
                    value,
                    std=std,
                    low=self.low,
                    high=self.high,
                    mode=self.mode,
                    floor=floor if self.truncate else None,
                )
            except ValueError as exc:
                raise ScenarioError(self.key_of("distribution"), str(exc)) from None
            self._within(declared_setting, dist)
            out.append(dist)
        return tuple(out)

    def _within(self, declared_setting, dist: Distribution) -> None:
        lowest, highest = dist.support
        bound = declared_setting.bound
        # a truncated normal stays inside its bound by construction (open at the bound)
        refused = not dist.truncated and (
            (bound == "positive" and not lowest > 0.0) or (bound == "non-negative" and lowest < 0.0)
        )
        if refused:
            hint = "; set truncate = true to cut it there" if self.distribution == "normal" else ""
            raise ScenarioError(
                self.key_of("distribution"),
                f"can give {self.name} = {lowest:.4g}, but it must be {bound}{hint}",
            )
        if declared_setting.maximum is not None and highest > declared_setting.maximum:
            raise ScenarioError(
                self.key_of("distribution"),
                f"can give {self.name} = {highest:.4g}, above its maximum "
                f"{declared_setting.maximum:g}",
            )

    @property
    def dimensions(self) -> int:
        """Independent draws of this input (two for a per-rope key with ``each``)."""
        return 2 if self.each else 1


@dataclass(frozen=True)
class Uncertainty(Section):
    """Input uncertainty: what `hoist uncertainty` samples and `hoist validate` propagates.

    Each ``[[uncertainty.input]]`` is one dotted scenario key with its distribution
    about the scenario's value. The scenario is checked with every input at the ends
    of its distribution's range before anything runs.
    """

    samples: int = setting(
        "integer",
        "Base sample count (runs: this many; with saltelli this x (draws + 2))",
        256,
        bound="positive",
        maximum=MAX_UNCERTAINTY_SAMPLES,
    )
    method: str = setting("string", "Sampling design", "sobol", choices=SAMPLING_METHODS)
    seed: int = setting(
        "integer", "Seed: the same seed gives the same samples", 1, bound="non-negative"
    )
    inputs: tuple[UncertainInput, ...] = setting(
        "tables", "The uncertain inputs", (), toml="input", table=UncertainInput
    )

    def _check(self) -> None:
        if not self.inputs:
            raise ScenarioError(self.key_of("input"), "missing: give at least one input")
        if self.method in ("sobol", "saltelli") and not _is_power_of_two(self.samples):
            below = 1 << (self.samples.bit_length() - 1)
            raise ScenarioError(
                self.key_of("samples"),
                f"must be a power of 2 with method {self.method!r} (got {self.samples}: "
                f"{below} or {2 * below})",
            )
        seen = {}
        for item in self.inputs:
            if item.name in seen:
                raise ScenarioError(
                    item.key_of("key"), f"'{item.name}' is already input[{seen[item.name]}]"
                )
            seen[item.name] = item.index

    @property
    def names(self) -> tuple[str, ...]:
        """One name per independent draw: the key, or ``key[0]``, ``key[1]`` with ``each``."""
        out = []
        for item in self.inputs:
            out += [f"{item.name}[{i}]" for i in range(2)] if item.each else [item.name]
        return tuple(out)


def uncertain_key(where: str, dotted: str, scenario: Scenario):
    """The declaration and nominal value of the physical input ``dotted``.

    Raises
    ------
    ScenarioError
        Naming ``where``, when ``dotted`` is no number of :data:`UNCERTAIN_SECTIONS`.
    """
    keys = uncertain_keys()
    if dotted not in keys:
        import difflib

        hint = difflib.get_close_matches(dotted, sorted(keys), n=1)
        raise ScenarioError(
            where,
            f"'{dotted}' is not a physical input of the models"
            + (f" (did you mean '{hint[0]}'?)" if hint else "")
            + "; solver and comparison settings are numerical, their effect is u_num",
        )
    section, _, name = dotted.rpartition(".")
    table = getattr(scenario, section) if section else scenario
    return keys[dotted], getattr(table, name)


def uncertain_keys() -> dict[str, Any]:
    """Dotted key -> declaration of every number a [[uncertainty.input]] may name."""
    from hoist.core.schema import declared

    out = {}
    for section in UNCERTAIN_SECTIONS:
        cls = Scenario
        if section:
            cls = next(s.table for f, s in declared(Scenario) if f.name == section)
        for f, s in declared(cls):
            if s.kind == "number" or (s.kind == "numbers" and s.per_rope):
                out[f"{section}.{f.name}" if section else f.name] = s
    return out


@dataclass(frozen=True, kw_only=True)
class Scenario(Section):
    """Everything one run needs, flowing unchanged through every model and report."""

    name: str = setting("string", "Scenario name (report folder and titles)")
    description: str = setting("string", "One line about the case", "", write_default=False)
    gravity: float = setting(
        "number", "Gravitational acceleration", GRAVITY, unit="m/s^2", bound="positive"
    )
    rope: Rope = setting("table", "The hoisting ropes", table=Rope, required=True)
    conveyance: Conveyance = setting("table", "The conveyance", table=Conveyance, required=True)
    lever: Lever = setting("table", "The balance lever", table=Lever, required=True)
    motion: Motion = setting("table", "The prescribed travel", table=Motion, required=True)
    excitation: tuple[Excitation, Excitation] = setting(
        "tables", "Top pay-out of rope 1, then rope 2", table=Excitation, count=2
    )
    actuator: Actuator = setting("table", "Head-sheave displacement actuators", table=Actuator)
    galerkin: GalerkinSettings = setting("table", "Galerkin solver", table=GalerkinSettings)
    lumped: LumpedSettings = setting("table", "Lumped model", table=LumpedSettings)
    output: Output = setting("table", "Result sampling", table=Output)
    validate: ValidateSettings = setting("table", "Comparison", table=ValidateSettings)
    validity: Validity = setting("table", "Model validity limits", table=Validity)
    uncertainty: Uncertainty | None = setting(
        "table",
        "Input uncertainty",
        None,
        table=Uncertainty,
        optional=True,
        placeholder="left out: none",
    )
    criteria: Criteria = setting("table", "Rope safety criteria", table=Criteria)

    def _check(self) -> None:
        # a sheave turns with this scenario's travel (fresh copies: tables are shared
        # between the scenarios that replace() makes)
        travel = self.motion.profile
        object.__setattr__(
            self,
            "excitation",
            tuple(
                dataclasses.replace(e, travel=travel)
                if e.kind == "sheave" and e.travel is not travel
                else e
                for e in self.excitation
            ),
        )
        if self.criteria.min_safety_factor is not None and self.rope.breaking_load is None:
            raise ScenarioError(
                "criteria.min_safety_factor", "needs rope.breaking_load, the ropes' breaking load"
            )
        if self.t_end <= 0.0:
            raise ScenarioError(
                "output.t_end", "required when the motion has zero duration (travel = 0)"
            )
        samples = self.t_end / self.output.dt
        if samples < 1.0 - 1e-9:
            raise ScenarioError(
                "output.dt",
                f"{self.output.dt:g} s is longer than the run ({self.t_end:g} s); a result "
                "needs at least two samples",
            )
        if samples > MAX_SAMPLES:
            given = self.output.t_end is not None
            raise ScenarioError(
                "output.t_end" if given else "motion",
                f"the run lasts {self.t_end:.4g} s"
                + ("" if given else " (the duration of the motion)")
                + f": {samples:.3g} samples at output.dt = {self.output.dt:g} s, at most "
                f"{MAX_SAMPLES:.0e}",
            )
        for i, shortest in enumerate(self._shortest_lengths()):
            if shortest <= 0.0:
                raise ScenarioError(
                    f"excitation[{i}]",
                    f"rope {i + 1} length reaches {shortest:.4g} m; it must stay positive",
                )
        if self.uncertainty is not None:
            for item in self.uncertainty.inputs:
                item.distributions(self)

    def _shortest_lengths(self) -> tuple[float, ...]:
        """The shortest length of each rope over the run, m, on a 1 ms grid (2e6 points
        on very long runs).

        Remembered for the last motion, excitations and actuator (by identity: sections
        are frozen): every replace() checks the scenario again, at least twice on
        loading, and most leave these alone, while the grid costs more than the rest of
        loading a long run's scenario.
        """
        inputs = (self.t_end, self.motion, self.actuator, *self.excitation)
        last, lengths = _LAST_SHORTEST[0]
        if len(last) == len(inputs) and last[0] == inputs[0]:
            if all(a is b for a, b in zip(last[1:], inputs[1:], strict=True)):
                return lengths
        t = np.linspace(0.0, self.t_end, int(min(max(self.t_end / 0.001, 2), 2e6)) + 1)
        travel = self.motion.profile(t).position  # once for both ropes
        lengths = tuple(
            float((travel + self.head_excitation(i, t).position).min()) for i in range(2)
        )
        _LAST_SHORTEST[0] = (inputs, lengths)
        return lengths

    @property
    def t_end(self) -> float:
        """End of the run, s."""
        return self.output.t_end if self.output.t_end is not None else self.motion.duration

    @property
    def suspended_mass(self) -> float:
        """Conveyance plus lever mass carried by the two rope ends, kg."""
        return self.conveyance.mass + self.lever.mass

    def times(self) -> np.ndarray:
        """The output grid 0, dt, ..., t_end, s (the last sample not past t_end)."""
        n = int(np.floor(self.t_end / self.output.dt * (1.0 + 1e-9)))
        return np.arange(n + 1) * self.output.dt

    def actuator_kinematics(self, rope: int, t) -> Kinematics:
        """Head-sheave actuator displacement e'_i of rope ``rope`` (0 or 1) at times t."""
        return self.actuator.signal(rope, self.excitation)(t)

    def head_excitation(self, rope: int, t) -> Kinematics:
        """What the rope's head end sees, e_i + e'_i, at times t.

        Summed before the travel is added, so that ``cancel`` leaves exactly l(t).
        """
        return self.excitation[rope].signal(t) + self.actuator_kinematics(rope, t)

    def input_files(self) -> list[Path]:
        """The table files a run reads (the drive log, excitation and actuator tables)."""
        files = [self.motion.file] + [e.file for e in self.excitation] + [self.actuator.file]
        return [Path(f) for f in files if f is not None]

    def rope_kinematics(self, rope: int, t) -> Kinematics:
        """Length l_i = l + e_i + e'_i of rope ``rope`` (0 or 1) and its rates at times t."""
        return self.motion.profile(t) + self.head_excitation(rope, t)

    def replace(self, section: str | None = None, **changes) -> Scenario:
        """A copy with ``changes`` applied to ``section`` (or to the top level).

        Values are checked again, so an override gets the same errors as a file. Keys
        changed in ``[lumped]`` count as set (:attr:`LumpedSettings.given`), as a file's,
        and the keys never set are resolved again, so a step left to its default follows
        a top segment changed here (as a sweep over ``lumped.top_segment`` does).
        """
        if section is None:
            return dataclasses.replace(self, **changes)
        old = getattr(self, section)
        if isinstance(old, LumpedSettings):
            changes = {"given": old.given | changes.keys(), **changes}
            new = dataclasses.replace(old, **changes)
            return dataclasses.replace(self, lumped=new.for_backend(new.backend))
        return dataclasses.replace(self, **{section: dataclasses.replace(old, **changes)})

    def to_dict(self) -> dict[str, Any]:
        """The fully resolved scenario as plain TOML-ready data.

        ``output.t_end`` is left out when it follows the motion (TOML has no null):
        writing the resolved value broke the round trip and froze t_end when the motion
        of the re-loaded scenario was changed.
        """
        return to_plain(self)

    def to_toml(self) -> str:
        """The fully resolved scenario as TOML text that :func:`load_scenario` reads back."""
        import tomli_w

        return tomli_w.dumps(self.to_dict())


bind(Scenario)

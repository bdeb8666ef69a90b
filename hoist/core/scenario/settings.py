"""The models' settings: the Galerkin solver and the lumped model with its backends'
own defaults."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from hoist.core.models import BACKEND_INFO
from hoist.core.schema import Section, setting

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

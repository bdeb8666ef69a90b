"""The hoist itself: the ropes, the conveyance and the balance lever (the tension
auto-balance device), in SI units."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hoist.core.schema import Section, setting

GRAVITY = 9.81  # m/s^2, the value the paper's static tensions imply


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

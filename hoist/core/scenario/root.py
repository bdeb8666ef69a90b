"""The root of a scenario: :class:`Scenario`, the tables of one shaft run."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hoist.core.errors import ScenarioError
from hoist.core.motion import (
    Kinematics,
)
from hoist.core.scenario.checks import Criteria, Output, ValidateSettings, Validity
from hoist.core.scenario.drive import Actuator, Excitation, Motion
from hoist.core.scenario.settings import GalerkinSettings, LumpedSettings
from hoist.core.scenario.system import GRAVITY, Conveyance, Lever, Rope
from hoist.core.scenario.uncertainty import Uncertainty
from hoist.core.schema import Section, bind, setting, to_plain

#: output samples a scenario may ask for (16 columns of 1e7 samples take 1.3 GB)
MAX_SAMPLES = 10_000_000
#: (inputs, result) of the last :meth:`Scenario._shortest_lengths`, replaced as a whole
_LAST_SHORTEST: list[tuple] = [((), ())]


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
        if not samples <= MAX_SAMPLES:  # an extreme motion's duration may be inf or nan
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
        changed in ``[lumped]`` count as set (:attr:`LumpedSettings.given`), as a file's.
        Nothing else is resolved again: a step resolved for the top segment at reading is
        kept when a sweep or a script changes only the top segment (one key varied, the
        others held), and switching backends goes through
        :meth:`LumpedSettings.for_backend`.
        """
        if section is None:
            return dataclasses.replace(self, **changes)
        old = getattr(self, section)
        if isinstance(old, LumpedSettings):
            changes = {"given": old.given | changes.keys(), **changes}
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

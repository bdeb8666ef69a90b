"""Input uncertainty: the ``[uncertainty]`` table of a scenario and the physical inputs
it may name."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hoist.core.distributions import DISTRIBUTIONS, Distribution
from hoist.core.distributions import build as _distribution
from hoist.core.errors import ScenarioError
from hoist.core.schema import Section, setting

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
#: runs a study may have: each is a scenario, a row of samples.csv and a file of its
#: channels, and the bands hold every run's channels at once (10,000 runs of 2001 band
#: points take 1.3 GB), as a sweep's cases
MAX_UNCERTAINTY_RUNS = 10_000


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

    def distributions(self, scenario: Section) -> tuple[Distribution, ...]:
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
        "Base sample count (runs: this many; with saltelli this x (draws + 2), which the "
        "maximum bounds too)",
        256,
        bound="positive",
        maximum=MAX_UNCERTAINTY_RUNS,
        too_large="{value!r} runs; at most {maximum}",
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
        if self.runs > MAX_UNCERTAINTY_RUNS:  # saltelli's: samples alone are declared so
            raise ScenarioError(
                self.key_of("samples"),
                f"{self.samples} samples x ({len(self.names)} draws + 2) is {self.runs} runs "
                f"with method 'saltelli'; at most {MAX_UNCERTAINTY_RUNS}",
            )
        seen = {}
        for item in self.inputs:
            if item.name in seen:
                raise ScenarioError(
                    item.key_of("key"), f"'{item.name}' is already input[{seen[item.name]}]"
                )
            seen[item.name] = item.index

    @property
    def runs(self) -> int:
        """Runs of the design (known before it is drawn)."""
        return self.samples * (len(self.names) + 2 if self.method == "saltelli" else 1)

    @property
    def names(self) -> tuple[str, ...]:
        """One name per independent draw: the key, or ``key[0]``, ``key[1]`` with ``each``."""
        out = []
        for item in self.inputs:
            out += [f"{item.name}[{i}]" for i in range(2)] if item.each else [item.name]
        return tuple(out)


def uncertain_key(where: str, dotted: str, scenario: Section):
    """The declaration and nominal value of the physical input ``dotted``.

    Raises
    ------
    ScenarioError
        Naming ``where``, when ``dotted`` is no number of :data:`UNCERTAIN_SECTIONS`, or
        one that the run does not read: a key of another ``kind`` of its table (the
        ``initial_length`` of a drive log, which the log gives) or an optional key the
        scenario leaves out.
    """
    keys = uncertain_keys(type(scenario))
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
    declared_setting, nominal = keys[dotted], getattr(table, name)
    kind = getattr(table, "kind", None)
    # a value the run does not read would give samples that all run alike
    if not declared_setting.applies(kind):
        raise ScenarioError(
            where,
            f"'{dotted}' does not change this run: [{section}] kind = \"{kind}\" does not "
            f"read it (a key of kind {', '.join(f'{k!r}' for k in declared_setting.kinds)} "
            "only)",
        )
    if nominal is None:
        raise ScenarioError(
            where, f"'{dotted}' does not change this run: the scenario does not set it"
        )
    return declared_setting, nominal


def uncertain_keys(root: type[Section]) -> dict[str, Any]:
    """Dotted key -> declaration of every number a [[uncertainty.input]] may name in a
    file of the tree ``root`` (:class:`~hoist.core.scenario.Scenario`)."""
    from hoist.core.schema import declared

    out = {}
    for section in UNCERTAIN_SECTIONS:
        cls = root
        if section:
            cls = next(s.table for f, s in declared(root) if f.name == section)
        for f, s in declared(cls):
            if s.kind == "number" or (s.kind == "numbers" and s.per_rope):
                out[f"{section}.{f.name}" if section else f.name] = s
    return out

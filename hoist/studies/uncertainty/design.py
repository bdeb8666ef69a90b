"""The sampling design of a scenario's ``[uncertainty]``: unit points, values, scenarios.

Every method first draws points of the unit hypercube, one dimension per independent
draw (:attr:`~hoist.core.scenario.Uncertainty.names`), and maps each dimension
through its input's inverse CDF (:mod:`hoist.core.distributions`). The points depend on
the method, the sample count and the seed only, so a design is the same on every
machine and worker count, which is what lets ``--resume`` match finished samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hoist.core.errors import HoistError, ScenarioError
from hoist.core.scenario import Scenario, Uncertainty, uncertain_key


def unit_points(method: str, samples: int, dimensions: int, seed: int) -> np.ndarray:
    """Points of the unit hypercube, shape (runs, dimensions).

    Parameters
    ----------
    method : {"sobol", "lhs", "random", "saltelli"}
        See :data:`hoist.core.scenario.SAMPLING_METHODS`.
    samples : int
        Base sample count; ``"saltelli"`` gives ``samples * (dimensions + 2)`` runs
        (first-order and total indices, no second order).
    dimensions : int
        Independent draws.
    seed : int
        The same seed gives the same points.
    """
    rng = np.random.default_rng(seed)
    if method == "random":
        return rng.random((samples, dimensions))
    if method == "saltelli":
        try:
            from SALib.sample import sobol as saltelli
        except ImportError:
            raise HoistError(
                'uncertainty.method "saltelli" needs SALib: pip install "hoist-xval[uncertainty]"'
            ) from None
        problem = {"num_vars": dimensions, "bounds": [[0.0, 1.0]] * dimensions}
        return saltelli.sample(problem, samples, calc_second_order=False, seed=seed)
    from scipy.stats import qmc

    if method == "sobol":
        return qmc.Sobol(dimensions, scramble=True, seed=rng).random(samples)
    return qmc.LatinHypercube(dimensions, seed=rng).random(samples)


@dataclass(frozen=True)
class Design:
    """The samples of one scenario's input uncertainty.

    Attributes
    ----------
    nominal : Scenario
        The scenario without its ``[uncertainty]`` (what each sample perturbs).
    settings : Uncertainty
        The ``[uncertainty]`` table.
    unit : ndarray, shape (runs, draws)
        The unit points (columns in :attr:`Uncertainty.names` order).
    values : dict of str to ndarray
        Dotted key -> its values, shape (runs,) or (runs, 2) for a per-rope key.
    truncated : tuple of str
        Keys whose normal distribution is cut at the key's bound.
    """

    nominal: Scenario
    settings: Uncertainty
    unit: np.ndarray
    values: dict[str, np.ndarray]
    truncated: tuple[str, ...]

    @property
    def runs(self) -> int:
        return len(self.unit)

    @property
    def names(self) -> tuple[str, ...]:
        return self.settings.names

    def sample(self, index: int) -> dict[str, float | tuple[float, float]]:
        """Dotted key -> value of run ``index``."""
        out = {}
        for key, values in self.values.items():
            v = values[index]
            out[key] = tuple(float(x) for x in v) if np.ndim(v) else float(v)
        return out

    def scenario(self, index: int) -> Scenario:
        """The scenario of run ``index`` (its values checked like a file's)."""
        return applied(self.nominal, self.sample(index))


def applied(scenario: Scenario, values: dict) -> Scenario:
    """``scenario`` with dotted-key ``values`` of physical inputs set."""
    by_section: dict[str, dict] = {}
    for key, value in values.items():
        section, _, name = key.rpartition(".")
        by_section.setdefault(section, {})[name] = value
    for section, changes in by_section.items():
        scenario = scenario.replace(section or None, **changes)
    return scenario


def uncertainty_of(scenario: Scenario) -> Uncertainty:
    """The ``[uncertainty]`` table of ``scenario``.

    Raises
    ------
    ScenarioError
        When the scenario has none.
    """
    if scenario.uncertainty is None:
        raise ScenarioError("uncertainty", "missing: the scenario has no [uncertainty] table")
    return scenario.uncertainty


def make_design(scenario: Scenario, settings: Uncertainty | None = None) -> Design:
    """The design of ``settings`` (default: the scenario's own ``[uncertainty]``).

    Each input is also set, alone, to each end of its distribution's range, so that a
    value the scenario refuses there (a rope length that would reach zero, say) is
    reported by input before any run.

    Raises
    ------
    ScenarioError
        No ``[uncertainty]``, or an input that can make the scenario invalid.
    """
    settings = settings or uncertainty_of(scenario)
    nominal = scenario.replace(None, uncertainty=None)
    unit = unit_points(settings.method, settings.samples, len(settings.names), settings.seed)
    values, truncated, column = {}, [], 0
    for item in settings.inputs:
        dists = item.distributions(nominal)
        declared_setting, _ = uncertain_key(item.key_of("key"), item.name, nominal)
        if declared_setting.per_rope:
            columns = (column, column + 1) if item.each else (column, column)
            values[item.name] = np.column_stack(
                [d.values(unit[:, c]) for d, c in zip(dists, columns, strict=True)]
            )
        else:
            values[item.name] = dists[0].values(unit[:, column])
        column += item.dimensions
        if any(d.truncated for d in dists):
            truncated.append(item.name)
        for end in (0, 1):
            # the extreme values a sample can take (inside a truncated normal's bound)
            value = tuple(float(d.values(float(end))) for d in dists)
            value = value if declared_setting.per_rope else value[0]
            try:
                applied(nominal, {item.name: value})
            except ScenarioError as exc:
                raise ScenarioError(
                    item.key_of("distribution"),
                    f"at {item.name} = {np.round(value, 6).tolist()}, {exc.key}: {exc.reason}",
                ) from None
    return Design(nominal, settings, unit, values, tuple(truncated))


__all__ = ["Design", "applied", "make_design", "uncertainty_of", "unit_points"]

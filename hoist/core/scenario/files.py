"""Scenario files: TOML in (files and the shipped presets).

TOML out is :meth:`~hoist.core.scenario.Scenario.to_toml`; both directions follow the
declarations of :mod:`hoist.core.scenario` through :mod:`hoist.core.schema`.
"""

from __future__ import annotations

import dataclasses
import os
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from hoist.core import schema
from hoist.core.errors import ScenarioError
from hoist.core.scenario.root import Scenario
from hoist.core.scenario.uncertainty import Uncertainty
from hoist.core.schema import Section, setting


def scenario_from_dict(data: dict[str, Any], base: Path = Path(".")) -> Scenario:
    """Build a :class:`Scenario` from parsed TOML data.

    Parameters
    ----------
    data : dict
        The parsed TOML document.
    base : pathlib.Path
        Folder that relative table-file paths are resolved against.
    """
    return resolved(schema.read_section(Scenario, data, "", base), data)


def resolved(scenario: Scenario, data: dict[str, Any]) -> Scenario:
    """``scenario`` read from ``data`` with what follows from the keys the file set: a
    file that picks a backend runs at that backend's own dx and step, unless it sets
    them in ``[lumped]`` (see :meth:`~hoist.core.scenario.LumpedSettings.for_backend`)."""
    lumped = dataclasses.replace(scenario.lumped, given=frozenset(data.get("lumped", {})))
    return scenario.replace(None, lumped=lumped.for_backend(lumped.backend))


@dataclass(frozen=True, kw_only=True)
class UncertaintyFile(Section):
    """A file of one ``[uncertainty]`` table (``--uncertainty FILE``)."""

    uncertainty: Uncertainty = setting(
        "table", "The input uncertainty", table=Uncertainty, required=True
    )


def with_uncertainty(scenario: Scenario, path: str | Path) -> Scenario:
    """``scenario`` with the ``[uncertainty]`` table of the TOML file ``path`` (which
    holds that table only), in place of its own.

    Raises
    ------
    ScenarioError
        Naming the file, the key and the reason: a missing or unreadable file, another
        table in it, or a bad value.
    """
    found, _ = schema.read_toml(path, UncertaintyFile, "--uncertainty")
    try:
        # the inputs are checked against the scenario's values here
        return scenario.replace(None, uncertainty=found.uncertainty)
    except ScenarioError as exc:
        exc.file = Path(path)
        raise


def preset_names() -> list[str]:
    """Names of the scenarios shipped with the package."""
    folder = resources.files("hoist.core") / "presets"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


#: the files already said to shadow a preset in this process
_SHADOWED: set[Path] = set()


def load_scenario(spec: str | Path) -> Scenario:
    """Load a scenario from a TOML file path or a preset name.

    Raises
    ------
    ScenarioError
        If the file or preset does not exist, is not valid TOML, or any value is bad.
    """
    path = Path(spec)
    if path.is_file() and str(spec) in preset_names() and path.resolve() not in _SHADOWED:
        # a file named like a preset in the working folder wins, but not silently (once)
        _SHADOWED.add(path.resolve())
        print(
            f"hoist: note: scenario '{spec}' is the file {path.resolve()}, not the preset "
            "of that name (rename the file, or run from another folder, for the preset)",
            file=sys.stderr,
        )
    if not path.is_file() and str(spec) in preset_names():
        path = Path(str(resources.files("hoist.core") / "presets" / f"{spec}.toml"))
    elif not os.path.lexists(path):
        raise ScenarioError(
            "scenario",
            f"'{spec}' is neither a file nor a preset (presets: {', '.join(preset_names())})",
        )
    scenario, data = schema.read_toml(path, Scenario, "scenario")
    try:
        return resolved(scenario, data)
    except ScenarioError as exc:
        exc.file = path
        raise

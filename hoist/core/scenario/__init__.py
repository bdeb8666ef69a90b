"""The scenario: one frozen, typed description of a shaft run, in SI units.

The one door to everything scenario-related; its modules each hold one part of a
scenario file:

- :mod:`~hoist.core.scenario.system`: the hoist itself (``[rope]``, ``[conveyance]``,
  ``[lever]``);
- :mod:`~hoist.core.scenario.drive`: what drives it (``[motion]``, ``[[excitation]]``,
  ``[actuator]``);
- :mod:`~hoist.core.scenario.settings`: the models' settings (``[galerkin]``,
  ``[lumped]``);
- :mod:`~hoist.core.scenario.checks`: what a run is checked against (``[output]``,
  ``[criteria]``, ``[validity]``, ``[validate]`` with its gates);
- :mod:`~hoist.core.scenario.uncertainty`: the input uncertainty (``[uncertainty]``);
- :mod:`~hoist.core.scenario.root`: the :class:`Scenario` that holds them;
- :mod:`~hoist.core.scenario.files`: TOML files and the shipped presets.

Each table of a scenario file is a frozen dataclass, and each of its keys is declared
once with :func:`~hoist.core.schema.setting` (type, unit, default, bounds or choices,
meaning). The checks, the TOML reader and writer, the docstrings' ``Parameters``
sections and ``docs/scenario.md`` all follow from those declarations
(:mod:`hoist.core.schema`); checks that relate several keys are the ``_check`` methods.
Every value is checked when an object is built, so a solver never sees an impossible
input; a bad value raises :class:`~hoist.core.errors.ScenarioError` naming the key.
A scenario is read by :func:`load_scenario`.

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

from hoist.core.scenario.checks import (
    COMPARED_PAIRS,
    REFERENCE,
    REFERENCE_PAIR_OF,
    REFERENCE_PAIRS,
    SIDES,
    ComparedGalerkin,
    ComparedLumped,
    Criteria,
    Gate,
    Output,
    ValidateSettings,
    Validity,
)
from hoist.core.scenario.drive import ACTUATOR_LAWS, Actuator, Excitation, Motion
from hoist.core.scenario.files import (
    load_scenario,
    preset_names,
    scenario_from_dict,
    with_uncertainty,
)
from hoist.core.scenario.root import MAX_SAMPLES, Scenario
from hoist.core.scenario.settings import (
    BASES,
    DAMPING_MODELS,
    MAX_MODES,
    TOP_SEGMENTS,
    ExudynSettings,
    GalerkinSettings,
    LumpedSettings,
    PybulletSettings,
    whole_multiple,
)
from hoist.core.scenario.system import GRAVITY, Conveyance, Lever, Rope
from hoist.core.scenario.uncertainty import (
    MAX_UNCERTAINTY_RUNS,
    SAMPLING_METHODS,
    UNCERTAIN_SECTIONS,
    UncertainInput,
    Uncertainty,
    uncertain_key,
)

__all__ = [
    "ACTUATOR_LAWS",
    "BASES",
    "COMPARED_PAIRS",
    "DAMPING_MODELS",
    "GRAVITY",
    "MAX_MODES",
    "MAX_SAMPLES",
    "MAX_UNCERTAINTY_RUNS",
    "REFERENCE",
    "REFERENCE_PAIRS",
    "REFERENCE_PAIR_OF",
    "SAMPLING_METHODS",
    "SIDES",
    "TOP_SEGMENTS",
    "UNCERTAIN_SECTIONS",
    "Actuator",
    "ComparedGalerkin",
    "ComparedLumped",
    "Conveyance",
    "Criteria",
    "Excitation",
    "ExudynSettings",
    "GalerkinSettings",
    "Gate",
    "Lever",
    "LumpedSettings",
    "Motion",
    "Output",
    "PybulletSettings",
    "Rope",
    "Scenario",
    "UncertainInput",
    "Uncertainty",
    "ValidateSettings",
    "Validity",
    "load_scenario",
    "preset_names",
    "scenario_from_dict",
    "uncertain_key",
    "whole_multiple",
    "with_uncertainty",
]

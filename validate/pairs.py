"""What a validation compares: the sides (models, the reference) and the pairs they make.

The paper's own formulation, run beside the compared pair, is declared here too: its
name is a history, a pair and a gate's ``pair`` at once.
"""

from __future__ import annotations

from hoist.core.errors import ScenarioError
from hoist.core.models import MODELS
from hoist.core.results import TimeHistory
from hoist.core.scenario import REFERENCE, REFERENCE_PAIR_OF, SIDES, Scenario

#: the paper's own formulation, run beside the compared pair as a third curve
PAPER_FORMULATION = {"basis": "paper", "modes": 10, "damping_model": "paper"}
#: its name in histories, exports (``paper-model.csv``), gates and tables
PAPER_MODEL = "paper-model"
#: the model whose settings it changes
PAPER_VARIANT_OF = "galerkin"


def compared_models(scenario: Scenario) -> tuple[str, str]:
    """The two models of gate pair "models": ``[validate] reference`` first, then the
    first other model of :data:`hoist.core.models.MODEL_INFO`."""
    reference = scenario.validate.reference
    return reference, next(m for m in MODELS if m != reference)


def compared_sides(models, reference: TimeHistory | None) -> tuple[str, ...]:
    """The sides of a validation: ``models`` as given (checked), or every model and, with
    a reference, the reference; in the order of :data:`SIDES`.

    Raises
    ------
    ScenarioError
        Naming ``--models``: an unknown side, "reference" without a reference, a
        reference left out, or fewer than two sides.
    """
    if not models:
        return SIDES if reference is not None else MODELS
    for m in models:
        if m not in SIDES:
            raise ScenarioError("--models", f"unknown side {m!r}; choose from {', '.join(SIDES)}")
    if REFERENCE in models and reference is None:
        raise ScenarioError("--models", '"reference" needs --reference MAPPING_OR_RESULT')
    if reference is not None and REFERENCE not in models:
        raise ScenarioError("--models", '--reference is given: add "reference" to the sides')
    chosen = tuple(m for m in SIDES if m in models)
    if len(chosen) < 2:
        raise ScenarioError("--models", f"needs two sides to compare (got {', '.join(chosen)})")
    return chosen


def compared_pairs(sides: tuple[str, ...], paper_model: bool) -> tuple[str, ...]:
    """The comparisons (gate pairs) the sides make."""
    has = set(sides)
    found = ["models"] if set(MODELS) <= has else []
    found += [PAPER_MODEL] if paper_model and PAPER_VARIANT_OF in has else []
    if REFERENCE in has:
        found += [pair for model, pair in REFERENCE_PAIR_OF.items() if model in has]
    return tuple(found)

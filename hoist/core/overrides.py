"""Changes of a scenario: ``--perturb`` of the validation, the cases of a sweep, and the
model settings the validation compares (which the studies run too).

``MODEL:SECTION.KEY=VALUE`` assignments in TOML syntax, checked as in a scenario file.
"""

from __future__ import annotations

import math
import tomllib

from hoist.core.errors import ScenarioError
from hoist.core.models import MODELS
from hoist.core.scenario import Scenario, scenario_from_dict

#: the Galerkin settings compared where ``[validate.galerkin]`` names none: the enriched
#: basis is converged in n to 1e-5 at n = 5, and material damping is what a chain of
#: bushings has
CONVERGED_GALERKIN = {"basis": "enriched", "modes": 10, "damping_model": "material"}
#: the largest step of the compared Galerkin model, s: its time error must stay a tenth of
#: the budget's largest term (chosen by benchmarks/bench_galerkin_step.py; docs/theory)
CONVERGED_STEP = 0.002


def converged_step(output_dt: float) -> float:
    """The compared Galerkin model's step where ``[validate.galerkin]`` names none: the
    largest step of at most :data:`CONVERGED_STEP` that divides ``output_dt``, s."""
    return output_dt / math.ceil(output_dt / CONVERGED_STEP * (1.0 - 1e-9))


def compared_settings(
    scenario: Scenario, modes: int | None = None, backend: str | None = None
) -> Scenario:
    """``scenario`` with the model settings the validation compares.

    The Galerkin model converged (:data:`CONVERGED_GALERKIN`, at :func:`converged_step`)
    unless ``[validate.galerkin]`` says otherwise; the lumped model as ``[lumped]`` unless
    ``[validate.lumped]`` says otherwise (its ``backend`` at that backend's own
    defaults). ``modes`` and ``backend`` (from the command line) replace those in turn.
    Not checked against the rest of ``[validate]``
    (:func:`hoist.validate.settings.compared_scenario` does that); the studies, which
    compare nothing, run these settings by default too.
    """
    galerkin = {
        **CONVERGED_GALERKIN,
        "time_step": converged_step(scenario.output.dt),
        **scenario.validate.galerkin.changes(),
    }
    if modes is not None:
        # --modes 0 is refused by the declared bound of galerkin.modes, not read as unset
        galerkin["modes"] = modes
    lumped = scenario.validate.lumped.changes()
    backend = backend or lumped.pop("backend", None)
    base = scenario.lumped.for_backend(backend) if backend else scenario.lumped
    # the compared dx and step count as set, so that no later backend switch moves them
    lumped = {"segment_length": base.segment_length, "time_step": base.time_step, **lumped}
    return scenario.replace("galerkin", **galerkin).replace(lumped=base).replace("lumped", **lumped)


def perturbed(scenario: Scenario, assignments: list[str]) -> dict[str, Scenario]:
    """One scenario per model, with ``assignments`` applied to one of them only.

    Used to prove that the check catches a physical difference: the gate must fail when
    one model sees, say, a 10 % stiffer rope.

    Parameters
    ----------
    scenario : Scenario
        The scenario both models would run.
    assignments : list of str
        Each ``MODEL:SECTION.KEY=VALUE`` with MODEL a name of
        :data:`hoist.core.models.MODEL_INFO` and VALUE in TOML syntax, e.g.
        ``lumped:rope.axial_stiffness=[5.4e8, 5.4e8]``.

    Returns
    -------
    dict
        Model name -> scenario that model runs.

    Raises
    ------
    ScenarioError
        If an assignment is malformed or the changed value is invalid.
    """
    data = {m: scenario.to_dict() for m in MODELS}
    changed = set()
    for text in assignments:
        model, sep, rest = text.partition(":")
        dotted, eq, value = rest.partition("=")
        if not sep or not eq or model not in MODELS or not dotted:
            raise ScenarioError(
                "--perturb", f"'{text}' must look like lumped:rope.axial_stiffness=[5e8, 5e8]"
            )
        try:
            parsed = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            raise ScenarioError("--perturb", f"'{value}' is not a TOML value") from None
        *sections, key = dotted.strip().split(".")
        if sections[:1] == ["validate"] or (not sections and key in ("name", "description")):
            raise ScenarioError(
                "--perturb",
                f"'{dotted}' is a setting of the comparison, not of the {model} model: "
                "changed for one model it would have no effect",
            )
        if sections == ["output"] and key == "t_end":
            # left out of to_dict() when it follows the motion (TOML has no null)
            data[model]["output"].setdefault("t_end", scenario.t_end)
        table = data[model]
        for name in sections:
            table = table.get(name)
            if not isinstance(table, dict):
                raise ScenarioError("--perturb", f"'{dotted}': no table '{name}'")
        if key not in table:
            raise ScenarioError("--perturb", f"'{dotted}': unknown key '{key}'")
        table[key] = parsed
        changed.add(model)
    out = {}
    for m in MODELS:
        if m in changed:
            data[m]["name"] = f"{scenario.name} ({m} perturbed)"
            out[m] = scenario_from_dict(data[m])
        else:
            out[m] = scenario
    return out

"""The compared scenario: the model settings a validation compares, and its
``[validate]`` values checked against the rest of the scenario before any model runs."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from hoist.core.errors import ScenarioError
from hoist.core.overrides import compared_settings
from hoist.core.scenario import Scenario, whole_multiple
from hoist.validate.convergence import segment_tiles
from hoist.validate.pairs import PAPER_MODEL


def check_settings(scenario: Scenario) -> None:
    """Refuse ``[validate]`` values that do not fit the rest of ``scenario``.

    Checked before any model runs (a long run is not lost to a bad value), but not when
    a scenario is built: a plain model run with a shorter ``output.t_end`` or another
    ``output.dt`` than its ``[validate]`` section assumes is fine.

    Raises
    ------
    ScenarioError
        Naming the ``validate.*`` key: t_start not at least two output intervals before
        the end of the run, lowpass_hz not below the Nyquist frequency 0.5 / output.dt
        or below 1 / t_end,
        a convergence (or compared, validate.lumped.*) segment length that does not divide
        motion.initial_length, or such a time step that does not divide output.dt.
    """
    v, dt, t_end = scenario.validate, scenario.output.dt, scenario.t_end
    if v.t_start + 2.0 * dt > t_end * (1.0 + 1e-9):
        raise ScenarioError(
            "validate.t_start",
            f"{v.t_start:g} s must lie at least two output intervals (output.dt = {dt:g} s) "
            f"before the end of the run t_end = {t_end:g} s",
        )
    nyquist = 0.5 / dt
    if not v.lowpass_hz < nyquist:
        raise ScenarioError(
            "validate.lowpass_hz",
            f"{v.lowpass_hz:g} Hz must lie below the Nyquist frequency {nyquist:g} Hz "
            f"of the output samples (0.5 / output.dt)",
        )
    if v.lowpass_hz * t_end < 1.0:
        # slower than the run, the filter keeps its mean only (and far below, its
        # design is singular)
        raise ScenarioError(
            "validate.lowpass_hz",
            f"{v.lowpass_hz:g} Hz must be at least 1 / t_end = {1.0 / t_end:.3g} Hz: a "
            "cut-off slower than the run keeps only its mean",
        )
    # the compared lumped settings too: the lumped model refuses them only after the
    # Galerkin run, and under the lumped.* key even when [validate] set them; a
    # convergence segment length that does not tile is skipped by the study with a note
    compared = v.lumped.changes()
    dx_key, dx = "lumped.segment_length", scenario.lumped.segment_length
    if "segment_length" in compared:
        dx_key, dx = "validate.lumped.segment_length", compared["segment_length"]
    # the compared steps set by [validate.lumped] and [validate.galerkin] (a derived
    # step divides output.dt by construction)
    given = {"lumped": compared, "galerkin": v.galerkin.changes()}
    steps = [
        (f"validate.{model}.time_step", changes["time_step"])
        for model, changes in given.items()
        if "time_step" in changes
    ]
    steps += [("validate.convergence_time_steps", h) for h in v.convergence_time_steps]
    steps += [
        ("validate.convergence_galerkin_time_steps", h) for h in v.convergence_galerkin_time_steps
    ]
    if not segment_tiles(scenario, dx):
        raise ScenarioError(
            dx_key,
            f"{dx:g} m must divide the initial rope length motion.initial_length = "
            f"{scenario.motion.initial_length:g} m a whole number of times (or use "
            'lumped.top_segment = "exact"; a drive log seldom starts on a whole metre)',
        )
    for gate in v.gates:
        if gate.pair == PAPER_MODEL and not v.paper_model:
            raise ScenarioError(
                gate.key_of("pair"),
                f'"{PAPER_MODEL}" needs the paper\'s formulation run: validate.paper_model '
                "is false",
            )
    if v.require_vv20 and scenario.uncertainty is None:
        raise ScenarioError(
            "validate.require_vv20",
            "the V&V 20 statement needs the inputs' uncertainty: add an [uncertainty] table "
            "(or pass --uncertainty FILE)",
        )
    for key, h in steps:
        if whole_multiple(dt, h) is None:
            raise ScenarioError(
                key,
                f"{h:g} s must divide the output interval output.dt = {dt:g} s a whole "
                "number of times",
            )


@contextmanager
def named_as_compared(scenario: Scenario) -> Iterator[None]:
    """Name a :class:`~hoist.core.errors.ScenarioError` about a model setting that
    ``[validate.galerkin]`` or ``[validate.lumped]`` of ``scenario`` changed by that key
    (``validate.lumped.segment_length``, not the ``lumped.segment_length`` it replaced)."""
    try:
        yield
    except ScenarioError as exc:
        section, _, name = exc.key.partition(".")
        if section in ("galerkin", "lumped"):
            if name in getattr(scenario.validate, section).changes():
                exc.key = f"validate.{exc.key}"
        raise


def compared_scenario(
    scenario: Scenario, modes: int | None = None, backend: str | None = None
) -> Scenario:
    """``scenario`` with the model settings the check compares.

    The Galerkin model is compared converged
    (:data:`~hoist.core.overrides.CONVERGED_GALERKIN`: enriched basis, n = 10, material
    damping) unless ``[validate.galerkin]`` says otherwise, whatever ``[galerkin]`` holds
    (the paper's own settings, kept for reproducing its figures, are run beside it as
    :data:`~hoist.validate.pairs.PAPER_FORMULATION`). The lumped model keeps
    ``[lumped]`` unless ``[validate.lumped]`` says otherwise. ``modes`` and
    ``backend`` (from the command line) replace those in turn. The ``[validate]`` values
    are checked against the rest of the scenario (see :func:`check_settings`), so that a
    bad one is refused before any model runs.
    """
    compared = compared_settings(scenario, modes, backend)
    check_settings(compared)
    return compared

"""Whether a stored result may stand for a run: its record, its coverage, its data.

The record of a run and its differences from a scenario are
:mod:`hoist.core.provenance`; this module refuses the results that do not fit a
comparison, before any model runs.
"""

from __future__ import annotations

import numpy as np

from hoist.core.errors import HoistError
from hoist.core.models import MODEL_INFO
from hoist.core.provenance import (
    Difference,
    allowed,
    check_imported,
    data_sha256,
    differences,
    is_imported,
    recorded_run,
    shown,
)
from hoist.core.results import TimeHistory
from hoist.core.scenario import Scenario
from hoist.validate.pairs import PAPER_VARIANT_OF, compared_models


def _stored_what(model: str, source: str | None) -> str:
    return f"the stored {model} result" + (f" '{source}'" if source else "")


def check_stored(
    model: str,
    history: TimeHistory,
    scenario: Scenario,
    source: str | None = None,
    allow: tuple[str, ...] = (),
) -> list[Difference]:
    """Refuse a stored ``model`` result that does not stand for ``scenario``'s run.

    A result of this package must carry the record of its run (see
    :mod:`hoist.core.provenance`): its ``meta["model"]`` must be ``model`` and its
    recorded scenario must agree with ``scenario`` on every physical key, the excitation,
    the motion, the end time and the model's settings, except the keys (or sections)
    in ``allow``. An imported result is checked by its provenance instead. It must not
    be partial, must hold every channel the gates compare, and its samples must cover
    the comparison window from ``[validate] t_start`` to ``scenario.t_end`` to within
    one output interval.

    Returns
    -------
    list of Difference
        The differences ``allow`` accepted, for the report.

    Raises
    ------
    HoistError
        Naming ``source`` (the file) and the reason: for a difference the key, both
        values and the ``--allow-different`` that would accept it.
    """
    what = _stored_what(model, source)
    meta = history.meta
    stored_model = meta.get("model")
    if stored_model is not None and str(stored_model) != model:
        raise HoistError(f"{what}: it is a {stored_model} result (meta model = {stored_model!r})")
    accepted: list[Difference] = []
    if is_imported(meta):
        check_imported(meta, what)
    else:
        record = recorded_run(meta, what)
        found = differences(record, scenario, MODEL_INFO[model].section, model)
        refused = [d for d in found if not allowed(d.key, allow)]
        if refused:
            others = ", ".join(d.key for d in refused[1:])
            more = f" (it differs also at {others})" if others else ""
            raise HoistError(
                f"{what}: its run differs: {refused[0].key} = {shown(refused[0].stored)}, "
                f"this comparison has {shown(refused[0].compared)}{more}; "
                f"--allow-different {refused[0].key} accepts it deliberately"
            )
        accepted = [d for d in found if allowed(d.key, allow)]
    if history.partial:
        reason = meta.get("stop_reason", "stopped early")
        raise HoistError(f"{what}: the run is partial ({reason})")
    for gate in scenario.validate.gates:
        involved = compared_models(scenario) if gate.pair == "models" else (PAPER_VARIANT_OF,)
        if model in involved and gate.channel not in history.channels:
            raise HoistError(
                f"{what} has no column {gate.channel} ({gate.key_of('channel')} compares it)"
            )
    t = np.asarray(history.t, dtype=float)
    start, end, dt = scenario.validate.t_start, scenario.t_end, scenario.output.dt
    slack = dt * (1.0 + 1e-6)
    if t.size < 2 or t[0] > start + slack or t[-1] < end - slack:
        span = f"{t[0]:g} to {t[-1]:g} s" if t.size else "no samples"
        raise HoistError(
            f"{what}: covers {span}, but the comparison needs {start:g} to {end:g} s "
            f"(validate.t_start to the end of the run, within output.dt = {dt:g} s)"
        )
    return accepted


def refuse_same_data(results: dict[str, TimeHistory], sources: dict[str, str]) -> None:
    """Refuse two stored results holding the same data (one file under two names).

    Raises
    ------
    HoistError
        Naming both results and their common SHA-256.
    """
    seen: dict[str, str] = {}
    for model, history in results.items():
        digest = data_sha256(history)
        if digest in seen:
            first = seen[digest]
            raise HoistError(
                f"{_stored_what(model, sources.get(model))} holds the same data as "
                f"{_stored_what(first, sources.get(first))} (SHA-256 {digest[:16]}...): a "
                "result compared with itself always agrees"
            )
        seen[digest] = model

"""Whether a stored result may stand for a run: its record, its coverage, its data.

The record of a run and its differences from a scenario are
:mod:`hoist.core.provenance`; this module refuses the results that do not fit a
comparison, before any model runs, and two sides of a pair holding the same data.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection

import numpy as np

from hoist.core.channels import COMPARED_CHANNELS
from hoist.core.errors import HoistError
from hoist.core.models import MODEL_INFO
from hoist.core.provenance import (
    Difference,
    allowed,
    also_differs,
    check_imported,
    differences,
    is_imported,
    recorded_run,
    shown,
)
from hoist.core.results import TimeHistory
from hoist.core.scenario import SIDES, Scenario
from hoist.core.validity import check_excitation_resolved, validity_warnings
from hoist.validate.pairs import PAPER_VARIANT_OF, compared_models

#: two results whose shared samples agree to this fraction of each channel's largest
#: magnitude hold the same data: what the 10 significant digits of a CSV result keep
#: (the results of two models, or of one model at two settings, differ far more)
SAME_DATA_RTOL = 1e-9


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
    in ``allow``; its time step must resolve the excitation under ``scenario``'s
    ``[validity]``. An imported result is checked by its import record instead
    (:func:`~hoist.core.provenance.check_imported`). It must not be partial, must hold
    every channel the gates compare, and its samples must cover the comparison window
    from ``[validate] t_start`` to ``scenario.t_end`` to within one output interval.

    A model's result is judged by ``scenario``'s ``[validity]``, not by the limits its
    own run had: its ``meta["warnings"]`` are replaced by
    :func:`~hoist.core.validity.validity_warnings` under ``scenario``.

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
    if stored_model is None and meta:
        raise HoistError(f"{what}: its metadata names no model ('model')")
    if stored_model is not None and str(stored_model) != model:
        raise HoistError(f"{what}: it is a {stored_model} result (meta model = {stored_model!r})")
    accepted: list[Difference] = []
    if is_imported(meta):
        check_imported(meta, what, scenario)
    else:
        record = recorded_run(meta, what)
        section = MODEL_INFO[model].section
        found = differences(record, scenario, section, model)
        refused = [d for d in found if not allowed(d.key, allow)]
        if refused:
            more = also_differs(refused)
            raise HoistError(
                f"{what}: its run differs: {refused[0].key} = {shown(refused[0].stored)}, "
                f"this comparison has {shown(refused[0].compared)}{more}; "
                f"--allow-different {refused[0].key} accepts it deliberately"
            )
        accepted = [d for d in found if allowed(d.key, allow)]
        settings = record.get(section)
        step = settings.get("time_step") if isinstance(settings, dict) else None
        if isinstance(step, int | float):
            # what this comparison's [validity] refuses before its own runs
            check_excitation_resolved(scenario, float(step), f"{section}.time_step")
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
    if model in MODEL_INFO:
        # judged by this comparison's [validity] limits, not by those its own run had
        meta["warnings"] = validity_warnings(scenario, history)
    return accepted


def same_data(a: TimeHistory, b: TimeHistory) -> bool:
    """Whether ``a`` and ``b`` hold the same data: at every sample time they share (equal
    to :data:`SAME_DATA_RTOL` of the longest time), at least two, each compared channel
    both hold agrees to :data:`SAME_DATA_RTOL` of its largest magnitude, and one of them
    is not zero throughout."""
    common = [c for c in COMPARED_CHANNELS if c in a.channels and c in b.channels]
    if a.t.size < 2 or b.t.size < 2 or not common:
        return False
    tolerance = SAME_DATA_RTOL * max(np.abs(a.t).max(), np.abs(b.t).max(), 1.0)
    after = np.clip(np.searchsorted(b.t, a.t), 1, b.t.size - 1)
    nearest = np.where(np.abs(b.t[after - 1] - a.t) < np.abs(b.t[after] - a.t), after - 1, after)
    shared = np.abs(b.t[nearest] - a.t) <= tolerance
    if shared.sum() < 2:
        return False
    scales = []
    for channel in common:
        x, y = a[channel][shared], b[channel][nearest[shared]]
        scale = max(np.abs(x).max(), np.abs(y).max())
        if not np.all(np.abs(x - y) <= SAME_DATA_RTOL * scale):
            return False
        scales.append(scale)
    return max(scales) > 0.0


def refuse_same_data(
    histories: dict[str, TimeHistory], sources: dict[str, str], given: Collection[str]
) -> None:
    """Refuse two sides of a comparison holding the same data (:func:`same_data`): one
    file under two names, or a reference holding a model's own run.

    Parameters
    ----------
    histories : dict of str to TimeHistory
        The sides by name (of :data:`~hoist.core.scenario.SIDES`; others are skipped).
    sources : dict of str to str
        The file each given side was read from, for the message.
    given : collection of str
        The sides read from files: only pairs with one of them are checked (two runs of
        this package's models never coincide but under a test's stand-ins).

    Raises
    ------
    HoistError
        Naming both sides and saying they hold the same data.
    """

    def named(side: str) -> str:
        return _stored_what(side, sources.get(side)) if side in given else f"the {side} run"

    sides = [s for s in histories if s in SIDES]
    for first, second in itertools.combinations(sides, 2):
        if (first in given or second in given) and same_data(histories[first], histories[second]):
            raise HoistError(
                f"{named(second)} holds the same data as {named(first)}: a result "
                "compared with itself always agrees"
            )

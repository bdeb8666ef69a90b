"""A mapped foreign result as a :class:`~hoist.core.results.TimeHistory`.

The reader of the mapping's format returns the requested columns as written; this
module converts the units (pint, dimension checked against the channel), applies scale,
offset and baseline, checks the time (strictly increasing, no long gap), keeps the
samples in the scenario's 0 to t_end and records the provenance in ``meta``.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import numpy as np

from hoist.core.channels import COMPARED_CHANNEL_INFO, COMPARED_CHANNELS
from hoist.core.errors import MappingError
from hoist.core.provenance import RECORD, import_record, run_record
from hoist.core.results import TimeHistory, file_sha256
from hoist.reference.columns import Request
from hoist.reference.mapping import ChannelMap, Mapping, load_mapping
from hoist.reference.units import to_si

#: a step between two samples longer than this many median steps is a gap
MAX_GAP_STEPS = 10
#: how the reference meets the other side of a pair (the rule the models' results follow)
RESAMPLING = (
    "linear interpolation onto the pair's common grid (their overlap at the coarser median "
    "step), as for the models"
)


def _row_error(key: str, what: str, row: int, t: np.ndarray | None) -> MappingError:
    at = "" if t is None or not np.isfinite(t[row]) else f" (t = {t[row]:.10g} s)"
    return MappingError(key, f"{what} in data row {row + 1}{at}")


def _time(mapping: Mapping, values: np.ndarray, file_unit: str | None) -> np.ndarray:
    spec = mapping.reference.time
    key = "reference.time.unit" if spec.unit else "reference.time.column"
    t = to_si(values, spec.unit or file_unit or "s", "s", key, "the time") + spec.shift
    nan = np.flatnonzero(~np.isfinite(t))
    if nan.size:
        raise _row_error("reference.time.column", "NaN", int(nan[0]), None)
    bad = np.flatnonzero(~(np.diff(t) > 0))
    if bad.size:
        row = int(bad[0]) + 1
        raise MappingError(
            "reference.time.column",
            f"time must be strictly increasing: data row {row + 1} has t = {t[row]:.10g} s "
            f"after t = {t[row - 1]:.10g} s (a restarted run repeats times: keep one run)",
        )
    return t


def _window(t: np.ndarray, t_end: float | None) -> tuple[np.ndarray, list[str]]:
    """Indices of the samples in 0 to t_end, and a note on those dropped."""
    eps = 1e-9 * max(1.0, abs(t[-1]))
    end = np.inf if t_end is None else t_end + eps
    keep = np.flatnonzero((t >= -eps) & (t <= end))
    before, after = int(np.sum(t < -eps)), int(np.sum(t > end))
    span = "t >= 0" if t_end is None else f"the scenario's 0 to {t_end:g} s"
    if keep.size < 2:
        raise MappingError(
            "reference.time.shift",
            f"no overlap with {span}: the file holds {t[0]:.6g} to {t[-1]:.6g} s after the shift",
        )
    notes = []
    if before or after:
        notes.append(
            f"{before + after} samples outside {span} dropped ({before} before, {after} after)"
        )
    steps = np.diff(t[keep])
    median = float(np.median(steps))
    gap = int(np.argmax(steps))
    if steps[gap] > MAX_GAP_STEPS * median:
        raise MappingError(
            "reference.time.column",
            f"a gap of {steps[gap]:.6g} s after t = {t[keep][gap]:.10g} s (data row "
            f"{keep[gap] + 1}): more than {MAX_GAP_STEPS} output steps of {median:.6g} s",
        )
    return keep, notes


def _quasi_static(scenario, t: np.ndarray) -> dict[str, np.ndarray]:
    """Quasi-static depth of each rope end and of the conveyance, m (downward positive).

    The pay-out l_i(t) plus the static stretch of the hanging rope under its own weight
    and half the suspended weight: g (M l_i / 2 + rho l_i^2 / 2) / EA_i.
    """
    g, rho, m = scenario.gravity, scenario.rope.density, scenario.suspended_mass
    depth = {}
    for i, ea in enumerate(scenario.rope.axial_stiffness):
        length = scenario.rope_kinematics(i, t).position
        depth[f"u{i + 1}"] = length + g * (0.5 * m * length + 0.5 * rho * length**2) / ea
    depth["uc"] = 0.5 * (depth["u1"] + depth["u2"])
    return depth


def _finite(x: np.ndarray, key: str, step: str, keep: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``x`` if every value is finite, else the error naming ``key`` and the first row."""
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise _row_error(
            key, f"not finite after {step} (a float holds up to 1.8e308)", int(keep[bad[0]]), t
        )
    return x


def _channel(
    c: ChannelMap, column, keep: np.ndarray, t: np.ndarray, scenario
) -> tuple[np.ndarray, str]:
    key = f"reference.channel[{c.index}]"
    values = column.values[keep]
    nan = np.flatnonzero(~np.isfinite(values))
    if nan.size:
        raise _row_error(f"{key}.column", "NaN", int(keep[nan[0]]), t)
    info = COMPARED_CHANNEL_INFO[c.channel]
    unit = c.unit or column.unit or info.unit
    # an overflow is refused below by key, not printed as a RuntimeWarning
    with np.errstate(over="ignore", invalid="ignore"):
        x = to_si(values, unit, info.unit, f"{key}.unit", f"channel {c.channel}")
        x = _finite(x, f"{key}.unit", "the unit conversion", keep, t)
        x = _finite(x * c.scale, f"{key}.scale", "the scale", keep, t)
        x = _finite(x + c.offset, f"{key}.offset", "the offset", keep, t)
        if c.baseline == "initial":
            x = x - x[0]
        elif c.baseline == "quasi-static":
            if scenario is None:
                raise MappingError(
                    f"{key}.baseline",
                    '"quasi-static" needs the scenario (hoist.load_reference(mapping, '
                    "scenario), hoist import --scenario)",
                )
            rest = _quasi_static(scenario, t[keep])[c.channel]
            x = x - rest
            x = x - x[0]
        x = _finite(x, f"{key}.baseline", "the baseline", keep, t)
    return x, unit


def load_reference(mapping: Mapping | str | Path, scenario=None) -> TimeHistory:
    """Read the result a mapping describes, as a :class:`TimeHistory`.

    Parameters
    ----------
    mapping : Mapping, str or Path
        The mapping, or its TOML file.
    scenario : Scenario, optional
        The scenario compared against: samples outside its 0 to t_end are dropped, and
        a ``"quasi-static"`` baseline subtracts its prescribed motion. Without it only
        samples before t = 0 are dropped.

    Returns
    -------
    TimeHistory
        ``t`` (s) and the mapped channels only, in SI units; ``meta["model"]`` is
        ``"reference"``, with the label, the source file and its SHA-256, the format,
        the units read, the rows dropped and the uncertainty, and the record of the
        import in ``meta["provenance"]`` (:func:`hoist.core.provenance.import_record`:
        the source, the mapping as given and ``scenario``'s run record).

    Raises
    ------
    MappingError
        One line naming the mapping key, for any bad input.
    """
    if not isinstance(mapping, Mapping):
        mapping = load_mapping(mapping)
    try:
        return _load(mapping, scenario)
    except MappingError as exc:
        # name the mapping file, as the errors of its own keys do
        exc.file = exc.file or mapping.source
        raise


def _load(mapping: Mapping, scenario) -> TimeHistory:
    ref = mapping.reference
    fmt = ref.reader
    requests = [Request("reference.time.column", ref.time.column)] + [
        Request(f"reference.channel[{c.index}].column", c.column, c.column_index)
        for c in ref.channels
    ]
    columns = importlib.import_module(fmt.module).read(ref.file, requests)
    rows = columns[0].values.size
    for r, column in zip(requests, columns, strict=True):
        if column.values.size != rows:
            raise MappingError(
                r.key, f"'{r.column}' has {column.values.size} values; the time has {rows}"
            )
    t = _time(mapping, columns[0].values, columns[0].unit)
    keep, notes = _window(t, None if scenario is None else scenario.t_end)
    channels, units = {}, {"t": ref.time.unit or columns[0].unit or "s"}
    for c, column in zip(ref.channels, columns[1:], strict=True):
        channels[c.channel], units[c.channel] = _channel(c, column, keep, t, scenario)
    uncertainty = ref.uncertainties()
    if not any(uncertainty.values()):
        notes.append("no uncertainty given: the data are taken as exact")
    digest = file_sha256(ref.file)
    meta = {
        "model": "reference",
        "name": ref.name,
        "source": ref.file.name,
        "source_sha256": digest,
        # what hoist.core.provenance checks of an imported result
        "provenance": import_record(
            ref.file, digest, mapping.given, None if scenario is None else run_record(scenario)
        ),
        "format": fmt.name,
        "mapping_file": str(mapping.source.resolve()) if mapping.source else None,
        "units": units,
        "rows_read": rows,
        "rows_dropped": rows - int(keep.size),
        "uncertainty": uncertainty,
        "resampling": RESAMPLING,
        "notes": notes,
        "partial": False,
    }
    ordered = {name: channels[name] for name in COMPARED_CHANNELS if name in channels}
    return TimeHistory(t=t[keep], channels=ordered, meta=meta)


def as_reference(spec: TimeHistory | Mapping | str | Path, scenario=None) -> TimeHistory:
    """A reference from what a user gives: a TimeHistory, a mapping (its TOML file) or a
    stored result file (``hoist import`` output or any result the project reads).

    A result file of a model becomes a reference named after the file, its model kept as
    ``meta["source_model"]``; its import record is the file itself, for the scenario its
    run records (so it is refused against another scenario, as an import is).
    """
    if isinstance(spec, TimeHistory):
        return spec
    if isinstance(spec, Mapping) or Path(spec).suffix.lower() == ".toml":
        return load_reference(spec, scenario)
    path = Path(spec)
    history = TimeHistory.load(path)
    if history.meta.get("model") != "reference":
        source_model = history.meta.get("model")
        digest = file_sha256(path)
        history.meta.update(model="reference", name=path.stem, source=path.name)
        history.meta.update(
            source_sha256=digest,
            # a model's result stands for the scenario its run records
            provenance=import_record(path, digest, None, history.meta.get(RECORD)),
        )
        history.meta.setdefault("notes", [])
        if source_model is not None:
            history.meta["source_model"] = source_model
    return history

"""Who made a result: the record every model run stores, and the check of a stored result.

A model run stores the scenario it ran, fully resolved, in ``meta["run_scenario"]``
(see :func:`run_record`; a CSV/TSV result keeps it in its JSON sidecar, which names
the table by its SHA-256). A stored result stands in for a run only when that record
agrees with the scenario the run would get on every key the result depends on
(:func:`differences`): the physical sections, the excitation and the motion, the end
time and the model's own settings; an input file (a drive log, an excitation or actuator
table) by its content, its SHA-256 recorded beside its path (``file_sha256``), so an
edited file is not trusted by its unchanged name. Results brought in from other tools carry the
record of their import instead (``meta["provenance"]``, kind ``"import"``: the source
file read and its SHA-256, the mapping and the scenario it was made for) and are checked
by :func:`check_imported`. That the data are those the record was written with is
checked when a result file is read (:meth:`hoist.core.results.TimeHistory.load`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hoist.core.errors import HoistError
from hoist.core.models import MODEL_INFO
from hoist.core.results import file_sha256

if TYPE_CHECKING:
    from hoist.core.scenario import Scenario

#: the key of a result's metadata holding the scenario its run was given
RECORD = "run_scenario"
#: the scenario keys (dotted prefixes) no model's result depends on: names, the
#: comparison, validity limits and criteria (read off a result afterwards) and the
#: sampling (``output.t_end`` excepted; coverage is checked on the samples). Every other
#: key is compared, so that a section added later is never trusted unseen
NOT_COMPARED = ("name", "description", "output", "validate", "validity", "criteria")
#: the provenance kind of a result imported from another tool (``hoist import``)
IMPORTED = "import"
#: what the record of an import holds beside its kind: the source file's name, absolute
#: path and SHA-256, the mapping as given (None: a result file taken as it is) and the
#: run record of the scenario it was made for (None: made for none)
IMPORT_RECORD = ("source", "source_file", "source_sha256", "mapping", "scenario")


def run_record(scenario: Scenario) -> dict[str, Any]:
    """The record a run stores: ``scenario.to_dict()`` with ``output.t_end`` resolved and
    a ``file_sha256`` beside every input file's ``file`` key (not in
    :data:`NOT_COMPARED` sections, which no result depends on)."""
    data = scenario.to_dict()
    data.setdefault("output", {})["t_end"] = scenario.t_end
    for section, value in data.items():
        if section not in NOT_COMPARED:
            _digest_files(value)
    return data


def _digest_files(value: Any) -> None:
    """Add ``file_sha256`` beside each ``file`` key in ``value`` (tables and their lists)."""
    if isinstance(value, list):
        for item in value:
            _digest_files(item)
    elif isinstance(value, dict):
        for item in value.values():
            _digest_files(item)
        if isinstance(value.get("file"), str):
            value["file_sha256"] = file_sha256(Path(value["file"]))


def flat(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested scenario data as dotted keys, ``excitation[0].amplitude`` for tables."""
    out: dict[str, Any] = {}
    for name, value in data.items():
        key = f"{prefix}{name}"
        if isinstance(value, dict):
            out.update(flat(value, f"{key}."))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for i, item in enumerate(value):
                out.update(flat(item, f"{key}[{i}]."))
        else:
            out[key] = value
    return out


def _under(key: str, prefix: str) -> bool:
    return key == prefix or key.startswith((f"{prefix}.", f"{prefix}["))


def _same(key: str, stored: Any, wanted: Any) -> bool:
    if key.endswith(".file") and stored is not None and wanted is not None:
        return Path(stored).resolve() == Path(wanted).resolve()
    if isinstance(stored, list | tuple) and isinstance(wanted, list | tuple):
        return len(stored) == len(wanted) and all(
            _same(key, a, b) for a, b in zip(stored, wanted, strict=True)
        )
    if isinstance(stored, bool) or isinstance(wanted, bool):
        return stored is wanted
    if isinstance(stored, int | float) and isinstance(wanted, int | float):
        # the JSON round trip of a float is exact; the slack only forgives a value
        # written by hand or by another tool with fewer digits
        return math.isclose(stored, wanted, rel_tol=1e-12, abs_tol=0.0)
    return stored == wanted


@dataclass(frozen=True)
class Difference:
    """One key on which a stored result's run differs from the run it stands in for."""

    model: str
    key: str
    stored: Any
    compared: Any

    def __str__(self) -> str:
        return (
            f"{self.model} result: {self.key} = {shown(self.stored)} in the stored run, "
            f"{shown(self.compared)} in this comparison"
        )


def shown(value: Any) -> str:
    """A recorded value for a message; a key one side lacks is \"(not set)\"."""
    return "(not set)" if value is None else repr(value)


def differences(record: dict[str, Any], scenario: Scenario, section: str | None, model: str):
    """Where the run of ``record`` differs from ``scenario`` on the keys a ``model``
    result (its settings in ``section``) depends on, as :class:`Difference` items: all
    but :data:`NOT_COMPARED` and the other models' sections.

    ``section`` None is an import's scenario: every model's section is skipped, and
    ``output.t_end`` too (what an import covers is checked on its samples).
    """
    have, want = flat(record), flat(run_record(scenario))
    others = tuple(m.section for m in MODEL_INFO.values() if m.section != section)
    skipped = (*NOT_COMPARED, *others)
    keys = sorted(
        k
        for k in have.keys() | want.keys()
        if (k == "output.t_end" and section is not None) or not any(_under(k, p) for p in skipped)
    )
    return [
        Difference(model, k, have.get(k), want.get(k))
        for k in keys
        if not _same(k, have.get(k), want.get(k))
    ]


def is_imported(meta: dict[str, Any]) -> bool:
    """True for a result imported from another tool (its provenance says so)."""
    provenance = meta.get("provenance")
    return isinstance(provenance, dict) and provenance.get("kind") == IMPORTED


def import_record(
    source: Path, digest: str, mapping: dict[str, Any] | None, scenario: dict[str, Any] | None
) -> dict[str, Any]:
    """The record of an import (``meta["provenance"]``; see :data:`IMPORT_RECORD`).

    Parameters
    ----------
    source : Path
        The file read.
    digest : str
        Its SHA-256, as read.
    mapping : dict or None
        The mapping as given; None for a result file taken as it is.
    scenario : dict or None
        The :func:`run_record` of the scenario the data were made for: the one an import
        was given (its window, a quasi-static baseline), or a model result's own.
    """
    return {
        "kind": IMPORTED,
        "source": source.name,
        "source_file": str(source.resolve()),
        "source_sha256": digest,
        "mapping": mapping,
        "scenario": scenario,
    }


def also_differs(found: list[Difference]) -> str:
    """The keys after the first of ``found``, for a message naming the first:
    " (it differs also at k2, k3)", or "" when there are none."""
    others = ", ".join(d.key for d in found[1:])
    return f" (it differs also at {others})" if others else ""


def check_imported(meta: dict[str, Any], what: str, scenario: Scenario) -> None:
    """An imported result's own rule: it carries its whole import record
    (:data:`IMPORT_RECORD`) and stands for that import only.

    The source, where it still is, must be the file the import read (its SHA-256), and
    an import made for a scenario must have been made for ``scenario``: it agrees on
    every key but :data:`NOT_COMPARED`, the models' settings and ``output.t_end``.

    Raises
    ------
    HoistError
        Naming ``what`` (the result and its file) and the entry missing, the source
        changed, or the first key of another scenario with both values.
    """
    provenance = meta["provenance"]
    for entry in IMPORT_RECORD:
        empty = entry in ("source", "source_file", "source_sha256") and not provenance.get(entry)
        if entry not in provenance or empty:
            raise HoistError(
                f"{what}: its import record has no '{entry}' (written by an older hoist or "
                "by hand); import it again with 'hoist import'"
            )
    for entry, kind in (("mapping", dict), ("scenario", dict)):
        if not isinstance(provenance[entry], kind | None):
            raise HoistError(f"{what}: its import record's '{entry}' is not a table")
    source = Path(provenance["source_file"])
    if source.is_file() and file_sha256(source) != provenance["source_sha256"]:
        raise HoistError(
            f"{what}: its source '{source}' changed after the import (its SHA-256 is not "
            "the one recorded); import it again with 'hoist import'"
        )
    if provenance["scenario"] is None:
        return
    found = differences(provenance["scenario"], scenario, None, "import")
    if found:
        more = also_differs(found)
        raise HoistError(
            f"{what}: it was imported for another scenario: {found[0].key} = "
            f"{shown(found[0].stored)} in the import's, {shown(found[0].compared)} in this "
            f"comparison{more}; import it again with this comparison's scenario "
            "('hoist import --scenario')"
        )


def recorded_run(meta: dict[str, Any], what: str) -> dict[str, Any]:
    """The scenario record of a stored result made by a model run of this package.

    Raises
    ------
    HoistError
        If there is no metadata at all (a CSV/TSV without its sidecar ``FILE.json``) or
        the metadata records no run.
    """
    if not meta:
        raise HoistError(
            f"{what}: has no metadata (the JSON file beside a CSV/TSV result); a stored "
            "result must show the run that made it: write it with 'hoist run', or bring "
            "another tool's results in with 'hoist import'"
        )
    record = meta.get(RECORD)
    if not isinstance(record, dict):
        raise HoistError(
            f"{what}: its metadata records no scenario ('{RECORD}'; written by an older "
            "hoist or by hand); run it again with 'hoist run'"
        )
    return record


def allowed(key: str, allow: tuple[str, ...] | list[str]) -> bool:
    """True when ``--allow-different`` names ``key`` or a section holding it."""
    return any(_under(key, a) for a in allow)

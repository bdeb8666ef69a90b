"""What makes two sweeps the same: the identity a resumed ``sweep.csv`` must share.

A row of ``sweep.csv`` is a result of its case's values *and* of everything the spec
holds fixed: the model, the base scenario (every key, and the contents of the tables it
reads), ``[fixed]`` and the swept keys. Those make up the spec's identity, hashed into
the table's first line (``# spec sha256=...``) and stored whole in ``sweep.csv.json``, so
that ``--resume`` with another spec is refused naming what changed. The swept values are
not part of it: a resume may add grid values (their cases run, the others are kept), and
each case's id comes from its values (:func:`case_id`), not its position.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from hoist.core.provenance import file_sha256
from hoist.core.schema import to_plain

#: how the first line of ``sweep.csv`` starts; the hash follows it
HEADER_PREFIX = "# spec sha256="


def _flat(data: Any, key: str, out: dict[str, str]) -> None:
    if isinstance(data, dict):
        for name, value in data.items():
            _flat(value, f"{key}.{name}" if key else name, out)
    elif isinstance(data, list) and data and all(isinstance(v, dict) for v in data):
        for i, value in enumerate(data):
            _flat(value, f"{key}[{i}]", out)
    else:
        out[key] = json.dumps(data, sort_keys=True, default=str)


def _file_hash(path: Path) -> str:
    try:
        return file_sha256(Path(path))
    except OSError as exc:
        return f"unreadable ({exc.strerror})"


def scenario_identity(scenario, model: str) -> dict[str, str]:
    """What a run of ``scenario`` by ``model`` depends on: dotted key -> JSON text of its
    value, for the model, every scenario key and each table file's SHA-256 (the identity
    of an uncertainty study's ``samples.csv``; a sweep adds its own keys)."""
    identity = {"model": json.dumps(model)}
    plain: dict[str, str] = {}
    _flat(to_plain(scenario), "", plain)
    identity.update({f"scenario.{k}": v for k, v in plain.items()})
    for path in scenario.input_files():
        identity[f"file {path}"] = json.dumps(_file_hash(path))
    return identity


def spec_identity(spec) -> dict[str, str]:
    """The identity of ``spec`` (a :class:`~hoist.studies.sweep.spec.SweepSpec`):
    :func:`scenario_identity` of its base scenario, ``[fixed]`` and the swept keys."""
    identity = scenario_identity(spec.base, spec.model)
    identity["swept"] = json.dumps(list(spec.swept_keys))
    identity.update(
        {f"fixed.{k}": json.dumps(v, sort_keys=True, default=str) for k, v in spec.fixed.items()}
    )
    return identity


def identity_hash(identity: dict[str, str]) -> str:
    """SHA-256 of ``identity`` (key order does not matter)."""
    return hashlib.sha256(json.dumps(identity, sort_keys=True).encode()).hexdigest()


def changes(before: dict[str, str], now: dict[str, str], limit: int = 3) -> str:
    """What differs between two identities, as ``key: old -> new`` phrases."""
    keys = sorted(set(before) | set(now))
    found = [
        f"{k}: {before.get(k, '(none)')} -> {now.get(k, '(none)')}"
        for k in keys
        if before.get(k) != now.get(k)
    ]
    more = f" and {len(found) - limit} more" if len(found) > limit else ""
    return "; ".join(found[:limit]) + more


def case_id(cells: tuple[str, ...]) -> str:
    """A case's id from its swept values as ``sweep.csv`` writes them: the same values
    give the same id in every spec and order, other values another id."""
    return hashlib.sha256(json.dumps(list(cells)).encode()).hexdigest()[:10]

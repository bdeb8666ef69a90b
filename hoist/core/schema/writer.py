"""A table as plain TOML-ready data, which the reader reads back (:func:`to_plain`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hoist.core.schema.declare import declared, toml_key
from hoist.core.schema.section import Section


def to_plain(obj: Section) -> dict[str, Any]:
    """A :class:`Section` as plain TOML-ready data that :func:`read_section` reads back.

    ``None`` values are left out (TOML has no null; an optional key left out reads back
    as ``None``), as are keys of another ``kind``.
    """
    out: dict[str, Any] = {}
    kind = getattr(obj, "kind", None)
    for f, s in declared(type(obj)):
        value = getattr(obj, f.name)
        if not s.applies(kind) or value is None:
            continue
        if not s.write_default and value == f.default:
            continue
        if s.kind == "table":
            value = to_plain(value)
        elif s.kind == "tables":
            value = [to_plain(v) for v in value]
        elif isinstance(value, tuple):
            value = value[0] if kind in s.scalar_kinds and len(value) == 1 else list(value)
        elif isinstance(value, Path):
            value = str(value)
        out[toml_key(f, s)] = value
    return out

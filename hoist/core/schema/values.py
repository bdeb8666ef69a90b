"""The value checks of a declared key (type, bounds, choices), each failure a
:class:`~hoist.core.errors.ScenarioError` naming the key."""

from __future__ import annotations

import numbers
from pathlib import Path

import numpy as np

from hoist.core.errors import ScenarioError
from hoist.core.schema.declare import _NUMBER_WORDS, Setting
from hoist.core.schema.filetypes import not_regular


def _is_number(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, numbers.Real)


def _checked(s: Setting, key: str, value):
    """``value`` normalised to the declared kind, or a ScenarioError naming ``key``."""
    if value is None:
        if s.optional:
            return None
        raise ScenarioError(key, "missing")
    value = _typed(s, key, value)
    if s.kind in ("number", "integer"):
        _bounded(s, key, value)
    elif s.kind == "numbers":
        if s.per_rope and len(value) != 2:
            raise ScenarioError(key, "needs two values, one per rope")
        for i, item in enumerate(value):
            _bounded(s, f"{key}[{i}]" if s.per_rope else key, item)
    elif s.kind == "integers":
        lowest = {"positive": 1, "non-negative": 0}.get(s.bound)
        if any(not isinstance(n, int) or (lowest is not None and n < lowest) for n in value):
            raise ScenarioError(key, f"must be {s.bound} integers (got {value!r})")
    elif s.kind == "strings":
        bad = [v for v in value if s.choices and v not in s.choices]
        if bad:
            raise ScenarioError(key, f"each must be one of {', '.join(s.choices)} (got {bad[0]!r})")
        if s.nonempty and not value:
            raise ScenarioError(key, f"missing: {s.nonempty}")
    elif s.kind == "string":
        if s.choices and value not in s.choices:
            raise ScenarioError(key, f"must be one of {', '.join(s.choices)} (got {value!r})")
        if s.nonempty and not value:
            raise ScenarioError(key, f"missing: {s.nonempty}")
    if s.check is not None:
        s.check(key, value)
    # resolved after the checks, so that their messages show the path as given
    return value.resolve() if s.kind == "path" else value


def _typed(s: Setting, key: str, value):
    """The type check of one kind; returns the normalised value."""
    kind = s.kind
    if kind == "number":
        if not _is_number(value):
            raise ScenarioError(key, f"must be a number (got {value!r})")
        if not np.isfinite(value):
            raise ScenarioError(key, f"must be finite (got {value!r})")
        return float(value)
    if kind == "integer":
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise ScenarioError(key, f"must be an integer (got {value!r})")
        return int(value)
    if kind == "string":
        if not isinstance(value, str):
            raise ScenarioError(key, f"must be a string (got {value!r})")
        return value
    if kind == "boolean":
        if not isinstance(value, bool):
            raise ScenarioError(key, f"must be true or false (got {value!r})")
        return value
    if kind in ("numbers", "integers"):
        items = value if isinstance(value, list | tuple) else [value]
        if not all(_is_number(v) and np.isfinite(v) for v in items):
            raise ScenarioError(key, f"must be a number or list of numbers (got {value!r})")
        if kind == "numbers":
            return tuple(float(v) for v in items)
        # TOML integers may arrive as 10.0: accepted; 10.5 is refused by the bound check
        return tuple(int(v) if v == int(v) else v for v in items)
    if kind == "strings":
        if not isinstance(value, list | tuple) or not all(isinstance(v, str) for v in value):
            raise ScenarioError(key, f"must be a list of strings (got {value!r})")
        return tuple(value)
    if kind == "assignments":
        if not isinstance(value, dict):
            raise ScenarioError(key, f"must be a table (got {type(value).__name__})")
        return dict(value)
    if kind == "path":
        if not isinstance(value, str | Path):
            raise ScenarioError(key, f"must be a string (got {value!r})")
        path = Path(value)
        if not path.is_file():
            raise ScenarioError(key, not_regular(path))
        return path
    if kind == "table":
        if not isinstance(value, s.table):
            raise ScenarioError(key, f"must be a table (got {type(value).__name__})")
        return value
    # tables
    items = tuple(value)
    if not all(isinstance(v, s.table) for v in items):
        raise ScenarioError(key, f"must be a list of [[{key}]] tables")
    if s.count is not None and len(items) != s.count:
        raise ScenarioError(key, f"needs exactly {_NUMBER_WORDS[s.count]} [[{key}]] tables")
    return items


def _bounded(s: Setting, key: str, value: float) -> None:
    integer = s.kind == "integer"
    if s.bound == "positive" and not value > 0:
        what = "a positive integer" if integer else "positive"
        raise ScenarioError(key, f"must be {what} (got {value!r})")
    if s.bound == "non-negative" and not value >= 0:
        reason = "must be a non-negative integer" if integer else "must not be negative"
        raise ScenarioError(key, f"{reason} (got {value!r})")
    if s.maximum is not None and value > s.maximum:
        raise ScenarioError(key, s.too_large.format(maximum=s.maximum, value=value))

"""The declaration of one key: :class:`Setting`, the field maker :func:`setting`, and the
declared fields of a table (:func:`declared`, :func:`toml_key`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

#: the value kinds a setting can take, as named in the reference page
KINDS = {
    "number": "number",
    "integer": "integer",
    "string": "string",
    "boolean": "boolean",
    "numbers": "number or list",
    "integers": "integer or list",
    "path": "file path",
    "strings": "list of strings",
    "assignments": "table of dotted keys",
    "table": "table",
    "tables": "array of tables",
}
_NUMBER_WORDS = ("zero", "one", "two", "three", "four")


@dataclass(frozen=True)
class Setting:
    """The declaration of one scenario key (kept in the dataclass field's metadata).

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`. ``"numbers"`` and ``"integers"`` accept one value or a
        list and hold a tuple, ``"strings"`` a list of strings (a tuple; with
        ``choices``, each among them); ``"assignments"`` is a table of free keys (dotted
        scenario keys, as in ``--perturb``) to TOML values, held as a dict and checked by
        ``check``; ``"table"`` is a sub-table of class ``table``, ``"tables"`` an array
        of such tables (``[[...]]`` in TOML).
    meaning : str
        What the key means, for the reference page and the docstring.
    unit : str
        SI unit, ``"-"`` when dimensionless or not a quantity.
    required : bool
        The reader refuses a table without this key.
    bound : {None, "positive", "non-negative"}
        Lower bound of a number, integer or every list item.
    maximum : int or float, optional
        Upper bound, refused with ``too_large`` (formatted with ``maximum`` and ``value``).
    choices : mapping of str to str
        Allowed values, each with its meaning (empty: any string).
    per_rope : bool
        A list of exactly two values, rope 1 then rope 2; item errors name the index.
    optional : bool
        ``None`` is allowed (written by leaving the key out).
    kinds : tuple of str
        The values of the table's ``kind`` key for which this key applies (empty: all).
    scalar_kinds : tuple of str
        The ``kind`` values for which a one-item list is written as a plain number.
    placeholder : str
        What a special value (0, "", or leaving the key out) means.
    nonempty : str
        Reason given when a string is empty (empty: an empty string is allowed).
    check : callable, optional
        ``check(key, value)`` raising ScenarioError, run after the declared checks.
    toml : str
        TOML key when it differs from the field name.
    table : type, optional
        The :class:`Section` subclass of a ``"table"`` or ``"tables"`` setting.
    count : int, optional
        Exact number of tables of a ``"tables"`` setting.
    write_default : bool
        Write the key back when it holds its default (false: leave it out).
    """

    kind: str
    meaning: str
    unit: str = "-"
    required: bool = False
    bound: str | None = None
    maximum: float | None = None
    too_large: str = "must be at most {maximum} (got {value!r})"
    choices: Mapping[str, str] = dataclasses.field(default_factory=dict)
    per_rope: bool = False
    optional: bool = False
    kinds: tuple[str, ...] = ()
    scalar_kinds: tuple[str, ...] = ()
    placeholder: str = ""
    nonempty: str = ""
    check: Callable[[str, Any], None] | None = None
    toml: str = ""
    table: type | None = None
    count: int | None = None
    write_default: bool = True

    def __post_init__(self):
        # programming errors in a declaration, not user input: fail loudly at import
        if self.kind not in KINDS:
            raise TypeError(f"unknown setting kind {self.kind!r}")
        if self.bound not in (None, "positive", "non-negative"):
            raise TypeError(f"unknown bound {self.bound!r}")
        if (self.kind in ("table", "tables")) != (self.table is not None):
            raise TypeError("a table setting needs its Section class, and only it")

    def applies(self, kind: str | None) -> bool:
        """Whether this key belongs to a table whose ``kind`` key is ``kind``."""
        return not self.kinds or kind in self.kinds


def setting(kind: str, meaning: str, default: Any = dataclasses.MISSING, **spec) -> Any:
    """Declare one scenario key as a dataclass field.

    Parameters
    ----------
    kind, meaning
        See :class:`Setting`.
    default
        The value when the key is left out; none makes the key required (and the field
        a required constructor argument). A ``"table"`` setting defaults to its class
        built with its own defaults unless ``required=True``.
    **spec
        The other attributes of :class:`Setting`.

    Returns
    -------
    dataclasses.Field
        The field, with the :class:`Setting` under ``metadata["setting"]``.
    """
    spec.setdefault("required", default is dataclasses.MISSING and kind != "table")
    declared = Setting(kind, meaning, **spec)
    metadata = {"setting": declared}
    if kind == "table" and default is dataclasses.MISSING and not declared.required:
        return dataclasses.field(default_factory=declared.table, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def declared(cls) -> list[tuple[dataclasses.Field, Setting]]:
    """The declared fields of a :class:`Section` class, in declaration order."""
    return [(f, f.metadata["setting"]) for f in dataclasses.fields(cls) if "setting" in f.metadata]


def toml_key(f: dataclasses.Field, s: Setting) -> str:
    """The TOML key of a declared field."""
    return s.toml or f.name

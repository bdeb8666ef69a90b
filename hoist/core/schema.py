"""The settings schema: each scenario setting declared once, and everything derived from it.

A scenario table is a frozen dataclass deriving from :class:`Section` whose fields are
declared with :func:`setting` (name, type, unit, default, bounds or choices, meaning), as
OpenMDAO's ``options.declare``. From those declarations this module derives

- the checks run whenever a table is built (:meth:`Section.__post_init__`), so a value
  set in Python gets the same :class:`~hoist.core.errors.ScenarioError` as one read
  from a file;
- the one reader of every input file (:func:`read_toml`, one error handling: a
  message naming the file, the key and the reason) and the strict table reader
  (:func:`read_section`: unknown keys refused with a did-you-mean hint, missing keys
  named);
- the plain TOML-ready data written back (:func:`to_plain`);
- the ``Parameters`` section of each table's docstring and the reference pages
  ``docs/scenario.md``, ``docs/suite.md``, ``docs/sweep.md`` (:func:`reference_markdown`).

Nothing here knows about ropes: the declarations live with the dataclasses in
:mod:`hoist.core.scenario` (scenarios), :mod:`hoist.validate.suite` (suite files),
:mod:`hoist.studies.sweep.file` (sweep specs) and :mod:`hoist.reference.mapping` (mapping
files).
"""

from __future__ import annotations

import dataclasses
import difflib
import numbers
import os
import re
import stat
import sys
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from hoist.core.errors import ScenarioError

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
#: bytes an input file may hold: a scenario is a few kB, and tomllib takes about a
#: second a MiB
MAX_INPUT_BYTES = 2**20
#: parts a dotted key may have (hoist's own keys have at most three): tomllib's time
#: grows with their square, 8,000 parts take seconds and 100,000 never end
MAX_KEY_PARTS = 100
#: one part of a dotted key (bare or quoted), and a run of parts joined by dots; both
#: possessive, so that a search of a whole file takes linear time
_PART = r"""(?>[A-Za-z0-9_-]++|"[^"\n]*+"|'[^'\n]*+')"""
_KEY_PART = re.compile(_PART)
_DOTTED_RUN = re.compile(_PART + r"(?:[ \t]*+\.[ \t]*+" + _PART + r")*+")
#: what a path that is no regular file is, by its stat mode test
_FILE_TYPES = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
)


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


def changes_table(cls, name: str, doc: str, left_out: str, module: str) -> type:
    """A :class:`Section` class with the keys of ``cls``, each optional: a table of changes
    to a ``cls`` table (``[validate.galerkin]`` changes ``[galerkin]`` for the comparison).

    Each key keeps its declaration (type, unit, bounds, choices, meaning) and defaults to
    ``None``, described by ``left_out``; its sub-tables are not repeated. The built table's
    :meth:`changes` are the keys given, for ``Scenario.replace``; checks across several
    keys of ``cls`` run when the changes are applied.

    Parameters
    ----------
    cls : type
        The :class:`Section` whose keys the table changes.
    name : str
        The new class's name.
    doc : str
        Its docstring.
    left_out : str
        What a key left out means, for the reference page.
    module : str
        The module that holds the new class under ``name`` (for pickling, as worker
        processes do).
    """
    fields = [
        (
            f.name,
            Any,
            dataclasses.field(
                default=None,
                metadata={
                    "setting": dataclasses.replace(
                        s, required=False, optional=True, placeholder=left_out
                    )
                },
            ),
        )
        for f, s in declared(cls)
        if s.kind not in ("table", "tables")
    ]

    def changes(self) -> dict[str, Any]:
        """The keys given, name -> value."""
        given = ((f.name, getattr(self, f.name)) for f, _ in declared(type(self)))
        return {name: value for name, value in given if value is not None}

    made = dataclasses.make_dataclass(
        name, fields, bases=(Section,), frozen=True, namespace={"changes": changes}
    )
    made.__doc__ = doc
    made.__module__ = module
    return made


def declared(cls) -> list[tuple[dataclasses.Field, Setting]]:
    """The declared fields of a :class:`Section` class, in declaration order."""
    return [(f, f.metadata["setting"]) for f in dataclasses.fields(cls) if "setting" in f.metadata]


def toml_key(f: dataclasses.Field, s: Setting) -> str:
    """The TOML key of a declared field."""
    return s.toml or f.name


class Section:
    """Base of the frozen scenario tables: checks every declared setting when built.

    Subclasses are frozen dataclasses whose keys are declared with :func:`setting`;
    checks that relate several keys go in :meth:`_check`. :func:`bind` gives each class
    its dotted key (``"lumped"``, ``"excitation[{index}]"``) once the tree is declared.
    """

    _key: ClassVar[str] = ""
    #: old TOML keys of this table, each to the dotted key (relative to the table) that
    #: replaced it; still read, named once on standard error (see :func:`read_section`)
    _renamed: ClassVar[dict[str, str]] = {}

    def __post_init__(self):
        kind = getattr(self, "kind", None)
        for f, s in declared(type(self)):
            if not s.applies(kind):
                continue
            value = getattr(self, f.name)
            checked = _checked(s, self.key_of(toml_key(f, s)), value)
            if checked is not value:
                # normalise (int to float, list to tuple, relative to resolved path) once
                object.__setattr__(self, f.name, checked)
        self._check()

    def _check(self) -> None:
        """Checks across several keys (none by default)."""

    @property
    def key(self) -> str:
        """Dotted key of this table in the scenario file ("" for the top level)."""
        return self._key.format(index=getattr(self, "index", 0))

    def key_of(self, name: str) -> str:
        """Dotted key of ``name`` in this table."""
        return f"{self.key}.{name}" if self.key else name


# --- checks ------------------------------------------------------------------------------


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


# --- reading -----------------------------------------------------------------------------


def refuse_unknown(data: dict, known, key_of) -> None:
    """Refuse the first key of ``data`` not in ``known``, with a did-you-mean hint.

    ``key_of(name)`` gives the dotted key of ``name`` for the message.
    """
    unknown = sorted(set(data) - set(known))
    if unknown:
        hint = difflib.get_close_matches(unknown[0], sorted(known), n=1)
        raise ScenarioError(
            key_of(unknown[0]), "unknown key" + (f" (did you mean '{hint[0]}'?)" if hint else "")
        )


def not_regular(path: Path) -> str:
    """Why ``path`` cannot be an input file (missing, a folder, a named pipe, ...), for a
    message; "" for a regular file."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return f"file not found: {path}"
    except OSError as exc:
        return f"cannot be read: {path} ({exc.strerror or exc})"
    problem = _file_type(mode)
    return f"{path} {problem}" if problem else ""


def _file_type(mode: int) -> str:
    """What the file of stat mode ``mode`` is instead of a regular file ("is a folder,
    not a regular file"), or "" for a regular file."""
    if stat.S_ISREG(mode):
        return ""
    what = next((name for test, name in _FILE_TYPES if test(mode)), "a special file")
    return f"is {what}, not a regular file"


def _input_text(path: Path, what: str) -> str:
    """The text of the input file ``path``, refused before it is read when it is no
    regular file (reading a named pipe waits for a writer, for ever) or larger than
    :data:`MAX_INPUT_BYTES`."""
    try:
        # non-blocking: opening a named pipe would wait for a writer; the checks are made
        # on the opened file, so that a file swapped after a check cannot pass
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise ScenarioError(what, f"{what} file not found: {path}") from None
    try:
        info = os.fstat(fd)
        problem = _file_type(info.st_mode)
        if problem:
            raise ScenarioError("", problem, file=path)
        if info.st_size > MAX_INPUT_BYTES:
            raise ScenarioError(
                "",
                f"holds {info.st_size} bytes; an input file holds at most {MAX_INPUT_BYTES} "
                "(1 MiB)",
                file=path,
            )
        with open(fd, "rb", closefd=False) as fh:
            # TOML is UTF-8 by definition (the locale's encoding is not)
            return fh.read().decode("utf-8")
    finally:
        os.close(fd)


def _refuse_deep_keys(text: str, path: Path) -> None:
    """Refuse a dotted key of more than :data:`MAX_KEY_PARTS` parts before tomllib reads
    it (a dotted value such as a float or a date counts too, but has at most a few)."""
    for run in _DOTTED_RUN.finditer(text):
        if run.end() - run.start() < 2 * MAX_KEY_PARTS + 1:
            continue  # too short to hold that many parts and their dots
        parts = len(_KEY_PART.findall(run.group()))
        if parts > MAX_KEY_PARTS:
            line = text.count("\n", 0, run.start()) + 1
            raise ScenarioError(
                "",
                f"line {line}: a dotted key of {parts} parts; at most {MAX_KEY_PARTS}",
                file=path,
            )


def read_toml(path: str | Path, root, what: str):
    """Read the input file ``path`` into the :class:`Section` ``root``, strictly.

    The one reader of every input file (scenarios, suite files, sweep specs, mapping
    files): the file must be a regular file of at most :data:`MAX_INPUT_BYTES`, readable
    UTF-8 TOML whose dotted keys have at most :data:`MAX_KEY_PARTS` parts and that does
    not nest too deeply; then :func:`read_section` builds ``root`` with relative paths
    resolved against the file's folder. Every error is a
    :class:`~hoist.core.errors.ScenarioError` whose message names the file, the key (as
    the file spells it) and the reason, on one line.

    Parameters
    ----------
    path : str or Path
        The file.
    root : type
        The :class:`Section` of the whole file.
    what : str
        What the file is ("scenario", "suite", "sweep"), the key of errors about the
        file itself.

    Returns
    -------
    tuple
        The built ``root`` and the parsed TOML data (for keys the reader needs to know
        were given).
    """
    path = Path(path)
    try:
        text = _input_text(path, what)
        _refuse_deep_keys(text, path)
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ScenarioError("", f"not valid TOML: {exc}", file=path) from None
    except RecursionError:
        raise ScenarioError("", "nests arrays or tables too deeply", file=path) from None
    except OSError as exc:
        raise ScenarioError("", f"cannot be read ({exc.strerror or exc})", file=path) from None
    try:
        return read_section(root, data, "", path.parent), data
    except ScenarioError as exc:
        if exc.file is None:
            exc.file = path
        raise


def read_section(cls, data: Any, key: str, base: Path, index: int | None = None):
    """Build the :class:`Section` ``cls`` from one parsed TOML table, strictly.

    Unknown keys are refused first (a misspelt key is reported as unknown, with a hint,
    not as the correct key missing); then required keys must be present; the values
    are checked when ``cls`` is built.

    Parameters
    ----------
    cls : type
        A :class:`Section` subclass.
    data : Any
        The parsed table (anything else is refused).
    key : str
        Dotted key of the table, for messages ("" at the top level).
    base : pathlib.Path
        Folder that relative file paths are resolved against.
    index : int, optional
        Position in an array of tables, stored in the ``index`` field.
    """
    if not isinstance(data, dict):
        raise ScenarioError(key, f"must be a table (got {type(data).__name__})")
    fields = declared(cls)
    kind = _variant(cls, fields, data, key)

    def sub(name: str) -> str:
        return f"{key}.{name}" if key else name

    data, spelled = _upgraded(cls, data, sub)
    known = [toml_key(f, s) for f, s in fields if s.applies(kind)]
    refuse_unknown(data, known, sub)
    values: dict[str, Any] = {} if index is None else {"index": index}
    try:
        for f, s in fields:
            name = toml_key(f, s)
            if not s.applies(kind):
                continue
            if name not in data:
                if s.required:
                    raise ScenarioError(sub(name), "missing")
                continue
            values[f.name] = _read_value(s, data[name], sub(name), base)
        return cls(**values)
    except ScenarioError as exc:
        # a value given in an old spelling is named as the file spells it
        exc.key = spelled.get(exc.key, exc.key)
        raise


#: the old keys already named in this process
_NOTED: set[str] = set()


def _upgraded(cls, data: dict, sub: Callable[[str], str]) -> tuple[dict, dict[str, str]]:
    """``data`` with the old keys of ``cls._renamed`` moved to the keys that replaced them,
    and the dotted key of each moved value to its old spelling.

    An old key's placeholder (0 or ""), which meant "left out", is dropped. Each old key
    is named once per process on standard error; one given in both spellings is refused.
    """
    old = [name for name in cls._renamed if name in data]
    if not old:
        return data, {}
    data, spelled = dict(data), {}
    for name in old:
        table, _, key = cls._renamed[name].rpartition(".")
        value = data.pop(name)
        target = data.setdefault(table, {})
        if not isinstance(target, dict):
            continue  # the reader refuses the table itself
        if key in target:
            raise ScenarioError(sub(name), f"also given as {sub(table)}.{key}: keep that one")
        if sub(name) not in _NOTED:
            _NOTED.add(sub(name))
            print(
                f"hoist: note: {sub(name)} is the old spelling of {sub(table)}.{key}, still "
                f"read; write it as [{sub(table)}] {key}",
                file=sys.stderr,
            )
        if not (value == 0 or value == "") or isinstance(value, bool):
            data[table] = {**target, key: value}
            spelled[f"{sub(table)}.{key}"] = sub(name)
    return data, spelled


def _variant(cls, fields, data: dict, key: str) -> str | None:
    """The checked ``kind`` of a table whose keys depend on it, else None.

    Read first: a misspelt kind used to be reported as "amplitude: unknown key".
    """
    if not any(s.kinds for _, s in fields):
        return None
    spec = next(s for f, s in fields if f.name == "kind")
    kind_key = f"{key}.kind" if key else "kind"
    if "kind" not in data:
        raise ScenarioError(kind_key, "missing")
    return _checked(spec, kind_key, data["kind"])


def _read_value(s: Setting, value, key: str, base: Path):
    if s.kind == "table":
        return read_section(s.table, value, key, base)
    if s.kind == "tables":
        if not isinstance(value, list):
            many = _NUMBER_WORDS[s.count] if s.count is not None else "a list of"
            raise ScenarioError(key, f"must be {many} [[{key}]] tables")
        return tuple(read_section(s.table, v, f"{key}[{i}]", base, i) for i, v in enumerate(value))
    if s.kind == "path" and isinstance(value, str):
        path = Path(value)
        return path if path.is_absolute() else base / path
    return value


# --- writing -----------------------------------------------------------------------------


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


# --- binding keys and documentation ------------------------------------------------------


def bind(root) -> None:
    """Give every :class:`Section` class under ``root`` its dotted key and its docstring.

    Call once, after the whole tree is declared. Each class must sit at one place in
    the tree, since its key is a class attribute (direct construction needs it).
    """
    for cls, key, _ in walk(root):
        bound = cls.__dict__.get("_key")
        if bound is not None and bound != key:
            raise TypeError(f"{cls.__name__} is used both as [{bound}] and as [{key}]")
        cls._key = key
        cls.__doc__ = (cls.__doc__ or "").rstrip() + "\n\n" + _parameters(cls) + "\n"


def walk(root, key: str = ""):
    """Yield ``(cls, key, setting)`` for ``root`` and every table below it, depth first.

    ``key`` of an array item holds ``{index}``; ``setting`` is None for ``root``.
    """
    yield from _walk(root, key, None)


def _walk(cls, key: str, s: Setting | None):
    yield cls, key, s
    for f, child in declared(cls):
        if child.kind in ("table", "tables"):
            sub = f"{key}.{toml_key(f, child)}" if key else toml_key(f, child)
            if child.kind == "tables":
                sub += "[{index}]"
            yield from _walk(child.table, sub, child)


def _parameters(cls) -> str:
    """The numpydoc Parameters section of a declared class."""
    lines = ["Parameters", "----------"]
    for f, s in declared(cls):
        unit = "" if s.unit == "-" else f", {s.unit}"
        lines.append(f"{f.name} : {KINDS[s.kind]}{unit}")
        lines.append(f"    {s.meaning}{_constraint_text(s)}")
    return "\n".join("    " + line for line in lines)


def _constraint_text(s: Setting, more: str = "") -> str:
    parts = []
    if s.bound:
        parts.append(s.bound)
    if s.maximum is not None:
        parts.append(f"at most {s.maximum:g}")
    if s.per_rope:
        parts.append("two values: rope 1, rope 2")
    if s.choices:
        parts.append("one of " + ", ".join(f'"{c}"' for c in s.choices))
    if s.kinds:
        parts.append("kind " + ", ".join(f'"{k}"' for k in s.kinds) + " only")
    if more:
        parts.append(more)
    if s.placeholder:
        parts.append(s.placeholder)
    return f" ({'; '.join(parts)})" if parts else ""


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple | list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)


def _default_text(f: dataclasses.Field, s: Setting) -> str:
    if s.required or s.nonempty:
        return "required"
    if s.placeholder.startswith("left out"):
        return "left out"
    if s.kind == "table":
        return "its defaults"
    if f.default is None or (s.kind == "tables" and not f.default):
        return "none"
    return f"`{_toml_value(f.default)}`"


def _markdown(text: str) -> str:
    """Docstring reST (double backticks, :class: roles) as Markdown, one paragraph a line."""
    text = re.sub(r":\w+:`~?([\w.]+)`", r"`\1`", text).replace("``", "`")
    return "\n\n".join(" ".join(p.split()) for p in text.strip().split("\n\n"))


def reference_markdown(root, title: str, intro: str) -> str:
    """The reference page of every table and key under ``root``, as Markdown.

    One section per table (in file order) with its docstring (up to the generated
    Parameters) and a table of its keys: type, unit, default, meaning with bounds and
    placeholder values; a key whose choices have meanings is followed by their list.
    """
    out = [f"# {title}", "", _markdown(intro), ""]
    for cls, key, s in walk(root):
        heading = "Top level" if not key else _heading(key, s)
        summary = (cls.__doc__ or "").split("Parameters\n")[0]
        out += [f"## {heading}", "", _markdown(summary), ""]
        if s is not None and s.count is not None:
            out += [f"Exactly {_NUMBER_WORDS[s.count]} tables, in rope order.", ""]
        rows = declared(cls)
        out += ["| key | type | unit | default | meaning |", "|---|---|---|---|---|"]
        listed = []
        for f, d in rows:
            name = toml_key(f, d)
            shown = f"[{key}.{name}]" if key and d.kind == "table" else name
            if d.choices and any(d.choices.values()):
                listed.append((name, d.choices))
                d = dataclasses.replace(d, choices={})  # listed with meanings below instead
                more = "one of the values listed below"
            else:
                more = ""
            meaning = (d.meaning + _constraint_text(d, more)).replace("|", "\\|")
            default = _default_text(f, d)
            out.append(f"| `{shown}` | {KINDS[d.kind]} | {d.unit} | {default} | {meaning} |")
        out.append("")
        for name, choices in listed:
            out += [f"`{name}`:", ""]
            out += [f"- `{_toml_value(c)}`: {m}" for c, m in choices.items()]
            out.append("")
    return "\n".join(out).rstrip() + "\n"


def _heading(key: str, s: Setting) -> str:
    plain = key.replace("[{index}]", "")
    return f"[[{plain}]]" if s.kind == "tables" else f"[{plain}]"

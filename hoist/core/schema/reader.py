"""The one reader of every input file (:func:`read_toml`) and the strict table reader
(:func:`read_section`), with the limits of an input file and the old keys still read."""

from __future__ import annotations

import difflib
import os
import re
import sys
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hoist.core.errors import ScenarioError
from hoist.core.schema.declare import _NUMBER_WORDS, Setting, declared, toml_key
from hoist.core.schema.filetypes import _file_type
from hoist.core.schema.values import _checked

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

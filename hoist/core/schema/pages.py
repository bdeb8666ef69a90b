"""Each table's dotted key and the Parameters of its docstring (:func:`bind`), and the
reference page of an input file (:func:`reference_markdown`)."""

from __future__ import annotations

import dataclasses
import re

from hoist.core.schema.declare import _NUMBER_WORDS, KINDS, Setting, declared, toml_key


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

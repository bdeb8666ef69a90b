"""The base of the declared tables, :class:`Section`, whose values are checked when it is
built, and the tables of changes to one (:func:`changes_table`)."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from hoist.core.schema.declare import declared, toml_key
from hoist.core.schema.values import _checked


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

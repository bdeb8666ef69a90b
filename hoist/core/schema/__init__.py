"""The settings schema: each scenario setting declared once, and everything derived from it.

A scenario table is a frozen dataclass deriving from :class:`Section` whose fields are
declared with :func:`setting` (name, type, unit, default, bounds or choices, meaning), as
OpenMDAO's ``options.declare``. From those declarations this package derives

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

Modules
-------
declare
    The declaration of one key (:class:`Setting`, :func:`setting`, :data:`KINDS`) and the
    declared fields of a table (:func:`declared`, :func:`toml_key`).
values
    The value checks of a declared key.
filetypes
    What a path is when it is no regular file (:func:`not_regular`).
section
    The base of the tables (:class:`Section`) and tables of changes
    (:func:`changes_table`).
reader
    :func:`read_toml`, :func:`read_section`, :func:`refuse_unknown` and the input limits.
writer
    :func:`to_plain`.
pages
    :func:`bind`, :func:`walk` and :func:`reference_markdown`.

The names below are importable from this package as they were from the one module it
replaced. The reader reads its limits and the old keys already named (``_NOTED``) from
:mod:`hoist.core.schema.reader`, so a test changing one sets it there.
"""

from hoist.core.schema.declare import KINDS, Setting, declared, setting, toml_key
from hoist.core.schema.filetypes import not_regular
from hoist.core.schema.pages import bind, reference_markdown, walk
from hoist.core.schema.reader import (
    MAX_INPUT_BYTES,
    MAX_KEY_PARTS,
    read_section,
    read_toml,
    refuse_unknown,
)
from hoist.core.schema.section import Section, changes_table
from hoist.core.schema.writer import to_plain

__all__ = [
    "KINDS",
    "MAX_INPUT_BYTES",
    "MAX_KEY_PARTS",
    "Section",
    "Setting",
    "bind",
    "changes_table",
    "declared",
    "not_regular",
    "read_section",
    "read_toml",
    "reference_markdown",
    "refuse_unknown",
    "setting",
    "to_plain",
    "toml_key",
    "walk",
]

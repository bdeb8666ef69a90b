"""Results of other codes and measurements as a side of the comparison.

A mapping file (:mod:`hoist.reference.mapping`, reference page ``docs/mapping.md``) names
a file, its format and its columns; one reader module per format of
:data:`~hoist.reference.mapping.FORMAT_INFO` (``adams_res``, ``adams_tab``, ``table``,
``matlab``) returns the columns, each ``read(path, requests)`` with
:class:`~hoist.reference.columns.Request` in and :class:`~hoist.reference.columns.Column`
out; :func:`load_reference` makes them a :class:`~hoist.core.results.TimeHistory`.
"""

from hoist.reference.history import as_reference, load_reference

__all__ = ["as_reference", "load_reference"]

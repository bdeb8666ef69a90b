"""What every reader takes and returns: the columns a mapping asks for, by mapping key."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from hoist.core.errors import MappingError

#: most values one variable of a foreign file may hold, checked on the shape it declares
#: before it is read: 2**25 float64 values are 256 MiB, twice the samples of a column of
#: the largest result a run may write (hoist.core.results.MAX_RESULT_BYTES, 16 columns)
MAX_VALUES = 2**25


@dataclass(frozen=True)
class Request:
    """One column a mapping asks a reader for.

    Attributes
    ----------
    key : str
        Mapping key of ``column`` (``"reference.channel[0].column"``), for messages.
    column : str
        The column as the mapping names it (its meaning depends on the format).
    index : int or None
        0-based column of a 2-D array (MATLAB only).
    """

    key: str
    column: str
    index: int | None = None

    @property
    def index_key(self) -> str:
        """Mapping key of ``index``."""
        return self.key.rsplit(".", 1)[0] + ".index"


@dataclass(frozen=True)
class Column:
    """The values of one requested column, as written in the file.

    Attributes
    ----------
    values : numpy.ndarray
        One value per data row, float.
    unit : str or None
        The unit the file itself gives the column (Adams results), else None.
    """

    values: np.ndarray
    unit: str | None = None


def check_declared(request: Request, shape: tuple[int, ...]) -> None:
    """Refuse a variable whose declared ``shape`` holds more than :data:`MAX_VALUES`.

    Raises
    ------
    MappingError
        Naming the request's key, the shape and the limit.
    """
    values = math.prod(shape)
    if values > MAX_VALUES:
        raise MappingError(
            request.key,
            f"'{request.column}' declares {' x '.join(map(str, shape))} = {values:,} values; "
            f"at most {MAX_VALUES:,} are read",
        )


def unknown_column(request: Request, names: Iterable[str], what: str = "column") -> MappingError:
    """The error for a column the file does not have, listing the closest names in it."""
    names = list(dict.fromkeys(names))
    close = difflib.get_close_matches(request.column, names, n=3, cutoff=0.5)
    if close:
        hint = "closest: " + ", ".join(f"'{n}'" for n in close)
    else:
        hint = "the file has " + ", ".join(f"'{n}'" for n in names[:8])
        hint += ", ..." if len(names) > 8 else ""
    return MappingError(request.key, f"no {what} '{request.column}' in the file ({hint})")


def bad_file(path, reason: str) -> MappingError:
    """The error for a file its reader cannot read."""
    return MappingError("reference.file", f"'{path.name}' cannot be read as {reason}")

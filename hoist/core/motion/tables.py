"""The CSV tables of drive logs, excitations and actuators: :func:`read_table` and its
limits (:data:`MIN_TABLE_ROWS`, :data:`MAX_TABLE_ROWS`, :data:`MAX_TABLE_BYTES`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: fewest rows of an excitation or actuator table: through two a natural spline is a
#: straight line, whose rate jumps at both ends, not a signal
MIN_TABLE_ROWS = 3
#: most rows of a table (a drive log of 1000 s at 1 kHz), and most bytes of its file,
#: checked before it is parsed: a spline through more takes minutes and gigabytes
MAX_TABLE_ROWS = 1_000_000
MAX_TABLE_BYTES = 64 * 2**20
_ROW_WORDS = {2: "two", 3: "three"}


def read_table(
    path: Path, columns: int | tuple[int, ...] = 2, names: str = "", min_rows: int = 2
) -> tuple[np.ndarray, ...]:
    """Read a CSV table of t and further columns, skipping one header row if present.

    Parameters
    ----------
    path : pathlib.Path
        The CSV file (``,`` or ``;`` separated, ``#`` comment lines skipped).
    columns : int or tuple of int
        How many columns the table has, t included, or the allowed counts (the first data
        row decides; every other row must have as many cells).
    names : str
        The columns as named in messages ("": t, e or t, e1, e2, ...).
    min_rows : int
        Fewest data rows (:data:`MIN_TABLE_ROWS` for a signal the models interpolate).

    Returns
    -------
    tuple of numpy.ndarray
        t (s) and each further column, in file order.

    Raises
    ------
    ValueError
        If the file cannot be read or parsed, is larger than :data:`MAX_TABLE_BYTES` or
        :data:`MAX_TABLE_ROWS`, has fewer than ``min_rows`` rows, a row with another
        number of cells or both separators (a decimal comma), holds a non-finite value or
        t is not strictly increasing. The message names the line.
    """
    allowed = (columns,) if isinstance(columns, int) else tuple(columns)
    try:
        size = path.stat().st_size
        if size > MAX_TABLE_BYTES:
            raise ValueError(
                f"{path} is {size / 2**20:.3g} MiB; a table may have at most "
                f"{MAX_TABLE_BYTES / 2**20:g} MiB ({MAX_TABLE_ROWS:,} rows): thin it"
            )
        text = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
        raise ValueError(f"cannot read {path}: {reason}") from None
    rows = [
        (number, line)
        for number, line in enumerate(text, start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if len(rows) > MAX_TABLE_ROWS + 1:  # and a header
        raise ValueError(f"{path} has {len(rows):,} rows; at most {MAX_TABLE_ROWS:,}: thin it")
    for number, line in rows:
        if ";" in line and "," in line:
            # "0,5;100" would read as the three cells 0, 5, 100
            raise ValueError(
                f"{path} line {number}: both ';' and ',': a decimal comma? Write numbers "
                "with a decimal point (0.5), cells separated by ',' or ';'"
            )
    rows = [(number, line.replace(";", ",").split(",")) for number, line in rows]
    try:
        float(rows[0][1][0])
    except (ValueError, IndexError):
        rows = rows[1:]
    width = len(rows[0][1]) if rows else 0
    counts = " or ".join(str(c) for c in allowed)
    names = names or (
        "t, e"
        if allowed == (2,)
        else "t, " + ", ".join(f"e{k}" for k in range(1, max(min(width, max(allowed)), 2)))
    )
    for number, values in rows:
        if len(values) != width or width > max(allowed):
            raise ValueError(
                f"{path} line {number}: {len(values)} cells, but the table has {counts} "
                f"columns ({names})"
            )
    many = _ROW_WORDS.get(min_rows, str(min_rows))
    needs = f"{path} needs at least {many} rows of {counts} columns ({names})"
    if width not in allowed:
        raise ValueError(needs)
    data = np.empty((len(rows), width))
    for i, (number, values) in enumerate(rows):
        try:
            data[i] = [float(v) for v in values]
        except ValueError as exc:
            raise ValueError(f"cannot parse {path} line {number}: {exc}") from None
        if not np.all(np.isfinite(data[i])):
            raise ValueError(f"{path} line {number}: contains non-finite values")
        if i and not data[i, 0] > data[i - 1, 0]:
            raise ValueError(
                f"{path} line {number}: t is not strictly increasing "
                f"({data[i, 0]:g} s after {data[i - 1, 0]:g} s)"
            )
    if len(rows) < min_rows:
        raise ValueError(needs)
    return tuple(data.T)

"""Units of foreign files, through pint, checked against the channel they are mapped to."""

from __future__ import annotations

import re
from functools import cache

import numpy as np

from hoist.core.errors import MappingError

#: names of the dimensions a channel can have, for messages
_DIMENSION_NAMES = {
    "[length]": "a length",
    "[time]": "a time",
    "[mass] * [length] / [time] ** 2": "a force",
    "[length] / [time] ** 2": "an acceleration",
    "[length] / [time]": "a speed",
    "[mass]": "a mass",
    "dimensionless": "dimensionless",
}
#: a hyphen between two letters is a product in Adams spellings (newton-meter)
_HYPHEN = re.compile(r"(?<=[A-Za-z])-(?=[A-Za-z])")
#: longest unit spelling read (a unit is a few characters: meter/sec**2): pint takes
#: seconds on a long one, and a message shows it
MAX_UNIT_LENGTH = 64
#: what a unit spelling is made of: names, exponents, products and quotients
_UNIT_SPELLING = re.compile(r"[A-Za-z0-9_ .*/^()-]+")


@cache
def _registry():
    import pint

    return pint.UnitRegistry()


def _quantity(spelling: str):
    if not _UNIT_SPELLING.fullmatch(spelling):
        return None
    try:
        return _registry().Quantity(1.0, _HYPHEN.sub(" * ", spelling.replace("^", "**")))
    except Exception:  # pint evaluates the spelling: an odd one raises anything
        # (AssertionError, ZeroDivisionError, RecursionError, ...), and is no unit
        return None


def _describe(quantity) -> str:
    dims = str(quantity.dimensionality)
    return _DIMENSION_NAMES.get(dims, f"of dimension {dims}")


def to_si(values: np.ndarray, unit: str, target: str, key: str, what: str) -> np.ndarray:
    """``values`` given in ``unit`` converted to the SI unit ``target``.

    Parameters
    ----------
    values : numpy.ndarray
        The column as read.
    unit : str
        Its unit, in pint's or Adams' spelling (``mm``, ``kN``, ``meter/sec**2``,
        ``newton-meter``).
    target : str
        The channel's SI unit (``m``, ``N``, ``m/s^2``, ``s``).
    key : str
        Mapping key that gave ``unit``, for messages.
    what : str
        What the column is (``"channel u1"``), for messages.

    Raises
    ------
    MappingError
        For an unknown unit or one of another dimension than ``target``.
    """
    if len(unit) > MAX_UNIT_LENGTH:
        raise MappingError(
            key, f"unit '{unit[:20]}...' is {len(unit)} characters long; at most {MAX_UNIT_LENGTH}"
        )
    given = _quantity(unit)
    if given is None:
        raise MappingError(key, f"unknown unit '{unit}'")
    wanted = _quantity(target)
    if given.dimensionality != wanted.dimensionality:
        reason = f"unit '{unit}' is {_describe(given)}; {what} is {_describe(wanted)}"
        raise MappingError(key, reason)
    return values * float(given.to(wanted.units).magnitude)

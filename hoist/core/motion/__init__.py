"""Prescribed conveyance travel l(t) and top pay-out excitations e_i(t).

Every kinematic object returns position, velocity and acceleration as arrays for an
array of times, in m, m/s and m/s^2. Lengths grow downward (pay-out positive).

Modules
-------
kinematics
    The value they return (:class:`Kinematics`).
profiles
    Planned travel (:class:`TrapezoidProfile`, :class:`SCurveProfile`), its phases and
    :func:`motion_summary`.
drive_log
    Travel from a drive log (:class:`DriveLog`).
excitations
    The head-sheave excitations (:class:`NoExcitation`, :class:`SineSum`,
    :class:`SheaveExcitation`, :class:`TableExcitation`, :class:`WeightedSum`).
tables
    The CSV reader of logs and excitation tables (:func:`read_table`) and its limits.

The names below are importable from this package as they were from the one module it
replaced. :func:`read_table` reads its limits from :mod:`hoist.core.motion.tables`, so a
test lowering one sets it there.
"""

from hoist.core.motion.drive_log import DriveLog
from hoist.core.motion.excitations import (
    NoExcitation,
    SheaveExcitation,
    SineSum,
    TableExcitation,
    WeightedSum,
)
from hoist.core.motion.kinematics import ArrayLike, Kinematics
from hoist.core.motion.profiles import Phase, SCurveProfile, TrapezoidProfile, motion_summary
from hoist.core.motion.tables import MAX_TABLE_BYTES, MAX_TABLE_ROWS, MIN_TABLE_ROWS, read_table

__all__ = [
    "MAX_TABLE_BYTES",
    "MAX_TABLE_ROWS",
    "MIN_TABLE_ROWS",
    "ArrayLike",
    "DriveLog",
    "Kinematics",
    "NoExcitation",
    "Phase",
    "SCurveProfile",
    "SheaveExcitation",
    "SineSum",
    "TableExcitation",
    "TrapezoidProfile",
    "WeightedSum",
    "motion_summary",
    "read_table",
]

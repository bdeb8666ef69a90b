"""The convergence study: refinement families of both models and their error budget.

Each family refines one setting of one model (Galerkin trial functions, lumped segment
length, lumped time step) around the compared run, which is one of its levels and is
not run again. Every level is measured against the other model's compared run; within
a family the levels are measured against each other, which gives the observed order of
convergence, a Richardson-extrapolated estimate and a numerical uncertainty in the
manner of Roache's grid convergence index (ASME V&V 20-2009, Sec. 5). The error budget
then asks whether the distance between the two compared runs lies within the sum of
their uncertainties.

Modules
-------
families
    The refinement families, declared once (:data:`FAMILIES`).
numerics
    Observed order, Richardson estimate, uncertainty, distance and relative noise:
    functions of the levels' arrays, no scenario and no model run.
levels
    Each model's refinement levels around its compared run (:data:`LEVELS`).
study
    Runs the levels, here or on worker processes, and estimates them
    (:func:`convergence_study`).
results
    The study's rows and the study itself (:class:`ConvergenceRow`,
    :class:`ConvergenceStudy`).
budget
    The error budget of the compared runs and against reference data (:class:`Budget`,
    :func:`reference_budgets`).

The names below are importable from this package as they were from the one module it
replaced, and so are the helpers :mod:`hoist.validate.vv20` and the tests import
(``_distance``, ``_budget``, ``_lumped_levels``).
"""

from hoist.validate.convergence.budget import Budget, ModelForm, percent, reference_budgets
from hoist.validate.convergence.budget import _budget as _budget
from hoist.validate.convergence.families import FAMILIES, Family
from hoist.validate.convergence.levels import LEVELS, MAX_LEVEL_COST, segment_tiles
from hoist.validate.convergence.levels import _lumped_levels as _lumped_levels
from hoist.validate.convergence.numerics import (
    ORDER_RANGE,
    SAFETY_ASSUMED,
    SAFETY_OBSERVED,
    STUDIED,
    STUDIED_METRIC,
    FamilyEstimate,
    estimate,
    relative_noise,
    uncertainty,
)
from hoist.validate.convergence.numerics import _distance as _distance
from hoist.validate.convergence.quantities import quantity_uncertainties
from hoist.validate.convergence.results import ConvergenceRow, ConvergenceStudy
from hoist.validate.convergence.study import convergence_study

__all__ = [
    "FAMILIES",
    "LEVELS",
    "MAX_LEVEL_COST",
    "ORDER_RANGE",
    "SAFETY_ASSUMED",
    "SAFETY_OBSERVED",
    "STUDIED",
    "STUDIED_METRIC",
    "Budget",
    "ConvergenceRow",
    "ConvergenceStudy",
    "Family",
    "FamilyEstimate",
    "ModelForm",
    "convergence_study",
    "estimate",
    "percent",
    "quantity_uncertainties",
    "reference_budgets",
    "relative_noise",
    "segment_tiles",
    "uncertainty",
]

"""Numerical uncertainty of any compared quantity, from the study's own levels.

The study measures u1 and u2 together; a gate on ``ac`` or a V&V 20 statement on a peak
needs the uncertainty of that quantity itself. For each term of the error budget the
quantity is evaluated with the refined model's run at every level of the family that
gave the term (the other model at its compared run), extrapolated with that family's
order (observed on u1, u2, else its formal order; none known: the whole last difference),
and its uncertainty is the factor of safety times the compared run's distance to that
estimate, as for the fields. The terms combine as root sum of squares, like the joint
u_num of :func:`hoist.validate.vv20.assess`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hoist.core.results import TimeHistory
from hoist.validate.convergence.families import FAMILIES
from hoist.validate.convergence.results import ConvergenceStudy

#: the values of every quantity of one evaluation: ``evaluate(model, history)`` with
#: ``history`` standing for ``model``'s run and the other model at its compared run
Evaluate = Callable[[str, TimeHistory], dict[str, float]]


def quantity_uncertainties(
    study: ConvergenceStudy, compared: dict[str, TimeHistory], evaluate: Evaluate
) -> dict[str, float]:
    """u_num of each quantity ``evaluate`` returns, by name (nan: a term not estimated).

    Parameters
    ----------
    study : ConvergenceStudy
        The study, with its levels' histories and its budget's term sources.
    compared : dict of str to TimeHistory
        The compared runs, by model.
    evaluate : callable
        See :data:`Evaluate`.
    """
    budget = study.budget
    nominal = {model: evaluate(model, history) for model, history in compared.items()}
    names = next(iter(nominal.values())).keys()
    squares = {name: 0.0 for name in names}
    if budget is None or budget.missing:
        return {name: float("nan") for name in names}
    for family in budget.sources.values():
        est = study.estimates[family]
        declared = FAMILIES[family]
        levels = sorted(study.histories.get(family, []), key=lambda lv: -declared.size(lv[0]))
        if len(levels) < 2:
            return {name: float("nan") for name in names}
        values = [evaluate(declared.model, history) for _, history, _ in levels]
        ratio = declared.size(levels[-2][0]) / declared.size(levels[-1][0])
        order = est.order if np.isfinite(est.order) else declared.formal_order
        divisor = ratio**order - 1.0 if order is not None and np.isfinite(order) else 1.0
        for name in names:
            finest, next_finest = values[-1][name], values[-2][name]
            limit = finest + (finest - next_finest) / divisor
            squares[name] += (est.safety * (nominal[declared.model][name] - limit)) ** 2
    return {name: float(np.sqrt(value)) for name, value in squares.items()}

"""The refinement families of the convergence study, declared once.

Each family refines one setting of one model around its compared run; the planning, the
estimates, the budget and the report read this table.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hoist.core.scenario import Scenario


@dataclass(frozen=True)
class Family:
    """One kind of refinement level.

    Attributes
    ----------
    name : str
        Family name in tables and exports.
    model : str
        The model refined (a name of :data:`hoist.core.models.MODELS`).
    label : str
        Format of a level's label, given the level times ``scale``.
    scale : float
        Factor from the level to the number in the label.
    ranked : bool
        Part of a refinement sequence, whose agreement must not worsen.
    marker : str
        matplotlib marker of the family in the report.
    setting : str
        The key of the model's scenario section the family refines; for a variant run
        beside the compared pair (one row), the key whose value is its level.
    formal_order : float or None
        Order assumed with only two levels; None for a spectral basis, whose error at
        the finer level is taken as small against the difference of the two.
    term : str
        The uncertainty this family gives in the budget ("" for none).
    worse : str
        What a level that moves away from the other model means.
    finding_if : callable or None
        Given the model's compared scenario, whether a worsening is a known property of
        its formulation: then reported as a finding, not counted against the comparison.
    finding : str
        What such a finding means.
    extrapolated : str
        The family of this family's Richardson estimate, added as a row ("" for none).
    fixed : tuple of (str, object)
        Settings of the model's section every level of the family has besides ``setting``.
    kept : tuple of str
        Settings of the model's section every level takes from the compared run, stated
        so that no default that follows ``fixed`` changes them (the exact top segment's
        own step, ``lumped.exudyn.exact_time_step``): the family then refines
        ``setting`` alone.
    limit_of_compared : bool
        The compared run is not one of the family's levels, but converges to the same
        limit: the family's ``term`` of the budget is then the compared run's distance to
        the family's Richardson estimate (times its factor of safety), when no family that
        holds the compared run gives that term.
    """

    name: str
    model: str
    label: str
    scale: float = 1.0
    ranked: bool = True
    marker: str = "o"
    setting: str = ""
    formal_order: float | None = None
    term: str = ""
    worse: str = ""
    finding_if: Callable[[Scenario], bool] | None = None
    finding: str = ""
    extrapolated: str = ""
    fixed: tuple[tuple[str, object], ...] = ()
    kept: tuple[str, ...] = ()
    limit_of_compared: bool = False

    def size(self, level: float) -> float:
        """The refinement size of ``level``: 1 / n for trial functions, else the level."""
        return 1.0 / level if self.setting == "modes" else level


_GALERKIN_WORSE = (
    "more trial functions moved the Galerkin model away from the lumped run, so it is "
    "not converged in n on this scenario"
)
#: the refinement families, in the order the study runs them
FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "paper-model",
            "galerkin",
            "paper's formulation n = {:g}",
            ranked=False,
            marker="D",
            setting="modes",
        ),
        Family("as-specified", "galerkin", "[galerkin] as in the file, n = {:g}", ranked=False),
        Family(
            "galerkin-paper",
            "galerkin",
            "sine basis n = {:g}",
            marker="o",
            setting="modes",
            term="modes",
            worse=_GALERKIN_WORSE,
            finding_if=lambda scenario: scenario.galerkin.damping_model == "paper",
            finding="This is the paper's strong-form damping (mu EA u_txx on the sine "
            "basis): it does not converge in n on this scenario, while the material form "
            "does; it is reported, not counted against the comparison",
        ),
        Family(
            "galerkin-enriched",
            "galerkin",
            "enriched basis n = {:g}",
            marker="s",
            setting="modes",
            term="modes",
            worse=_GALERKIN_WORSE,
        ),
        Family(
            "galerkin-h",
            "galerkin",
            "Galerkin h = {:g} ms",
            scale=1e3,
            marker="x",
            setting="time_step",
            formal_order=2.0,  # generalized-alpha, second order (galerkin/solver.py)
            term="galerkin h",
            extrapolated="galerkin-h-limit",
            worse="a shorter step moved the Galerkin model away from the lumped run: its "
            "integration is not converged",
        ),
        Family(
            "lumped-dx",
            "lumped",
            "chain dx = {:g} m",
            marker="^",
            setting="segment_length",
            formal_order=1.0,
            term="dx",
            extrapolated="lumped-dx-extrapolated",
            worse="shorter segments moved the chain away from the Galerkin model: it is not "
            "in its first-order range, or the models differ in their physics",
        ),
        Family(
            "lumped-dx-exact",
            "lumped",
            "chain dx = {:g} m, exact top segment",
            marker="<",
            setting="segment_length",
            formal_order=1.0,
            term="dx",
            extrapolated="lumped-dx-exact-limit",
            fixed=(("top_segment", "exact"),),
            # the compared chain's step: its dx distance must not mix in an h error
            kept=("time_step",),
            limit_of_compared=True,
            worse="shorter segments moved the exact-top-segment chain away from the Galerkin "
            "model: it is not in its asymptotic range, or the models differ in their physics",
        ),
        Family(
            "lumped-dt",
            "lumped",
            "chain h = {:g} ms",
            scale=1e3,
            marker="v",
            setting="time_step",
            formal_order=2.0,
            term="h",
            worse="a shorter time step moved the chain away from the Galerkin model: its "
            "integration is not converged",
        ),
        Family(
            "lumped-dx-extrapolated",
            "lumped",
            "chain, Richardson dx -> 0",
            ranked=False,
            marker="*",
        ),
        Family(
            "lumped-dx-exact-limit",
            "lumped",
            "chain, exact top segment, Richardson dx -> 0",
            ranked=False,
            marker="P",
        ),
        Family(
            "galerkin-h-limit",
            "galerkin",
            "Galerkin, Richardson h -> 0",
            ranked=False,
            marker="X",
        ),
        Family(
            "lumped-limit",
            "lumped",
            "chain, Richardson dx -> 0 and h -> 0",
            ranked=False,
            marker="h",
        ),
    )
}

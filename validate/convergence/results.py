"""What the convergence study gives: its rows, and the study with its verdicts."""

from __future__ import annotations

from dataclasses import dataclass, field

from hoist.core.models import MODELS
from hoist.validate.convergence.budget import Budget
from hoist.validate.convergence.families import FAMILIES
from hoist.validate.convergence.numerics import FamilyEstimate


@dataclass(frozen=True)
class ConvergenceRow:
    """One refinement level.

    Attributes
    ----------
    family : str
        A name of :data:`FAMILIES`.
    level : float
        Trial functions per rope (Galerkin), segment length in m or time step in s
        (0 for the extrapolated estimate).
    rel_l2 : dict of str to float
        Relative L2 error of u1 and u2 against the other model's compared run.
    correlation : dict of str to float
        Correlation of u1 and u2 with it.
    wall_time_s : float
        Run time of this level, s (nan for the extrapolated estimate).
    observed_order : float
        Order of the family fitted to its levels (nan where there is none).
    uncertainty : float
        Estimated numerical error of this level, relative L2 of u1 and u2 together
        against the Richardson estimate, times the factor of safety (nan: none).
    compared : bool
        This level is the compared run itself (not run again).
    """

    family: str
    level: float
    rel_l2: dict[str, float]
    correlation: dict[str, float]
    wall_time_s: float
    observed_order: float = float("nan")
    uncertainty: float = float("nan")
    compared: bool = False

    @property
    def model(self) -> str:
        """The model this level refines."""
        return FAMILIES[self.family].model

    @property
    def label(self) -> str:
        family = FAMILIES[self.family]
        return family.label.format(self.level * family.scale)

    @property
    def ranked(self) -> bool:
        """Part of a refinement sequence (single rows stand alone)."""
        return FAMILIES[self.family].ranked


@dataclass
class ConvergenceStudy:
    """Refinement levels of both models, their estimates and the error budget.

    Attributes
    ----------
    rows : list of ConvergenceRow
        In the order run, coarse to fine within each family.
    slack : float
        Allowed worsening of rel_l2 per refinement (absolute, dimensionless), see
        ``[validate] convergence_slack``.
    compared : dict of str to str
        Label of each model's compared run.
    estimates : dict of str to FamilyEstimate
        By family, for families of two or more levels.
    budget : Budget or None
        The error budget of the compared runs.
    notes : list of str
        Levels skipped and why.
    findings_of : tuple of str
        Families whose worsening is a property of the formulation run (see
        :attr:`~hoist.validate.convergence.families.Family.finding_if`).
    histories : dict of str to list
        By family, each level's (level, TimeHistory, compared): what
        :func:`~hoist.validate.convergence.quantities.quantity_uncertainties` evaluates
        other quantities on (emptied once the validation has used them).
    """

    rows: list[ConvergenceRow]
    slack: float
    compared: dict[str, str] = field(default_factory=dict)
    estimates: dict[str, FamilyEstimate] = field(default_factory=dict)
    budget: Budget | None = None
    notes: list[str] = field(default_factory=list)
    findings_of: tuple[str, ...] = ()
    #: by pair ("reference", "reference-lumped"): the compared run against the reference
    #: data, within the run's numerical uncertainty plus the data's (see reference_budgets)
    reference_budgets: dict[str, Budget] = field(default_factory=dict)
    histories: dict[str, list] = field(default_factory=dict, repr=False)

    def _worsening(self) -> list[tuple[str, str]]:
        """(family, sentence) of each refinement that made the agreement worse."""
        found = []
        for family in dict.fromkeys(r.family for r in self.rows if r.ranked):
            levels = [r for r in self.rows if r.family == family]
            for coarse, fine in zip(levels, levels[1:], strict=False):
                for ch, err in fine.rel_l2.items():
                    if not err <= coarse.rel_l2[ch] + self.slack:
                        found.append(
                            (
                                family,
                                f"{family} ({coarse.label} -> {fine.label}): {ch} rel_l2 "
                                f"rose from {coarse.rel_l2[ch]:.4g} to {err:.4g}; "
                                f"{FAMILIES[family].worse}",
                            )
                        )
        return found

    def _is_finding(self, family: str) -> bool:
        return family in self.findings_of

    def violations(self) -> list[str]:
        """Refinements that made the agreement worse by more than the slack."""
        return [text for family, text in self._worsening() if not self._is_finding(family)]

    def findings(self) -> list[str]:
        """Worsenings that are a property of a formulation, not a failed comparison."""
        return [
            f"{text}. {FAMILIES[family].finding}"
            for family, text in self._worsening()
            if self._is_finding(family)
        ]

    @property
    def converges(self) -> bool:
        return not self.violations()

    def headline(self) -> str:
        """The study's result in a few words, claiming no more than it shows: that no
        refinement worsened the agreement (whether the models agree within their
        uncertainties is the budget's verdict, "not judged" while a term is missing)."""
        if not self.converges:
            return "NOT CONVERGING"
        return f"no refinement worsens the agreement by more than {self.slack:g}"

    def against(self, row: ConvergenceRow) -> str:
        """The run a row's rel_l2 and correlation compare with."""
        model = next(m for m in (self.compared or MODELS) if m != row.model)
        return self.compared.get(model, model)

"""The convergence study: refinement families of both models and their error budget.

Each family refines one setting of one model (Galerkin trial functions, lumped segment
length, lumped time step) around the compared run, which is one of its levels and is
not run again. Every level is measured against the other model's compared run; within
a family the levels are measured against each other, which gives the observed order of
convergence, a Richardson-extrapolated estimate and a numerical uncertainty in the
manner of Roache's grid convergence index (ASME V&V 20-2009, Sec. 5). The error budget
then asks whether the distance between the two compared runs lies within the sum of
their uncertainties.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from hoist.core.models import MODEL_INFO, MODELS
from hoist.core.results import TimeHistory
from hoist.core.scenario import REFERENCE_PAIR_OF, Scenario, whole_multiple
from hoist.validate.metrics import correlation, rel_l2

#: the channels the study compares
STUDIED = ("u1", "u2")
#: the agreement metric its levels, uncertainties and budget are measured in
STUDIED_METRIC = "rel_l2"
#: Roache's factor of safety with an order observed from three or more levels
SAFETY_OBSERVED = 1.25
#: and with two levels, the formal order assumed
SAFETY_ASSUMED = 3.0
#: bounds of the fitted order; a fit at the lower bound means no asymptotic range
ORDER_RANGE = (0.25, 8.0)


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
    )
}


#: a lumped refinement level may cost at most this many times the compared run (the paper
#: presets' 0.5 m level against 1 m costs 2; a 0.5 m level against PyBullet's 10 m, 20)
MAX_LEVEL_COST = 4.0


def segment_tiles(scenario: Scenario, segment_length: float) -> bool:
    """Whether the lumped model can start ``scenario`` with segments of ``segment_length``.

    The one tiling rule of the lumped model, read by the check of the compared segment
    length and by the dx family: today every segment is whole, so the initial rope length
    must be a whole number of them. A top segment of any length (the paper's 1 m start
    with 2 m or 4 m segments) would make every positive length tile.
    """
    if scenario.lumped.top_segment == "exact":
        return True  # the free span takes whatever the whole segments leave
    return whole_multiple(scenario.motion.initial_length, segment_length) is not None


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


@dataclass(frozen=True)
class FamilyEstimate:
    """What the levels of one family say about its error.

    Attributes
    ----------
    family : str
        A name of :data:`FAMILIES`.
    order : float
        Observed order (or the formal order assumed with two levels; nan: none).
    observed : bool
        The order was fitted to three or more levels.
    safety : float
        The factor of safety used.
    extrapolated : dict of str to numpy.ndarray or None
        Richardson estimate of u1, u2 on the comparison grid.
    note : str
        How the order was found, or why there is none.
    """

    family: str
    order: float
    observed: bool
    safety: float
    extrapolated: dict[str, np.ndarray] | None
    note: str


def percent(value: float) -> str:
    """A fraction as a percentage with three significant digits, e.g. "0.0193 %"."""
    return f"{100.0 * value:.3g} %"


@dataclass(frozen=True)
class Budget:
    """Is the distance of the compared runs within their numerical uncertainties?

    Attributes
    ----------
    distance : float
        Relative L2 of u1 and u2 together between the two compared runs.
    terms : dict of str to float
        Uncertainty of the compared runs by term ("modes", "dx", "h"), same measure.
    missing : tuple of str
        Terms without an estimate (a family with fewer than two levels).
    distance_label : str
        What ``distance`` measures, for the verdict.
    sources : dict of str to str
        The family that gave each term.
    """

    distance: float
    terms: dict[str, float]
    missing: tuple[str, ...] = ()
    distance_label: str = "model distance"
    sources: dict[str, str] = field(default_factory=dict)

    @property
    def total(self) -> float:
        return float(sum(self.terms.values()))

    @property
    def dominant(self) -> str:
        return max(self.terms, key=self.terms.get) if self.terms else ""

    @property
    def complete(self) -> bool:
        """Every term estimated."""
        return not self.missing

    @property
    def holds(self) -> bool:
        """The distance lies within the sum (True while a term is missing: not judged)."""
        return not self.complete or bool(self.distance <= self.total)

    def verdict(self) -> str:
        """One sentence: within or not, and the dominant term."""
        parts = ", ".join(
            f"{k} {percent(v)}" + (f" from {self.sources[k]}" if k in self.sources else "")
            for k, v in self.terms.items()
        )
        if not self.complete:
            return (
                f"not judged: no estimate of {', '.join(self.missing)} (fewer than two levels); "
                f"{self.distance_label} {percent(self.distance)}, estimated terms: "
                f"{parts or 'none'}"
            )
        relation = "lies within" if self.holds else "EXCEEDS"
        return (
            f"{self.distance_label} {percent(self.distance)} {relation} the sum of the "
            "uncertainties "
            f"{percent(self.total)} ({parts}); {self.dominant} dominates"
        )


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
        :attr:`Family.finding_if`).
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


def _joint(arrays: dict[str, np.ndarray]) -> np.ndarray:
    return np.concatenate([arrays[ch] for ch in STUDIED])


def _distance(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> float:
    """Relative L2 of u1 and u2 together, normalised by ``b``."""
    return rel_l2(_joint(b), _joint(a))


def _fit_order(sizes: np.ndarray, differences: np.ndarray) -> float:
    """Order p of ``differences[j] = C |sizes[j]^p - sizes[-1]^p|`` by least squares in log.

    ``sizes`` are coarse to fine with the finest last; ``differences`` are those of the
    coarser levels to the finest (one fewer). With two differences the fit is exact.
    """
    from scipy.optimize import minimize_scalar

    logs = np.log(differences)

    def misfit(p: float) -> float:
        shape = np.log(np.abs(sizes[:-1] ** p - sizes[-1] ** p))
        residual = logs - shape
        return float(np.sum((residual - residual.mean()) ** 2))

    return float(minimize_scalar(misfit, bounds=ORDER_RANGE, method="bounded").x)


def estimate(
    family: Family, levels: list[tuple[float, dict[str, np.ndarray]]]
) -> FamilyEstimate | None:
    """Observed order, factor of safety and Richardson estimate from a family's levels.

    Parameters
    ----------
    family : Family
        Supplies the refinement size of a level and the formal order.
    levels : list of (level, arrays)
        u1, u2 on the comparison grid, in any order; at least two levels.

    Returns
    -------
    FamilyEstimate or None
        None with fewer than two levels.
    """
    if len(levels) < 2:
        return None
    levels = sorted(levels, key=lambda lv: -family.size(lv[0]))  # coarse to fine
    sizes = np.array([family.size(level) for level, _ in levels])
    finest, next_finest = levels[-1][1], levels[-2][1]
    ratio = sizes[-2] / sizes[-1]
    if len(levels) >= 3:
        differences = np.array([_distance(u, finest) for _, u in levels[:-1]])
        order = _fit_order(sizes, differences)
        observed, safety = True, SAFETY_OBSERVED
        note = f"order fitted to {len(levels)} levels"
        if order <= ORDER_RANGE[0] * 1.01 or not np.all(np.diff(differences) < 0.0):
            note = (
                f"no asymptotic range: the differences to the finest level "
                f"({', '.join(f'{d:.3g}' for d in differences)}) do not fall with the level"
            )
            order, observed, safety = float("nan"), False, SAFETY_ASSUMED
    else:
        order, observed, safety = (
            float("nan") if family.formal_order is None else family.formal_order,
            False,
            SAFETY_ASSUMED,
        )
        note = (
            f"two levels: formal order {family.formal_order:g} assumed"
            if family.formal_order is not None
            else "two levels of a spectral basis: the finer level's error taken as at most "
            "their difference"
        )
    # the factor the last difference is divided by; 1 where no order is known (the
    # whole difference is taken as the finer level's error, an upper bound when the
    # levels converge at all)
    divisor = ratio**order - 1.0 if np.isfinite(order) else 1.0
    extrapolated = {ch: finest[ch] + (finest[ch] - next_finest[ch]) / divisor for ch in STUDIED}
    return FamilyEstimate(family.name, order, observed, safety, extrapolated, note)


def uncertainty(est: FamilyEstimate, arrays: dict[str, np.ndarray]) -> float:
    """Numerical uncertainty of one level: safety times its distance to the estimate."""
    return est.safety * _distance(arrays, est.extrapolated)


def _galerkin_levels(
    scenario: Scenario, as_specified: Scenario | None, notes: list[str]
) -> list[tuple[str, float, dict | None]]:
    """The Galerkin levels: the file's own settings, then n in both bases.

    The levels keep the compared damping form, so only the basis is refined.
    """
    g, v = scenario.galerkin, scenario.validate
    plan: list[tuple[str, float, dict | None]] = []
    if as_specified is not None:
        spec = as_specified.galerkin
        own = (spec.basis, spec.modes, spec.damping_model)
        if own not in {(g.basis, g.modes, g.damping_model), ("paper", 10, "paper")}:
            settings = {"modes": own[1], "basis": own[0], "damping_model": own[2]}
            plan.append(("as-specified", own[1], settings))
    for basis, modes in (
        ("paper", v.convergence_paper_modes),
        ("enriched", v.convergence_enriched_modes),
    ):
        levels = sorted(set(modes) | ({g.modes} if basis == g.basis else set()))
        for n in levels:
            same = basis == g.basis and n == g.modes
            plan.append((f"galerkin-{basis}", n, None if same else {"modes": n, "basis": basis}))
    return plan


def _lumped_levels(
    scenario: Scenario, as_specified: Scenario | None, notes: list[str]
) -> list[tuple[str, float, dict | None]]:
    """The lumped levels: one setting at a time (segment length, then time step) from the
    compared run; a level too costly or a segment length that does not tile the initial
    rope length (see :func:`segment_tiles`) is skipped with a note.

    A compared chain of whole segments also gets the exact-top-segment family
    (``convergence_exact_segment_lengths``), which tiles any start; its finer
    whole-segment levels are then run only with ``convergence_thorough``.
    """
    lump, v = scenario.lumped, scenario.validate
    exact_family = lump.top_segment == "whole" and bool(v.convergence_exact_segment_lengths)
    plan: list[tuple[str, float, dict | None]] = []
    for family, key, values in (
        ("lumped-dx", "segment_length", v.convergence_segment_lengths),
        ("lumped-dx-exact", "segment_length", v.convergence_exact_segment_lengths),
        ("lumped-dt", "time_step", v.convergence_time_steps),
    ):
        own = getattr(lump, key)
        fixed = dict(FAMILIES[family].fixed)
        fixed |= {k: getattr(lump, k) for k in FAMILIES[family].kept}
        if fixed and not exact_family:
            if values:
                notes.append(
                    f"{family}: not run: the compared chain has the exact top segment, so "
                    "lumped-dx is that family"
                )
            continue
        levels = set(values) | (set() if fixed else {own})
        for level in sorted(levels, reverse=True):
            cost = own / level  # the chain's cost goes as 1 / dx and as 1 / h
            if cost > MAX_LEVEL_COST:
                notes.append(
                    f"{family}: {level:g} skipped: it would cost about {cost:.0f} times the "
                    f"compared run ({key} = {own:g}); at most {MAX_LEVEL_COST:g} times"
                )
                continue
            if key == "segment_length" and not fixed and not segment_tiles(scenario, level):
                notes.append(
                    f"lumped-dx: {level:g} m skipped: whole segments of {level:g} m do not "
                    f"tile the initial rope length {scenario.motion.initial_length:g} m "
                    '(lumped.top_segment = "exact" takes any dx)'
                )
                continue
            thorough = v.convergence_thorough
            if family == "lumped-dx" and exact_family and level < own and not thorough:
                notes.append(
                    f"lumped-dx: {level:g} m skipped: the exact-top-segment family gives the dx "
                    "estimate (validate.convergence_thorough, hoist validate --thorough, runs it)"
                )
                continue
            same = level == own and not fixed
            plan.append((family, level, None if same else {key: level, **fixed}))
    return plan


#: each model's refinement levels around its compared run, (family, level, settings or
#: None for the compared run itself); a model without an entry is not refined
LEVELS = {"galerkin": _galerkin_levels, "lumped": _lumped_levels}


def convergence_study(
    scenarios: dict[str, Scenario],
    compared: dict[str, TimeHistory],
    grid: np.ndarray,
    pair: tuple[str, str],
    as_specified: Scenario | None = None,
    workers: int | None = None,
) -> ConvergenceStudy:
    """Run the refinement levels of ``[validate]``, estimate each family and the budget.

    Parameters
    ----------
    scenarios : dict of str to Scenario
        The scenario each model runs (they differ only under a perturbation), with the
        compared settings.
    compared : dict of str to TimeHistory
        The compared runs by model name, and "paper-model" when the paper's formulation
        was run (its row is added).
    grid : numpy.ndarray
        The comparison grid, s.
    pair : tuple of str
        The two compared models, in the order of :data:`hoist.core.models.MODEL_INFO`:
        each one's levels are measured against the other's compared run.
    as_specified : Scenario, optional
        The scenario as its file gives it: its own model settings are added as a row of
        family "as-specified" when they differ from the compared run and from the
        paper's formulation (see :data:`LEVELS`).
    workers : int, optional
        Worker processes the levels run on, at most one per level (default: one per
        core); 0 or 1 runs them in this process. The rows are the same either way.
    """
    v = scenarios[pair[0]].validate

    def on_grid(history: TimeHistory) -> dict[str, np.ndarray]:
        return {ch: np.interp(grid, history.t, history[ch]) for ch in STUDIED}

    reference = {m: on_grid(compared[m]) for m in pair}
    other = dict(zip(pair, reversed(pair), strict=True))
    notes: list[str] = []
    plan = [
        level
        for model in pair
        if model in LEVELS
        for level in LEVELS[model](scenarios[model], as_specified, notes)
    ]

    histories = _run_levels(plan, scenarios, compared, workers)
    runs: dict[str, list[tuple[float, dict[str, np.ndarray], float, bool]]] = {}
    for (family, level, settings), history in zip(plan, histories, strict=True):
        wall = float(history.meta.get("wall_time_s", np.nan))
        runs.setdefault(family, []).append((level, on_grid(history), wall, settings is None))

    estimates = {}
    for family, levels in runs.items():
        if FAMILIES[family].ranked:
            found = estimate(FAMILIES[family], [(lv, u) for lv, u, _, _ in levels])
            if found is not None:
                estimates[family] = found

    def row(family, level, arrays, wall, is_compared) -> ConvergenceRow:
        against = reference[other[FAMILIES[family].model]]
        est = estimates.get(family)
        return ConvergenceRow(
            family=family,
            level=level,
            rel_l2={ch: rel_l2(against[ch], arrays[ch]) for ch in STUDIED},
            correlation={ch: correlation(against[ch], arrays[ch]) for ch in STUDIED},
            wall_time_s=wall,
            observed_order=est.order if est and est.observed else float("nan"),
            uncertainty=uncertainty(est, arrays) if est else float("nan"),
            compared=is_compared,
        )

    rows = []
    # the variants run beside the compared pair (the paper's formulation), one row each
    for name, history in compared.items():
        if name in FAMILIES and FAMILIES[name].model in pair:
            level = history.meta.get(FAMILIES[name].setting, float("nan"))
            wall = float(history.meta.get("wall_time_s", np.nan))
            rows.append(row(name, level, on_grid(history), wall, True))
    for family, levels in runs.items():
        rows += [row(family, *level) for level in levels]
        extrapolated = FAMILIES[family].extrapolated
        if extrapolated and family in estimates:
            rows.append(row(extrapolated, 0.0, estimates[family].extrapolated, float("nan"), False))

    findings = tuple(
        f.name
        for f in FAMILIES.values()
        if f.finding_if is not None and f.model in pair and f.finding_if(scenarios[f.model])
    )
    return ConvergenceStudy(
        rows,
        v.convergence_slack,
        compared={m: MODEL_INFO[m].settings_line(scenarios[m], brief=True) for m in pair},
        estimates=estimates,
        budget=_budget(reference, estimates, runs, pair),
        notes=notes,
        findings_of=findings,
    )


def _run_level(model: str, scenario: Scenario, label: str) -> TimeHistory:
    """One refinement level (module level, so that a worker process can run it)."""
    return MODEL_INFO[model].run(scenario, label)


def _run_levels(plan, scenarios, compared, workers: int | None) -> list[TimeHistory]:
    """The histories of ``plan``, in its order: the compared runs as given, the others
    run here or, costliest first, on ``workers`` local worker processes."""
    jobs = {}
    for index, (family, level, settings) in enumerate(plan):
        if settings is not None:
            model = MODEL_INFO[FAMILIES[family].model]
            variant = model.with_settings(scenarios[model.name], **settings)
            label = ConvergenceRow(family, level, {}, {}, 0.0).label
            jobs[index] = (model.name, variant, label)
    workers = min((os.cpu_count() or 1) if workers is None else workers, len(jobs))
    if workers <= 1:
        done = {i: _run_level(*job) for i, job in jobs.items()}
    else:
        from hoist.studies.sweep.executors import executor

        # the longest runs first, so that the last to finish is a short one
        order = sorted(jobs, key=lambda i: -_cost(jobs[i][1], jobs[i][0]))
        with executor(workers, None) as pool:
            futures = {i: pool.submit(_run_level, *jobs[i]) for i in order}
            done = {i: future.result() for i, future in futures.items()}
    return [
        done[i] if i in done else compared[MODEL_INFO[FAMILIES[family].model].name]
        for i, (family, _, _) in enumerate(plan)
    ]


def _cost(scenario: Scenario, model: str) -> float:
    """Relative cost of a run: steps times, for the lumped model, segments."""
    steps = scenario.t_end / MODEL_INFO[model].time_step(scenario)
    if model == "lumped":
        steps *= scenario.motion.initial_length + abs(scenario.motion.travel)
        steps /= scenario.lumped.segment_length
    return steps


def _budget(reference, estimates, runs, pair: tuple[str, str]) -> Budget:
    """Uncertainties of the two compared runs against their distance.

    Each family with a budget term that holds a compared run gives its term (missing
    without an estimate); the distance is normalised by the first model of ``pair``.
    """
    terms, missing, sources = {}, [], {}
    # the families that hold a compared run first; a family that only shares its limit
    # gives a term no such family gave
    for family in sorted(FAMILIES.values(), key=lambda f: f.limit_of_compared):
        if not family.term or family.term in terms or not runs.get(family.name):
            continue
        holds_compared = any(is_cmp for *_, is_cmp in runs[family.name])
        if not (holds_compared or family.limit_of_compared):
            continue
        est = estimates.get(family.name)
        if est is None:
            if holds_compared:
                missing.append(family.term)
            continue
        if holds_compared:
            arrays = next(u for _, u, _, is_cmp in runs[family.name] if is_cmp)
        else:
            arrays = reference[family.model]
        terms[family.term] = uncertainty(est, arrays)
        sources[family.term] = family.name
    missing = [term for term in missing if term not in terms]
    first, second = pair
    distance = _distance(reference[second], reference[first])
    return Budget(distance, terms, tuple(missing), sources=sources)


def relative_noise(sigma: dict[str, float], on_data: dict[str, np.ndarray]) -> float:
    """The relative L2 that white noise of standard deviation ``sigma[ch]`` adds to the
    signals ``on_data`` (channel -> samples on one grid): ``sqrt(sum_ch N sigma_ch^2) /
    |data|`` over the channels of ``on_data``; a channel without a sigma counts as 0."""
    n = next(iter(on_data.values())).size
    noise = np.sqrt(sum(n * float(sigma.get(ch) or 0.0) ** 2 for ch in on_data))
    return float(noise / np.linalg.norm(np.concatenate(list(on_data.values()))))


def reference_budgets(
    study: ConvergenceStudy, data: TimeHistory, compared: dict[str, TimeHistory], grid: np.ndarray
) -> tuple[dict[str, Budget], list[str]]:
    """Each compared run against reference data, with the data's uncertainty as a term.

    The data are treated as a measurement: their standard uncertainty per channel
    (``meta["uncertainty"]``, SI, from the mapping) becomes the relative term
    ``sqrt(sum_ch N sigma_ch^2) / |data|`` over u1 and u2 together (the relative L2
    that white noise of that size would add), beside the run's numerical terms of the
    study (the terms of the families refining that model: ``modes`` for the Galerkin
    run, ``dx`` and ``h`` for the chain).

    Parameters
    ----------
    study : ConvergenceStudy
        The study of the compared runs (its budget's terms are reused).
    data : TimeHistory
        The reference; needs u1 and u2.
    compared : dict of str to TimeHistory
        The compared runs by model name.
    grid : numpy.ndarray
        The comparison grid, s; only its part inside the data's time range is used.

    Returns
    -------
    budgets : dict of str to Budget
        By pair, for each model in ``compared``.
    notes : list of str
        Why a budget is missing, or that the data's uncertainty was taken as zero.
    """
    missing = [ch for ch in STUDIED if ch not in data.channels]
    if missing:
        return {}, [f"reference budget: not made, the reference has no {', '.join(missing)}"]
    grid = grid[(grid >= data.t[0]) & (grid <= data.t[-1])]
    on_data = {ch: np.interp(grid, data.t, data[ch]) for ch in STUDIED}
    sigma = data.meta.get("uncertainty", {}) or {}
    notes = []
    if not any(sigma.get(ch) for ch in STUDIED):
        notes.append("reference budget: the data's uncertainty is taken as 0 (none given)")
    data_term = relative_noise(sigma, on_data)
    terms = study.budget.terms if study.budget is not None else {}
    budgets = {}
    for model, history in compared.items():
        pair = REFERENCE_PAIR_OF[model]
        numerical = tuple(
            dict.fromkeys(f.term for f in FAMILIES.values() if f.model == model and f.term)
        )
        run = {ch: np.interp(grid, history.t, history[ch]) for ch in STUDIED}
        found = {term: terms[term] for term in numerical if term in terms}
        budgets[pair] = Budget(
            _distance(run, on_data),  # normalised by the data
            {**found, "data": data_term},
            tuple(term for term in numerical if term not in terms),
            f"distance of the {model} run to the reference",
        )
    return budgets, notes

"""Suites: lists of validation cases in a TOML file, run one after the other.

A suite file (keys declared in :class:`SuiteFile`, reference page
``docs/suite.md``) has a ``description`` and ``[[case]]`` tables::

    [[case]]
    name = "short-lowering"            # also the report folder name
    scenario = "ci-short-lowering.toml" # path relative to the suite file, or a preset
    convergence = false                 # optional, overrides [validate] convergence
    expect = "pass"                     # or "fail": a negative control must fail
    perturb = ["lumped:rope.axial_stiffness=[5.4e8, 5.4e8]"]  # optional, one model only

Tolerances stay in the scenario files; the suite only says what to run.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

from hoist.core import interrupt
from hoist.core.errors import HoistError, MappingError, ScenarioError, SimulationError
from hoist.core.files import atomic_open, hold_folder, safe_name, staged_folder
from hoist.core.overrides import perturbed
from hoist.core.scenario import load_scenario
from hoist.core.schema import Section, bind, read_toml, setting
from hoist.reference.mapping import load_mapping

if TYPE_CHECKING:
    from hoist.validate.validation import Validation

TIERS = ("ci", "full")

EXPECTATIONS = {
    "pass": "every gate holds and the models converge",
    "fail": "a negative control: the check must catch the error the case puts in",
}


def _case_name(key: str, name: str) -> None:
    safe_name(name, key)  # it names the case's folder and files


@dataclass(frozen=True)
class SuiteCase(Section):
    """One validation case of a suite: a scenario checked as ``hoist validate`` would."""

    name: str = setting("string", "Case name; names its report folder", check=_case_name)
    scenario: str = setting(
        "string", "Scenario file (relative to the suite file) or preset name", nonempty="a path"
    )
    expect: str = setting("string", "The verdict the case must give", "pass", choices=EXPECTATIONS)
    convergence: bool | None = setting(
        "boolean",
        "Run the convergence study",
        None,
        optional=True,
        placeholder="left out: as the scenario's [validate] convergence says",
    )
    perturb: tuple[str, ...] = setting(
        "strings",
        "One-model changes, each MODEL:KEY=VALUE as in hoist validate --perturb, e.g. "
        "'lumped:rope.axial_stiffness=[5.4e8, 5.4e8]'",
        (),
    )
    reference: Path | None = setting(
        "path",
        "A foreign result compared as a third side, as hoist validate --reference: a "
        "mapping file (docs/mapping.md) or a result of hoist import, relative to the suite "
        "file",
        None,
        optional=True,
        placeholder="left out: the two models only",
    )
    index: int = 0  # position among the [[case]] tables, for messages


@dataclass(frozen=True, kw_only=True)
class SuiteFile(Section):
    """A named list of validation cases, run one after the other by ``hoist suite``.

    Tolerances stay in the scenario files; the suite only says what to run.
    """

    description: str = setting("string", "One line about the suite", "")
    cases: tuple[SuiteCase, ...] = setting(
        "tables", "The cases, in the order they run", toml="case", table=SuiteCase, required=True
    )

    def _check(self) -> None:
        if not self.cases:
            raise ScenarioError("case", "lists no [[case]]")
        names = [c.name for c in self.cases]
        if len(set(names)) != len(names):
            raise ScenarioError("case", "case names must be unique (they name folders)")


bind(SuiteFile)


@dataclass(frozen=True)
class Suite:
    """A named list of cases read from ``path``."""

    path: Path
    description: str
    cases: tuple[SuiteCase, ...]


def suite_path(tier: str) -> Path:
    """The shipped suite file of ``tier`` ("ci" or "full")."""
    if tier not in TIERS:
        raise HoistError(f"suite tier '{tier}': must be one of {', '.join(TIERS)}")
    return Path(str(resources.files("hoist.validate") / "suites" / f"{tier}.toml"))


def load_suite(path: Path) -> Suite:
    """Read and check a suite file (keys declared in :class:`SuiteFile`).

    Each case's scenario (relative to the suite file, or a preset) is read, compared as
    ``hoist validate`` would, and its perturbations applied, so a bad one is refused
    before any case runs.

    Raises
    ------
    ScenarioError
        If the file is missing, not TOML, or a case is malformed (the file and key are
        named), or a case's scenario or perturbation is bad.
    """
    path = Path(path)
    declared, _ = read_toml(path, SuiteFile, "suite")
    cases = []
    for case in declared.cases:
        local = path.parent / case.scenario
        if local.is_file():
            case = dataclasses.replace(case, scenario=str(local))
        cases.append(case)
    from hoist.validate.settings import compared_scenario

    # fail on a bad scenario, [validate] value, perturbation or mapping before the runs
    for case in cases:
        try:
            perturbed(compared_scenario(load_scenario(case.scenario)), list(case.perturb))
            if case.reference is not None and case.reference.suffix.lower() == ".toml":
                load_mapping(case.reference)
        except ScenarioError as exc:
            raise _in_case(exc, case, path) from None
    return Suite(path, declared.description, tuple(cases))


def _in_case(exc: ScenarioError, case: SuiteCase, path: Path) -> ScenarioError:
    """``exc``, raised for ``case``'s scenario, perturbation or mapping, as an error of
    the suite file ``path`` at the case's key (``case[2].perturb``)."""
    # the case's own values: a scenario that is neither a file nor a preset, a perturbation
    own = {"scenario": "scenario", "--perturb": "perturb"}.get(exc.key)
    if exc.file is None and own is not None:
        return ScenarioError(case.key_of(own), exc.reason, file=path)
    where = "reference" if isinstance(exc, MappingError) else "scenario"
    return ScenarioError(case.key_of(where), str(exc), file=path)


@dataclass(frozen=True)
class CaseOutcome:
    """What one case gave.

    Attributes
    ----------
    case : SuiteCase
    passed : bool
        The check's own verdict (gates, convergence, validity and rope criteria); False
        on an error.
    wall_time_s : float
        Time for the whole case including reports, s.
    summary : str
        Headline numbers (u1/u2 relative L2 and correlation) or the error.
    error : bool
        The check could not be made: a model run crashed (SimulationError) or a result
        is partial. Never "as expected", not even for a negative control.
    validation : Validation or None
        Everything the check produced (None when a run crashed), for the JUnit and JSON
        files (:mod:`hoist.validate.outputs.junit`, :mod:`hoist.validate.outputs.summary`).
    """

    case: SuiteCase
    passed: bool
    wall_time_s: float
    summary: str
    error: bool = False
    validation: Validation | None = None

    @property
    def verdict(self) -> str:
        """The case's verdict: pass, fail, or error when the check could not be made
        (a run crashed or stopped early)."""
        if self.error:
            return "error"
        return "pass" if self.passed else "fail"

    @property
    def as_expected(self) -> bool:
        """The verdict the case expects; an error never is (a crash is no caught fault)."""
        return not self.error and self.passed == (self.case.expect == "pass")


def write_summary(outcomes: list[CaseOutcome], path: Path) -> Path:
    """One CSV row per case: name, expected and actual verdict, wall time (s), headline."""
    import csv

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_open(path, newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["case", "expect", "verdict", "as_expected", "wall_time_s", "summary"])
        for o in outcomes:
            writer.writerow(
                [
                    o.case.name,
                    o.case.expect,
                    o.verdict,
                    int(o.as_expected),
                    f"{o.wall_time_s:.1f}",
                    o.summary,
                ]
            )
    return path


def run_case(case: SuiteCase, out: Path, report: bool = True) -> CaseOutcome:
    """Validate one case, writing results and (with ``report``) the PDF into ``out/name``.

    The case's folder is held while the case runs (:func:`~hoist.core.files.hold_folder`:
    a ``hoist validate`` into it meanwhile is refused, and what a killed run left beside
    it is cleared) and replaced as a whole when the case ends
    (:func:`~hoist.core.files.staged_folder`); an interrupt adds the partial results to
    it and changes nothing else.
    """
    folder = Path(out) / case.name
    with hold_folder(folder, "--out"):
        return _run_case(case, folder, report)


def _run_case(case: SuiteCase, folder: Path, report: bool) -> CaseOutcome:
    """:func:`run_case` in the held ``folder``."""
    from hoist.validate.outputs.exports import keep_interrupted, write_results
    from hoist.validate.runner import validate_scenario
    from hoist.validate.settings import compared_scenario

    start = time.perf_counter()
    original = load_scenario(case.scenario)
    scenario = compared_scenario(original)
    reference = None
    if case.reference is not None:
        from hoist.reference import as_reference

        reference = as_reference(case.reference, scenario)
    try:
        v = validate_scenario(
            scenario,
            perturb=list(case.perturb),
            convergence=case.convergence,
            as_specified=original,
            reference=reference,
            sources={} if case.reference is None else {"reference": str(case.reference)},
        )
    except SimulationError as exc:
        # a diverging solver is neither bad input nor a failed check: a negative control
        # that crashes has not shown that the gates catch its error
        return CaseOutcome(
            case, False, time.perf_counter() - start, f"run failed: {exc}", error=True
        )
    except interrupt.Interrupted as stop:
        keep_interrupted(stop, folder)
        raise
    try:
        with staged_folder(folder) as stage:  # the case's folder changes as a whole
            write_results(v, stage)
            if report:
                from hoist.validate.outputs.report import write_report

                write_report(v, stage / f"{case.name}.pdf")
    except Exception as exc:  # a full disk or a plotting failure ends this case only
        detail = str(exc) if isinstance(exc, HoistError) else f"{type(exc).__name__}: {exc}"
        why = f"writing its results failed ({detail}); {folder} is unchanged"
        return CaseOutcome(case, False, time.perf_counter() - start, why, error=True)
    c = v.comparison
    summary = ", ".join(
        f"{ch} rel_l2 {c.value(ch, 'rel_l2'):.4f} corr {c.value(ch, 'correlation'):.5f}"
        for ch in ("u1", "u2")
        if ch in c.metrics
    )
    if v.partial:
        summary = f"a result is partial (the run stopped early); {summary}"
    if not v.criteria_passed:
        summary = f"rope criteria violated ({'; '.join(v.criteria_violations)}); {summary}"
    return CaseOutcome(
        case,
        v.passed and not v.partial,
        time.perf_counter() - start,
        summary,
        error=v.partial,
        validation=v,
    )

"""Suites: lists of validation cases in a TOML file, run one after the other.

A suite file has a ``description`` and ``[[case]]`` tables::

    [[case]]
    name = "short-lowering"            # also the report folder name
    scenario = "ci-short-lowering.toml" # path relative to the suite file, or a preset
    convergence = false                 # optional, overrides [validate] convergence
    expect = "pass"                     # or "fail": a negative control must fail
    perturb = ["lumped:rope.axial_stiffness=[5.4e8, 5.4e8]"]  # optional, one model only

Tolerances stay in the scenario files; the suite only says what to run.
"""

from __future__ import annotations

import time
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from hoistcore.errors import HoistError, ScenarioError, SimulationError
from hoistcore.scenario import load_scenario

TIERS = ("ci", "full")


@dataclass(frozen=True)
class Case:
    """One validation case of a suite.

    Attributes
    ----------
    name : str
        Case name, used as the output folder name.
    scenario : str
        Scenario file (resolved against the suite folder) or preset name.
    expect : str
        "pass", or "fail" for a negative control (the check must catch the error).
    convergence : bool or None
        Convergence study on or off (None: as the scenario's ``[validate]`` says).
    perturb : tuple of str
        One-model assignments (see :func:`validate.runner.perturbed`).
    """

    name: str
    scenario: str
    expect: str = "pass"
    convergence: bool | None = None
    perturb: tuple[str, ...] = ()


@dataclass(frozen=True)
class Suite:
    """A named list of cases read from ``path``."""

    path: Path
    description: str
    cases: tuple[Case, ...]


def suite_path(tier: str) -> Path:
    """The shipped suite file of ``tier`` ("ci" or "full")."""
    if tier not in TIERS:
        raise HoistError(f"suite tier '{tier}': must be one of {', '.join(TIERS)}")
    return Path(str(resources.files("validate") / "suites" / f"{tier}.toml"))


def load_suite(path: Path) -> Suite:
    """Read and check a suite file.

    Raises
    ------
    ScenarioError
        If the file is missing, not TOML, or a case is malformed (the key is named).
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError("suite", f"file not found: {path}")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("suite", f"{path} is not valid TOML: {exc}") from None
    unknown = set(data) - {"description", "case"}
    if unknown:
        raise ScenarioError(f"suite.{sorted(unknown)[0]}", "unknown key")
    cases = []
    for i, raw in enumerate(data.get("case", [])):
        key = f"suite.case[{i}]"
        if not isinstance(raw, dict) or not {"name", "scenario"} <= set(raw):
            raise ScenarioError(key, "each [[case]] needs name and scenario")
        extra = set(raw) - {"name", "scenario", "expect", "convergence", "perturb"}
        if extra:
            raise ScenarioError(f"{key}.{sorted(extra)[0]}", "unknown key")
        expect = raw.get("expect", "pass")
        if expect not in ("pass", "fail"):
            raise ScenarioError(f"{key}.expect", f"must be 'pass' or 'fail' (got {expect!r})")
        spec = str(raw["scenario"])
        local = path.parent / spec
        cases.append(
            Case(
                name=str(raw["name"]),
                scenario=str(local) if local.is_file() else spec,
                expect=expect,
                convergence=raw.get("convergence"),
                perturb=tuple(raw.get("perturb", ())),
            )
        )
    if not cases:
        raise ScenarioError("suite.case", f"{path} lists no [[case]]")
    names = [c.name for c in cases]
    if len(set(names)) != len(names):
        raise ScenarioError("suite.case", "case names must be unique (they name folders)")
    from validate.runner import perturbed

    for case in cases:  # fail on a bad scenario or perturbation before the runs, not after
        perturbed(load_scenario(case.scenario), list(case.perturb))
    return Suite(path, str(data.get("description", "")), tuple(cases))


@dataclass(frozen=True)
class CaseOutcome:
    """What one case gave.

    Attributes
    ----------
    case : Case
    passed : bool
        The check's own verdict (gates and convergence).
    wall_time_s : float
        Time for the whole case including reports, s.
    summary : str
        Headline numbers (u1/u2 relative L2 and correlation) or the error.
    """

    case: Case
    passed: bool
    wall_time_s: float
    summary: str

    @property
    def as_expected(self) -> bool:
        return self.passed == (self.case.expect == "pass")


def write_summary(outcomes: list[CaseOutcome], path: Path) -> Path:
    """One CSV row per case: name, expected and actual verdict, wall time (s), headline."""
    import csv

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["case", "expect", "verdict", "as_expected", "wall_time_s", "summary"])
        for o in outcomes:
            verdict = "pass" if o.passed else "fail"
            writer.writerow(
                [
                    o.case.name,
                    o.case.expect,
                    verdict,
                    int(o.as_expected),
                    f"{o.wall_time_s:.1f}",
                    o.summary,
                ]
            )
    return path


def run_case(case: Case, out: Path, report: bool = True) -> CaseOutcome:
    """Validate one case, writing results and (with ``report``) the PDF into ``out/name``."""
    from validate.runner import compared_scenario, validate_scenario, write_results

    start = time.perf_counter()
    original = load_scenario(case.scenario)
    scenario = compared_scenario(original)
    folder = Path(out) / case.name
    try:
        v = validate_scenario(
            scenario,
            perturb=list(case.perturb),
            convergence=case.convergence,
            as_specified=original.galerkin,
        )
    except SimulationError as exc:  # a diverging solver is a failed check, not bad input
        return CaseOutcome(case, False, time.perf_counter() - start, f"run failed: {exc}")
    write_results(v, folder)
    if report:
        from validate.report import write_report

        write_report(v, folder / f"{case.name}.pdf")
    c = v.comparison
    summary = ", ".join(
        f"{ch} rel_l2 {c.value(ch, 'rel_l2'):.4f} corr {c.value(ch, 'correlation'):.5f}"
        for ch in ("u1", "u2")
    )
    return CaseOutcome(case, v.passed and not v.partial, time.perf_counter() - start, summary)

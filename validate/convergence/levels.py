"""The refinement levels of each model around its compared run (the study's plan)."""

from __future__ import annotations

from hoist.core.scenario import Scenario, whole_multiple
from hoist.validate.convergence.families import FAMILIES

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

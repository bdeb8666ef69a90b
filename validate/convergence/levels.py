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


#: the coarser levels a step family derives, as multiples of the compared step: the
#: smallest step dividing the output interval at least this many times the compared one
STEP_RATIOS = (2.0, 5.0)
#: the exact-top-segment dx levels derived, as multiples of the compared segment length
EXACT_SEGMENT_RATIOS = (20.0, 10.0, 5.0)
#: the whole-segment dx levels derived (where they tile the initial rope length)
WHOLE_SEGMENT_RATIOS = (4.0, 2.0)


def coarser_steps(output_dt: float, step: float) -> tuple[float, ...]:
    """The derived levels of a time-step family: for each of :data:`STEP_RATIOS`, the
    smallest step that divides ``output_dt`` and is at least that many times ``step``
    (none past ``output_dt`` itself), s.

    Coarser levels cost less than the compared run; a step must divide the output
    interval, so the levels are ``output_dt / k`` for whole k.
    """
    found = []
    for ratio in STEP_RATIOS:
        parts = int(output_dt / (ratio * step) * (1.0 + 1e-9))
        if parts >= 1:
            found.append(output_dt / parts)
    return tuple(sorted(set(found), reverse=True))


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
    # a family's levels: the file's, or, where it gives none, derived from the scenario
    steps = v.convergence_galerkin_time_steps or coarser_steps(scenario.output.dt, g.time_step)
    for h in sorted(set(steps) | {g.time_step}, reverse=True):
        plan.append(("galerkin-h", h, None if h == g.time_step else {"time_step": h}))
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
    dx = lump.segment_length
    # a family's levels: the file's, or, where it gives none, derived from the scenario
    exact_lengths = v.convergence_exact_segment_lengths or tuple(
        r * dx for r in EXACT_SEGMENT_RATIOS
    )
    whole_lengths = v.convergence_segment_lengths or tuple(
        r * dx for r in WHOLE_SEGMENT_RATIOS if segment_tiles(scenario, r * dx)
    )
    steps = v.convergence_time_steps or coarser_steps(scenario.output.dt, lump.time_step)
    exact_family = lump.top_segment == "whole"
    plan: list[tuple[str, float, dict | None]] = []
    for family, key, values in (
        ("lumped-dx", "segment_length", whole_lengths),
        ("lumped-dx-exact", "segment_length", exact_lengths),
        ("lumped-dt", "time_step", steps),
    ):
        own = getattr(lump, key)
        fixed = dict(FAMILIES[family].fixed)
        fixed |= {k: getattr(lump, k) for k in FAMILIES[family].kept}
        if fixed and not exact_family:
            if v.convergence_exact_segment_lengths:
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

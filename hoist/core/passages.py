"""Resonance passages: when a rope's first natural frequency crosses an excitation frequency.

An excitation's frequency is a curve along the run: constant for a sine, following the
speed for a head sheave (order v(t) / (2 pi R)). The report marks the passages and zooms
in on them; the paper's Figs. 8 and 10 plot the same first frequencies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hoist.core.scenario import Scenario


@dataclass(frozen=True)
class Passage:
    """A time when a rope's first natural frequency crosses an excitation frequency.

    Attributes
    ----------
    time : float
        Crossing time, s.
    rope : int
        Rope index 0 or 1.
    frequency : float
        The excitation frequency crossed (at that time, for one that varies), Hz.
    excitation : str
        The excitation component crossed, e.g. "0.5 Hz" or "sheave order 2, R = 1.5 m".
    """

    time: float
    rope: int
    frequency: float
    excitation: str = ""


@dataclass(frozen=True)
class ExcitationCurve:
    """One excitation component's frequency along the run.

    Attributes
    ----------
    label : str
        What it is: "0.5 Hz" for a sine, "sheave order 2, R = 1.5 m" for a sheave.
    sources : tuple of str
        The excitations that have it ("e1", "e2"); both ropes see each, because the
        conveyance carries (e_1 + e_2) / 2.
    hz : numpy.ndarray
        Its frequency at the times asked for, Hz.
    constant : bool
        True for a fixed frequency (a sine).
    """

    label: str
    sources: tuple[str, ...]
    hz: np.ndarray
    constant: bool


def first_frequencies(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    """First natural frequency of each rope alone carrying half the suspended mass, Hz.

    Returns an array of shape (2, len(t)) (the paper's Figs. 8 and 10).
    """
    from hoist.core.analytic import rope_first_frequency

    return np.array(
        [
            rope_first_frequency(
                scenario.rope.density,
                scenario.rope.axial_stiffness[i],
                scenario.suspended_mass / 2.0,
                scenario.rope_kinematics(i, t).position,
            )
            for i in range(2)
        ]
    )


def excitation_curves(scenario: Scenario, t: np.ndarray) -> list[ExcitationCurve]:
    """Each distinct excitation component's frequency at times ``t``, Hz.

    Components of equal curves (the same sine frequency, or the same order on sheaves of
    one radius) are one curve with both sources; components of zero frequency are left
    out. Constant curves come first, ascending, then the varying ones.
    """
    found: list[ExcitationCurve] = []
    for k, e in enumerate(scenario.excitation):
        curves = e.frequency_curves(t)
        for j in range(curves.shape[-1]):
            hz = np.array(curves[:, j], dtype=float)
            if not np.any(hz > 0.0):
                continue
            match = next((c for c in found if np.array_equal(c.hz, hz)), None)
            if match is not None:
                found[found.index(match)] = ExcitationCurve(
                    match.label, (*match.sources, f"e{k + 1}"), match.hz, match.constant
                )
                continue
            if e.kind == "sheave":
                label = f"sheave order {e.order[j]}, R = {e.radius:g} m"
            else:
                label = f"{hz[0]:g} Hz"
            found.append(ExcitationCurve(label, (f"e{k + 1}",), hz, e.kind != "sheave"))
    return sorted(found, key=lambda c: (not c.constant, c.hz[0] if c.constant else 0.0))


def excitation_frequencies(scenario: Scenario) -> list[float]:
    """Distinct positive constant excitation frequencies (sines) of both ropes, Hz, ascending.

    Both ropes see both, because the conveyance carries (e_1 + e_2) / 2.
    """
    found = {f for e in scenario.excitation for f in e.frequencies if f > 0.0}
    return sorted(found)


def crossing_times(t: np.ndarray, curve: np.ndarray, level) -> list[float]:
    """Times at which the sampled ``curve`` crosses ``level`` (a number or a curve sampled
    at ``t``), linearly interpolated, s."""
    gap = curve - level
    found = []
    for k in np.nonzero(np.sign(gap[:-1]) != np.sign(gap[1:]))[0]:
        found.append(float(t[k] - gap[k] * (t[k + 1] - t[k]) / (gap[k + 1] - gap[k])))
    return found


def resonance_passages(scenario: Scenario, t: np.ndarray | None = None) -> list[Passage]:
    """Every crossing of a rope's first frequency through an excitation frequency curve,
    by time."""
    t = np.arange(0.0, scenario.t_end, 0.05) if t is None else t
    freqs = first_frequencies(scenario, t)
    found = [
        Passage(tc, rope, float(np.interp(tc, t, curve.hz)), curve.label)
        for rope in range(2)
        for curve in excitation_curves(scenario, t)
        for tc in crossing_times(t, freqs[rope], curve.hz)
    ]
    return sorted(found, key=lambda p: p.time)


def zoom_windows(scenario: Scenario) -> list[tuple[float, float]]:
    """Time windows around the resonance passages, s; the response peaks after the crossing.

    A window starts 10 s before a crossing and ends 25 s after it (the sweep lag of the
    paper case), scaled down for runs shorter than 160 s. Crossings of both ropes that
    close merge into one window; a run without passages gets none.
    """
    scale = min(1.0, scenario.t_end / 160.0)
    before, after = 10.0 * scale, 25.0 * scale
    windows: list[list[float]] = []
    for p in resonance_passages(scenario):
        lo, hi = max(p.time - before, 0.0), min(p.time + after, scenario.t_end)
        if windows and lo <= windows[-1][1]:
            windows[-1][1] = max(windows[-1][1], hi)
        else:
            windows.append([lo, hi])
    return [tuple(w) for w in windows]

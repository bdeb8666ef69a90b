"""Is a run inside the models' validity? Checks every model applies to its own result.

Both models assume taut, linearly elastic ropes, excited slowly enough for their time
step. A result that leaves those assumptions is still written, with one sentence per
finding in ``meta["warnings"]`` (naming the channel, the time and the value); a run inside
its validity has an empty list. An excitation the time step cannot resolve is refused
before the run.
"""

from __future__ import annotations

import numpy as np

from hoist.core.criteria import rope_safety
from hoist.core.errors import ScenarioError
from hoist.core.motion import read_table
from hoist.core.results import MAX_RESULT_BYTES, TimeHistory
from hoist.core.scenario import Scenario

#: integrator steps a run may take: beyond it a Galerkin run takes tens of minutes and a
#: lumped chain of 1000 segments days (step costs: docs/performance.md)
MAX_STEPS = 100_000_000
#: columns of a result (the shared channels, sheave tensions and model extras)
_COLUMNS = 16

#: spectral amplitude, as a fraction of a table's largest, that counts as its content
#: (what the step must resolve, as it must a sine's frequency)
TABLE_CONTENT = 0.01
#: most samples of a table's spectrum (a finer table is resampled coarser)
_TABLE_SAMPLES = 2**20

#: multiple of a rope's largest static tension (rope and half the suspended load) beyond
#: which a tension is not physics but a diverged integration: a taut linear rope at the
#: strain limit carries a few times its static tension, and a steel rope breaks below 10
ABSURD_TENSION_FACTOR = 100.0

#: tension channels and the rope each belongs to (0-based)
_TENSIONS = {"T1": 0, "T2": 1, "Ttop1": 0, "Ttop2": 1}


def check_run(scenario: Scenario, time_step: float, key: str) -> None:
    """Refuse, before a model allocates anything, a run it cannot do well or at all.

    The excitation must stay below ``validity.nyquist_fraction`` of the Nyquist
    frequency of ``time_step``, and the run's steps and result memory within
    :data:`MAX_STEPS` and :data:`MAX_RESULT_BYTES`.

    Parameters
    ----------
    scenario : Scenario
        Its excitations and actuator (see :func:`check_excitation_resolved`) and its span.
    time_step : float
        The model's integrator step, s.
    key : str
        The scenario key of that step, for the message.

    Raises
    ------
    ScenarioError
        Naming the key to change and the numbers.
    """
    steps = scenario.t_end / time_step
    if steps > MAX_STEPS:
        raise ScenarioError(
            key,
            f"{time_step:g} s over the {scenario.t_end:.6g} s run is {steps:.3g} steps; at "
            f"most {MAX_STEPS:.0e} (shorten output.t_end or the motion, or lengthen the step)",
        )
    samples = scenario.t_end / scenario.output.dt + 1
    columns = _COLUMNS + 2 * scenario.output.field_points
    size = samples * columns * 8
    if size > MAX_RESULT_BYTES:
        raise ScenarioError(
            "output.dt",
            f"{samples:.3g} samples of {columns} columns take {size / 2**30:.3g} GiB; at most "
            f"{MAX_RESULT_BYTES / 2**30:g} GiB (lengthen output.dt or shorten the run)",
        )
    check_excitation_resolved(scenario, time_step, key)


def _tables(scenario: Scenario):
    """``(key, t, signals)`` of each table the run reads: excitations, then the actuator."""
    for excitation in scenario.excitation:
        if excitation.kind == "table":
            t, e = read_table(excitation.file)
            yield excitation.key_of("file"), t, (e,)
    if scenario.actuator.law == "table":
        t, *columns = read_table(scenario.actuator.file, columns=3)
        yield scenario.actuator.key_of("file"), t, tuple(columns)


def table_content_frequency(t: np.ndarray, e: np.ndarray) -> float:
    """Highest frequency (Hz) of a table's signal with at least :data:`TABLE_CONTENT` of
    its largest spectral amplitude.

    The spectrum is that of the models' signal, the table's spline, sampled at the
    table's shortest interval, less the straight line between its end values (a trend is
    not content) and under a Hann window (its leakage falls below 1 % within four bins).
    """
    from scipy.interpolate import CubicSpline

    span = t[-1] - t[0]
    samples = int(min(span / np.min(np.diff(t)), _TABLE_SAMPLES)) + 1
    grid = np.linspace(t[0], t[-1], samples)
    signal = CubicSpline(t, e, bc_type="natural")(grid)
    signal = signal - np.interp(grid, (t[0], t[-1]), (e[0], e[-1]))
    amplitude = np.abs(np.fft.rfft(signal * np.hanning(samples)))
    if not amplitude.max() > 0.0:
        return 0.0
    frequencies = np.fft.rfftfreq(samples, span / (samples - 1))
    return float(frequencies[amplitude >= TABLE_CONTENT * amplitude.max()].max())


def check_excitation_resolved(scenario: Scenario, time_step: float, key: str) -> None:
    """Refuse an excitation above ``validity.nyquist_fraction`` of 1 / (2 ``time_step``).

    Parameters
    ----------
    scenario : Scenario
        Its ``excitation`` entries are checked: sine frequencies, a sheave's at the peak
        speed, and the spectrum of each table (:func:`table_content_frequency`, the
        actuator's too), which must also cover the run from 0 to ``t_end``.
    time_step : float
        The model's integrator step, s.
    key : str
        The scenario key of that step, for the message.

    Raises
    ------
    ScenarioError
        Naming the excitation's frequency key (or the table's file key), the limit and
        the step.
    """
    fraction = scenario.validity.nyquist_fraction
    limit = fraction / (2.0 * time_step)
    for i, excitation in enumerate(scenario.excitation):
        peaks = excitation.peak_frequencies
        for k, f in enumerate(peaks):
            if f > limit:
                sheave = excitation.kind == "sheave"
                raise ScenarioError(
                    f"excitation[{i}]." + ("order" if sheave else "frequency"),
                    f"{f:g} Hz"
                    + (" (order x peak speed / (2 pi radius))" if sheave else "")
                    + f" is above {limit:g} Hz, {fraction:g} of the Nyquist frequency "
                    f"of {key} = {time_step:g} s (at least {1 / fraction:g} steps per "
                    f"period); lower it or the step"
                    + (f" (value {k + 1})" if len(peaks) > 1 else ""),
                )
    for file_key, t, signals in _tables(scenario):
        if t[0] > 0.0 or t[-1] < scenario.t_end:
            raise ScenarioError(
                file_key,
                f"the table spans {t[0]:g} s to {t[-1]:g} s but the run 0 s to "
                f"{scenario.t_end:g} s (output.t_end); outside it the signal would be held "
                "constant: extend the table or shorten the run",
            )
        for column, e in enumerate(signals, start=1):
            f = table_content_frequency(t, e)
            if f > limit:
                raise ScenarioError(
                    file_key,
                    f"the table's spectrum has content at {f:.4g} Hz (at least "
                    f"{TABLE_CONTENT:.0%} of its largest component"
                    + (f", column {column + 1}" if len(signals) > 1 else "")
                    + f"), above {limit:g} Hz, {fraction:g} of the Nyquist frequency of "
                    f"{key} = {time_step:g} s; smooth the table or lower the step",
                )


def absurd_state(history: TimeHistory, tension_bound: float) -> tuple[int, str] | None:
    """The first sample of ``history`` no rope can reach, and why; None if there is none.

    A sample is absurd when a channel is not finite or a tension exceeds
    ``tension_bound`` in magnitude: a run that got there diverged, whatever its engine
    reported, and nothing after it is a result.

    Parameters
    ----------
    history : TimeHistory
        A model result.
    tension_bound : float
        Largest tension magnitude a rope can carry in the scenario, N (see
        :data:`ABSURD_TENSION_FACTOR`).

    Returns
    -------
    tuple of (int, str) or None
        The sample's index and one sentence naming the channel, time and value.
    """
    bad = []
    for name in history.channels:
        values = np.asarray(history[name], dtype=float)
        wrong = ~np.isfinite(values)
        if name in _TENSIONS:
            wrong |= np.abs(values) > tension_bound
        if wrong.any():
            k = int(np.argmax(wrong))
            bad.append((k, name, values[k]))
    if not bad:
        return None
    k, name, value = min(bad, key=lambda item: item[0])
    limit = "" if not np.isfinite(value) else f", beyond {tension_bound:.3g} N"
    return k, f"{name} = {value:.4g} at t = {history.t[k]:.3f} s{limit}"


def validity_warnings(scenario: Scenario, history: TimeHistory) -> list[str]:
    """Findings that put ``history`` outside the models' validity, one sentence each.

    Parameters
    ----------
    scenario : Scenario
        Supplies the ropes' axial stiffness EA and ``validity.max_strain``.
    history : TimeHistory
        A model result; every tension channel it has (T1, T2 at the lever, Ttop1, Ttop2
        at the sheave) is checked.

    Returns
    -------
    list of str
        Empty when the ropes stay taut and within ``max_strain`` and the driven
        acceleration within ``max_acceleration``.
    """
    found = []
    profile = scenario.motion.profile
    if profile.peak_acceleration > scenario.validity.max_acceleration:
        logged = scenario.motion.kind == "table"
        found.append(
            f"the driven acceleration reaches {profile.peak_acceleration:.4g} m/s^2, above "
            f"validity.max_acceleration = {scenario.validity.max_acceleration:g} m/s^2"
            + (" (smooth the log more: motion.smoothing)" if logged else "")
        )
    max_strain = scenario.validity.max_strain
    stiffness = scenario.rope.axial_stiffness
    for name, rope in _TENSIONS.items():
        if name not in history.channels:
            continue
        tension = np.asarray(history[name], dtype=float)
        if tension.size == 0:
            continue
        low = int(np.argmin(tension))
        if tension[low] < 0.0:
            found.append(
                f"{name} falls to {tension[low]:.4g} N at t = {history.t[low]:.3f} s: the rope "
                "goes slack, outside the models (taut ropes only)"
            )
        high = int(np.argmax(tension))
        strain = tension[high] / stiffness[rope]
        if strain > max_strain:
            found.append(
                f"{name} reaches {tension[high]:.4g} N at t = {history.t[high]:.3f} s, a strain "
                f"of {strain:.3g} above the limit {max_strain:g} of the linear-elastic model"
            )
    return found


def annotate(scenario: Scenario, history: TimeHistory) -> None:
    """Add to ``history.meta`` what every model's result states about its run.

    ``warnings`` (:func:`validity_warnings`), ``motion`` (the travel driven: duration,
    phases, peaks; for a drive log its distance from the samples) and ``criteria`` (the
    rope safety numbers and violated criteria, :func:`hoist.core.criteria.rope_safety`).
    """
    history.meta["warnings"] = validity_warnings(scenario, history)
    history.meta["motion"] = {"kind": scenario.motion.kind, **scenario.motion.profile.summary()}
    history.meta["criteria"] = rope_safety(scenario, history)

"""Agreement metrics between two time histories of the same scenario.

Both results are put on one time grid, the acceleration and tension channels are
reduced to their dynamic part and low-pass filtered, and every metric of
:data:`hoist.core.channels.METRICS` is computed per channel. This module never imports
matplotlib, so a headless check costs only numpy and scipy.

Conventions
-----------
``reference`` is the model named by ``[validate] reference``; asymmetric metrics
(``rel_l2``, ``nrmse``, ``peak_diff``) are normalised by it. The others do not change
when the two models swap roles (``russell_magnitude`` only changes sign), which is why
the shipped gates use them wherever they can. ``peak_time_diff`` jumps by a period when
two peaks of nearly equal height swap rank (0.5 s on the Fig. 6 acceleration), so the
shipped files report it without gating it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from hoist.core.channels import COMPARED_CHANNELS, METRIC_INFO, METRICS, Metric
from hoist.core.errors import HoistError
from hoist.core.results import TimeHistory
from hoist.core.scenario import Scenario

#: metrics whose value (or magnitude) does not depend on which model is the reference
SYMMETRIC_METRICS = frozenset(m.name for m in METRIC_INFO.values() if m.symmetric)
#: channels compared as deviation from the rigid-body value and through the low-pass
FILTERED_CHANNELS = ("ac", "T1", "T2", "Ttop1", "Ttop2")
#: Butterworth order of each pass of the zero-phase filter
FILTER_ORDER = 4
#: windows whose reference energy is below this fraction of the largest one carry
#: no usable dominant frequency (noise), and get no weight
QUIET_WINDOW = 0.01


# --- signal preparation ---------------------------------------------------------------


def common_grid(t_a: np.ndarray, t_b: np.ndarray) -> np.ndarray:
    """Time grid on the overlap of two sample-time arrays, at the coarser spacing, s.

    Raises
    ------
    HoistError
        If the two runs overlap by fewer than three samples.
    """
    start, end = max(t_a[0], t_b[0]), min(t_a[-1], t_b[-1])
    dt = max(np.median(np.diff(t_a)), np.median(np.diff(t_b)))
    n = int(np.floor((end - start) / dt + 1e-9)) + 1
    if n < 3:
        raise HoistError(
            f"the two results overlap only from {start:g} s to {end:g} s; nothing to compare"
        )
    return start + dt * np.arange(n)


def lowpass(x: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """Zero-phase Butterworth low-pass (forward and backward pass, no time shift).

    Each pass is order :data:`FILTER_ORDER`; run twice, the amplitude response is
    ``1 / (1 + (f / cutoff_hz)^(2 order))``, i.e. exactly 0.5 (-6 dB) at the cut-off and
    falling at 48 dB per octave above it.

    Parameters
    ----------
    x : numpy.ndarray
        Signal sampled every ``dt``.
    dt : float
        Sample interval, s.
    cutoff_hz : float
        Cut-off frequency, Hz; must be below the Nyquist frequency 1 / (2 dt).
    """
    from scipy.signal import butter, sosfiltfilt

    nyquist = 0.5 / dt
    if not 0.0 < cutoff_hz < nyquist:
        raise HoistError(
            f"low-pass cut-off {cutoff_hz:g} Hz must lie below the Nyquist frequency "
            f"{nyquist:g} Hz of the {dt:g} s samples"
        )
    sos = butter(FILTER_ORDER, cutoff_hz / nyquist, output="sos")
    return sosfiltfilt(sos, x)


def rigid_body_part(scenario: Scenario, t: np.ndarray) -> dict[str, np.ndarray]:
    """What the filtered channels would be for rigid ropes: identical in both models.

    The conveyance follows the mean pay-out, so its rigid acceleration is
    a = (a_1 + a_2) / 2 (m/s^2, downward positive) and each rope end carries half the
    suspended weight less its inertia force, (M / 2)(g - a) in N. At the sheave, rope i
    adds its own weight less its inertia, rho l_i (g - a_i), with l_i and a_i the length
    and acceleration of rope i's pay-out (the rigid rope moves with its top).
    Comparing what is left isolates the part a model can get wrong; the rigid part
    (up to 1 m/s^2, 330 kN at the lever and 19 kN more at the sheave) would otherwise
    dominate every normalised metric.
    """
    ropes = [scenario.rope_kinematics(i, t) for i in range(2)]
    a = 0.5 * (ropes[0].acceleration + ropes[1].acceleration)
    tension = 0.5 * scenario.suspended_mass * (scenario.gravity - a)
    rope_weight = [
        scenario.rope.density * r.position * (scenario.gravity - r.acceleration) for r in ropes
    ]
    return {
        "ac": a,
        "T1": tension,
        "T2": tension,
        "Ttop1": tension + rope_weight[0],
        "Ttop2": tension + rope_weight[1],
    }


def prepare(
    history: TimeHistory,
    t: np.ndarray,
    scenario: Scenario,
    cutoff_hz: float,
    channels: tuple[str, ...] = COMPARED_CHANNELS,
) -> dict[str, np.ndarray]:
    """Channels of ``history`` interpolated to ``t``, filtered channels made dynamic and smooth.

    Parameters
    ----------
    history : TimeHistory
        One model's result.
    t : numpy.ndarray
        Uniform target grid, s.
    scenario : Scenario
        Supplies the rigid-body part subtracted from the filtered channels.
    cutoff_hz : float
        Low-pass cut-off of :data:`FILTERED_CHANNELS`, Hz.
    channels : tuple of str
        The channels to prepare.
    """
    rigid = rigid_body_part(scenario, t)
    out = {}
    for name in channels:
        x = np.interp(t, history.t, history[name])
        if name in FILTERED_CHANNELS:
            x = lowpass(x - rigid[name], t[1] - t[0], cutoff_hz)
        out[name] = x
    return out


def shared_channels(*histories: TimeHistory) -> tuple[str, ...]:
    """The compared channels every one of ``histories`` has, in table order.

    A result stored before the sheave tensions were written lacks Ttop1, Ttop2; it is
    compared on the rest.
    """
    return tuple(c for c in COMPARED_CHANNELS if all(c in h.channels for h in histories))


# --- metrics of one channel -------------------------------------------------------------


def rel_l2(reference: np.ndarray, other: np.ndarray) -> float:
    """Relative L2 error ||other - reference|| / ||reference||, dimensionless."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(np.linalg.norm(other - reference) / np.linalg.norm(reference))


def nrmse(reference: np.ndarray, other: np.ndarray) -> float:
    """RMS error divided by the reference range max - min, dimensionless."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(np.sqrt(np.mean((other - reference) ** 2)) / np.ptp(reference))


def max_error(t: np.ndarray, reference: np.ndarray, other: np.ndarray) -> tuple[float, float]:
    """Largest absolute difference (channel unit) and the time it occurs, s."""
    k = int(np.argmax(np.abs(other - reference)))
    return float(abs(other[k] - reference[k])), float(t[k])


def peak(t: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """Peak magnitude max |x| (channel unit) and its time, s."""
    k = int(np.argmax(np.abs(x)))
    return float(abs(x[k])), float(t[k])


def correlation(reference: np.ndarray, other: np.ndarray) -> float:
    """Pearson correlation coefficient, dimensionless (nan for a constant signal)."""
    a, b = reference - reference.mean(), other - other.mean()
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(np.dot(a, b) / np.sqrt(np.dot(a, a) * np.dot(b, b)))


def russell(reference: np.ndarray, other: np.ndarray) -> tuple[float, float, float]:
    """Russell's magnitude, phase and comprehensive error factors (Russell 1997).

    With A = sum other^2, B = sum reference^2 and m = (A - B) / sqrt(A B):
    RM = sign(m) log10(1 + |m|), RP = arccos(sum other reference / sqrt(A B)) / pi,
    RC = sqrt(pi / 4 (RM^2 + RP^2)). RM > 0 means ``other`` is the larger signal;
    RC < 0.15 is commonly called excellent, < 0.28 acceptable.
    """
    a, b = float(np.dot(other, other)), float(np.dot(reference, reference))
    with np.errstate(divide="ignore", invalid="ignore"):
        norm = np.sqrt(a * b)
        m = (a - b) / norm
        p = np.clip(np.dot(other, reference) / norm, -1.0, 1.0)
    magnitude = float(np.sign(m) * np.log10(1.0 + abs(m)))
    phase = float(np.arccos(p) / np.pi)
    return magnitude, phase, float(np.sqrt(np.pi / 4.0 * (magnitude**2 + phase**2)))


@dataclass(frozen=True)
class FrequencyTrack:
    """Dominant frequency of a signal in sliding windows (half-overlapping).

    Attributes
    ----------
    centre : numpy.ndarray
        Window mid times, s.
    frequency : numpy.ndarray
        Dominant (largest spectral peak) frequency in each window, Hz.
    energy : numpy.ndarray
        Sum of squares of the detrended signal in each window (channel unit^2).
    """

    centre: np.ndarray
    frequency: np.ndarray
    energy: np.ndarray


def dominant_frequency(t: np.ndarray, x: np.ndarray, window_s: float) -> FrequencyTrack:
    """Track the dominant frequency of ``x`` in windows of ``window_s`` seconds.

    Each window is linearly detrended (the quasi-static drift is not a vibration),
    Hann-tapered and zero-padded eightfold; the largest peak above the lowest resolvable
    frequency 1 / window is refined by a parabola through the log-magnitudes, which
    gives about 1 % of a bin for a clean sine.
    """
    dt = t[1] - t[0]
    n_win = min(max(int(round(window_s / dt)), 8), len(t))
    hop = max(n_win // 2, 1)
    n_fft = 1 << int(np.ceil(np.log2(8 * n_win)))
    freqs = np.fft.rfftfreq(n_fft, dt)
    lowest = int(np.searchsorted(freqs, 1.0 / (n_win * dt)))
    starts = np.arange(0, len(t) - n_win + 1, hop)
    segs = np.lib.stride_tricks.sliding_window_view(x, n_win)[starts]
    ramp = np.arange(n_win) - 0.5 * (n_win - 1)
    segs = segs - segs.mean(axis=1, keepdims=True)
    segs = segs - np.outer(segs @ ramp / np.dot(ramp, ramp), ramp)
    spectrum = np.abs(np.fft.rfft(segs * np.hanning(n_win), n_fft, axis=1))
    k = lowest + np.argmax(spectrum[:, lowest:], axis=1)
    inner = (k > 0) & (k < len(freqs) - 1)
    kk = np.clip(k, 1, len(freqs) - 2)
    rows = np.arange(len(starts))
    lo, mid, hi = (np.log(spectrum[rows, kk + d] + 1e-300) for d in (-1, 0, 1))
    denom = lo - 2.0 * mid + hi
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(inner & (denom < 0.0), 0.5 * (lo - hi) / denom, 0.0)
    centres = t[starts] + 0.5 * (n_win - 1) * dt
    found = freqs[k] + shift * (freqs[1] - freqs[0])
    energies = np.einsum("ij,ij->i", segs, segs)
    return FrequencyTrack(centres, found, energies)


def dominant_frequency_diff(reference: FrequencyTrack, other: FrequencyTrack) -> float:
    """Mean |f_other - f_reference| over windows, weighted by reference energy, Hz.

    Energy weighting keeps quiet windows (before the first resonance, where the dominant
    peak is noise) from deciding the result; windows below :data:`QUIET_WINDOW` of the
    most energetic one are left out.
    """
    energy = reference.energy
    weight = np.where(energy >= QUIET_WINDOW * energy.max(), energy, 0.0)
    if not weight.sum() > 0.0:
        return float("nan")
    return float(np.sum(weight * np.abs(other.frequency - reference.frequency)) / weight.sum())


# --- one computation per declared metric -------------------------------------------------


@dataclass
class SignalPair:
    """One channel of both models on the comparison grid, and the work metrics share.

    Each shared quantity (the largest difference, the peaks, Russell's factors, the
    frequency tracks) is computed on first use and kept, so metrics drawing on the
    same one pay for it once.

    Attributes
    ----------
    t : numpy.ndarray
        Uniform comparison grid, s.
    reference, other : numpy.ndarray
        The two signals on ``t``.
    window_s : float
        Window of the dominant-frequency tracks, s.
    """

    t: np.ndarray
    reference: np.ndarray
    other: np.ndarray
    window_s: float

    @cached_property
    def max_error(self) -> tuple[float, float]:
        """(largest absolute difference in the channel unit, its time in s)."""
        return max_error(self.t, self.reference, self.other)

    @cached_property
    def peaks(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(max |x|, its time in s) of the reference and of the other signal."""
        return peak(self.t, self.reference), peak(self.t, self.other)

    @cached_property
    def russell(self) -> tuple[float, float, float]:
        """Russell's magnitude, phase and comprehensive factors."""
        return russell(self.reference, self.other)

    @cached_property
    def tracks(self) -> tuple[FrequencyTrack, FrequencyTrack]:
        """Dominant-frequency tracks of the reference and of the other signal."""
        return (
            dominant_frequency(self.t, self.reference, self.window_s),
            dominant_frequency(self.t, self.other, self.window_s),
        )


@dataclass(frozen=True)
class MetricComputation:
    """How one declared metric is computed and printed.

    Attributes
    ----------
    metric : hoist.core.channels.Metric
        The declaration (name, unit, symmetry, meaning).
    compute : callable
        ``compute(pair: SignalPair) -> float``.
    format : str
        Format spec of the value in the printed table.
    """

    metric: Metric
    compute: Callable[[SignalPair], float]
    format: str = ".4g"


#: metric name -> its one computation (see :func:`computes`)
COMPUTATIONS: dict[str, MetricComputation] = {}


def computes(name: str, format: str = ".4g"):
    """Register the decorated ``function(pair) -> float`` as the computation of ``name``.

    Raises
    ------
    ValueError
        If ``name`` is not declared in :data:`hoist.core.channels.METRIC_INFO` or already
        has a computation.
    """

    def register(function: Callable[[SignalPair], float]) -> Callable[[SignalPair], float]:
        if name not in METRIC_INFO:
            raise ValueError(f"metric {name!r} is not declared in hoist.core.channels")
        if name in COMPUTATIONS:
            raise ValueError(f"metric {name!r} has a computation already")
        COMPUTATIONS[name] = MetricComputation(METRIC_INFO[name], function, format)
        return function

    return register


@computes("rel_l2")
def _rel_l2_of(pair: SignalPair) -> float:
    return rel_l2(pair.reference, pair.other)


@computes("nrmse")
def _nrmse_of(pair: SignalPair) -> float:
    return nrmse(pair.reference, pair.other)


@computes("max_error")
def _max_error_of(pair: SignalPair) -> float:
    return pair.max_error[0]


@computes("peak_diff")
def _peak_diff_of(pair: SignalPair) -> float:
    (reference, _), (other, _) = pair.peaks
    with np.errstate(divide="ignore", invalid="ignore"):
        # a zero reference peak (a channel at rest) has no relative difference: NaN,
        # which no gate passes
        return float(np.divide(abs(other - reference), reference))


@computes("peak_time_diff")
def _peak_time_diff_of(pair: SignalPair) -> float:
    (_, reference), (_, other) = pair.peaks
    return abs(other - reference)


@computes("correlation", format=".6f")  # 0.99997 must not print as 1
def _correlation_of(pair: SignalPair) -> float:
    return correlation(pair.reference, pair.other)


@computes("russell_magnitude")
def _russell_magnitude_of(pair: SignalPair) -> float:
    return pair.russell[0]


@computes("russell_phase")
def _russell_phase_of(pair: SignalPair) -> float:
    return pair.russell[1]


@computes("russell_comprehensive")
def _russell_comprehensive_of(pair: SignalPair) -> float:
    return pair.russell[2]


@computes("dominant_frequency_diff")
def _dominant_frequency_diff_of(pair: SignalPair) -> float:
    return dominant_frequency_diff(*pair.tracks)


@computes("iso18571", format=".4f")
def _iso18571_of(pair: SignalPair) -> float:
    from hoist.validate.iso18571 import rating

    if np.ptp(pair.reference) == 0.0:
        return float("nan")  # a channel at rest: no corridor, no correlation
    return rating(pair.t, pair.reference, pair.other).total


_uncomputed = [name for name in METRICS if name not in COMPUTATIONS]
if _uncomputed:
    raise ImportError(f"declared metrics without a computation: {', '.join(_uncomputed)}")


# --- all channels ----------------------------------------------------------------------


class Location(NamedTuple):
    """Where an extreme of one channel is: a row printed after the metrics."""

    label: str
    value: float
    #: "s", or "channel" for the unit of the compared channel
    unit: str


@dataclass(frozen=True)
class ChannelMetrics:
    """All metrics of one channel plus where the extremes occur.

    Attributes
    ----------
    channel : str
        Channel name (see :data:`hoist.core.channels.CHANNEL_INFO`).
    values : dict of str to float
        Metric name -> value, for every name in :data:`hoist.core.channels.METRICS`.
        ``max_error`` is in the channel unit, ``peak_time_diff`` in s,
        ``dominant_frequency_diff`` in Hz, the rest are dimensionless.
    max_error_time : float
        When the largest difference occurs, s.
    peak_reference, peak_other : tuple of float
        (max |x|, time in s) of each model.
    tracks : tuple of FrequencyTrack
        Dominant-frequency tracks of the reference and the other model.
    """

    channel: str
    values: dict[str, float]
    max_error_time: float
    peak_reference: tuple[float, float]
    peak_other: tuple[float, float]
    tracks: tuple[FrequencyTrack, FrequencyTrack]

    def locations(self) -> dict[str, Location]:
        """Max-error time and both peaks (value, time), by export key."""
        return {
            "max_error_time": Location("max_error at", self.max_error_time, "s"),
            "peak_reference": Location("peak reference", self.peak_reference[0], "channel"),
            "peak_time_reference": Location("peak time reference", self.peak_reference[1], "s"),
            "peak_other": Location("peak other", self.peak_other[0], "channel"),
            "peak_time_other": Location("peak time other", self.peak_other[1], "s"),
        }


def channel_metrics(
    channel: str, t: np.ndarray, reference: np.ndarray, other: np.ndarray, window_s: float
) -> ChannelMetrics:
    """Every metric of :data:`hoist.core.channels.METRICS` for one pair of signals."""
    pair = SignalPair(t, reference, other, window_s)
    values = {name: COMPUTATIONS[name].compute(pair) for name in METRICS}
    return ChannelMetrics(channel, values, pair.max_error[1], *pair.peaks, pair.tracks)


@dataclass
class Comparison:
    """Two model results on one grid, as compared, and their metrics.

    Attributes
    ----------
    t : numpy.ndarray
        Comparison grid (from ``[validate] t_start`` on), s.
    reference, other : dict of str to numpy.ndarray
        The compared signals per channel (those of FILTERED_CHANNELS as dynamic parts, low-passed).
    reference_model, other_model : str
        Model names, e.g. "galerkin" and "lumped".
    metrics : dict of str to ChannelMetrics
        Per channel.
    lowpass_hz : float
        Cut-off used for :data:`FILTERED_CHANNELS`, Hz.
    """

    t: np.ndarray
    reference: dict[str, np.ndarray]
    other: dict[str, np.ndarray]
    reference_model: str
    other_model: str
    metrics: dict[str, ChannelMetrics]
    lowpass_hz: float
    meta: dict[str, dict] = field(default_factory=dict)

    def value(self, channel: str, metric: str) -> float:
        """One metric of one channel."""
        return self.metrics[channel].values[metric]


def compare(
    results: dict[str, TimeHistory],
    scenario: Scenario,
    models: tuple[str, str] | None = None,
    channels: tuple[str, ...] | None = None,
) -> Comparison:
    """Compare two model results, the reference named by ``[validate] reference``.

    ``results`` holds them by model name; ``models`` names the two compared (default:
    the reference and the first other model of ``results``). See :func:`compare_pair`
    for the other parameters and the errors.
    """
    ref = scenario.validate.reference
    if models is None:
        models = (ref, next(name for name in results if name != ref))
    (oth,) = (name for name in models if name != ref)
    return compare_pair(results[ref], results[oth], scenario, (ref, oth), channels)


def _aligned(reference: TimeHistory, other: TimeHistory, scenario: Scenario, channels):
    """The comparison grid and both results' ``channels`` prepared on it (see
    :func:`compare_pair`)."""
    settings = scenario.validate
    grid = common_grid(reference.t, other.t)
    keep = grid >= settings.t_start - 1e-9
    if keep.sum() < 3:
        raise HoistError(
            f"validate.t_start = {settings.t_start:g} s leaves nothing of the overlap "
            f"{grid[0]:g} to {grid[-1]:g} s"
        )
    ref, oth = (
        {k: v[keep] for k, v in prepare(res, grid, scenario, settings.lowpass_hz, channels).items()}
        for res in (reference, other)
    )
    return grid[keep], ref, oth


def metric_values(
    reference: TimeHistory,
    other: TimeHistory,
    scenario: Scenario,
    wanted: tuple[tuple[str, str], ...],
) -> dict[tuple[str, str], float]:
    """The values of the (channel, metric) pairs ``wanted`` only, as :func:`compare_pair`
    computes them: for a quantity evaluated many times (the study's levels), where the
    costly metrics (ISO 18571's warping) of the other channels are not needed."""
    channels = tuple(dict.fromkeys(ch for ch, _ in wanted))
    t, ref, oth = _aligned(reference, other, scenario, channels)
    window = scenario.validate.window_s
    pairs = {ch: SignalPair(t, ref[ch], oth[ch], window) for ch in channels}
    return {(ch, m): COMPUTATIONS[m].compute(pairs[ch]) for ch, m in wanted}


def compare_pair(
    reference: TimeHistory,
    other: TimeHistory,
    scenario: Scenario,
    names: tuple[str, str] = ("reference", "other"),
    channels: tuple[str, ...] | None = None,
) -> Comparison:
    """Compare ``other`` against ``reference`` under ``scenario.validate``.

    Parameters
    ----------
    reference, other : TimeHistory
        The two results (any sampling; they are interpolated to the coarser grid over
        their overlap, so a partial run is compared where it exists).
    scenario : Scenario
        Supplies low-pass cut-off, comparison start, window length and rigid-body motion.
    names : tuple of str
        Labels of the two results, e.g. ("galerkin", "lumped").
    channels : tuple of str, optional
        Channels to compute metrics for; default every compared channel both have.

    Raises
    ------
    HoistError
        If the results do not overlap in time or the cut-off exceeds the Nyquist frequency.
    """
    settings = scenario.validate
    channels = shared_channels(reference, other) if channels is None else channels
    t, ref, oth = _aligned(reference, other, scenario, channels)
    metrics = {ch: channel_metrics(ch, t, ref[ch], oth[ch], settings.window_s) for ch in channels}
    return Comparison(
        t=t,
        reference=ref,
        other=oth,
        reference_model=names[0],
        other_model=names[1],
        metrics=metrics,
        lowpass_hz=settings.lowpass_hz,
        meta={"reference": reference.meta, "other": other.meta},
    )

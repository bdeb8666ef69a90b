"""The pages of what drives the hoist: the prescribed motion and the natural and
excitation frequencies with their resonance passages.
"""

from __future__ import annotations

import numpy as np

from hoist.core.passages import (
    excitation_curves,
    excitation_frequencies,
    first_frequencies,
    resonance_passages,
)
from hoist.validate.outputs.report.layout import PAGE, STYLE_REF
from hoist.validate.validation import Validation

#: readable ticks of the logarithmic frequency axis, Hz
FREQUENCY_TICKS = (0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0)


def motion_page(plt, v: Validation):
    """The prescribed motion, like the paper's Fig. 3: its phases, and for a drive log the
    travel, speed and acceleration driven beside those of the logged samples."""
    s = v.scenario
    t = s.times()
    motion = s.motion.profile
    driven = motion(t)
    fig, axes = plt.subplots(3, 1, figsize=PAGE, sharex=True)
    summary = motion.summary()
    fig.suptitle(
        f"Prescribed conveyance motion ({s.motion.kind}, paper Fig. 3): "
        f"{summary['duration_s']:.4g} s, peak {summary['peak_speed_m_s']:.4g} m/s and "
        f"{summary['peak_acceleration_m_s2']:.3g} m/s$^2$"
    )
    # drawn over a drive log's samples
    axes[0].plot(t, driven.position, label="driven", zorder=3, **STYLE_REF)
    axes[1].plot(t, driven.velocity, zorder=3, **STYLE_REF)
    if s.motion.kind == "trapezoid":
        # piecewise constant: hold each interval's mid value, so a sample that falls
        # exactly on a jump draws no stub
        axes[2].stairs(motion(0.5 * (t[:-1] + t[1:])).acceleration, t, baseline=None, **STYLE_REF)
    else:
        axes[2].plot(t, driven.acceleration, zorder=3, **STYLE_REF)
    if s.motion.kind == "table":
        # differences of the samples show what the smoothing spline removed
        logged_t, logged = motion.sample_times, np.asarray(motion.length)
        speed = np.asarray(motion.speed) if motion.speed else np.gradient(logged, logged_t)
        raw = {"color": "tab:orange", "linewidth": 0.6, "alpha": 0.8}
        axes[0].plot(logged_t, logged, ".", markersize=2, label="logged samples", **raw)
        axes[1].plot(logged_t, speed, label="logged" if motion.speed else "differences", **raw)
        axes[2].plot(logged_t, np.gradient(speed, logged_t), label="differences", **raw)
        axes[0].set_title(
            f"drive log {motion.file.name}: {summary['log_samples']} samples, smoothing "
            f"{motion.smoothing:g} s; driven length within "
            f"{summary['length_deviation_max_m']:.3g} m of the samples "
            f"(rms {summary['length_deviation_rms_m']:.3g} m)",
            fontsize=9,
        )
        for ax in axes:
            ax.legend(fontsize=7, loc="upper right")
        axes[2].set_ylim(*_padded(driven.acceleration, 3.0))
    phases = motion.phases if len(motion.phases) > 1 else ()
    for ax in axes:
        for phase in phases[1:]:
            ax.axvline(phase.start, color="0.6", linestyle=":", linewidth=0.8)
    for k, phase in enumerate(phases):
        axes[2].annotate(
            str(k + 1),
            (0.5 * (phase.start + phase.end), 0.97),
            xycoords=("data", "axes fraction"),
            ha="center",
            va="top",
            fontsize=7,
            color="0.35",
        )
    if phases:
        names = "; ".join(
            f"{k + 1} {p.name} {p.start:.4g}-{p.end:.4g} s" for k, p in enumerate(phases)
        )
        axes[2].set_title(f"phases: {names}", fontsize=7, loc="left", wrap=True)
    for ax, label in zip(
        axes,
        ("rope length l(t) [m]", "velocity v(t) [m/s]", "acceleration a(t) [m/s$^2$]"),
        strict=True,
    ):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time t [s]")
    return fig


def _padded(values: np.ndarray, factor: float) -> tuple[float, float]:
    """Axis limits showing ``values`` with room for noise ``factor`` times their range."""
    lo, hi = float(np.min(values)), float(np.max(values))
    half = 0.5 * max(hi - lo, 1e-3) * factor
    return 0.5 * (lo + hi) - half, 0.5 * (lo + hi) + half


def passage_groups(scenario) -> list[tuple[float, float, str]]:
    """(time s, frequency Hz, label) of each passage, ropes passing together merged.

    The label names the ropes and the excitation crossed, e.g.
    "ropes 1 and 2 at 1 Hz (e2)" or "rope 1 at 2.55 Hz (sheave order 3, R = 1.5 m: e1)".
    """
    t = np.arange(0.0, scenario.t_end, 0.05)
    sources = {c.label: c.sources for c in excitation_curves(scenario, t)}
    groups: dict[tuple[float, str], list] = {}
    for p in resonance_passages(scenario, t):
        groups.setdefault((round(p.time, 1), p.excitation), []).append(p)
    out = []
    for (time, excitation), found in groups.items():
        ropes = sorted(p.rope + 1 for p in found)
        who = f"rope {ropes[0]}" if len(ropes) == 1 else f"ropes {' and '.join(map(str, ropes))}"
        frequency = found[0].frequency
        what = " and ".join(sources[excitation])
        if not excitation.endswith(" Hz"):
            what = f"{excitation}: {what}"
        out.append((time, frequency, f"{who} at {frequency:.3g} Hz ({what})"))
    return out


_EXCITATION_STYLES = ({"linestyle": ":"}, {"linestyle": (0, (5, 2, 1, 2))}, {"linestyle": "-."})


def frequency_page(plt, v: Validation):
    """First natural frequency of each rope against time with the excitation frequencies
    (Figs. 8/10): lines for sines, curves following the speed for sheaves."""
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator

    s = v.scenario
    t = np.linspace(0.0, s.t_end, 801)
    freqs = first_frequencies(s, t)
    fig, ax = plt.subplots(figsize=PAGE)
    styles = [{"linestyle": "-", "color": "black"}, {"linestyle": "--", "color": "tab:blue"}]
    for rope in range(2):
        ax.plot(t, freqs[rope], label=f"rope {rope + 1} alone, carrying M/2", **styles[rope])
    for curve, style in zip(excitation_curves(s, t), _EXCITATION_STYLES * 9, strict=False):
        name = f"excitation {curve.label} ({' and '.join(curve.sources)})"
        if not curve.constant:
            # a sheave's frequency follows the speed: a curve, named in the legend
            ax.plot(t, curve.hz, color="0.35", linewidth=1.2, label=name, **style)
            continue
        ax.axhline(curve.hz[0], color="0.4", linestyle=":", linewidth=1.2)
        ax.annotate(
            name, (0.99, curve.hz[0]), xycoords=("axes fraction", "data"), ha="right",
            va="bottom", fontsize=8,
        )  # fmt: skip
    for time, frequency, label in passage_groups(s):
        ax.plot(time, frequency, marker="s", color="black", markerfacecolor="white")
        late = time > 0.6 * s.t_end  # label to the left, inside the axes
        ax.annotate(
            f"{time:.1f} s: {label}",
            (time, frequency),
            xytext=(-8 if late else 8, 8),
            textcoords="offset points",
            ha="right" if late else "left",
            fontsize=8,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1},
        )
    ax.set_yscale("log")
    # a sheave's frequency starts from 0 at rest: keep the axis on the ropes' range
    ax.set_ylim(bottom=max(ax.get_ylim()[0], 0.3 * float(freqs.min())))
    lo, hi = ax.get_ylim()
    ticks = sorted(set(FREQUENCY_TICKS) | set(excitation_frequencies(s)))
    ax.yaxis.set_major_locator(FixedLocator([f for f in ticks if lo <= f <= hi]))
    ax.yaxis.set_major_formatter(plt.FuncFormatter(lambda f, _: f"{f:g}"))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("first natural frequency [Hz]")
    ax.set_title("First natural frequency of each rope (paper Figs. 8/10); squares: passages")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left")
    return fig

"""The validation report: a multi-page PDF and one PNG per page beside it.

matplotlib is imported inside the functions (with the non-interactive Agg backend), so
importing :mod:`validate` for a headless check never loads it. Every overlay uses line
style and markers as well as colour, so the pages read in black and white. Tables,
legends and titles are built from the registries (channels, metrics, gates, models), so
a newly registered metric or channel appears without a change here.
"""

from __future__ import annotations

import datetime as _dt
import platform
import textwrap
from importlib import metadata
from pathlib import Path

import numpy as np

from hoist.core.channels import COMPARED_CHANNEL_INFO, METRIC_INFO, SHEAVE_CHANNEL_INFO
from hoist.core.files import atomic_paths
from hoist.core.models import MODELS
from hoist.core.passages import (
    excitation_curves,
    excitation_frequencies,
    first_frequencies,
    resonance_passages,
    zoom_windows,
)
from hoist.core.scenario import REFERENCE
from hoist.validate.convergence import FAMILIES, SAFETY_ASSUMED, SAFETY_OBSERVED
from hoist.validate.gate import metric_rows
from hoist.validate.metrics import COMPUTATIONS, FILTERED_CHANNELS, SYMMETRIC_METRICS
from hoist.validate.pairs import PAPER_MODEL
from hoist.validate.validation import Validation

PAGE = (11.69, 8.27)  # A4 landscape, inches
#: reference: solid black; compared model: dashed, open circles every few points;
#: the paper's formulation: thin dash-dot blue
STYLE_REF = {"color": "black", "linestyle": "-", "linewidth": 1.1}
STYLE_OTHER = {
    "color": "tab:red",
    "linestyle": "--",
    "linewidth": 1.0,
    "marker": "o",
    "markersize": 3.5,
    "markerfacecolor": "none",
}
STYLE_PAPER = {"color": "tab:blue", "linestyle": "-.", "linewidth": 0.8}
#: the foreign reference (--reference) beside the compared pair: thin solid green
STYLE_DATA = {"color": "tab:green", "linestyle": "-", "linewidth": 0.9}
PACKAGES = ("hoist-xval", "numpy", "scipy", "matplotlib", "exudyn", "pybullet")
#: readable ticks of the logarithmic frequency axis, Hz
FREQUENCY_TICKS = (0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 50.0, 100.0)
#: the late zoom covers this fraction of the run before its end
LATE_ZOOM = 0.07
VERDICT_COLOUR = {True: "tab:green", False: "tab:red"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def package_versions() -> dict[str, str]:
    """Installed versions of the packages that produced the numbers."""
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _other_style(n_points: int) -> dict:
    return {**STYLE_OTHER, "markevery": max(n_points // 40, 1)}


def _model_settings(meta: dict) -> str:
    skip = {"model", "wall_time_s", "scenario", "partial", "warnings"}
    items = [
        f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
        for k, v in meta.items()
        if k not in skip and not isinstance(v, (dict, list))
    ]
    return ", ".join(items) or "(no settings recorded)"


def _unit(channel: str) -> str:
    return COMPARED_CHANNEL_INFO[channel].unit


def _table(ax, header, rows, widths, fontsize=8.0, colours=None):
    """A table filling ``ax`` whose cells wrap at ``widths`` characters per column.

    ``colours`` maps (row, column) of ``rows`` to a text colour.
    """
    ax.axis("off")
    wrapped = [
        [textwrap.wrap(str(x), w) or [""] for x, w in zip(r, widths, strict=True)] for r in rows
    ]
    heights = [1] + [max(len(cell) for cell in r) for r in wrapped]
    text = [["\n".join(cell) for cell in r] for r in wrapped]
    table = ax.table(
        cellText=text,
        colLabels=header,
        colWidths=[w / sum(widths) for w in widths],
        loc="upper left",
        cellLoc="left",
        colLoc="left",
    )
    table.auto_set_font_size(False)
    table.set_fontsize(fontsize)
    unit = 1.0 / max(sum(heights), 1)
    for (i, j), cell in table.get_celld().items():
        cell.set_height(unit * heights[i] * 0.98)
        cell.set_linewidth(0.4)
        cell.PAD = 0.02
        if i == 0:
            cell.set_text_props(weight="bold")
            cell.set_facecolor("0.92")
        elif colours and (i - 1, j) in colours:
            cell.get_text().set_color(colours[i - 1, j])
    return table


def _overlay(ax, v: Validation, channel: str, lo: float = -np.inf, hi: float = np.inf):
    """Reference, compared model, the foreign reference (with ``--reference``) and (for
    u1, u2) the paper's formulation on [lo, hi]."""
    c = v.comparison
    sel = (c.t >= lo) & (c.t <= hi)
    t = c.t[sel]
    ax.plot(t, c.reference[channel][sel], label=v.labels[c.reference_model], **STYLE_REF)
    ax.plot(t, c.other[channel][sel], label=v.labels[c.other_model], **_other_style(t.size))
    data = next((r for r in v.pairs.values() if channel in r.reference), None)
    if data is not None:
        dsel = (data.t >= lo) & (data.t <= hi)
        ax.plot(
            data.t[dsel], data.reference[channel][dsel], label=v.labels[REFERENCE], **STYLE_DATA
        )
    paper = v.paper
    if paper is not None and channel in ("u1", "u2"):
        psel = (paper.t >= lo) & (paper.t <= hi)
        ax.plot(
            paper.t[psel], paper.other[channel][psel], label=v.labels[PAPER_MODEL], **STYLE_PAPER
        )
    ax.grid(alpha=0.3)


def title_page(plt, v: Validation):
    """Summary: the verdict, the compared models, key numbers, the headline overlay, warnings."""
    s = v.scenario
    fig = plt.figure(figsize=PAGE)
    fig.text(0.04, 0.95, f"Cross-validation report: {s.name}", fontsize=16, weight="bold")
    fig.text(0.04, 0.92, s.description, fontsize=9)
    verdict = "PASS" if v.passed and not v.partial else "FAIL"
    fig.text(
        0.04, 0.82, verdict, fontsize=44, weight="bold", color=VERDICT_COLOUR[verdict == "PASS"]
    )
    failed = sum(not r.passed for r in v.gates)
    status = [f"{len(v.gates) - failed} of {len(v.gates)} gates within tolerance ({v.gate_source})"]
    if v.convergence is not None:
        status.append("convergence: " + v.convergence.headline())
        if v.convergence.budget is not None:
            status.append("error budget: " + v.convergence.budget.verdict())
    else:
        status.append("convergence study not run: the numerical uncertainties are not estimated")
    status.append(
        f"{_dt.datetime.now(_dt.UTC):%Y-%m-%d %H:%M UTC}; settings and versions: appendix"
    )
    wrapped = [line for text in status for line in textwrap.wrap(text, 80)]
    fig.text(0.20, 0.895, "\n".join(wrapped), fontsize=8.5, va="top")

    rows = []
    for name, h in v.histories.items():
        wall = float(h.meta.get("wall_time_s", np.nan))
        how = "stored" if name in v.stored else "run now"
        role = {v.comparison.reference_model: "reference", v.comparison.other_model: "compared"}
        run = "data" if name == REFERENCE else f"{wall:.1f} s ({how})"
        rows.append([name, role.get(name, "beside"), v.labels.get(name, name), run])
    if REFERENCE in v.histories:
        meta = v.histories[REFERENCE].meta
        fig.text(
            0.04,
            0.605,
            f"reference {meta.get('name', REFERENCE)}: {meta.get('source', '?')}, SHA-256 "
            f"{meta.get('source_sha256', 'not recorded')}\nmapping "
            f"{meta.get('mapping_file') or 'not recorded'}",
            fontsize=7,
            va="top",
            family="monospace",
        )
    _table(
        fig.add_axes([0.04, 0.62, 0.53, 0.15]),
        ["model", "role", "settings", "run time"],
        rows,
        [11, 9, 46, 19],
    )

    gate_rows, colours = [], {}
    for k, r in enumerate(v.gates):
        g = r.gate
        where = g.channel if g.pair == "models" else f"{g.channel} ({g.pair})"
        gate_rows.append(
            [where, g.metric, f"{r.actual:{COMPUTATIONS[g.metric].format}}", g.tolerance, r.verdict]
        )
        colours[k, 4] = VERDICT_COLOUR[r.passed]
    height = min(0.48, 0.03 * (len(gate_rows) + 1))
    _table(
        fig.add_axes([0.04, 0.56 - height, 0.53, height]),
        ["channel", "metric", "actual", "tolerance", "verdict"],
        gate_rows,
        [16, 24, 10, 10, 7],
        colours=colours,
    )

    ax = fig.add_axes([0.67, 0.50, 0.31, 0.31])
    lo, hi = response_windows(v, "u1")[-1]
    _overlay(ax, v, "u1", lo, hi)
    ax.set_xlabel("time t [s]", fontsize=8)
    ax.set_ylabel(f"u1 [{_unit('u1')}]", fontsize=8)
    ax.set_title(f"u1, rope 1's lower end, {lo:.0f}-{hi:.0f} s (whole run: page 3)", fontsize=9)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(0.0, -0.16))

    warnings = v.warnings()
    lines = ["Warnings:"] + (
        [f"- {w}" for w in warnings] if warnings else ["- none: no model-validity warning"]
    )
    # skipped levels are notes, as on the terminal: they do not question the verdict
    lines += ["Notes:"] + [f"- {n}" for n in v.notes()] if v.notes() else []
    text = "\n".join(
        line for item in lines for line in textwrap.wrap(item, 70, subsequent_indent="  ")
    )
    fig.text(0.64, 0.33, text, fontsize=7.5, va="top")
    return fig


def appendix_page(plt, v: Validation):
    """The full scenario and model settings, the comparison set-up and package versions."""
    s, c = v.scenario, v.comparison
    asymmetric = [m for m in METRIC_INFO if m not in SYMMETRIC_METRICS]
    lines = [
        f"scenario      {s.name}: {s.description}",
        "rope          rho = {:g} kg/m, mu = {:g} s, EA = {:g} / {:g} N".format(
            s.rope.density, s.rope.damping, *s.rope.axial_stiffness
        ),
        f"conveyance    {s.conveyance.mass:g} kg; lever {s.lever.length:g} m, {s.lever.mass:g} kg",
        f"motion        {s.motion.kind}: {s.motion.initial_length:g} m + {s.motion.travel:g} m, "
        f"peak {s.motion.profile.peak_speed:.4g} m/s, "
        f"{s.motion.profile.peak_acceleration:.4g} m/s^2"
        + (f", jerk {s.motion.jerk:g} m/s^3" if s.motion.kind == "s-curve" else "")
        + (f", log {s.motion.file.name}" if s.motion.kind == "table" else "")
        + f", {s.t_end:g} s",
        "excitation    "
        + "; ".join(
            f"e{i + 1}: "
            + (
                ", ".join(
                    f"{a:g} sin(2 pi {f:g} t + {p:.3g})"
                    for a, f, p in zip(e.amplitude, e.frequency, e.phase, strict=True)
                )
                if e.kind in ("sine", "sines")
                else f"sheave R = {e.radius:g} m, "
                + ", ".join(
                    f"{a:g} sin({n} theta + {p:.3g})"
                    for a, n, p in zip(e.eccentricity, e.order, e.phase, strict=True)
                )
                if e.kind == "sheave"
                else e.kind
            )
            for i, e in enumerate(s.excitation)
        ),
        "",
    ]
    for name, h in v.histories.items():
        text = f"{name:<13} {v.labels.get(name, name)}; {_model_settings(h.meta)}"
        lines += textwrap.wrap(text, width=120, subsequent_indent=" " * 14)
    lines += [
        "",
        f"reference     {c.reference_model} ({', '.join(asymmetric)} are normalised by it;",
        "              the other metrics do not depend on which model is the reference)",
        f"window        {c.t[0]:g} s to {c.t[-1]:g} s, {c.t[1] - c.t[0]:g} s samples",
        f"filtered      {', '.join(FILTERED_CHANNELS)}: rigid-body value subtracted, "
        "(M/2)(g - a) at the lever and (M/2)(g - a) + rho l_i (g - a_i) at sheave i,",
        "              a = (a1 + a2)/2 for ac; then zero-phase Butterworth low-pass at "
        f"{c.lowpass_hz:g} Hz (order 4 each way, -6 dB at the cut-off):",
        "              removes the lumped model's release ripple (one segment every dx / v s)",
        "",
        "packages      " + ", ".join(f"{k} {ver}" for k, ver in package_versions().items()),
    ]
    fig = plt.figure(figsize=PAGE)
    fig.suptitle("Appendix: settings and versions", fontsize=14, x=0.05, ha="left")
    fig.text(0.05, 0.91, "\n".join(lines), family="monospace", fontsize=8, va="top")
    return fig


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


def criteria_page(plt, v: Validation):
    """Rope safety: each rope's sheave tension envelope per model with the static tension,
    the limits drawn, and the safety numbers."""
    from hoist.core.criteria import limits_text, safety_lines, static_sheave_tension

    s = v.scenario
    limits = s.criteria
    fig, axes = plt.subplots(2, 1, figsize=PAGE, sharex=True)
    fig.suptitle("Rope safety: tension at the head sheave (unfiltered) and at the lever")
    compared = [name for name in MODELS if name in v.histories]
    # thin lines without markers: the envelopes of fast oscillations
    styles = [{"color": "black", "linestyle": "-"}, {"color": "tab:red", "linestyle": "--"}]
    table = []
    for rope, ax in enumerate(axes):
        for name, style in zip(compared, styles, strict=False):
            h = v.histories[name]
            if f"Ttop{rope + 1}" in h.channels:
                top = h[f"Ttop{rope + 1}"] / 1e3
                ax.plot(h.t, top, label=f"{name}: sheave", lw=0.7, **style)
            ax.plot(
                h.t, h[f"T{rope + 1}"] / 1e3, label=f"{name}: lever", lw=0.4, alpha=0.5, **style
            )
        t = v.histories[compared[0]].t
        static = static_sheave_tension(s, rope, t)
        ax.plot(t, static / 1e3, color="tab:green", linewidth=1.0, label="static at the sheave")
        breaking = s.rope.breaking_load
        if breaking is not None and limits.min_safety_factor is not None:
            allowed = breaking[rope] / limits.min_safety_factor / 1e3
            ax.axhline(allowed, color="tab:red", linestyle="--", linewidth=1.0)
            ax.annotate(
                f"breaking load / min_safety_factor = {allowed:.4g} kN",
                (0.01, allowed),
                xycoords=("axes fraction", "data"),
                va="bottom",
                fontsize=7,
                color="tab:red",
            )
        if limits.max_dynamic_factor is not None:
            ax.plot(
                t,
                limits.max_dynamic_factor * static / 1e3,
                color="tab:red",
                linestyle=":",
                linewidth=1.0,
                label=f"max_dynamic_factor x static ({limits.max_dynamic_factor:g})",
            )
        if limits.min_tension is not None:
            ax.axhline(limits.min_tension / 1e3, color="tab:red", linestyle="-.", linewidth=1.0)
        ax.set_ylabel(f"rope {rope + 1} tension [kN]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, loc="lower right", ncol=2)
    for name, found in v.criteria.items():
        table += [f"{name} {line}" for line in safety_lines(found)]
        table += [f"{name}: VIOLATED {w}" for w in found["violations"]]
    verdict = "PASS" if v.criteria_passed else "FAIL"
    table.insert(0, f"criteria: {limits_text(limits.limits)}; {verdict}")
    axes[-1].set_xlabel("time t [s]")
    fig.text(0.06, 0.005, "\n".join(table), fontsize=7, va="bottom", family="monospace")
    fig.subplots_adjust(bottom=0.08 + 0.022 * len(table))
    return fig


def response_windows(v: Validation, channel: str) -> list[tuple[float, float]]:
    """Zooms: the resonance passages (or the peak) and the end of the run."""
    c = v.comparison
    windows = zoom_windows(v.scenario)
    if not windows:
        tp = c.metrics[channel].peak_reference[1]
        half = min(15.0, 0.25 * (c.t[-1] - c.t[0]))
        windows = [(max(tp - half, c.t[0]), min(tp + half, c.t[-1]))]
    late = (c.t[-1] - LATE_ZOOM * (c.t[-1] - c.t[0]), c.t[-1])
    if windows[-1][1] >= late[0]:
        windows[-1] = (windows[-1][0], late[1])
    else:
        windows.append(late)
    return [(max(lo, c.t[0]), hi) for lo, hi in windows]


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


def response_page(plt, v: Validation, channel: str):
    """Fig. 6-style overlay of one channel: whole run, zooms at the passages and the end, error."""
    from matplotlib.ticker import MaxNLocator

    c = v.comparison
    unit = _unit(channel)
    windows = response_windows(v, channel)
    fig = plt.figure(figsize=PAGE)
    grid = fig.add_gridspec(3, len(windows), height_ratios=[1.2, 1.0, 0.7], hspace=0.5)
    full = fig.add_subplot(grid[0, :])
    _overlay(full, v, channel)
    for lo, hi in windows:
        full.axvspan(lo, hi, color="0.88", zorder=0)
    full.set_ylabel(f"{channel} [{unit}]")
    full.legend(loc="upper left", fontsize=7)
    m = c.metrics[channel].values
    title = (
        f"{COMPARED_CHANNEL_INFO[channel].meaning}: {c.other_model} against {c.reference_model} "
        f"rel_l2 {m['rel_l2']:.3g}, correlation {m['correlation']:.5f}"
    )
    if v.paper is not None:
        title += f"; paper's formulation rel_l2 {v.paper.value(channel, 'rel_l2'):.3g}"
    full.set_title(title, fontsize=9)
    passages = passage_groups(v.scenario)
    for k, (lo, hi) in enumerate(windows):
        ax = fig.add_subplot(grid[1, k])
        _overlay(ax, v, channel, lo, hi)
        for time, _, label in passages:
            if lo <= time <= hi:
                ax.axvline(time, color="0.4", linestyle=":", linewidth=1.0)
                ax.annotate(
                    label,
                    (time, 0.02),
                    xycoords=("data", "axes fraction"),
                    xytext=(3, 0),
                    textcoords="offset points",
                    rotation=90,
                    va="bottom",
                    fontsize=6.5,
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1},
                )
        ax.xaxis.set_major_locator(MaxNLocator(5))
        what = "end of the run" if hi >= c.t[-1] else "passage"
        ax.set_title(f"{what}, {lo:.0f}-{hi:.0f} s", fontsize=8.5)
        ax.set_ylabel(f"{channel} [{unit}]", fontsize=8)
        ax.tick_params(labelsize=7)
    err = fig.add_subplot(grid[2, :], sharex=full)
    err.plot(c.t, c.other[channel] - c.reference[channel], color="black", linewidth=0.8)
    err.set_ylabel(f"{c.other_model} - {c.reference_model}\n[{unit}]", fontsize=8)
    err.set_xlabel("time t [s]")
    err.grid(alpha=0.3)
    fig.suptitle(
        f"Longitudinal response {channel} (paper Fig. 6 style); dotted: a rope's first "
        "natural frequency equals an excitation frequency",
        fontsize=11,
    )
    return fig


#: the paper-ready Fig. 6: a column wide, two panels, vector PDF and a 300 dpi PNG
PAPER_FIGURE_SIZE = (6.5, 5.2)
PAPER_FIGURE_DPI = 300


def paper_figure(plt, v: Validation):
    """Fig. 6 for a paper: (a) u1 and (b) u2 of both compared models (and the paper's
    formulation), the chain's curve drawn over the reference with markers, a legend
    that reads at print size, and the time window in the caption when the comparison
    does not start at t = 0."""
    c = v.comparison
    fig, axes = plt.subplots(2, 1, figsize=PAPER_FIGURE_SIZE, sharex=True, layout="constrained")
    for ax, channel, letter in zip(axes, ("u1", "u2"), "ab", strict=True):
        _overlay(ax, v, channel)
        for line in ax.get_lines()[1:]:
            line.set_zorder(3)  # the compared curves over the reference
        ax.set_ylabel(f"{channel} [{_unit(channel)}]", fontsize=10)
        ax.tick_params(labelsize=9)
        ax.text(0.01, 0.96, f"({letter})", transform=ax.transAxes, fontsize=11, va="top")
    axes[0].legend(fontsize=8, loc="lower left", bbox_to_anchor=(0.0, 1.02), ncol=1)
    axes[1].set_xlabel("time t [s]", fontsize=10)
    t_start = v.scenario.validate.t_start
    if t_start > 0.0:
        axes[1].annotate(
            f"compared from t = {t_start:g} s to {c.t[-1]:g} s (validate.t_start)",
            (1.0, -0.32),
            xycoords="axes fraction",
            ha="right",
            fontsize=8,
        )
    return fig


def write_paper_figure(v: Validation, stem: Path) -> list[Path]:
    """``<stem>_fig6.pdf`` (vector) and ``<stem>_fig6.png`` (300 dpi), written together."""
    plt = _pyplot()
    pdf = stem.with_name(f"{stem.name}_fig6.pdf")
    png = stem.with_name(f"{stem.name}_fig6.png")
    fig = paper_figure(plt, v)
    with atomic_paths(pdf, png) as (pdf_tmp, png_tmp):
        fig.savefig(pdf_tmp)
        fig.savefig(png_tmp, dpi=PAPER_FIGURE_DPI)
    plt.close(fig)
    return [pdf, png]


def _channel_page(plt, v: Validation, channels, title: str, note: str):
    c = v.comparison
    fig, axes = plt.subplots(len(channels), 1, figsize=PAGE, sharex=True, squeeze=False)
    axes = axes[:, 0]
    fig.suptitle(title, fontsize=11)
    for ax, ch in zip(axes, channels, strict=True):
        _overlay(ax, v, ch)
        ax.set_ylabel(f"{ch} dyn. [{_unit(ch)}]")
        m = c.metrics[ch].values
        ax.set_title(
            f"{COMPARED_CHANNEL_INFO[ch].meaning}: rel_l2 {m['rel_l2']:.3g}, "
            f"correlation {m['correlation']:.5f}",
            fontsize=8.5,
        )
    axes[0].legend(loc="upper left", fontsize=7)
    axes[-1].set_xlabel("time t [s]")
    fig.text(0.5, 0.005, note, ha="center", va="bottom", fontsize=8)
    return fig


def _lever_inertia(mass: float) -> str:
    """The footnote's qualifier of the equal load share, from the lever's real mass."""
    return "the lever is massless" if mass == 0.0 else f"up to the inertia of its {mass:g} kg"


def filtered_page(plt, v: Validation):
    """Overlay of the low-passed dynamic parts of ac, T1 and T2."""
    channels = [
        ch
        for ch in FILTERED_CHANNELS
        if ch not in SHEAVE_CHANNEL_INFO and ch in v.comparison.metrics
    ]
    return _channel_page(
        plt,
        v,
        channels,
        "Dynamic part of the conveyance acceleration and the lever tensions, rigid-body "
        f"part (M/2)(g - a) removed, zero-phase low-pass {v.comparison.lowpass_hz:g} Hz",
        "T1 and T2 repeat ac: the lever's moment balance shares the load equally between "
        f"its ends ({_lever_inertia(v.scenario.lever.mass)}), and the vertical balance gives "
        "T1 + T2 = M (g - ac), so each dynamic tension is -(M/2) ac.",
    )


def sheave_page(plt, v: Validation):
    """Overlay of the low-passed dynamic tensions at the head sheaves."""
    channels = [ch for ch in SHEAVE_CHANNEL_INFO if ch in v.comparison.metrics]
    return _channel_page(
        plt,
        v,
        channels,
        "Dynamic tension at the head sheaves, rigid part (M/2)(g - a) + rho l_i (g - a_i) "
        f"removed, zero-phase low-pass {v.comparison.lowpass_hz:g} Hz",
        "Galerkin: from the momentum balance of the whole rope; chain: the force of the top "
        "bushing. The low-pass removes the release ripple at v / dx.",
    )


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


def _metric_table(ax, comparison, title: str):
    channels = list(comparison.metrics)
    rows = [[name, *values, unit] for name, values, unit in metric_rows(comparison)]
    _table(ax, ["metric", *channels, "unit"], rows, [24] + [10] * len(channels) + [8], fontsize=7)
    ax.set_title(title, fontsize=9, loc="left")


def metrics_page(plt, v: Validation, pairs: list[str]):
    """The metric tables of ``pairs`` (two to a page), channels a reference lacks named."""
    from hoist.validate.gate import not_in_reference

    fig = plt.figure(figsize=PAGE)
    fig.suptitle("Agreement metrics", fontsize=14, x=0.04, ha="left")
    tall = 0.85 / len(pairs)
    for k, pair in enumerate(pairs):
        c = v.comparisons[pair]
        missing = not_in_reference(pair, c)
        title = (
            f"{pair}: {v.labels[c.other_model]} against {v.labels[c.reference_model]} "
            f"(reference), {c.t[0]:g} to {c.t[-1]:g} s"
        )
        if missing:
            title += f"; not in the reference: {', '.join(missing)}"
        top = 0.92 - k * tall
        _metric_table(fig.add_axes([0.04, top - tall + 0.05, 0.92, tall - 0.08]), c, title)
    fig.text(
        0.04,
        0.015,
        "* normalised by the reference. max_error and peaks in the channel unit; "
        f"{', '.join(FILTERED_CHANNELS)} as dynamic parts low-passed at "
        f"{v.comparison.lowpass_hz:g} Hz.",
        fontsize=7.5,
    )
    return fig


def gates_page(plt, v: Validation):
    """The gate verdicts with their reasons."""
    fig = plt.figure(figsize=PAGE)
    fig.suptitle(f"Gates (tolerances from the {v.gate_source})", fontsize=14, x=0.04, ha="left")
    fig.text(
        0.04,
        0.91,
        "compared: " + " | ".join(v.labels[m] for m in (*MODELS, REFERENCE) if m in v.histories),
        fontsize=9,
    )
    rows, colours = [], {}
    for k, r in enumerate(v.gates):
        g = r.gate
        unit = METRIC_INFO[g.metric].unit
        unit = _unit(g.channel) if unit == "channel" else unit
        rows.append(
            [g.pair, g.channel, g.metric, f"{r.actual:.6g}", unit, g.tolerance, r.verdict, g.reason]
        )
        colours[k, 6] = VERDICT_COLOUR[r.passed]
    for u in v.unchecked:
        g = u.gate
        rows.append([g.pair, g.channel, g.metric, "-", "", g.tolerance, u.why, g.reason])
    height = min(
        0.84, 0.045 * (len(rows) + 1) + 0.01 * sum(len(g.gate.reason) // 60 for g in v.gates)
    )
    _table(
        fig.add_axes([0.04, 0.88 - height, 0.92, height]),
        ["pair", "channel", "metric", "actual", "unit", "tolerance", "verdict", "reason"],
        rows,
        [11, 7, 22, 11, 5, 10, 7, 62],
        colours=colours,
    )
    return fig


def vv20_page(plt, v: Validation):
    """The V&V 20 statement: the table, and u1 of the compared model in its input band."""
    from hoist.validate.vv20 import METHOD, VV20_COLUMNS, K, vv20_rows

    study = v.vv20
    fig = plt.figure(figsize=PAGE)
    gated = (
        "a gate ([validate] require_vv20)"
        if v.scenario.validate.require_vv20
        else ("reported, not gated")
    )
    fig.suptitle(
        f"V&V 20: |E| <= {K:g} u_val, u_val = sqrt(u_num^2 + u_input^2 + u_D^2) ({gated})",
        fontsize=13,
        x=0.04,
        ha="left",
    )
    fig.text(
        0.04,
        0.915,
        textwrap.fill(f"u_input: {METHOD}; inputs stepped: {', '.join(study.steps)}", 190),
        fontsize=7.5,
        va="top",
    )
    rows = vv20_rows(study)
    colours = {
        (k, VV20_COLUMNS.index("verdict")): VERDICT_COLOUR[s.holds]
        for k, s in enumerate(study.statements)
    }
    # both pairs (models, reference) make up to ~20 rows: the notes and the band below
    height = min(0.44, 0.022 * (len(rows) + 1))
    _table(
        fig.add_axes([0.04, 0.88 - height, 0.92, height]),
        list(VV20_COLUMNS),
        rows,
        [9, 27, 5, 10, 10, 10, 6, 10, 9, 8, 9],
        fontsize=7.0,
        colours=colours,
    )
    notes = "\n".join(textwrap.fill(f"- {n}", 170) for n in study.notes)
    fig.text(0.04, 0.865 - height, notes, fontsize=7.0, va="top")
    ax = fig.add_axes([0.07, 0.05, 0.9, 0.17])
    band = study.band
    sim = v.comparison.other_model
    t, u1, width = band["t"], band["u1"], K * band["u1_u_input"]
    ax.fill_between(
        t,
        u1 - width,
        u1 + width,
        color="tab:orange",
        alpha=0.35,
        linewidth=0,
        label=f"{v.labels[sim]} +- {K:g} u_input",
    )
    _overlay(ax, v, "u1")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("u1 (m)")
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title("u1 of both models, and the compared model's input band", fontsize=9)
    return fig


def convergence_page(plt, v: Validation):
    """Refinement plots by setting, the table, orders, the budget and the findings."""
    study = v.convergence
    fig = plt.figure(figsize=PAGE)
    fig.suptitle(
        "Convergence: each level against the other model's compared run "
        f"({' | '.join(study.compared.values())})",
        fontsize=10,
    )
    axes = {
        "modes": fig.add_axes([0.08, 0.58, 0.24, 0.32]),
        "segment_length": fig.add_axes([0.41, 0.58, 0.24, 0.32]),
        "time_step": fig.add_axes([0.74, 0.58, 0.24, 0.32]),
    }
    xlabels = {
        "modes": "Galerkin trial functions per rope n",
        "segment_length": "chain segment length dx [m]",
        "time_step": "time step h of the Galerkin model and the chain [ms]",
    }
    scale = {"modes": 1.0, "segment_length": 1.0, "time_step": 1e3}
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, ScalarFormatter

    for family in dict.fromkeys(r.family for r in study.rows):
        f = FAMILIES[family]
        rows = [r for r in study.rows if r.family == family]
        if family == "paper-model":
            for r in rows:
                axes["modes"].loglog(
                    [r.level],
                    [r.rel_l2["u1"]],
                    linestyle="none",
                    marker=f.marker,
                    color="tab:blue",
                    label="paper's formulation, u1",
                )
        if family == "lumped-dx-extrapolated":
            for ch, ls in (("u1", "-"), ("u2", "--")):
                axes["segment_length"].axhline(
                    rows[0].rel_l2[ch],
                    color="tab:blue",
                    linestyle=ls,
                    linewidth=0.8,
                    label=f"Richardson dx -> 0, {ch}",
                )
        if f.setting not in axes:
            continue
        ax = axes[f.setting]
        for ch, ls in (("u1", "-"), ("u2", "--")):
            ax.loglog(
                [r.level * scale[f.setting] for r in rows],
                [r.rel_l2[ch] for r in rows],
                linestyle=ls,
                marker=f.marker,
                color="black" if ch == "u1" else "0.45",
                markerfacecolor="none" if ch == "u2" else "black",
                label=f"{f.label.split(' =')[0]}, {ch}",
            )
    for key, ax in axes.items():
        ax.set_xlabel(xlabels[key], fontsize=8)
        ax.set_ylabel("rel. L2 distance of u to the other model", fontsize=8)
        levels = sorted(
            {r.level * scale[key] for r in study.rows if FAMILIES[r.family].setting == key}
        )
        if levels:
            ax.set_xticks(levels)
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3, which="both")
        if key != "modes":
            ax.invert_xaxis()  # finer to the right, as on the Galerkin axis
        if ax.has_data():
            ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{100 * y:.3g} %"))
            ax.yaxis.set_minor_formatter(NullFormatter())
            ax.legend(fontsize=6.5)
        else:
            ax.text(0.5, 0.5, "no levels", ha="center", transform=ax.transAxes)
    rows = []
    for r in study.rows:
        order = f"{r.observed_order:.2f}" if np.isfinite(r.observed_order) else ""
        unc = f"{r.uncertainty:.3g}" if np.isfinite(r.uncertainty) else ""
        wall = (
            "compared run" if r.compared and r.family != "paper-model" else f"{r.wall_time_s:.1f}"
        )
        if not np.isfinite(r.wall_time_s):
            wall = "estimate"
        rows.append(
            [r.family, r.label, f"{r.rel_l2['u1']:.4g}", f"{r.rel_l2['u2']:.4g}", order, unc, wall]
        )
    _table(
        fig.add_axes([0.04, 0.04, 0.52, 0.45]),
        ["family", "level", "rel_l2 u1", "rel_l2 u2", "order", "uncertainty", "run time s"],
        rows,
        [18, 28, 9, 9, 6, 10, 12],
        fontsize=6.5,
    )
    lines = []
    for name, est in study.estimates.items():
        if est.observed:
            order = f"observed order {est.order:.2f}"
        else:
            order = f"order {est.order:g} assumed" if np.isfinite(est.order) else "no order"
        lines.append(f"{name}: {order} ({est.note}; safety factor {est.safety:g})")
    if study.budget is not None:
        lines.append("Error budget: " + study.budget.verdict() + ".")
    for pair, budget in study.reference_budgets.items():
        lines.append(f"Error budget against the reference ({pair}): {budget.verdict()}.")
    violations = study.violations()
    lines.append("Verdict: " + ("converging." if not violations else "NOT CONVERGING:"))
    lines += violations + study.findings() + study.notes
    lines += [
        "",
        "rel_l2: ||u_level - u_other|| / ||u_other|| over the comparison window, u_other the "
        "other model's compared run; uncertainty: the level's distance to the Richardson "
        f"estimate of its family, u1 and u2 together, times Roache's factor of safety "
        f"({SAFETY_OBSERVED:g} with an order fitted to three or more levels, {SAFETY_ASSUMED:g} "
        "with two and the formal order assumed: 1 in dx, 2 in h; ASME V&V 20).",
        f"Allowed worsening: a refinement may raise rel_l2 by at most {study.slack:g} "
        f"(absolute, i.e. {study.slack:.1%} of the reference's norm) before its family counts "
        "as not converging. as-specified: the scenario file's own [galerkin] settings; "
        "paper's formulation: sine basis, n = 10, strong-form damping.",
    ]
    text = "\n".join(ln for item in lines for ln in (textwrap.wrap(item, 78) or [""]))
    fig.text(0.59, 0.49, text, fontsize=7, va="top")
    return fig


def _pages(v: Validation):
    """(slug, builder) of every page, in order."""
    pages = [
        ("title", title_page),
        ("motion", motion_page),
        *(
            (f"response_{ch}", lambda plt, v, ch=ch: response_page(plt, v, ch))
            for ch in ("u1", "u2")
            if ch in v.comparison.metrics
        ),
        ("filtered", filtered_page),
    ]
    if any(ch in v.comparison.metrics for ch in SHEAVE_CHANNEL_INFO):
        pages.append(("sheave", sheave_page))
    pages += [("frequencies", frequency_page), ("criteria", criteria_page)]
    pairs = list(v.comparisons)
    for k in range(0, len(pairs), 2):
        shown = pairs[k : k + 2]
        slug = "metrics" if k == 0 else f"metrics_{'_'.join(shown)}"
        pages.append((slug, lambda plt, v, shown=shown: metrics_page(plt, v, shown)))
    pages.append(("gates", gates_page))
    if v.convergence is not None:
        pages.append(("convergence", convergence_page))
    if v.vv20 is not None:
        pages.append(("vv20", vv20_page))
    pages.append(("appendix", appendix_page))
    return pages


def write_report(v: Validation, path: Path, png: bool = True) -> list[Path]:
    """Write the PDF report to ``path`` and, with ``png``, ``<stem>_<page>.png`` beside it.

    Returns
    -------
    list of pathlib.Path
        The PDF first, then the PNG files (``<stem>_response_u1.png`` is the Fig. 6-style
        overlay), then (with ``png``) the paper-ready Fig. 6 (:func:`paper_figure`) as
        ``<stem>_fig6.pdf`` and ``<stem>_fig6.png``.
    """
    from matplotlib.backends.backend_pdf import PdfPages

    plt = _pyplot()
    path = Path(path)
    pages = list(_pages(v))
    pngs = [path.with_name(f"{path.stem}_{slug}.png") for slug, _ in pages] if png else []
    # all pages to temporaries, renamed together: a failed or killed run leaves the
    # earlier report and its PNGs untouched
    with atomic_paths(path, *pngs) as (pdf_tmp, *png_tmps):
        with PdfPages(pdf_tmp, metadata={"Title": f"hoist validate {v.scenario.name}"}) as pdf:
            for k, (_, build) in enumerate(pages):
                fig = build(plt, v)
                pdf.savefig(fig)
                if png:
                    fig.savefig(png_tmps[k], dpi=110)
                plt.close(fig)
    return [path, *pngs, *(write_paper_figure(v, path.with_suffix("")) if png else [])]

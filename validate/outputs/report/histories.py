"""The pages of the compared histories: the u1/u2 overlays with their zooms, the
paper-ready Fig. 6, and the filtered lever and sheave channels.
"""

from __future__ import annotations

from pathlib import Path

from hoist.core.channels import COMPARED_CHANNEL_INFO, SHEAVE_CHANNEL_INFO
from hoist.core.files import atomic_paths
from hoist.core.passages import zoom_windows
from hoist.validate.metrics import FILTERED_CHANNELS
from hoist.validate.outputs.report.layout import PAGE, _overlay, _pyplot, _unit
from hoist.validate.outputs.report.studies import passage_groups
from hoist.validate.validation import Validation

#: the late zoom covers this fraction of the run before its end
LATE_ZOOM = 0.07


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

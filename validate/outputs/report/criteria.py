"""The rope safety page: sheave and lever tensions against the scenario's criteria."""

from __future__ import annotations

from hoist.core.models import MODELS
from hoist.validate.outputs.report.layout import PAGE
from hoist.validate.validation import Validation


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

"""The appendix page: the scenario and model settings, the comparison set-up and the
package versions.
"""

from __future__ import annotations

import platform
import textwrap
from importlib import metadata

from hoist.core.channels import METRIC_INFO
from hoist.validate.metrics import FILTERED_CHANNELS, SYMMETRIC_METRICS
from hoist.validate.outputs.report.layout import PAGE
from hoist.validate.validation import Validation

PACKAGES = ("hoist-xval", "numpy", "scipy", "matplotlib", "exudyn", "pybullet")


def package_versions() -> dict[str, str]:
    """Installed versions of the packages that produced the numbers."""
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _model_settings(meta: dict) -> str:
    skip = {"model", "wall_time_s", "scenario", "partial", "warnings"}
    items = [
        f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
        for k, v in meta.items()
        if k not in skip and not isinstance(v, (dict, list))
    ]
    return ", ".join(items) or "(no settings recorded)"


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

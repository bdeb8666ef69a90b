"""What the samples say: scalar outputs of a run, bands over time, Sobol indices.

Pure numpy (and SALib for the indices); the CLI writes and draws what these return.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hoist.core.channels import COMPARED_CHANNELS
from hoist.core.errors import HoistError
from hoist.core.results import TimeHistory
from hoist.core.scenario import Scenario

#: the two-sided interval of bands and scalar summaries
INTERVAL = (2.5, 97.5)
#: the scalar outputs of one run: name -> (unit, meaning)
SCALAR_OUTPUTS = {
    "peak_u1": ("m", "largest |u1|"),
    "peak_u2": ("m", "largest |u2|"),
    "peak_sheave_tension": ("N", "largest head-sheave tension of either rope"),
    "dynamic_factor": (
        "-",
        "largest ratio of a rope's head-sheave tension to its static value (M/2 + rho l_i) g",
    ),
    "safety_factor": ("-", "the smaller rope.breaking_load / largest sheave tension of the ropes"),
}
#: at most this many time points in the bands (the output grid is thinned to it)
BAND_POINTS = 2001


def scalar_outputs(history: TimeHistory, scenario: Scenario) -> dict[str, float]:
    """The :data:`SCALAR_OUTPUTS` of one run (``safety_factor`` only with a breaking load):
    the worse rope's numbers of :func:`hoist.core.criteria.rope_safety`."""
    from hoist.core.criteria import rope_safety

    ropes = rope_safety(scenario, history)["ropes"]
    out = {f"peak_{c}": float(np.max(np.abs(history[c]))) for c in ("u1", "u2")}
    out["peak_sheave_tension"] = max(r["max_sheave_tension_N"] for r in ropes)
    out["dynamic_factor"] = max(r["dynamic_factor"] for r in ropes)
    if scenario.rope.breaking_load is not None:
        out["safety_factor"] = min(r["safety_factor"] for r in ropes)
    return out


def band_stride(samples: int) -> int:
    """Every how many output samples the bands keep (at most :data:`BAND_POINTS`)."""
    return max(1, -(-(samples - 1) // (BAND_POINTS - 1)))


def band_channels(history: TimeHistory) -> dict[str, np.ndarray]:
    """The compared channels of one run on the band grid (every ``band_stride`` sample)."""
    step = band_stride(len(history.t))
    return {"t": np.asarray(history.t[::step])} | {
        c: np.asarray(history[c][::step]) for c in COMPARED_CHANNELS
    }


@dataclass(frozen=True)
class Band:
    """Statistics of one channel over the runs, at each time of the band grid."""

    mean: np.ndarray
    std: np.ndarray
    low: np.ndarray
    high: np.ndarray


def band(runs: np.ndarray) -> Band:
    """Mean, standard deviation and the :data:`INTERVAL` percentiles over axis 0.

    Parameters
    ----------
    runs : ndarray, shape (runs, times)
        One channel of every completed run.
    """
    runs = np.asarray(runs, dtype=float)
    low, high = np.percentile(runs, INTERVAL, axis=0)
    # one run has no spread to estimate (numpy would warn and give NaN)
    std = runs.std(axis=0, ddof=1) if len(runs) > 1 else np.full(runs.shape[1], np.nan)
    return Band(runs.mean(axis=0), std, low, high)


def summary(values) -> dict[str, float]:
    """Mean, standard deviation (ddof 1) and the :data:`INTERVAL` percentiles of a scalar."""
    values = np.asarray(values, dtype=float)
    low, high = np.percentile(values, INTERVAL)
    return {
        "mean": float(values.mean()),
        "std": float(values.std(ddof=1)) if len(values) > 1 else float("nan"),
        "p2.5": float(low),
        "p97.5": float(high),
        "runs": int(len(values)),
    }


def sobol_indices(names, outputs, seed: int) -> dict[str, dict[str, float]]:
    """First-order and total Sobol indices with 95 % confidence half-widths (SALib).

    Parameters
    ----------
    names : sequence of str
        One per draw, in the design's column order.
    outputs : ndarray, shape (samples * (draws + 2),)
        One scalar per run of a Saltelli design (``calc_second_order = False``), in the
        design's order; every run must have completed.
    seed : int
        Seed of the bootstrap of the confidence intervals.

    Returns
    -------
    dict
        Name -> {"S1", "S1_conf", "ST", "ST_conf"}.
    """
    from SALib.analyze import sobol

    outputs = np.asarray(outputs, dtype=float)
    if not np.all(np.isfinite(outputs)):
        raise HoistError("Sobol indices need every run of the Saltelli design to complete")
    problem = {"num_vars": len(names), "names": list(names), "bounds": [[0.0, 1.0]] * len(names)}
    result = sobol.analyze(problem, outputs, calc_second_order=False, conf_level=0.95, seed=seed)
    return {
        name: {k: float(result[k][i]) for k in ("S1", "S1_conf", "ST", "ST_conf")}
        for i, name in enumerate(names)
    }

"""Synthetic model results for the validation tests: no solver needed."""

from __future__ import annotations

import numpy as np
import pytest

from hoist.core.overrides import CONVERGED_GALERKIN, converged_step
from hoist.core.provenance import RECORD, run_record
from hoist.core.results import TimeHistory
from hoist.core.scenario import Gate, load_scenario
from hoist.validate.metrics import rigid_body_part

RIPPLE_HZ = 10.0  # release ripple of 1 m segments at 10 m/s


@pytest.fixture
def scenario():
    """The paper's Fig. 6 case shortened to 60 s of a 150 m shaft, with two gates, its
    Galerkin settings those a validation compares (so that a synthetic result of it
    stands for the compared run)."""
    base = load_scenario("paper-fig6")
    gates = (
        Gate("u1", "rel_l2", max=0.05, reason="test: 5 % of the response", index=0),
        Gate("u2", "correlation", min=0.99, reason="test: in phase", index=1),
    )
    return (
        base.replace("motion", travel=150.0)
        .replace("output", t_end=60.0)
        .replace("validate", gates=gates, convergence=False)
        .replace(
            "galerkin",
            **CONVERGED_GALERKIN,
            time_step=converged_step(base.output.dt),
        )
    )


def synthetic(scenario, model, gain=1.0, lag=0.0, ripple=0.0):
    """A plausible result: decaying sines per rope plus rigid-body ac and tensions,
    recording ``scenario`` as its run's (as a model run does).

    Parameters
    ----------
    gain : float
        Amplitude factor of the dynamic part.
    lag : float
        Time lag of the dynamic part, s.
    ripple : float
        Amplitude of a 10 Hz release ripple on ac (m/s^2) and tensions (scaled to N).
    """
    t = scenario.times()
    ts = t - lag
    env = 1.0 - np.exp(-ts.clip(0.0) / 8.0)
    u1 = gain * 0.02 * env * np.sin(2 * np.pi * 0.5 * ts)
    u2 = gain * 0.03 * env * np.sin(2 * np.pi * 1.0 * ts)
    rigid = rigid_body_part(scenario, t)
    buzz = ripple * np.sin(2 * np.pi * RIPPLE_HZ * t)
    ac_dyn = gain * 0.2 * env * np.sin(2 * np.pi * 0.75 * ts)
    mass = scenario.suspended_mass
    channels = {
        "u1": u1,
        "u2": u2,
        "uc": 0.5 * (u1 + u2),
        "ac": rigid["ac"] + ac_dyn + buzz,
        "T1": rigid["T1"] - 0.5 * mass * (ac_dyn + buzz),
        "T2": rigid["T2"] - 0.5 * mass * (ac_dyn + buzz),
    }
    meta = {"model": model, "wall_time_s": 1.0, RECORD: run_record(scenario)}
    return TimeHistory(t=t, channels=channels, meta=meta)


@pytest.fixture
def pair(scenario):
    """Galerkin-like and lumped-like results that agree to about 1 %."""
    return {
        "galerkin": synthetic(scenario, "galerkin"),
        "lumped": synthetic(scenario, "lumped", gain=1.01, lag=0.002, ripple=0.05),
    }


@pytest.fixture
def synthesize():
    """The :func:`synthetic` factory, for tests that need results of their own."""
    return synthetic

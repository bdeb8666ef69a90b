"""Write pybullet_reference.npz: short runs of the PyBullet backend kept as the reference
that tests/lumped/test_pybullet_reference.py compares the backend with.

Generated once with the backend of commit 6ace2a9 (before the banded solve, the one-map
loads and the pendulum torques in the implicit solve); rerun only to extend the cases,
from that commit:

    python tests/lumped/data/make_pybullet_reference.py
"""

from pathlib import Path

import numpy as np

from hoist import lumped
from hoist.core.scenario import Excitation, load_scenario

WOBBLE = tuple(
    Excitation(kind="sine", amplitude=(0.01,), frequency=(0.8,), phase=(0.0,), index=i)
    for i in range(2)
)
#: channels compared (the axial ones; the lateral w1, w2 are not: see the test)
CHANNELS = ("u1", "u2", "ac", "T1", "T2", "Ttop1", "Ttop2", "released1", "released2")
#: numbers from the run's meta data compared
META = ("releases", "captures", "release_energy_J", "capture_energy_J", "steps")


def cases():
    """Name -> scenario: lowering (exact 10 m, the PyBullet defaults; whole 1 m), a deep
    chain of 60 bodies, hoisting up with captures (exact 5 m)."""
    paper = load_scenario("paper-fig6")
    defaults = paper.replace(lumped=paper.lumped.for_backend("pybullet"))
    up = (
        paper.replace("motion", initial_length=40.0, travel=-20.0, max_speed=6.0)
        .replace(excitation=WOBBLE)
        .replace("output", t_end=3.0)
    )
    return {
        "down_exact": defaults.replace("output", t_end=6.0),
        "deep_exact": defaults.replace("motion", initial_length=300.0, travel=100.0).replace(
            "output", t_end=1.0
        ),
        "down_whole": paper.replace("output", t_end=3.0).replace("lumped", backend="pybullet"),
        "up_exact": up.replace(
            "lumped", backend="pybullet", segment_length=5.0, top_segment="exact"
        ),
    }


def main() -> None:
    out = {}
    for name, scenario in cases().items():
        history = lumped.simulate(scenario)
        out[f"{name}/t"] = history.t
        for channel in CHANNELS:
            out[f"{name}/{channel}"] = history[channel]
        for key in META:
            out[f"{name}/meta/{key}"] = np.asarray(history.meta[key], dtype=float)
        print(name, history.t[-1], history.meta["steps"], history.meta["wall_time_s"])
    np.savez_compressed(Path(__file__).with_name("pybullet_reference.npz"), **out)


if __name__ == "__main__":
    main()

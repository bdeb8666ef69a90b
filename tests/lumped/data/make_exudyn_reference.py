"""Write exudyn_reference.npz: short runs of the Exudyn backend kept as the reference that
tests/lumped/test_exudyn_reference.py compares the backend with (to 1e-9 relative).

Generated once with the per-step Python drive of commit f04d0cd (the backend before the
scheduled drive); rerun only to extend the cases, from that commit:

    python tests/lumped/data/make_exudyn_reference.py
"""

from pathlib import Path

import numpy as np

from hoist import lumped
from hoist.core.scenario import Excitation, load_scenario

WOBBLE = tuple(
    Excitation(kind="sine", amplitude=(0.01,), frequency=(0.8,), phase=(0.0,), index=i)
    for i in range(2)
)
#: channels compared
CHANNELS = ("u1", "u2", "ac", "T1", "T2", "Ttop1", "Ttop2", "released1", "released2")
#: numbers from the run's meta data compared
META = ("releases", "captures", "release_energy_J", "capture_energy_J", "steps")


def cases():
    """Name -> scenario: lowering with both top segments, hoisting up with both (all at
    the 2 ms step they were generated with, now the exact span's default is 5 ms)."""
    paper = load_scenario("paper-fig6")
    up = (
        paper.replace("motion", initial_length=61.0, travel=-60.0, max_speed=6.0)
        .replace("conveyance", mass=40000.0)
        .replace(excitation=WOBBLE)
    )
    return {
        "down_whole": paper.replace("output", t_end=8.0),
        "down_exact": paper.replace("output", t_end=30.0).replace(
            "lumped", segment_length=10.0, top_segment="exact", time_step=0.002
        ),
        "up_whole": up,
        "up_exact": up.replace("lumped", segment_length=5.0, top_segment="exact", time_step=0.002),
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
    np.savez_compressed(Path(__file__).with_name("exudyn_reference.npz"), **out)


if __name__ == "__main__":
    main()

"""Write pybullet_reference.npz: short runs of the PyBullet backend kept as the reference
that tests/lumped/test_pybullet_reference.py compares the backend with (the axial
channels of reference_runs.py; the lateral w1, w2 are not kept, see the test).

Generated once with the backend of commit 6ace2a9 (before the banded solve, the one-map
loads and the pendulum torques in the implicit solve); rerun only to extend the cases,
from that commit:

    python tests/lumped/data/make_pybullet_reference.py
"""

from reference_runs import WOBBLE, write

from hoist.core.scenario import load_scenario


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


if __name__ == "__main__":
    write(cases(), "pybullet_reference.npz")

"""Write exudyn_reference.npz: short runs of the Exudyn backend kept as the reference that
tests/lumped/test_exudyn_reference.py compares the backend with (to 1e-9 relative).

Generated once with the per-step Python drive of commit f04d0cd (the backend before the
scheduled drive); rerun only to extend the cases, from that commit:

    python tests/lumped/data/make_exudyn_reference.py
"""

from reference_runs import WOBBLE, write

from hoist.core.scenario import load_scenario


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


if __name__ == "__main__":
    write(cases(), "exudyn_reference.npz")

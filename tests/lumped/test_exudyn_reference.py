"""The Exudyn backend reproduces, to 1e-9 relative, the runs of its earlier per-step
Python drive (tests/lumped/data/exudyn_reference.npz, written by the script beside it).

The drive is now scheduled in advance (tables read by Exudyn, Python only at the steps
where a segment is released or captured or a sample is taken), and the bushings and masses
are carried by block objects instead of one spring-damper and one mass per segment; the
physics must not move.
"""

import importlib.util
from pathlib import Path

import pytest

from hoist import lumped
from hoist.lumped.exudyn_backend import ExudynBackend

spec = importlib.util.spec_from_file_location(
    "reference_runs", Path(__file__).with_name("data") / "reference_runs.py"
)
runs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(runs)
make_ref = runs.script("make_exudyn_reference.py")

pytestmark = pytest.mark.exudyn
#: the physics must not move: round-off only
BOUND = 1e-9


@pytest.fixture(scope="module")
def reference():
    return runs.read("exudyn_reference.npz")


@pytest.mark.parametrize("case", sorted(make_ref.cases()))
def test_backend_reproduces_the_per_step_drive(case, reference):
    runs.assert_reproduces(lumped.simulate(make_ref.cases()[case]), case, reference, BOUND)


@pytest.mark.parametrize("case", sorted(make_ref.cases()))
def test_small_blocks_reproduce_it(case, reference):
    """Blocks of 3 segments: the reference runs cross block boundaries both ways (a
    block's first bushing switched on or off, the top spring moving to another node),
    which the default blocks never reach in these runs."""
    backend = ExudynBackend(block_segments=3)
    history = lumped.simulate(make_ref.cases()[case], backend=backend)
    runs.assert_reproduces(history, case, reference, BOUND)

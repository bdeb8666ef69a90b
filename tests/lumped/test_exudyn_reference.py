"""The Exudyn backend reproduces, to 1e-9 relative, the runs of its earlier per-step
Python drive (tests/lumped/data/exudyn_reference.npz, written by the script beside it).

The drive is now scheduled in advance (tables read by Exudyn, Python only at the steps
where a segment is released or captured or a sample is taken), and the bushings and masses
are carried by block objects instead of one spring-damper and one mass per segment; the
physics must not move.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from hoist import lumped
from hoist.lumped.exudyn_backend import ExudynBackend

DATA = Path(__file__).with_name("data")
spec = importlib.util.spec_from_file_location("make_ref", DATA / "make_exudyn_reference.py")
make_ref = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_ref)

pytestmark = pytest.mark.exudyn


@pytest.fixture(scope="module")
def reference():
    with np.load(DATA / "exudyn_reference.npz") as data:
        return dict(data)


def assert_reproduces(history, case, reference):
    np.testing.assert_array_equal(history.t, reference[f"{case}/t"])
    for channel in make_ref.CHANNELS:
        old, new = reference[f"{case}/{channel}"], history[channel]
        gap = np.linalg.norm(new - old) / np.linalg.norm(old)
        assert gap <= 1e-9, f"{channel}: relative L2 {gap:.2e}"
    for key in make_ref.META:
        old = reference[f"{case}/meta/{key}"]
        np.testing.assert_allclose(np.asarray(history.meta[key], dtype=float), old, rtol=1e-9)


@pytest.mark.parametrize("case", sorted(make_ref.cases()))
def test_backend_reproduces_the_per_step_drive(case, reference):
    assert_reproduces(lumped.simulate(make_ref.cases()[case]), case, reference)


@pytest.mark.parametrize("case", sorted(make_ref.cases()))
def test_small_blocks_reproduce_it(case, reference):
    """Blocks of 3 segments: the reference runs cross block boundaries both ways (a
    block's first bushing switched on or off, the top spring moving to another node),
    which the default blocks never reach in these runs."""
    backend = ExudynBackend(block_segments=3)
    assert_reproduces(lumped.simulate(make_ref.cases()[case], backend=backend), case, reference)

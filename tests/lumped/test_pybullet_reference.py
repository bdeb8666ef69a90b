"""The PyBullet backend reproduces the axial results of its earlier per-step code
(tests/lumped/data/pybullet_reference.npz, written by the script beside it at 6ace2a9).

Since then the chain's implicit solve is a banded Cholesky (RCM order) instead of a
sparse LU, the loads are spread by one sparse map and applied through map(): round-off
only, 2.4e-11 relative L2 at most on these channels (measured in one process against
6ace2a9). The implicit solve also predicts the pendulum torques PyBullet applies (see
test_pybullet.py): that corrects the lateral motion, which it moves by 1-35 %, and through
it u by up to 3.8e-6 (whole 1 m segments), the tensions and the energy book by up to
4e-9. The bound below (channels and meta data) is therefore 1e-5: a change of the axial
physics (the time error alone is 4e-4 at 2 ms) fails it.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from hoist import lumped

DATA = Path(__file__).with_name("data")
spec = importlib.util.spec_from_file_location("make_ref", DATA / "make_pybullet_reference.py")
make_ref = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_ref)

pytestmark = pytest.mark.pybullet
pytest.importorskip("pybullet")


@pytest.fixture(scope="module")
def reference():
    with np.load(DATA / "pybullet_reference.npz") as data:
        return dict(data)


@pytest.mark.parametrize("case", sorted(make_ref.cases()))
def test_backend_reproduces_the_earlier_axial_results(case, reference):
    history = lumped.simulate(make_ref.cases()[case])
    np.testing.assert_array_equal(history.t, reference[f"{case}/t"])
    for channel in make_ref.CHANNELS:
        old, new = reference[f"{case}/{channel}"], history[channel]
        gap = np.linalg.norm(new - old) / np.linalg.norm(old)
        assert gap <= 1e-5, f"{channel}: relative L2 {gap:.2e}, tol 1e-5"
    for key in make_ref.META:
        old = reference[f"{case}/meta/{key}"]
        np.testing.assert_allclose(np.asarray(history.meta[key], dtype=float), old, rtol=1e-5)

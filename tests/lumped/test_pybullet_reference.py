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

import pytest

from hoist import lumped

spec = importlib.util.spec_from_file_location(
    "reference_runs", Path(__file__).with_name("data") / "reference_runs.py"
)
runs = importlib.util.module_from_spec(spec)
spec.loader.exec_module(runs)
make_ref = runs.script("make_pybullet_reference.py")

pytestmark = pytest.mark.pybullet
pytest.importorskip("pybullet")


@pytest.fixture(scope="module")
def reference():
    return runs.read("pybullet_reference.npz")


@pytest.mark.parametrize("case", sorted(make_ref.cases()))
def test_backend_reproduces_the_earlier_axial_results(case, reference):
    runs.assert_reproduces(lumped.simulate(make_ref.cases()[case]), case, reference, 1e-5)

"""The backends' reference files: what they hold, how they are written, how a backend is
held to one.

Shared by ``make_exudyn_reference.py`` and ``make_pybullet_reference.py`` (run as scripts
from this folder, which puts it on the path) and by the tests that compare a backend with
their files (which load the scripts through :func:`script`).
"""

import importlib.util
import sys
from pathlib import Path

import numpy as np

from hoist import lumped
from hoist.core.scenario import Excitation

HERE = Path(__file__).resolve().parent
#: the up-trips' head excitation: 1 cm at 0.8 Hz on both ropes
WOBBLE = tuple(
    Excitation(kind="sine", amplitude=(0.01,), frequency=(0.8,), phase=(0.0,), index=i)
    for i in range(2)
)
#: channels compared
CHANNELS = ("u1", "u2", "ac", "T1", "T2", "Ttop1", "Ttop2", "released1", "released2")
#: numbers from the run's meta data compared
META = ("releases", "captures", "release_energy_J", "capture_energy_J", "steps")


def write(cases: dict, name: str) -> None:
    """Run every scenario of ``cases`` (name -> scenario) and keep them in ``name``."""
    out = {}
    for case, scenario in cases.items():
        history = lumped.simulate(scenario)
        out[f"{case}/t"] = history.t
        for channel in CHANNELS:
            out[f"{case}/{channel}"] = history[channel]
        for key in META:
            out[f"{case}/meta/{key}"] = np.asarray(history.meta[key], dtype=float)
        print(case, history.t[-1], history.meta["steps"], history.meta["wall_time_s"])
    np.savez_compressed(HERE / name, **out)


def read(name: str) -> dict:
    """The arrays of reference file ``name``."""
    with np.load(HERE / name) as data:
        return dict(data)


def assert_reproduces(history, case: str, reference: dict, bound: float) -> None:
    """``history`` has the reference's times, and every channel and meta number of
    ``case`` within ``bound`` relative (L2 for channels)."""
    np.testing.assert_array_equal(history.t, reference[f"{case}/t"])
    for channel in CHANNELS:
        old, new = reference[f"{case}/{channel}"], history[channel]
        gap = np.linalg.norm(new - old) / np.linalg.norm(old)
        assert gap <= bound, f"{channel}: relative L2 {gap:.2e}, tol {bound:g}"
    for key in META:
        old = reference[f"{case}/meta/{key}"]
        np.testing.assert_allclose(np.asarray(history.meta[key], dtype=float), old, rtol=bound)


def script(name: str):
    """The script ``name`` of this folder as a module (its cases); it imports this module
    by name, as when it runs from here."""
    if str(HERE) not in sys.path:
        sys.path.append(str(HERE))
    spec = importlib.util.spec_from_file_location(name.removesuffix(".py"), HERE / name)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module

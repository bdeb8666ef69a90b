"""What ``pip install`` puts into site-packages: one import package, ``hoist``.

The repository keeps its user-facing folders (``galerkin/``, ``lumped/``, ``validate/``)
at the top; ``pyproject.toml`` maps them under ``hoist``. A top-level ``validate`` would
collide with configobj's own ``validate`` module.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: what a source distribution would carry (the git work tree without build products)
IGNORED = shutil.ignore_patterns(
    ".git", ".venv", "build", "dist", "*.egg-info", "__pycache__", "reports", ".*_cache"
)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """A wheel built from a clean copy of the tree (stale build/ folders cannot leak in)."""
    work = tmp_path_factory.mktemp("wheel")
    source = work / "src"
    shutil.copytree(ROOT, source, ignore=IGNORED)
    done = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(work), str(source)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    (built,) = work.glob("*.whl")
    return built


def test_wheel_has_one_top_level_package(wheel):
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
    top = {n.split("/")[0] for n in names if not n.split("/")[0].endswith((".dist-info", ".data"))}
    assert top == {"hoist"}, f"top-level entries of {wheel.name}: {sorted(top)}"
    for module in (
        "hoist/galerkin/solver.py",
        "hoist/lumped/exudyn_backend.py",
        "hoist/validate/runner.py",
        "hoist/studies/sweep/run.py",
        "hoist/core/scenario/__init__.py",
        "hoist/core/schema/__init__.py",
        "hoist/core/presets/paper-fig6.toml",
        "hoist/validate/suites/ci.toml",
        "hoist/cli/__init__.py",
        "hoist/validate/outputs/report/__init__.py",
    ):
        assert module in names, f"{module} missing from {wheel.name}"


def test_configobj_validate_and_hoist_validate_both_import(tmp_path):
    """Outside the source tree, configobj's top-level validate and ours coexist."""
    pytest.importorskip("configobj")  # installed by the [test] extra
    code = (
        "import validate, hoist.validate, hoist.galerkin, hoist.lumped;"
        "print(validate.__file__); print(hoist.validate.__file__)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    theirs, ours = (Path(p).resolve() for p in done.stdout.split())
    assert ROOT not in theirs.parents, f"top-level validate came from the source tree: {theirs}"
    assert theirs != ours

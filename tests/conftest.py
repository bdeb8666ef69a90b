"""Shared test policy: the optional engines, and no stop request carried between tests.

Tests that need an optional engine carry its marker (``@pytest.mark.exudyn``,
``@pytest.mark.pybullet``). Without the engine they are skipped, except in CI
(``CI=true``), where the extras are installed on purpose and a missing engine must
fail the run instead of hiding its tests behind skips.
"""

import importlib.util
import os
import subprocess
import sys
from contextlib import contextmanager

import pytest

OPTIONAL_ENGINES = ("exudyn", "pybullet")


def pytest_runtest_setup(item):
    for engine in OPTIONAL_ENGINES:
        if item.get_closest_marker(engine) is None or importlib.util.find_spec(engine):
            continue
        reason = f"needs the {engine} extra: pip install 'hoist-xval[{engine}]'"
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI=true but {engine} is not installed ({reason})", pytrace=False)
        pytest.skip(reason)


@pytest.fixture(autouse=True)
def _no_stop_request_left_over():
    """A test that sends itself a stop signal must not stop the next test's solves."""
    from hoist.core import interrupt

    interrupt.reset()
    yield
    interrupt.reset()


#: a process holding the output folder argv[1] (as a run does) until its stdin closes
_HOLDER = (
    "import sys\n"
    "from hoist.core.files import hold_folder\n"
    "with hold_folder(sys.argv[1], '--out'):\n"
    "    print('held', flush=True)\n"
    "    sys.stdin.read()\n"
)


@pytest.fixture
def held_elsewhere():
    """``with held_elsewhere(folder) as holder``: ``folder`` held by another process (a
    :class:`subprocess.Popen`, its id ``holder.pid``) for the block."""

    @contextmanager
    def hold(folder):
        holder = subprocess.Popen(
            [sys.executable, "-c", _HOLDER, str(folder)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            assert holder.stdout.readline() == "held\n"
            yield holder
        finally:
            if holder.poll() is None:
                holder.stdin.close()
            holder.wait(timeout=30)

    return hold

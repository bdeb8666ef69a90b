"""Parameter sweeps of one model over scenario values, on local cores or a Dask cluster.

Modules
-------
spec
    The sweep spec (a base scenario, a model, ``[grid]`` and ``[latin_hypercube]`` over
    dotted scenario keys) read, checked and expanded into cases (:func:`load_sweep`).
table
    ``sweep.csv``: its columns, cell texts and the file appended row by row.
executors
    In this process, local worker processes, or a dask.distributed cluster.
run
    One case's run and row, the scheduler, and :func:`run_sweep`.
heatmap
    The heat map of result columns over two swept keys (matplotlib, lazily).
"""

from hoist.studies.sweep.file import toml_value
from hoist.studies.sweep.run import SweepSummary, run_sweep
from hoist.studies.sweep.spec import Case, SweepSpec, load_sweep
from hoist.studies.sweep.table import SweepTable

__all__ = [
    "Case",
    "SweepSpec",
    "SweepSummary",
    "SweepTable",
    "load_sweep",
    "run_sweep",
    "toml_value",
]

"""What a validation writes; the comparison itself stays in :mod:`hoist.validate`.

Modules
-------
terminal
    What ``hoist validate`` prints.
exports
    CSV/TSV exports of the histories, metrics and convergence table.
report
    The PDF report and its PNG pages (imports matplotlib lazily).
junit, summary
    The JUnit XML and the JSON summary of validated cases (``--junit``, ``--json``).
ci
    Those two files' paths checked before the runs, and written atomically.
"""

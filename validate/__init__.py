"""Cross-validation of the Galerkin model against the lumped multibody model.

Modules
-------
metrics
    Common time grid, zero-phase low-pass, and one registered computation for each
    metric of ``hoist.core.channels.METRICS`` (:data:`hoist.validate.metrics.COMPUTATIONS`),
    per channel (:func:`hoist.validate.metrics.compare`). numpy and scipy only.
gate
    Tolerances from ``[[validate.gate]]`` (or ``suites/default-gates.toml``), the printed
    tables and the metric CSV/TSV.
pairs, settings
    What is compared: the sides and the pairs they make, and the compared scenario with
    its ``[validate]`` values checked (:func:`hoist.validate.settings.compared_scenario`).
stored
    Stored results refused when they do not stand for the compared run.
runner
    Runs both models (from :data:`hoist.core.models.MODEL_INFO`), perturbs one of them
    for negative controls, compares and checks (:func:`hoist.validate.runner.validate_scenario`).
validation
    What a validation produced (:class:`hoist.validate.validation.Validation`).
convergence
    The refinement study against the finest lumped run, its families declared once.
suite
    Suite files (``suites/ci.toml``, ``suites/full.toml``) and their cases.
outputs
    What a validation writes: the terminal text, CSV/TSV exports, the PDF report and its
    PNG pages, the JUnit XML and the JSON summary (``--junit``, ``--json``) and their CI
    checks.

:func:`hoist.cross_validate` is the function that runs it all; ``hoist validate`` and
``hoist suite`` are :mod:`hoist.cli.validate` and :mod:`hoist.cli.suite`.
"""

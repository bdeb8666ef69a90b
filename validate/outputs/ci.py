"""The ``--junit FILE`` and ``--json FILE`` outputs of ``hoist validate`` and ``hoist suite``.

The paths are checked when the command starts, before any model runs (a long suite is
not lost to a typo); the files an earlier run left there are removed when the runs start
(:meth:`CIFiles.clear`), and each file is written last, atomically: a temporary file in
the same folder, then :func:`os.replace`, so that a CI never reads half a file, and a run
that stops before its verdict leaves no verdict file, not the previous one.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from hoist.core.errors import HoistError
from hoist.core.files import check_writable_file, write_text
from hoist.validate.suite import CaseOutcome, SuiteCase
from hoist.validate.validation import Validation


def validation_outcome(
    case: SuiteCase, validation: Validation | None, wall_time_s: float, crash: str = ""
) -> CaseOutcome:
    """The outcome of ``hoist validate`` as a case, as :func:`hoist.validate.suite.run_case`
    gives it: an error when a result is partial or (``validation`` None) a run crashed
    with the message ``crash``."""
    if validation is None:
        return CaseOutcome(case, False, wall_time_s, crash, error=True)
    return CaseOutcome(
        case,
        validation.passed and not validation.partial,
        wall_time_s,
        "",
        error=validation.partial,
        validation=validation,
    )


@dataclass(frozen=True)
class CIFiles:
    """The JUnit and JSON files a command was asked for (None: not asked)."""

    junit: Path | None = None
    json: Path | None = None

    @classmethod
    def from_args(cls, args) -> CIFiles:
        """The checked ``--junit`` and ``--json`` paths of parsed arguments.

        Raises
        ------
        HoistError
            If a path cannot be written (see :func:`hoist.core.files.check_writable_file`)
            or both name one file.
        """
        junit = check_writable_file(args.junit, "--junit") if args.junit else None
        summary = check_writable_file(args.json, "--json") if args.json else None
        if junit and summary and junit.resolve() == summary.resolve():
            raise HoistError(f"--json '{summary}': names the same file as --junit")
        return cls(junit, summary)

    def clear(self) -> None:
        """Remove the files an earlier run left at these paths, as a run starts (after
        its checks): they are written last, so a run killed or failed before its verdict
        then leaves none, never the earlier run's verdict (a CI step reading the file
        after a killed rerun saw the old ``as_expected: true``)."""
        for path in (self.junit, self.json):
            if path is not None:
                path.unlink(missing_ok=True)

    def write(
        self, outcomes: list[CaseOutcome], command: str, source: str, wall_time_s: float
    ) -> list[Path]:
        """Write the requested files for ``outcomes``; returns their paths.

        ``command`` is "validate" or "suite", ``source`` the scenario or suite file as
        given (it names the JUnit ``<testsuites>``), ``wall_time_s`` the command's time.
        """
        written = []
        if self.junit:
            from hoist.validate.outputs.junit import junit_text

            written.append(write_text(self.junit, junit_text(outcomes, f"{command} {source}")))
        if self.json:
            from hoist.validate.outputs.summary import summary_document, summary_text

            document = summary_document(outcomes, command, source, wall_time_s)
            written.append(write_text(self.json, summary_text(document)))
        return written

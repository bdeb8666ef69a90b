"""``sweep.csv``: its columns, the text of its cells, and the file appended row by row."""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path

from hoist.core.errors import HoistError
from hoist.core.files import write_text
from hoist.core.results import sidecar_path
from hoist.studies.sweep.file import SWEEP_VALUE_INFO
from hoist.studies.sweep.identity import HEADER_PREFIX, changes, identity_hash

#: columns after ``case`` and the swept keys, in order
RESULT_COLUMNS = (
    "status",
    "error",
    "peak_u1",
    "peak_u1_time",
    "peak_u2",
    "peak_u2_time",
    "min_tension",
    "min_tension_channel",
    "min_tension_time",
    "warnings",
    "wall_time_s",
)
#: result columns that hold numbers (what a heat map can show), and their units
NUMERIC_COLUMNS = tuple(SWEEP_VALUE_INFO)
COLUMN_UNITS = {name: c.unit for name, c in SWEEP_VALUE_INFO.items()}


def error_row(message: str) -> dict[str, str]:
    """The result columns of a failed case."""
    row = dict.fromkeys(RESULT_COLUMNS, "")
    row.update(status="error", error=message)
    return row


class SweepTable:
    """``sweep.csv``: rows appended and flushed as cases finish.

    Given the spec's ``identity`` (:mod:`hoist.studies.sweep.identity`), a new table
    starts with ``# spec sha256=...`` and gets ``sweep.csv.json`` holding the identity;
    resuming a table written under another identity is refused naming what changed.

    Each row is one ``write`` of a whole line to a file opened for appending, so a
    killed sweep leaves at most an unterminated last line, which :meth:`open` drops.
    """

    def __init__(self, path: Path, columns: tuple[str, ...], identity: dict | None = None):
        self.path, self.columns, self.identity = path, columns, identity
        self._fd: int | None = None

    def read(self) -> list[dict[str, str]]:
        """The complete rows now in the file (an unterminated last line left out)."""
        data = self.path.read_bytes() if self.path.is_file() else b""
        return self._parse(data[: data.rfind(b"\n") + 1].decode("utf-8"))

    def _check_identity(self, text: str) -> None:
        """Refuse to resume a table another spec wrote, naming what changed."""
        first = text.partition("\n")[0]
        if not first.startswith(HEADER_PREFIX):
            raise HoistError(
                f"--resume: {self.path} does not record the spec that wrote it (an older "
                "sweep): its rows cannot be trusted to be this spec's; start a new folder"
            )
        written, now = first.removeprefix(HEADER_PREFIX).strip(), identity_hash(self.identity)
        if written == now:
            return
        try:
            before = json.loads(sidecar_path(self.path).read_text(encoding="utf-8"))
            what = changes(before["identity"], self.identity)
        except (OSError, ValueError, KeyError, TypeError):
            what = f"spec sha256 {written[:12]} then, {now[:12]} now"
        raise HoistError(
            f"--resume: {self.path} was written by another spec ({what}); its rows are not "
            "results of this one: start a new folder, or undo the change"
        )

    def _parse(self, text: str) -> list[dict[str, str]]:
        if text.startswith(HEADER_PREFIX):
            text = text.partition("\n")[2]
        lines = list(csv.reader(io.StringIO(text)))
        if not lines:
            return []
        if tuple(lines[0]) != self.columns:
            raise HoistError(
                f"--resume: {self.path} has the columns {', '.join(lines[0])}, but this spec "
                f"gives {', '.join(self.columns)}; another spec wrote it"
            )
        for number, cells in enumerate(lines[1:], start=2):
            if len(cells) != len(self.columns):
                raise HoistError(f"--resume: {self.path} line {number}: wrong number of cells")
        return [dict(zip(self.columns, cells, strict=True)) for cells in lines[1:]]

    def open(self, resume: bool) -> list[dict[str, str]]:
        """Open for appending and return the rows already there.

        Without ``resume`` an existing non-empty file is refused rather than overwritten.
        """
        data = self.path.read_bytes() if self.path.is_file() else b""
        if data and not resume:
            raise HoistError(
                f"--out: {self.path} exists; pass --resume to continue that sweep, or remove it"
            )
        complete = data[: data.rfind(b"\n") + 1]
        if complete and self.identity is not None:
            self._check_identity(complete.decode("utf-8"))
        rows = self._parse(complete.decode("utf-8"))
        if len(complete) != len(data):
            # the unterminated line of a killed write: cut it off so appends stay rows
            os.truncate(self.path, len(complete))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        if not complete:
            if self.identity is not None:
                record = {"spec_sha256": identity_hash(self.identity), "identity": self.identity}
                write_text(sidecar_path(self.path), json.dumps(record, indent=1))
                self._append(f"{HEADER_PREFIX}{record['spec_sha256']}\n")
            self._write(self.columns)
        return rows

    def _write(self, cells) -> None:
        buffer = io.StringIO()
        csv.writer(buffer, lineterminator="\n").writerow(cells)
        self._append(buffer.getvalue())

    def _append(self, line: str) -> None:
        try:
            os.write(self._fd, line.encode("utf-8"))
        except OSError as exc:
            # a write to a descriptor names no file (a full disk was "standard output")
            raise OSError(exc.errno, exc.strerror, str(self.path)) from None

    def append(self, row: dict[str, str]) -> None:
        self._write([row[c] for c in self.columns])

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

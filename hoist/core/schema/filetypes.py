"""What a path is when it is no regular file: the one test of the input files read and of
the ``path`` settings."""

from __future__ import annotations

import os
import stat
from pathlib import Path

#: what a path that is no regular file is, by its stat mode test
_FILE_TYPES = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
)


def not_regular(path: Path) -> str:
    """Why ``path`` cannot be an input file (missing, a folder, a named pipe, ...), for a
    message; "" for a regular file."""
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return f"file not found: {path}"
    except OSError as exc:
        return f"cannot be read: {path} ({exc.strerror or exc})"
    problem = _file_type(mode)
    return f"{path} {problem}" if problem else ""


def _file_type(mode: int) -> str:
    """What the file of stat mode ``mode`` is instead of a regular file ("is a folder,
    not a regular file"), or "" for a regular file."""
    if stat.S_ISREG(mode):
        return ""
    what = next((name for test, name in _FILE_TYPES if test(mode)), "a special file")
    return f"is {what}, not a regular file"

"""Writing output files safely: atomic replacement, safe file names, writable folders.

Every output is written to a temporary file in the destination folder and renamed into
place, so a failed or killed run leaves the earlier file untouched; a name taken from a
scenario or suite file becomes a file name only through :func:`safe_name`.
"""

from __future__ import annotations

import ctypes
import os
import re
import secrets
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from hoist.core.errors import HoistError, ScenarioError

#: longest name accepted for a scenario or case (file systems allow 255 bytes per name,
#: and exports add prefixes and suffixes)
MAX_NAME_LENGTH = 120
#: bytes an output's name may grow by: the hidden temporary it is written through
#: (".NAME.0123abcd.tmp"), a ".partial" and a ".json" sidecar, a staging folder's suffix
NAME_GROWTH = 32
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]*")


def safe_name(name: str, key: str) -> str:
    """``name`` if it can be used as a single file or folder name, else ScenarioError.

    Accepted: letters, digits and ``. _ + -``, starting with a letter or digit, at most
    :data:`MAX_NAME_LENGTH` characters; so no separators, no ``..``, no NUL and no
    absolute paths.

    Parameters
    ----------
    name : str
        The name from the scenario or suite file.
    key : str
        Its key, for the error message (e.g. ``"name"`` or ``"case[2].name"``).
    """
    if len(name) > MAX_NAME_LENGTH:
        raise ScenarioError(key, f"is {len(name)} characters long; at most {MAX_NAME_LENGTH}")
    if not _NAME.fullmatch(name) or ".." in name:
        raise ScenarioError(
            key,
            f"{name!r} cannot be a file name: use letters, digits and . _ + - only, "
            "starting with a letter or digit (no separators or '..')",
        )
    return name


def _temporary(path: Path) -> Path:
    # same folder (rename stays on one file system), same suffix (writers that
    # choose the format by suffix), hidden, unique per attempt
    return path.with_name(f".{path.stem}.{secrets.token_hex(4)}.tmp{path.suffix}")


@contextmanager
def atomic_paths(*paths: str | Path) -> Iterator[tuple[Path, ...]]:
    """Temporary paths to write ``paths`` to; renamed into place when the block succeeds.

    On an exception (or a kill) the temporary files are removed (or left as hidden
    ``.NAME.*.tmp*`` files) and the destinations keep their earlier contents. Several
    paths (a CSV and its JSON sidecar) are renamed back to back once all are written.

    Raises
    ------
    HoistError
        If a destination cannot be written (one line naming the file and the reason).
    """
    paths = tuple(Path(p) for p in paths)
    temps = tuple(_temporary(p) for p in paths)
    try:
        for p in paths:
            p.parent.mkdir(parents=True, exist_ok=True)
        yield temps
        for tmp, dest in zip(temps, paths, strict=True):
            os.replace(tmp, dest)
    except OSError as exc:
        # name the destination, not the hidden temporary the error may carry
        named = {str(t): d for t, d in zip(temps, paths, strict=True)}.get(
            str(exc.filename), paths[0]
        )
        raise HoistError(f"'{named}': cannot be written ({exc.strerror or exc})") from None
    finally:
        for tmp in temps:
            tmp.unlink(missing_ok=True)


@contextmanager
def atomic_open(path: str | Path, newline: str | None = None) -> Iterator:
    """A text file (UTF-8) to write ``path`` through; renamed into place when the block
    succeeds (see :func:`atomic_paths`)."""
    with atomic_paths(path) as (tmp,), tmp.open("w", newline=newline, encoding="utf-8") as fh:
        yield fh


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_paths(path) as (tmp,):
        tmp.write_text(text)
    return Path(path)


def _limit(folder: Path, name: str, default: int) -> int:
    try:
        return os.pathconf(folder, name)
    except (OSError, ValueError):
        return default


def _check_lengths(path: Path, ancestor: Path, option: str, shown: Path) -> None:
    """Refuse a name or path too long for the file system at ``ancestor``, counting what
    the outputs add (:data:`NAME_GROWTH`), before any run rather than at its end."""
    name_max = _limit(ancestor, "PC_NAME_MAX", 255)
    for part in path.absolute().relative_to(ancestor.absolute()).parts:
        size = len(os.fsencode(part))
        if size + NAME_GROWTH > name_max:
            raise HoistError(
                f"{option} '{shown}': the name '{part[:32]}...' is {size} bytes long; the file "
                f"system takes {name_max} bytes per name and the outputs add up to "
                f"{NAME_GROWTH}: at most {name_max - NAME_GROWTH}"
            )
    path_max = _limit(ancestor, "PC_PATH_MAX", 4096)
    size = len(os.fsencode(str(path.absolute())))
    if size + NAME_GROWTH > path_max:
        raise HoistError(
            f"{option} '{shown}': the path is {size} bytes long; at most "
            f"{path_max - NAME_GROWTH} on this file system"
        )


def _nearest_folder(path: Path, option: str, shown: Path) -> Path:
    """Refuse ``path`` (to be a folder) unless it or its nearest existing ancestor is a
    writable folder and the names it adds fit the file system; nothing is created (a
    refused command leaves no trace). Returns that ancestor."""
    ancestor = path
    while not os.path.exists(ancestor):  # False, not an error, for a name too long
        if os.path.islink(ancestor):  # a link in a loop, or to a missing path
            raise HoistError(f"{option} '{shown}': '{ancestor}' is a link that leads nowhere")
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise HoistError(f"{option} '{shown}': '{ancestor}' is a file, not a folder")
    try:
        # a real probe, removed at once: permission bits do not tell for root, /proc or
        # a read-only file system
        with tempfile.TemporaryFile(dir=ancestor):
            pass
    except OSError as exc:
        raise HoistError(
            f"{option} '{shown}': folder '{ancestor}' is not writable ({exc.strerror})"
        ) from None
    _check_lengths(path, ancestor, option, shown)
    return ancestor


def check_writable_folder(folder: str | Path, option: str) -> Path:
    """Refuse, before any run, a folder that cannot take output files.

    Parameters
    ----------
    folder : str or Path
        Destination folder (created later, when something is written).
    option : str
        The command-line option or key that named it, for the message.

    Raises
    ------
    HoistError
        Naming ``option`` when ``folder`` or its nearest existing ancestor is a file or
        not writable.
    """
    folder = Path(folder)
    _nearest_folder(folder, option, folder)
    return folder


def check_writable_file(path: str | Path, option: str) -> Path:
    """Refuse, before any run, a file path that cannot be written.

    Raises
    ------
    HoistError
        If the path is a folder, its folder cannot be created or written, or its name is
        too long for the file system.
    """
    path = Path(path)
    if os.path.isdir(path):
        raise HoistError(f"{option} '{path}': is a folder; give a file name")
    _check_lengths(path, _nearest_folder(path.parent, option, path), option, path)
    return path


#: the file a staged folder carries, so that a later run knows it may replace the folder
FOLDER_MARK = ".hoist-outputs"
#: names of files an earlier run (before :data:`FOLDER_MARK`) left in its folder
_OUTPUT_NAME = re.compile(r"[^/]+\.(csv|tsv|json|npz|pdf|png|toml|xml)")
#: renameat2's flag that swaps two paths in one step (Linux 3.15; else two renames)
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def check_replaceable_folder(folder: str | Path, option: str) -> Path:
    """Refuse, before any run, an output folder that a run replaced as a whole would
    lose other files with: it must be missing, empty, one a run staged
    (:func:`staged_folder`) or hold only files named like outputs.

    Raises
    ------
    HoistError
        Naming ``option`` and the first entry that is not an output.
    """
    folder = check_writable_folder(folder, option)
    if not folder.is_dir() or (folder / FOLDER_MARK).is_file():
        return folder
    for entry in sorted(folder.iterdir()):
        if not (entry.is_file() and _OUTPUT_NAME.fullmatch(entry.name)):
            raise HoistError(
                f"{option} '{folder}': holds '{entry.name}', which no run wrote; the folder "
                "is replaced as a whole when the run ends: choose a new or empty folder"
            )
    return folder


def _exchange(a: Path, b: Path) -> bool:
    """Swap the folders ``a`` and ``b`` in one step; False where the system cannot."""
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    done = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    return done == 0


@contextmanager
def staged_folder(folder: str | Path) -> Iterator[Path]:
    """A fresh folder beside ``folder`` to write a run's outputs to, swapped in for it
    when the block succeeds; ``folder`` changes as a whole, or (on an error, a signal or
    a kill) not at all.

    The staged folder is hidden (``.NAME.0123abcd.staging``) beside ``folder``, on the
    same file system; the swap is one ``renameat2`` exchange where Linux has it, else two
    renames with the stop signals held off between them. The earlier folder is then
    removed. A staged folder carries :data:`FOLDER_MARK`, which lets the next run
    replace it (:func:`check_replaceable_folder`).
    """
    from hoist.core import interrupt

    folder = Path(folder).resolve()  # a link to a folder: the folder it names is replaced
    stage = folder.with_name(f".{folder.name}.{secrets.token_hex(4)}.staging")
    try:
        stage.mkdir(parents=True)
        (stage / FOLDER_MARK).write_text("outputs of one hoist run, replaced by the next\n")
        yield stage
        with interrupt.deferred():
            if folder.is_dir() and _exchange(stage, folder):
                pass  # stage now holds the earlier folder
            elif folder.is_dir():
                old = stage.with_suffix(".old")
                os.rename(folder, old)
                os.rename(stage, folder)
                stage = old
            else:
                os.rename(stage, folder)
    except OSError as exc:
        raise HoistError(f"'{folder}': cannot be written ({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    interrupt.check()


def staged_path(path: str | Path, folder: Path, stage: Path) -> Path:
    """Where ``path`` is written while ``folder`` is staged in ``stage``: inside the
    stage if it lies in ``folder``, else ``path`` itself (written on its own)."""
    path = Path(path)
    try:
        return stage / path.resolve().relative_to(folder.resolve())
    except ValueError:
        return path


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name one file (also through links); False if either is missing."""
    a, b = Path(a), Path(b)
    try:
        return a.resolve() == b.resolve() or a.samefile(b)
    except OSError:
        return False


def run_inputs(scenario, source: str | Path) -> list[Path]:
    """The files a run reads: the scenario file (if ``source`` names one) and its tables."""
    return ([Path(source)] if Path(source).is_file() else []) + scenario.input_files()


def refuse_overwriting_inputs(outputs, inputs, option: str) -> None:
    """Refuse, before any run, an output path that is one of the run's input files.

    Parameters
    ----------
    outputs, inputs : iterables of str or Path
        What the run will write and what it reads.
    option : str
        The option that named the outputs, for the message.

    Raises
    ------
    HoistError
        Naming ``option``, the output and the input it would overwrite.
    """
    for out in outputs:
        for path in inputs:
            if same_file(out, path):
                raise HoistError(f"{option} '{out}': would overwrite an input of this run ({path})")

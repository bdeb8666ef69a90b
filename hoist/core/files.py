"""Writing output files safely: atomic replacement, safe file names, writable folders,
output folders held by one run and replaced as a whole.

Every output is written to a temporary file in the destination folder and renamed into
place, so a failed or killed run leaves the earlier file untouched; a name taken from a
scenario or suite file becomes a file name only through :func:`safe_name`. A run holds
its output folder (:func:`hold_folder`), a folder replaced as a whole is staged beside
it and swapped in (:func:`staged_folder`), and only a folder whose every entry a run
wrote is replaced (:func:`check_replaceable_folder`).
"""

from __future__ import annotations

import ctypes
import json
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


#: the record a run keeps in each output folder it writes: every entry (file or folder,
#: as a path relative to the folder) that runs wrote there. A folder is replaced as a
#: whole only when its record lists everything it holds: what a user put there is never
#: deleted.
FOLDER_MARK = ".hoist-outputs"
#: renameat2's flag that swaps two paths in one step (Linux 3.15; else two renames)
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _listed(folder: Path) -> set[str]:
    """The entries the record of ``folder`` lists (none when it has no readable one)."""
    try:
        record = json.loads((folder / FOLDER_MARK).read_text(encoding="utf-8"))
        return set(record["entries"])
    except (OSError, ValueError, KeyError, TypeError):
        return set()


def _entries(folder: Path) -> Iterator[str]:
    """Every entry under ``folder`` as a relative POSIX path, each folder before what it
    holds (links are entries, never followed)."""
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        for name in sorted([*dirs, *files]):
            yield (Path(root) / name).relative_to(folder).as_posix()


def _foreign_entry(folder: Path) -> str | None:
    """The first entry of ``folder`` that its record does not list: no run wrote it."""
    listed = _listed(folder) | {FOLDER_MARK}
    return next((entry for entry in _entries(folder) if entry not in listed), None)


def _write_record(folder: Path, entries) -> None:
    entries = sorted(set(entries) - {FOLDER_MARK})
    text = json.dumps({"written_by": "hoist", "entries": entries}, indent=1)
    write_text(folder / FOLDER_MARK, text + "\n")


def record_outputs(folder: str | Path, paths) -> None:
    """Add ``paths`` (those inside ``folder``; others are ignored) to the record of what
    runs wrote there, for outputs written into a folder outside :func:`staged_folder`
    (the partial results of an interrupted run, verdict files named inside it)."""
    folder = Path(folder).resolve()
    added = set()
    for path in paths:
        try:
            relative = Path(path).resolve().relative_to(folder)
        except ValueError:
            continue
        added.update(p.as_posix() for p in [relative, *relative.parents][:-1])
    if added:
        _write_record(folder, _listed(folder) | added)


def check_replaceable_folder(folder: str | Path, option: str) -> Path:
    """Refuse, before any run, an output folder that a run replaced as a whole would
    lose files with: it must be missing, empty, or hold only what runs wrote there (the
    entries its :data:`FOLDER_MARK` lists). A user's own files (a thesis table, a
    notebook or a folder added to a report folder) are never deleted: the run is
    refused, and the message names one.

    Raises
    ------
    HoistError
        Naming ``option``, the folder and the first entry no run wrote.
    """
    folder = check_writable_folder(folder, option)
    foreign = _foreign_entry(folder)
    if foreign is None:
        return folder
    record = f"its {FOLDER_MARK} does not list it"
    if (folder / FOLDER_MARK).is_file() and not _listed(folder):
        # the mark of an earlier version, which listed nothing: its files cannot be told
        # from the user's
        record = f"its {FOLDER_MARK} is an older hoist's, which lists nothing: remove the folder"
    raise HoistError(
        f"{option} '{folder}': holds '{foreign}', which no run wrote ({record}); the "
        "folder is replaced as a whole when the run ends: choose a new or empty folder"
    )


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

    The caller holds ``folder`` (:func:`hold_folder`) and has checked it
    (:func:`check_replaceable_folder`). The staged folder is hidden
    (``.NAME.0123abcd.staging``) beside ``folder``, on the same file system, and gets
    the record of what it holds (:data:`FOLDER_MARK`); the swap is one ``renameat2``
    exchange where Linux has it, else two renames, with the stop signals held off. The
    earlier folder is then removed; what a kill leaves is cleared by the next
    :func:`hold_folder`.

    Raises
    ------
    HoistError
        If the folder cannot be written, or an entry no run wrote was put in it while
        the run ran: the folder is then left as it is and the new outputs are kept
        beside it as ``NAME.new-0123abcd``.
    """
    from hoist.core import interrupt

    folder = Path(folder).resolve()  # a link to a folder: the folder it names is replaced
    token = secrets.token_hex(4)
    stage = folder.with_name(f".{folder.name}.{token}.staging")
    try:
        stage.mkdir(parents=True)
        yield stage
        _write_record(stage, _entries(stage))
        with interrupt.deferred():
            foreign = _foreign_entry(folder)
            if foreign is not None:
                kept = folder.with_name(f"{folder.name}.new-{token}")
                os.rename(stage, kept)
                raise HoistError(
                    f"'{folder}': '{foreign}' was put in it during the run, and no run "
                    f"wrote it: the folder is left as it is; this run's outputs are in "
                    f"'{kept}'"
                )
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


def _clear_left_by_a_kill(folder: Path) -> None:
    """Remove the staged folders a killed run left beside ``folder``; after a kill
    between the two renames of a swap (no ``renameat2``), put the earlier folder back."""
    left = re.compile(rf"\.{re.escape(folder.name)}\.[0-9a-f]{{8}}\.(staging|old)")
    for entry in sorted(folder.parent.iterdir()):
        if not (left.fullmatch(entry.name) and entry.is_dir() and not entry.is_symlink()):
            continue
        if entry.suffix == ".old" and not folder.exists():
            os.rename(entry, folder)
        else:
            shutil.rmtree(entry, ignore_errors=True)


def _lock(path: Path, option: str, shown: Path) -> int:
    """The descriptor of the lock file ``path``, locked (``flock``) and holding this
    process's id."""
    import fcntl

    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 64).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            raise HoistError(
                f"{option} '{shown}': in use by another hoist run (process {holder}; lock "
                f"'{path}'): wait for it to end, or choose another folder"
            ) from None
        except OSError:
            os.close(fd)
            raise
        try:
            if os.path.samestat(os.fstat(fd), os.stat(path)):
                break
        except FileNotFoundError:
            pass
        os.close(fd)  # its holder removed it between the open and the lock: lock anew
    os.ftruncate(fd, 0)
    os.write(fd, f"{os.getpid()}\n".encode())
    return fd


@contextmanager
def hold_folder(folder: str | Path, option: str) -> Iterator[Path]:
    """Hold the output folder ``folder`` for this run: another run that would write it
    meanwhile is refused.

    The lock is the file ``.NAME.lock`` beside the folder (the folder itself may be
    swapped whole, :func:`staged_folder`), holding the process id and locked with
    ``flock``, which the kernel releases when the process ends, however it ends: a lock
    file a killed run left (its process gone) is taken over. Holding the folder, a run
    clears what a killed one left beside it (:func:`staged_folder`'s hidden folders).
    The lock file is removed when the block ends.

    Raises
    ------
    HoistError
        Naming ``option``, the folder and the process that holds it, or why the folder
        cannot be written (:func:`check_writable_folder`) or locked.
    """
    real = check_writable_folder(folder, option).resolve()
    lock = real.with_name(f".{real.name}.lock")
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        fd = _lock(lock, option, Path(folder))
    except OSError as exc:
        raise HoistError(f"{option} '{folder}': cannot be locked ({exc.strerror or exc})") from None
    try:
        _clear_left_by_a_kill(real)
        yield Path(folder)
    finally:
        lock.unlink(missing_ok=True)
        os.close(fd)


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

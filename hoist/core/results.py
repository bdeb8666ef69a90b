"""The time history every model returns, and its CSV/TSV/NPZ files.

Channel names and meanings are shared by all models, so results of different models
can be compared column by column.
"""

from __future__ import annotations

import hashlib
import json
import math
import warnings
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from hoist.core.channels import CHANNEL_INFO, SHEAVE_CHANNEL_INFO
from hoist.core.errors import HoistError
from hoist.core.files import atomic_paths

REQUIRED = ("t", *CHANNEL_INFO)
#: columns after the shared channels: the rope tension at each sheave, N
SHEAVE_TENSION = tuple(SHEAVE_CHANNEL_INFO)
#: memory the sampled result of one run may take, bytes: a run is refused beyond it
#: (:func:`hoist.core.validity.check_run`) and a result file declaring more is not read
MAX_RESULT_BYTES = 2**31
#: the metadata entry naming the data a result's metadata belongs to (see
#: :meth:`TimeHistory.load`)
DATA_SHA256 = "data_sha256"


class Progress(Protocol):
    """Called by a solver with the simulated time reached, s."""

    def __call__(self, t: float) -> None: ...


@dataclass
class TimeHistory:
    """Sampled results of one model run.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, s.
    channels : dict of str to numpy.ndarray
        At least the channels of :data:`CHANNEL_INFO`, each sampled at ``t``.
    meta : dict
        What produced it: model, settings, scenario name, wall time, ``partial``.
    fields : dict of str to numpy.ndarray
        Optional extra arrays (for example the displacement field u_i(x, t));
        stored only in NPZ files.
    """

    t: np.ndarray
    channels: dict[str, np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)
    fields: dict[str, np.ndarray] = field(default_factory=dict)

    @classmethod
    def from_ends(
        cls,
        t: np.ndarray,
        *,
        end_displacement: np.ndarray,
        end_acceleration: np.ndarray,
        end_tension: np.ndarray,
        sheave_tension: np.ndarray,
        extra: dict[str, np.ndarray] | None = None,
        meta: dict[str, Any] | None = None,
        fields: dict[str, np.ndarray] | None = None,
    ) -> TimeHistory:
        """The shared channels of a model's rope-end values, in the order of :data:`CHANNEL_INFO`.

        The conveyance hangs from the middle of the lever, so its displacement ``uc`` and
        acceleration ``ac`` are the means of the two rope ends'. Columns: the channels of
        :data:`CHANNEL_INFO`, then :data:`SHEAVE_TENSION`, then ``extra``.

        Parameters
        ----------
        t : numpy.ndarray
            Sample times, s, shape (samples,).
        end_displacement : numpy.ndarray
            Dynamic displacement of each rope's lower end, m, shape (samples, 2).
        end_acceleration : numpy.ndarray
            Total acceleration of each rope's lower end, m/s^2, downward positive,
            shape (samples, 2).
        end_tension : numpy.ndarray
            Tension at each rope's lower end, N, shape (samples, 2).
        sheave_tension : numpy.ndarray
            Tension at each rope's sheave, N, shape (samples, 2).
        extra : dict of str to numpy.ndarray, optional
            Model-specific channels, each of shape (samples,).
        meta, fields : dict, optional
            As in :class:`TimeHistory`.

        Raises
        ------
        ValueError
            If an array is not (samples, 2) or an extra channel reuses a shared name.
        """
        ends = {
            "end_displacement": end_displacement,
            "end_acceleration": end_acceleration,
            "end_tension": end_tension,
            "sheave_tension": sheave_tension,
        }
        for name, values in ends.items():
            if np.shape(values) != (len(t), 2):
                raise ValueError(f"{name}: shape {np.shape(values)}, expected ({len(t)}, 2)")
        computed = {
            "u1": end_displacement[:, 0],
            "u2": end_displacement[:, 1],
            "uc": end_displacement.mean(axis=1),
            "ac": end_acceleration.mean(axis=1),
            "T1": end_tension[:, 0],
            "T2": end_tension[:, 1],
        }
        undefined = [name for name in CHANNEL_INFO if name not in computed]
        if undefined:
            raise ValueError(f"no rule for the declared channels {', '.join(undefined)}")
        channels = {name: computed[name] for name in CHANNEL_INFO}
        channels.update(zip(SHEAVE_TENSION, sheave_tension.T, strict=True))
        clash = sorted(set(extra or {}) & set(channels))
        if clash:
            raise ValueError(f"extra channels {', '.join(clash)} would replace shared ones")
        channels.update(extra or {})
        return cls(t=t, channels=channels, meta=dict(meta or {}), fields=dict(fields or {}))

    def __getitem__(self, name: str) -> np.ndarray:
        return self.t if name == "t" else self.channels[name]

    @property
    def partial(self) -> bool:
        """True when the run stopped early (interrupted or failed) and was kept."""
        return bool(self.meta.get("partial", False))

    def to_pandas(self):
        """The channels as a ``pandas.DataFrame`` indexed by ``t`` (s); needs pandas.

        ``meta`` goes into ``DataFrame.attrs``.
        """
        try:
            import pandas as pd
        except ImportError:
            raise HoistError(
                "TimeHistory.to_pandas needs pandas (pip install pandas); the channels "
                "are numpy arrays in TimeHistory.channels"
            ) from None
        frame = pd.DataFrame(self.channels, index=pd.Index(self.t, name="t"))
        frame.attrs.update(self.meta)
        return frame

    def save(self, path: str | Path) -> Path:
        """Write to ``path``: .csv or .tsv (header row; metadata in ``<path>.json``) or .npz.

        The file (with its sidecar) is written to a temporary name and renamed into
        place, so a failed or killed write leaves an earlier file untouched. A partial
        result never replaces an existing file: it goes beside it as ``NAME.partial.EXT``.

        Returns
        -------
        Path
            Where the result was written.
        """
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".csv", ".tsv", ".npz"):
            raise HoistError(f"output file '{path}': must end in .csv, .tsv or .npz")
        if self.partial and path.exists():
            path = partial_path(path)
        names = ["t", *self.channels]
        if suffix in (".csv", ".tsv"):
            sep = "," if suffix == ".csv" else "\t"
            table = np.column_stack([self[n] for n in names])
            # what numpy.savetxt(fmt="%.10g") writes, byte for byte, in one formatting
            # call instead of one per row (a third of the time on 16,001 rows)
            line = sep.join(["%.10g"] * len(names)) + "\n"
            body = (line * len(table)) % tuple(table.ravel().tolist())
            data = (sep.join(names) + "\n" + body).encode()
            # the sidecar names its table, so a pair mixed up by a kill between the two
            # renames (or by hand) is refused on reading
            meta = {**self.meta, DATA_SHA256: hashlib.sha256(data).hexdigest()}
            with atomic_paths(path, sidecar_path(path)) as (tmp, tmp_meta):
                tmp.write_bytes(data)
                tmp_meta.write_text(json.dumps(meta, indent=2, default=str))
        else:
            arrays = {n: np.asarray(self[n]) for n in names}
            arrays.update({f"field:{k}": np.asarray(v) for k, v in self.fields.items()})
            # the metadata names the arrays it was written with, as a CSV's sidecar its table
            meta = {**self.meta, DATA_SHA256: _arrays_sha256(arrays)}
            with atomic_paths(path) as (tmp,):
                # through a file object: given a name not ending in lower-case ".npz",
                # numpy appends ".npz" (out.NPZ -> out.NPZ.npz)
                with tmp.open("wb") as fh:
                    np.savez_compressed(fh, **arrays, meta=json.dumps(meta, default=str))
        return path

    @classmethod
    def load(cls, path: str | Path) -> TimeHistory:
        """Read a file written by :meth:`save` (or any CSV/TSV with the required columns).

        Metadata proves the data it describes: a file with metadata (an NPZ's ``meta``,
        a CSV's sidecar) must name its data by their SHA-256 (``data_sha256``: of a CSV's
        bytes, of an NPZ's arrays), and is refused when the data are not those it was
        written with. Only a table without any metadata is read unproven (a stored
        result then stands for no run: :func:`hoist.core.provenance.recorded_run`).

        Raises
        ------
        HoistError
            One line naming the file: unreadable, truncated, declaring arrays larger than
            :data:`MAX_RESULT_BYTES` or than its entries hold, missing columns, metadata
            that is not a JSON object, names no data or other data, or a time column that
            is not strictly increasing (naming the first bad row).
        """
        path = Path(path)
        if not path.is_file():
            raise HoistError(f"result file '{path}': not found")
        try:
            columns, meta, fields_, digest = _read(path)
        except (OSError, ValueError, IndexError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            # a malformed file is bad input: say which file and why, not a traceback
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
            raise HoistError(f"result file '{path}': cannot be read ({reason})") from None
        stored = meta.pop(DATA_SHA256, None)
        if meta and stored is None:
            raise HoistError(
                f"result file '{path}': its metadata names no data ('{DATA_SHA256}', "
                "written by an older hoist or by hand): write it again with 'hoist run' "
                "or 'hoist import'"
            )
        if stored is not None and stored != digest:
            raise HoistError(
                f"result file '{path}': its metadata was written for other data (the "
                f"'{DATA_SHA256}' it records is not that of the file's data): a result "
                "edited after it was written proves nothing"
            )
        # an imported reference holds the channels its mapping names, and only those
        required = ("t",) if meta.get("model") == "reference" else REQUIRED
        missing = [n for n in required if n not in columns]
        if missing:
            raise HoistError(f"result file '{path}': missing columns {', '.join(missing)}")
        if "partial" in meta and not isinstance(meta["partial"], bool):
            raise HoistError(
                f"result file '{path}': metadata 'partial' must be true or false, "
                f"got {meta['partial']!r}"
            )
        t = columns.pop("t")
        steps = np.diff(t)
        bad = np.flatnonzero(~(steps > 0))
        if bad.size:
            row = int(bad[0]) + 1  # data row (0-based) that fails to advance
            raise HoistError(
                f"result file '{path}': time column must be strictly increasing; data row "
                f"{row + 1} (line {row + 2}) has t = {t[row]:.10g} s after "
                f"t = {t[row - 1]:.10g} s"
            )
        return cls(t=t, channels=columns, meta=meta, fields=fields_)


def file_sha256(path: Path) -> str:
    """SHA-256 of a file, read in chunks (result files reach gigabytes)."""
    digest = hashlib.sha256()
    with path.open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 16), b""):
            digest.update(chunk)
    return digest.hexdigest()


def sidecar_path(path: str | Path) -> Path:
    """The JSON metadata file beside a CSV/TSV result."""
    return Path(f"{path}.json")


def partial_path(path: str | Path) -> Path:
    """Where a partial result goes when ``path`` holds another: ``NAME.partial.EXT``
    (``path`` itself when it is such a name: one partial file per output, replaced)."""
    path = Path(path)
    if path.stem.endswith(".partial"):
        return path
    return path.with_name(f"{path.stem}.partial{path.suffix}")


def _arrays_sha256(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 of named arrays: names, dtypes, shapes and values, in the order of the names
    (an NPZ's members may be listed in any order)."""
    digest = hashlib.sha256()
    for name in sorted(arrays):
        array = np.asarray(arrays[name])
        digest.update(f"{name}\0{array.dtype.str}\0{array.shape}\0".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


def _check_declared(archive: zipfile.ZipFile) -> None:
    """Refuse an NPZ whose entries declare more than :data:`MAX_RESULT_BYTES`, or an array
    larger than its entry holds, before numpy allocates any of it (a zip bomb).

    Raises
    ------
    ValueError
        Naming the array and the sizes.
    """
    entries = archive.infolist()
    total = sum(e.file_size for e in entries)
    if total > MAX_RESULT_BYTES:
        raise ValueError(
            f"its arrays declare {total / 2**20:.4g} MiB; a result holds at most "
            f"{MAX_RESULT_BYTES / 2**20:g} MiB"
        )
    for entry in entries:
        with archive.open(entry) as member:
            version = np.lib.format.read_magic(member)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(member)
            elif version == (2, 0):
                shape, _, dtype = np.lib.format.read_array_header_2_0(member)
            else:
                raise ValueError(f"array '{entry.filename}': .npy version {version} not read")
        declared = math.prod(shape) * dtype.itemsize
        if declared > entry.file_size:
            raise ValueError(
                f"array '{entry.filename}' declares shape {shape} ({declared} bytes) but its "
                f"entry holds {entry.file_size} bytes"
            )


def _read(
    path: Path,
) -> tuple[dict[str, np.ndarray], dict[str, Any], dict[str, np.ndarray], str]:
    """Columns, metadata, fields and the SHA-256 of the data of a result file (see
    :meth:`TimeHistory.load`): of a CSV's bytes, of an NPZ's arrays."""
    suffix = path.suffix.lower()
    if suffix == ".npz":
        if not zipfile.is_zipfile(path):
            # np.load would try it as a pickle and say so
            raise ValueError("not an NPZ file (an NPZ is a zip archive of arrays)")
        with zipfile.ZipFile(path) as archive:
            _check_declared(archive)
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"])) if "meta" in data else {}
            if not isinstance(meta, dict):
                raise ValueError("its metadata is not a JSON object")
            arrays = {k: data[k] for k in data.files if k != "meta"}
        fields_ = {k[6:]: v for k, v in arrays.items() if k.startswith("field:")}
        columns = {k: v for k, v in arrays.items() if not k.startswith("field:")}
        return columns, meta, fields_, _arrays_sha256(arrays)
    if suffix not in (".csv", ".tsv"):
        raise HoistError(f"result file '{path}': must end in .csv, .tsv or .npz")
    sep = "," if suffix == ".csv" else "\t"
    with path.open() as fh:
        names = [n.strip() for n in fh.readline().strip().split(sep)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # an empty table is reported below
        data = np.loadtxt(path, delimiter=sep, skiprows=1, ndmin=2)
    if data.shape[0] == 0:
        raise ValueError("no data rows")
    if data.shape[1] != len(names):
        raise ValueError(f"{len(names)} header names but {data.shape[1]} data columns")
    sidecar = sidecar_path(path)
    meta = json.loads(sidecar.read_text()) if sidecar.is_file() else {}
    if not isinstance(meta, dict):
        raise ValueError(f"its metadata {sidecar.name} is not a JSON object")
    columns = {n: data[:, i] for i, n in enumerate(names)}
    return columns, meta, {}, file_sha256(path)

"""MATLAB ``.mat`` files: v4 to v7 through scipy, v7.3 (HDF5) through h5py.

``column`` is a variable, or a field of a struct as a dotted path (``sim.rope.u1``).
A vector is a column as it is; a 2-D array needs ``index``, the 0-based column. v7.3
files store arrays column-major, so an N x 2 MATLAB matrix is a 2 x N HDF5 dataset:
it is transposed back here. Only numeric arrays are read: nothing is unpickled or
executed (MATLAB objects, cells and strings are refused as not numeric). A file is read
only from itself: an HDF5 link (external or soft), external storage, a virtual dataset or
a filter outside HDF5's own (a plugin library) is refused, and so is a variable whose
declared shape exceeds :data:`~hoist.reference.columns.MAX_VALUES`, before it is read.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from hoist.core.errors import MappingError
from hoist.reference.columns import Column, Request, bad_file, check_declared, unknown_column

#: what starts the HDF5 part of a v7.3 file, after MATLAB's 512-byte user block
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
#: HDF5's own filters (deflate, shuffle, fletcher32, szip, nbit, scaleoffset): any other
#: is a plugin, a shared library HDF5 would load to read the dataset
_HDF5_FILTERS = frozenset(range(1, 7))
_NUMERIC_CLASSES = {
    "double",
    "single",
    *(f"{s}int{n}" for s in ("", "u") for n in (8, 16, 32, 64)),
}


def is_v73(path: Path) -> bool:
    """Whether ``path`` is a MATLAB v7.3 (HDF5) file."""
    with path.open("rb") as fh:
        head = fh.read(520)
    return head[512:520] == _HDF5_SIGNATURE or head[:8] == _HDF5_SIGNATURE


def read(path: Path, requests: list[Request]) -> list[Column]:
    """The requested variables (or struct fields) of a .mat file."""
    arrays = _read_hdf5(path, requests) if is_v73(path) else _read_classic(path, requests)
    return [Column(_vector(r, a)) for r, a in zip(requests, arrays, strict=True)]


def _not_numeric(request: Request, what: str) -> MappingError:
    return MappingError(request.key, f"'{request.column}' is not numeric (a MATLAB {what})")


def _vector(request: Request, array: np.ndarray) -> np.ndarray:
    """The 1-D column of ``array`` that ``request`` names."""
    if array.dtype.kind not in "fiu":
        raise _not_numeric(request, f"{array.dtype} array")
    shape = array.shape
    array = array.reshape([n for n in shape if n != 1] or [1])
    if request.index is None:
        if array.ndim != 1:
            raise MappingError(
                request.key,
                f"'{request.column}' is a {' x '.join(map(str, shape))} array; give index, "
                "the 0-based column",
            )
        return array.astype(float)
    if array.ndim != 2:
        raise MappingError(
            request.index_key,
            f"'{request.column}' is a {' x '.join(map(str, shape))} array, not a matrix",
        )
    if request.index >= array.shape[1]:
        raise MappingError(
            request.index_key,
            f"{request.index} is out of range: '{request.column}' has {array.shape[1]} "
            f"columns (0 to {array.shape[1] - 1})",
        )
    return array[:, request.index].astype(float)


def _read_classic(path: Path, requests: list[Request]) -> list[np.ndarray]:
    from scipy.io import loadmat, whosmat
    from scipy.io.matlab import MatReadError, mat_struct

    # what scipy raises on a file that is not MATLAB's (a pickle named .mat)
    unreadable = (MatReadError, ValueError, OSError, NotImplementedError, IndexError)
    try:
        shapes = {name: shape for name, shape, _ in whosmat(str(path))}
    except (*unreadable, EOFError, struct.error) as exc:
        raise bad_file(path, f"a MATLAB file ({exc})") from None
    names = list(shapes)
    for r in requests:
        if r.column.split(".")[0] in shapes:
            check_declared(r, shapes[r.column.split(".")[0]])
    tops = sorted({r.column.split(".")[0] for r in requests} & set(names))
    try:
        data = loadmat(str(path), squeeze_me=True, struct_as_record=False, variable_names=tops)
    except (*unreadable, EOFError, struct.error) as exc:
        raise bad_file(path, f"a MATLAB file ({exc})") from None
    out = []
    for r in requests:
        parts = r.column.split(".")
        if parts[0] not in data:
            raise unknown_column(r, names, "variable")
        value = data[parts[0]]
        for depth, part in enumerate(parts[1:], start=1):
            fields = list(value._fieldnames) if isinstance(value, mat_struct) else []
            if part not in fields:
                shown = ".".join(parts[:depth])
                if not fields:
                    raise MappingError(r.key, f"'{shown}' is not a struct (in '{r.column}')")
                raise unknown_column(r, [f"{shown}.{f}" for f in fields], "field")
            value = getattr(value, part)
        if isinstance(value, mat_struct):
            raise _not_numeric(r, "struct")
        if not isinstance(value, np.ndarray | int | float):
            raise _not_numeric(r, type(value).__name__)
        out.append(np.asarray(value))
    return out


def _read_hdf5(path: Path, requests: list[Request]) -> list[np.ndarray]:
    try:
        import h5py
    except ImportError:
        raise MappingError(
            "reference.file",
            f"'{path.name}' is a MATLAB v7.3 (HDF5) file: reading it needs h5py "
            "(pip install 'hoist-xval[matlab]')",
        ) from None
    out = []
    try:
        with h5py.File(path, "r") as fh:
            for r in requests:
                node = fh
                parts = r.column.split(".")
                for depth, part in enumerate(parts):
                    if not isinstance(node, h5py.Group):
                        shown = ".".join(parts[:depth])
                        raise MappingError(r.key, f"'{shown}' is not a struct (in '{r.column}')")
                    link = node.get(part, getlink=True)
                    if link is None:
                        prefix = ".".join(parts[:depth])
                        names = [f"{prefix}.{k}" if prefix else k for k in node if k != "#refs#"]
                        raise unknown_column(r, names, "variable" if depth == 0 else "field")
                    if not isinstance(link, h5py.HardLink):
                        # a link names another object, here or in another file: not followed
                        external = isinstance(link, h5py.ExternalLink)
                        kind = "an external link" if external else "a soft link"
                        raise _not_itself(path, ".".join(parts[: depth + 1]), kind)
                    node = node[part]
                if isinstance(node, h5py.Group):
                    raise _not_numeric(r, "struct")
                matlab_class = node.attrs.get("MATLAB_class", b"")
                if isinstance(matlab_class, bytes):
                    matlab_class = matlab_class.decode()
                if matlab_class not in _NUMERIC_CLASSES or node.dtype.kind not in "fiu":
                    raise _not_numeric(r, matlab_class or str(node.dtype))
                _refuse_foreign_storage(path, r.column, node)
                check_declared(r, tuple(reversed(node.shape)))
                out.append(np.asarray(node[()]).T)  # column-major: MATLAB N x 2 is 2 x N here
    except OSError as exc:
        raise bad_file(path, f"a MATLAB v7.3 file ({exc})") from None
    return out


def _not_itself(path: Path, column: str, what: str) -> MappingError:
    return MappingError(
        "reference.file",
        f"'{path.name}': '{column}' is {what}; refused (a MATLAB file is read only from itself)",
    )


def _refuse_foreign_storage(path: Path, column: str, dataset) -> None:
    """Refuse a dataset whose values are not in the file itself or need a plugin library:
    external storage (raw data in other files), a virtual dataset (mapped from other
    datasets, maybe other files) or a filter that is not one of HDF5's own."""
    if dataset.external:
        raise _not_itself(path, column, f"stored in another file ('{dataset.external[0][0]}')")
    if dataset.is_virtual:
        raise _not_itself(path, column, "a virtual dataset (mapped from other datasets)")
    plist = dataset.id.get_create_plist()
    for k in range(plist.get_nfilters()):
        code, _, _, name = plist.get_filter(k)
        if code not in _HDF5_FILTERS:
            shown = name.decode(errors="replace") or "unnamed"
            raise _not_itself(
                path, column, f"compressed by a user-defined filter ({shown}, id {code})"
            )

"""Helpers shared by the demonstration readers: path checks, ``.npz`` access, array checks.

Third-party parsers (zipfile, numpy, scipy.io, rosbags) raise a zoo of exception types on
damaged input (``BadZipFile``, ``EOFError``, ``zlib.error``, ``struct.error``, ...). The readers
call them only through narrow ``try`` blocks that turn any such failure into a
:class:`~canalsa.errors.FormatError` naming the file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import FormatError

__all__ = [
    "require_existing",
    "read_failure",
    "npz_keys",
    "read_npz_arrays",
    "checked_table",
    "checked_column",
]

_NPZ_FIX = "The file may be truncated or not an .npz archive; save it again with numpy.savez"


def _unreadable(what: str, path: Path, exc: Exception) -> FormatError:
    """The error for numpy failing on ``path``; pickled object arrays are named as such, not in numpy's words."""
    if isinstance(exc, ValueError) and "Object arrays" in str(exc):
        return FormatError(
            "holds Python objects (pickled arrays), which canalsa never loads",
            str(path),
            "A demonstration holds only numbers: save float arrays with numpy.savez (docs/formats.md)",
        )
    if isinstance(exc, ValueError) and "pickle" in str(exc):  # numpy's word for any file it cannot parse
        return FormatError(f"{what} (not a numpy file)", str(path), _NPZ_FIX)
    return FormatError(f"{what} ({type(exc).__name__}: {exc})", str(path), _NPZ_FIX)


def require_existing(path: Path) -> None:
    """Raise :class:`FormatError` unless ``path`` exists (file or directory)."""
    if not path.exists():
        raise FormatError("file not found", str(path), "Check the path and the current directory")


def read_failure(path: Path, exc: OSError) -> FormatError:
    """The error for a file that exists but cannot be opened for reading."""
    return FormatError(f"cannot read ({exc.strerror})", str(path), "Check the file permissions")


def _open_npz(path: Path) -> np.lib.npyio.NpzFile:
    try:
        archive = np.load(path, allow_pickle=False)
    except Exception as exc:  # any parser failure means an unreadable file
        raise _unreadable("cannot read as .npz", path, exc) from exc
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise FormatError("is a single .npy array, not an .npz archive", str(path), "Save with numpy.savez")
    return archive


def npz_keys(path: Path) -> list[str]:
    """Names of the arrays in an ``.npz`` archive.

    Raises
    ------
    FormatError
        When the file is not a readable ``.npz`` archive.
    """
    with _open_npz(path) as archive:
        return list(archive.files)


def read_npz_arrays(
    path: Path, required: tuple[str, ...], optional: tuple[str, ...], fix: str
) -> dict[str, np.ndarray]:
    """Read the named arrays of an ``.npz`` archive, leaving every other array unread.

    Parameters
    ----------
    path : Path
    required : tuple of str
        Keys that must be present.
    optional : tuple of str
        Keys read when present.
    fix : str
        Advice given when required keys are missing.

    Returns
    -------
    dict of str to ndarray
        The required keys and the optional keys that were present.

    Raises
    ------
    FormatError
        When the archive is unreadable, a required key is missing, or an array cannot be read.
    """
    with _open_npz(path) as archive:
        present = set(archive.files)
        missing = [key for key in required if key not in present]
        if missing:
            raise FormatError(f"missing keys {missing} (the file has {sorted(present)})", str(path), fix)
        arrays = {}
        for key in (*required, *(key for key in optional if key in present)):
            try:
                arrays[key] = archive[key]
            except Exception as exc:  # damaged member or pickled object array
                raise _unreadable(f"cannot read array {key!r}", path, exc) from exc
        return arrays


def _numeric(values: object, name: str, where: str) -> np.ndarray:
    array = np.asarray(values)
    if array.dtype.kind not in "biuf":  # complex values would lose their imaginary part silently
        raise FormatError(f"{name} holds {array.dtype} values, not numbers", where, "Store real numeric arrays")
    return array.astype(float)


def checked_table(values: object, name: str, columns: int, where: str, rows: int | None = None) -> np.ndarray:
    """Check that ``values`` is a numeric table of ``columns`` columns.

    Parameters
    ----------
    values : array_like, shape (T, columns)
    name : str
        Name of the array in the file, for the message.
    columns : int
    where : str
        The file (and demonstration index), for the message.
    rows : int, optional
        Required number of rows T (the length of the positions).

    Returns
    -------
    ndarray, shape (T, columns)
        The values as floats.

    Raises
    ------
    FormatError
        On non-numeric values or a wrong shape.
    """
    array = _numeric(values, name, where)
    expected = (rows if rows is not None else "T", columns)
    if array.ndim != 2 or array.shape[1] != columns or (rows is not None and len(array) != rows):
        raise FormatError(
            f"{name} has shape {array.shape}, expected ({expected[0]}, {columns})",
            where,
            f"Store one row of {columns} values per sample",
        )
    return array


def checked_column(values: object, name: str, rows: int, where: str) -> np.ndarray:
    """Check that ``values`` is a numeric vector of ``rows`` values.

    Parameters
    ----------
    values : array_like, shape (rows,)
    name : str
    rows : int
    where : str

    Returns
    -------
    ndarray, shape (rows,)

    Raises
    ------
    FormatError
        On non-numeric values or a wrong shape.
    """
    array = _numeric(values, name, where)
    if array.shape != (rows,):
        raise FormatError(f"{name} has shape {array.shape}, expected ({rows},)", where, "Store one value per sample")
    return array

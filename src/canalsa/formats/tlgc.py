"""TLGC demonstration files (MATLAB ``.mat`` with a ``smoothData`` cell array).

TLGC (Trajectory Learning using Generalized Cylinders, Ahmadzadeh & Chernova) stores several
position-only demonstrations of one task in ``smoothData``, a 1 x K cell array of (T, 3)
matrices, sometimes transposed to (3, T). Positions are read as given: the real recordings
have bounding-box diagonals of 0.25 to 1.7 units, consistent with metres; synthetic files are
in arbitrary units.
The file's ``idx`` (a suggested trim) is not applied.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.demos import Demonstration
from ..errors import FormatError
from ._common import checked_table

__all__ = ["TLGC_VARIABLE", "read_tlgc_mat"]

#: Name of the MATLAB variable holding the demonstrations.
TLGC_VARIABLE = "smoothData"


def read_tlgc_mat(path: Path) -> list[Demonstration]:
    """Read every demonstration of a TLGC ``.mat`` file.

    Parameters
    ----------
    path : Path

    Returns
    -------
    list of Demonstration
        One position-only demonstration per cell, ``source`` ``"path[k]"``.

    Raises
    ------
    FormatError
        When the file is unreadable (or MATLAB v7.3), has no ``smoothData`` cell array, or a
        cell is not a (T, 3) or (3, T) numeric matrix.
    DemonstrationError
        When a demonstration is unusable (NaN, too short, ...).
    """
    where = str(path)
    variables = _load_mat(path)
    if TLGC_VARIABLE not in variables:
        found = sorted(name for name in variables if not name.startswith("__"))
        raise FormatError(
            f"no variable {TLGC_VARIABLE!r} (the file has {found})",
            where,
            f"A TLGC file stores its demonstrations in a 1 x K cell array named {TLGC_VARIABLE}",
        )
    cells = variables[TLGC_VARIABLE]
    if cells.dtype != object or cells.size == 0:
        raise FormatError(
            f"{TLGC_VARIABLE} is a {cells.dtype} array of shape {cells.shape}, not a non-empty cell array",
            where,
            f"Store each demonstration as one cell of {TLGC_VARIABLE}",
        )
    demos = []
    for index, cell in enumerate(cells.flat):
        source = f"{where}[{index}]"
        demos.append(Demonstration(_cell_positions(cell, source), source=source))
    return demos


def _load_mat(path: Path) -> dict[str, np.ndarray]:
    try:
        import scipy.io  # here: its import costs every other command ~0.1 s

        return scipy.io.loadmat(path)
    except NotImplementedError as exc:  # scipy's answer to HDF5-based v7.3 files
        raise FormatError(
            "is a MATLAB v7.3 file, which scipy cannot read", str(path), "Save it again in MATLAB with save(..., '-v7')"
        ) from exc
    except Exception as exc:  # any parser failure means an unreadable file
        raise FormatError(
            f"cannot read as a MATLAB file ({type(exc).__name__}: {exc})",
            str(path),
            "The file may be truncated or not a .mat file",
        ) from exc


def _cell_positions(cell: object, where: str) -> np.ndarray:
    matrix = np.asarray(cell)
    if matrix.ndim == 2 and matrix.shape[1] != 3 and matrix.shape[0] == 3:
        matrix = matrix.T
    return checked_table(matrix, TLGC_VARIABLE, 3, where)

"""GeoSACS demonstration files (``.npz`` with ``position`` and w-first ``orientation``).

GeoSACS stores quaternions scalar-first ``(w, x, y, z)``; they are reordered to canalsa's
scalar-last ``(x, y, z, w)`` here, at the file boundary. Other arrays in the file are ignored.
"""

from __future__ import annotations

from pathlib import Path

from ..core.demos import Demonstration
from ..core.geometry import quaternions_wxyz_to_xyzw
from ._common import checked_table, read_npz_arrays

__all__ = ["GEOSACS_KEYS", "read_geosacs_npz"]

#: Keys a GeoSACS ``.npz`` must hold.
GEOSACS_KEYS = ("position", "orientation")


def read_geosacs_npz(path: Path) -> list[Demonstration]:
    """Read one demonstration from a GeoSACS ``.npz`` file.

    The file holds ``position``, shape (T, 3), in metres and ``orientation``, shape (T, 4),
    scalar-first quaternions ``(w, x, y, z)``.

    Parameters
    ----------
    path : Path

    Returns
    -------
    list of Demonstration
        One demonstration with scalar-last orientations, ``source`` the path.

    Raises
    ------
    FormatError
        When the file is unreadable or the arrays are missing or of the wrong shape.
    DemonstrationError
        When the content is unusable (NaN, too short, ...).
    """
    where = str(path)
    arrays = read_npz_arrays(
        path, GEOSACS_KEYS, (), "A GeoSACS file holds position (T, 3) and orientation (T, 4, w first)"
    )
    positions = checked_table(arrays["position"], "position", 3, where)
    orientations_wxyz = checked_table(arrays["orientation"], "orientation", 4, where, rows=len(positions))
    return [Demonstration(positions, quaternions_wxyz_to_xyzw(orientations_wxyz), source=where)]

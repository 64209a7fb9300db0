"""canalsa's own demonstration ``.npz`` files.

Keys: ``canalsa_format`` (the string :data:`NPZ_MARKER`), ``schema_version`` (int, 1),
``positions`` (T, 3) in metres, and optionally ``orientations`` (T, 4) scalar-last,
``gripper`` (T,) in [0, 1] and ``times`` (T,) in seconds. Orientations are left out when the
demonstration had none, so a position-only demonstration reloads as position-only.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.demos import Demonstration
from ..errors import FormatError
from ..files import atomic_open
from ._common import checked_column, checked_table, read_npz_arrays

__all__ = ["NPZ_MARKER", "NPZ_SCHEMA_VERSION", "read_native_npz", "write_native_npz"]

#: Value of the ``canalsa_format`` key that marks canalsa's own files.
NPZ_MARKER = "canalsa-demonstration"

#: Schema version written and read by this version of canalsa.
NPZ_SCHEMA_VERSION = 1

_REQUIRED = ("canalsa_format", "schema_version", "positions")
_OPTIONAL = ("orientations", "gripper", "times")


def read_native_npz(path: Path) -> list[Demonstration]:
    """Read one demonstration from a canalsa ``.npz`` file.

    Parameters
    ----------
    path : Path

    Returns
    -------
    list of Demonstration
        One demonstration, ``source`` the path.

    Raises
    ------
    FormatError
        When the file is unreadable, not marked as a canalsa demonstration, of another schema
        version, or its arrays are of the wrong shape.
    DemonstrationError
        When the content is unusable (NaN, too short, ...).
    """
    where = str(path)
    arrays = read_npz_arrays(
        path, _REQUIRED, _OPTIONAL, f"Write the file with canalsa.formats.save_demonstration (marker {NPZ_MARKER!r})"
    )
    _check_header(arrays, where)
    positions = checked_table(arrays["positions"], "positions", 3, where)
    n = len(positions)
    orientations = arrays.get("orientations")
    gripper = arrays.get("gripper")
    times = arrays.get("times")
    return [
        Demonstration(
            positions,
            None if orientations is None else checked_table(orientations, "orientations", 4, where, rows=n),
            None if gripper is None else checked_column(gripper, "gripper", n, where),
            None if times is None else checked_column(times, "times", n, where),
            source=where,
        )
    ]


def _check_header(arrays: dict[str, np.ndarray], where: str) -> None:
    marker = arrays["canalsa_format"]
    if marker.shape != () or str(marker.item()) != NPZ_MARKER:
        raise FormatError(
            f"canalsa_format is {marker!r}, expected {NPZ_MARKER!r}",
            where,
            "This .npz is not a canalsa demonstration; pass format= if it is another format",
        )
    version = arrays["schema_version"]
    if version.shape != () or not np.issubdtype(version.dtype, np.integer):
        raise FormatError(f"schema_version is {version!r}, expected an integer", where, "Save the file again")
    if int(version) != NPZ_SCHEMA_VERSION:
        raise FormatError(
            f"schema version {int(version)} is not supported (this canalsa reads {NPZ_SCHEMA_VERSION})",
            where,
            "Use the canalsa version that wrote the file, or upgrade canalsa",
        )


def write_native_npz(demo: Demonstration, path: Path) -> None:
    """Write ``demo`` atomically to a canalsa ``.npz`` file, overwriting it.

    Parameters
    ----------
    demo : Demonstration
    path : Path
        Destination, ending in ``.npz``.

    Raises
    ------
    OutputError
        When the file cannot be written (written atomically: an existing file is then unchanged).
    """
    arrays = {"canalsa_format": np.array(NPZ_MARKER), "schema_version": np.array(NPZ_SCHEMA_VERSION)}
    arrays["positions"] = demo.positions
    if demo.orientation_given:
        arrays["orientations"] = demo.orientations
    if demo.gripper is not None:
        arrays["gripper"] = demo.gripper
    if demo.times is not None:
        arrays["times"] = demo.times
    with atomic_open(path, "wb") as file:
        np.savez(file, **arrays)

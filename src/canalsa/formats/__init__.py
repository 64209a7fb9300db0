"""Reading and writing demonstration files.

:func:`load_demonstrations` reads GeoSACS ``.npz``, canalsa's own ``.npz`` and ``.csv``, TLGC
``.mat`` and ROS 1 / ROS 2 bags into validated :class:`~canalsa.core.demos.Demonstration` objects;
:func:`save_demonstration` writes canalsa's own ``.npz`` or ``.csv``. Quaternions are
converted to scalar-last ``(x, y, z, w)`` here, at the file boundary. See ``docs/formats.md``.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from ..core.demos import Demonstration
from ..errors import FormatError
from ._common import require_existing
from .detect import FORMATS, detect_format
from .geosacs import read_geosacs_npz
from .native_csv import read_native_csv, write_native_csv
from .native_npz import read_native_npz, write_native_npz
from .rosbag import read_rosbag
from .tlgc import read_tlgc_mat

__all__ = ["FORMATS", "detect_format", "load_demonstrations", "save_demonstration"]

PathLike = str | os.PathLike[str]

_FILE_READERS = {
    "geosacs-npz": read_geosacs_npz,
    "npz": read_native_npz,
    "csv": read_native_csv,
    "tlgc-mat": read_tlgc_mat,
}

_WRITERS = {".npz": write_native_npz, ".csv": write_native_csv}


def load_demonstrations(
    paths: PathLike | Iterable[PathLike], format: str | None = None, topic: str | None = None
) -> list[Demonstration]:
    """Read demonstrations from files.

    Parameters
    ----------
    paths : path or iterable of paths
        Files (or ROS 2 bag directories). A file may hold several demonstrations (TLGC).
    format : str, optional
        One of :data:`FORMATS`; detected from each file's content and suffix when omitted.
    topic : str, optional
        Pose topic to read from ROS bags; other formats ignore it. May be omitted when a bag
        has exactly one pose topic.

    Returns
    -------
    list of Demonstration
        In the order of ``paths``, then of the demonstrations within each file. ``source`` is
        the path, or ``"path[k]"`` for the k-th demonstration of a multi-demonstration file.

    Raises
    ------
    FormatError
        When a file is missing, unreadable, of an unknown format, or lacks the expected
        keys, columns or shapes.
    DemonstrationError
        When a demonstration's content is unusable (too short, NaN, ...); it names the file.
    """
    if format is not None and format not in FORMATS:
        raise FormatError(f"unknown format {format!r}", fix=f"Use one of {', '.join(FORMATS)}")
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    demos: list[Demonstration] = []
    for path in map(Path, paths):
        require_existing(path)
        kind = format or detect_format(path)
        demos.extend(read_rosbag(path, topic) if kind == "rosbag" else _FILE_READERS[kind](path))
    return demos


def save_demonstration(demo: Demonstration, path: PathLike) -> None:
    """Write a demonstration in canalsa's own format, chosen by the suffix.

    ``.npz`` and ``.csv`` files read back with :func:`load_demonstrations` to the same
    positions, gripper values and times bit for bit, and to the same orientations (up to the
    last bit, as loading normalises quaternions again).

    Parameters
    ----------
    demo : Demonstration
    path : path
        Destination ending in ``.npz`` or ``.csv``; an existing file is replaced atomically.

    Raises
    ------
    FormatError
        On another suffix.
    OutputError
        When the file cannot be written (an existing file is then unchanged).
    """
    path = Path(path)
    writer = _WRITERS.get(path.suffix.lower())
    if writer is None:
        raise FormatError(
            f"cannot save a demonstration with suffix {path.suffix!r}", str(path), "Use a path ending in .npz or .csv"
        )
    writer(demo, path)

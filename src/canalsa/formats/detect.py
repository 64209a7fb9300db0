"""Tell a demonstration file's format from its content and suffix.

Binary formats are recognised by their first bytes (zip archive, MATLAB header, ROS 1 bag,
SQLite, MCAP); ``.npz`` archives are further told apart by their keys. When the content is
not recognised, the suffix decides (``.csv`` and the binary suffixes, whose reader then
reports the damage).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import FormatError
from ._common import npz_keys, read_failure, require_existing
from .geosacs import GEOSACS_KEYS

__all__ = ["FORMATS", "detect_format"]

#: Names of the formats :func:`canalsa.formats.load_demonstrations` reads.
FORMATS = ("geosacs-npz", "npz", "csv", "tlgc-mat", "rosbag")

_ZIP = "zip"  # an .npz archive, still to be told apart by its keys

_MAGIC = (
    (b"PK\x03\x04", _ZIP),
    (b"PK\x05\x06", _ZIP),  # empty zip archive
    (b"MATLAB", "tlgc-mat"),
    (b"#ROSBAG", "rosbag"),
    (b"SQLite format 3\x00", "rosbag"),
    (b"\x89MCAP", "rosbag"),
)

_SUFFIXES = {
    ".npz": _ZIP,
    ".csv": "csv",
    ".mat": "tlgc-mat",
    ".bag": "rosbag",
    ".db3": "rosbag",
    ".mcap": "rosbag",
}


def detect_format(path: Path | str) -> str:
    """The format of a demonstration file or ROS 2 bag directory.

    Parameters
    ----------
    path : Path or str

    Returns
    -------
    str
        One of :data:`FORMATS`.

    Raises
    ------
    FormatError
        When the path is missing or its format cannot be told (the message lists the formats).
    """
    path = Path(path)
    require_existing(path)
    if path.is_dir():
        if (path / "metadata.yaml").is_file():
            return "rosbag"
        raise FormatError(
            "is a directory without metadata.yaml, so not a ROS 2 bag",
            str(path),
            "Pass a demonstration file, or the ROS 2 bag directory itself",
        )
    kind = _kind_from_content(path) or _SUFFIXES.get(path.suffix.lower())
    if kind is None:
        raise FormatError(
            f"cannot tell the format (suffix {path.suffix!r}, content not recognised)",
            str(path),
            f"Name it with --format (format= in Python): one of {', '.join(FORMATS)}",
        )
    return _npz_flavour(path) if kind == _ZIP else kind


def _kind_from_content(path: Path) -> str | None:
    try:
        with open(path, "rb") as file:
            head = file.read(32)
    except OSError as exc:
        raise read_failure(path, exc) from exc
    return next((kind for magic, kind in _MAGIC if head.startswith(magic)), None)


def _npz_flavour(path: Path) -> str:
    keys = set(npz_keys(path))
    if "canalsa_format" in keys:
        return "npz"
    if set(GEOSACS_KEYS) <= keys:
        return "geosacs-npz"
    raise FormatError(
        f"an .npz with keys {sorted(keys)} is neither a GeoSACS file (position, orientation) "
        "nor a canalsa file (canalsa_format, schema_version, positions, ...)",
        str(path),
        "Rename the arrays as described in docs/formats.md, or save with canalsa.formats.save_demonstration",
    )

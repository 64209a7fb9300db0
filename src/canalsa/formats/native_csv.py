"""canalsa's own demonstration ``.csv`` files.

A header row names the columns, in any order: ``x, y, z`` (metres, required), ``t`` (seconds,
optional), ``qx, qy, qz, qw`` (scalar-last quaternion, all four or none) and ``gripper``
(0 open to 1 closed, optional). Blank lines and lines starting with ``#`` are skipped.
Values are written with ``repr`` (shortest text that reads back to the same float), so a
file written by :func:`write_native_csv` reads back bit for bit.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.demos import Demonstration
from ..errors import FormatError
from ..files import write_text
from ._common import read_failure

__all__ = ["CSV_COLUMNS", "CSV_COMMENT", "csv_columns", "csv_line", "read_native_csv", "write_native_csv"]

#: Every column name canalsa's CSV knows, in the order it writes them.
CSV_COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw", "gripper")

_POSITION = ("x", "y", "z")
_QUATERNION = ("qx", "qy", "qz", "qw")

#: The first line canalsa writes in a demonstration CSV.
CSV_COMMENT = "# canalsa demonstration: t in s, x y z in m, quaternion scalar-last (qx qy qz qw), gripper 0 open 1 closed"


def csv_columns(times: bool, orientations: bool, gripper: bool) -> list[str]:
    """The column names of a demonstration with these fields, in the order canalsa writes them."""
    return [*(["t"] if times else []), *_POSITION, *(_QUATERNION if orientations else ()), *(["gripper"] if gripper else [])]


def csv_line(values) -> str:
    """One data row: the values with ``repr`` precision (they read back bit for bit), comma-separated."""
    return ",".join(repr(float(value)) for value in values)


def read_native_csv(path: Path) -> list[Demonstration]:
    """Read one demonstration from a canalsa ``.csv`` file.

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
        When the file is not text, has no header, has unknown, duplicated or missing columns,
        a row with the wrong number of values, or a value that is not a number (the message
        gives the line number and column name).
    DemonstrationError
        When the content is unusable (NaN, too short, ...).
    """
    where = str(path)
    rows = _data_lines(path)
    if not rows:
        raise FormatError("has no header row", where, f"Start the file with a header such as {','.join(CSV_COLUMNS)}")
    header_number, header = rows[0]
    names = _checked_header(header, f"{where}, line {header_number}")
    values = [_parsed_row(number, line, names, where) for number, line in rows[1:]]
    table = np.array(values, dtype=float).reshape(len(values), len(names))
    column = {name: table[:, index] for index, name in enumerate(names)}
    return [
        Demonstration(
            np.column_stack([column[name] for name in _POSITION]),
            np.column_stack([column[name] for name in _QUATERNION]) if "qw" in column else None,
            column.get("gripper"),
            column.get("t"),
            source=where,
        )
    ]


def _data_lines(path: Path) -> list[tuple[int, str]]:
    """Non-blank, non-comment lines with their 1-based line numbers."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FormatError(
            f"is not UTF-8 text (byte {exc.start})", str(path), "A CSV demonstration must be a text file"
        ) from exc
    except OSError as exc:
        raise read_failure(path, exc) from exc
    lines = enumerate(text.splitlines(), start=1)
    return [(number, line) for number, line in lines if line.strip() and not line.lstrip().startswith("#")]


def _checked_header(header: str, where: str) -> list[str]:
    names = [name.strip().lower() for name in header.split(",")]
    unknown = [name for name in names if name not in CSV_COLUMNS]
    if unknown:
        raise FormatError(
            f"unknown columns {unknown} in the header", where, f"Use only the columns {', '.join(CSV_COLUMNS)}"
        )
    duplicated = sorted({name for name in names if names.count(name) > 1})
    if duplicated:
        raise FormatError(f"columns {duplicated} appear more than once", where, "Name every column once")
    missing = [name for name in _POSITION if name not in names]
    if missing:
        raise FormatError(f"position columns {missing} are missing", where, "Give x, y and z in metres")
    quaternion = [name for name in _QUATERNION if name in names]
    if quaternion and len(quaternion) != len(_QUATERNION):
        raise FormatError(
            f"only quaternion columns {quaternion} are present",
            where,
            "Give all of qx, qy, qz, qw (scalar last) or none of them",
        )
    return names


def _parsed_row(number: int, line: str, names: list[str], where: str) -> list[float]:
    cells = line.split(",")
    if len(cells) != len(names):
        raise FormatError(
            f"{len(cells)} values, but the header has {len(names)} columns",
            f"{where}, line {number}",
            "Give one value per header column on every row",
        )
    values = []
    for name, cell in zip(names, cells):
        try:
            values.append(float(cell))
        except ValueError:
            raise FormatError(
                f"value {cell.strip()!r} in column {name!r} is not a number",
                f"{where}, line {number}",
                "Write plain decimal numbers (e.g. 0.125 or 1.5e-3)",
            ) from None
    return values


def write_native_csv(demo: Demonstration, path: Path) -> None:
    """Write ``demo`` atomically to a canalsa ``.csv`` file, overwriting it.

    Only the columns the demonstration has are written: ``t`` when it has times, the
    quaternion when its orientations were given, ``gripper`` when it has gripper values.

    Parameters
    ----------
    demo : Demonstration
    path : Path
        Destination, ending in ``.csv``.

    Raises
    ------
    OutputError
        When the file cannot be written (written atomically: an existing file is then unchanged).
    """
    names = csv_columns(demo.times is not None, demo.orientation_given, demo.gripper is not None)
    columns = [demo.times[:, None]] if demo.times is not None else []
    columns.append(demo.positions)
    if demo.orientation_given:
        columns.append(demo.orientations)
    if demo.gripper is not None:
        columns.append(demo.gripper[:, None])
    table = np.hstack(columns)
    lines = [CSV_COMMENT, ",".join(names), *(csv_line(row) for row in table.tolist())]
    write_text(path, "\n".join(lines) + "\n")

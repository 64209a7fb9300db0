"""Study results as a table: one row per participant x condition x task, read from and written to CSV.

A results CSV has a header line and one row per participant, condition and task; the columns
that identify a row are named by the caller (``participant``, ``condition``, ``task`` by
default), every other column whose values are all numbers is a **measure**. An empty cell or
``NA`` is a missing value; ``nan`` and ``inf`` are refused, so nothing undefined enters a test.
``docs/study.md`` shows the layout.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import FormatError
from ..files import atomic_open

__all__ = [
    "MISSING_VALUES",
    "SINGLE_TASK",
    "StudyRow",
    "StudyTable",
    "parse_number",
    "read_csv_rows",
    "read_results",
    "write_results",
]

#: Cell texts read as a missing value (compared case-insensitively, after stripping spaces).
MISSING_VALUES = ("", "na")

#: Task name given to every row of a table without a task column.
SINGLE_TASK = "all"


@dataclass(frozen=True)
class StudyRow:
    """One participant's values in one condition of one task.

    Attributes
    ----------
    participant, condition, task : str
        What identifies the row.
    values : mapping of str to float or None
        Measure name to value; None where the cell was empty.
    line : int
        Line of the row in its CSV file (1 is the header), 0 when not read from a file.
    """

    participant: str
    condition: str
    task: str
    values: Mapping[str, float | None]
    line: int = 0


@dataclass(frozen=True)
class StudyTable:
    """Rows of a study, with the measures they share.

    Attributes
    ----------
    rows : tuple of StudyRow
        In file order; no two share participant, condition and task.
    measures : tuple of str
        Names of the numeric columns, in file order.
    source : str
        Where the rows came from (a file path, or a description).
    ignored_columns : tuple of str
        Columns that are neither identifiers nor numeric (e.g. notes), not analysed.
    """

    rows: tuple[StudyRow, ...]
    measures: tuple[str, ...]
    source: str = ""
    ignored_columns: tuple[str, ...] = field(default=())

    @property
    def conditions(self) -> tuple[str, ...]:
        """Conditions in order of first appearance."""
        return tuple(dict.fromkeys(row.condition for row in self.rows))

    @property
    def tasks(self) -> tuple[str, ...]:
        """Tasks in order of first appearance."""
        return tuple(dict.fromkeys(row.task for row in self.rows))

    @property
    def participants(self) -> tuple[str, ...]:
        """Participants in order of first appearance."""
        return tuple(dict.fromkeys(row.participant for row in self.rows))


def read_csv_rows(path: str | Path) -> tuple[list[str], list[tuple[int, dict[str, str]]]]:
    """The header and the rows of a CSV file, each row with its line number.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    header : list of str
        Column names, stripped of spaces.
    rows : list of (int, dict of str to str)
        Line number (the header is line 1) and the row's cells by column name; blank lines
        are skipped.

    Raises
    ------
    FormatError
        If the file cannot be read, is empty, has an empty or repeated column name, or a row
        has more or fewer cells than the header.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise FormatError(f"cannot read the file ({exc.strerror})", str(path), "Check the path") from None
    except UnicodeDecodeError:
        raise FormatError("the file is not UTF-8 text", str(path), "Export it as CSV in UTF-8") from None
    reader = csv.reader(text.splitlines(keepends=True))
    try:
        header = [name.strip() for name in next(reader)]
    except StopIteration:
        raise FormatError("the file is empty", str(path), "Write a header line and one row per observation") from None
    except csv.Error as exc:
        raise FormatError(f"line 1 is not valid CSV ({exc})", str(path)) from None
    for name in header:
        if not name or header.count(name) > 1:
            raise FormatError(
                f"line 1: column name {name!r} is empty or repeated", str(path), "Give every column its own name"
            )
    rows = []
    try:
        for cells in reader:
            if not any(cell.strip() for cell in cells):
                continue
            if len(cells) != len(header):
                raise FormatError(
                    f"line {reader.line_num} has {len(cells)} cells, the header has {len(header)}",
                    str(path),
                    "Give every row one cell per column (leave missing values empty)",
                )
            rows.append((reader.line_num, dict(zip(header, (cell.strip() for cell in cells)))))
    except csv.Error as exc:
        raise FormatError(f"line {reader.line_num} is not valid CSV ({exc})", str(path)) from None
    return header, rows


def parse_number(text: str, column: str, line: int, source: str) -> float | None:
    """A finite number from a CSV cell, or None for a missing value.

    Raises
    ------
    FormatError
        If the cell is neither a missing value nor a finite number.
    """
    if text.strip().lower() in MISSING_VALUES:
        return None
    try:
        value = float(text)
    except ValueError:
        raise FormatError(
            f"line {line}: {column} = {text!r} is not a number", source, "Write a number, or leave the cell empty"
        ) from None
    if not math.isfinite(value):
        raise FormatError(
            f"line {line}: {column} = {text!r} is not finite", source, "Leave missing values empty instead"
        )
    return value


def _is_number(text: str) -> bool:
    if text.strip().lower() in MISSING_VALUES:
        return True
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def read_results(
    path: str | Path,
    measures: Sequence[str] | None = None,
    participant_col: str = "participant",
    condition_col: str = "condition",
    task_col: str | None = None,
) -> StudyTable:
    """Read a results CSV (one row per participant x condition x task).

    Parameters
    ----------
    path : str or Path
    measures : sequence of str, optional
        Columns to read as measures; every one must hold numbers (or be empty). Default:
        every other column whose cells are all numbers or empty.
    participant_col, condition_col : str
        Names of the identifying columns.
    task_col : str, optional
        Name of the task column. Default: ``"task"`` when the file has one; otherwise every
        row belongs to the single task :data:`SINGLE_TASK`.

    Returns
    -------
    StudyTable

    Raises
    ------
    FormatError
        For a missing column, an empty identifier, a measure cell that is not a number (with
        its line), a repeated participant x condition x task (with both lines), or a file
        without rows.
    """
    source = str(path)
    header, raw_rows = read_csv_rows(path)
    if task_col is None:
        task_col = "task" if "task" in header else None
    identifiers = [c for c in (participant_col, condition_col, task_col) if c is not None]
    for column in identifiers:
        if column not in header:
            raise FormatError(
                f"line 1: no column {column!r} (columns: {', '.join(header)})",
                source,
                "Name the column, or pass its name with --participant-col / --condition-col / --task-col",
            )
    candidates = [c for c in header if c not in identifiers]
    numeric = [c for c in candidates if all(_is_number(cells[c]) for _, cells in raw_rows)]
    if measures is None:
        chosen = numeric
    else:
        chosen = list(dict.fromkeys(measures))
        unknown = [m for m in chosen if m not in candidates]
        if unknown:
            raise FormatError(
                f"no measure column {unknown} (measure columns: {', '.join(candidates)})", source, "Check --measure"
            )
    if not raw_rows:
        raise FormatError("the file has a header but no rows", source, "Add one row per participant, condition and task")
    rows = []
    seen: dict[tuple[str, str, str], int] = {}
    for line, cells in raw_rows:
        key = tuple(_identifier(cells, c, line, source) for c in identifiers)
        participant, condition = key[0], key[1]
        task = key[2] if task_col is not None else SINGLE_TASK
        if (participant, condition, task) in seen:
            raise FormatError(
                f"line {line} repeats participant {participant!r}, condition {condition!r}, task {task!r} "
                f"of line {seen[participant, condition, task]}",
                source,
                "Keep one row per participant, condition and task",
            )
        seen[participant, condition, task] = line
        values = {m: parse_number(cells[m], m, line, source) for m in chosen}
        rows.append(StudyRow(participant, condition, task, values, line))
    ignored = tuple(c for c in candidates if c not in numeric and c not in chosen)
    return StudyTable(tuple(rows), tuple(chosen), source, ignored)


def _identifier(cells: dict[str, str], column: str, line: int, source: str) -> str:
    value = cells[column]
    if not value:
        raise FormatError(f"line {line}: {column} is empty", source, f"Fill in the {column} of every row")
    return value


def write_results(
    rows: Iterable[StudyRow],
    path: str | Path,
    measures: Sequence[str],
    extra: Mapping[str, Sequence[str]] | None = None,
) -> Path:
    """Write rows as a results CSV that :func:`read_results` reads back.

    Parameters
    ----------
    rows : iterable of StudyRow
    path : str or Path
        The file to write, atomically; its folder is created.
    measures : sequence of str
        Measure columns, in order; a None value is written as an empty cell. Numbers are
        written with ``repr`` precision.
    extra : mapping of str to sequence of str, optional
        Text columns written after the measures (e.g. the source file), one value per row.

    Returns
    -------
    Path
    """
    rows = list(rows)
    extra = dict(extra or {})
    path = Path(path)
    with atomic_open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["participant", "condition", "task", *measures, *extra])
        for i, row in enumerate(rows):
            cells = [_cell(row.values.get(m)) for m in measures]
            writer.writerow([row.participant, row.condition, row.task, *cells, *(column[i] for column in extra.values())])
    return path


def _cell(value: float | None) -> str:
    """CSV text of a value: empty for None, integers without a decimal point, floats exactly."""
    if value is None:
        return ""
    value = float(value)
    return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)

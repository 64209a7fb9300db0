"""Questionnaire scoring: NASA-TLX (raw) and the USE questionnaire, from a CSV of answers.

Both read a CSV with one row per participant x condition (and task, when there is a ``task``
column), the identifying columns named as in :func:`canalsa.study.results.read_results`, and
return the scores as a :class:`~canalsa.study.results.StudyTable` that
:func:`canalsa.study.statistics.compare_conditions` compares like any measure.

**NASA-TLX (raw TLX).** Six subscales, columns ``mental``, ``physical``, ``temporal``,
``performance``, ``effort``, ``frustration`` (with an optional prefix). On the ``100`` scale an
answer is 0 to 100 in steps of 5 (the 21 marks of the form); on the ``20`` scale it is the raw
mark 0 to 20, multiplied by 5. Every subscale is scored 0-100 with higher = more workload;
performance is anchored "perfect" (0) to "failure" (100) on the original form, and forms that
ask it the other way round are scored ``100 - answer`` with ``performance_reversed``. The raw TLX
is the unweighted mean of the six subscales (no pairwise weighting).

**USE** (Lund, 2001). 30 statements answered on a Likert scale from 1 (strongly disagree) to
``points`` (7: strongly agree), columns ``use_1`` ... ``use_30`` in the original numbering
(:data:`USE_ITEMS`): usefulness 1-8, ease of use 9-19, ease of learning 20-23, satisfaction
24-30. A subscale's score is the mean of its items present in the file; subscales without any
item column are not scored, so a study may give only ease of use, ease of learning and
satisfaction, as the paper did.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from ..errors import ConfigError, FormatError
from .results import SINGLE_TASK, StudyRow, StudyTable, parse_number, read_csv_rows

__all__ = [
    "TLX_SUBSCALES",
    "USE_SUBSCALES",
    "USE_ITEMS",
    "QuestionnaireScores",
    "score_tlx",
    "score_use",
]

#: NASA-TLX subscales, in the order of the form.
TLX_SUBSCALES = ("mental", "physical", "temporal", "performance", "effort", "frustration")

#: USE subscales and their item numbers (Lund, 2001).
USE_SUBSCALES: dict[str, tuple[int, ...]] = {
    "usefulness": tuple(range(1, 9)),
    "ease_of_use": tuple(range(9, 20)),
    "ease_of_learning": tuple(range(20, 24)),
    "satisfaction": tuple(range(24, 31)),
}

#: The 30 USE statements, by item number.
USE_ITEMS: dict[int, str] = {
    1: "It helps me be more effective.",
    2: "It helps me be more productive.",
    3: "It is useful.",
    4: "It gives me more control over the activities in my life.",
    5: "It makes the things I want to accomplish easier to get done.",
    6: "It saves me time when I use it.",
    7: "It meets my needs.",
    8: "It does everything I would expect it to do.",
    9: "It is easy to use.",
    10: "It is simple to use.",
    11: "It is user friendly.",
    12: "It requires the fewest steps possible to accomplish what I want to do with it.",
    13: "It is flexible.",
    14: "Using it is effortless.",
    15: "I can use it without written instructions.",
    16: "I don't notice any inconsistencies as I use it.",
    17: "Both occasional and regular users would like it.",
    18: "I can recover from mistakes quickly and easily.",
    19: "I can use it successfully every time.",
    20: "I learned to use it quickly.",
    21: "I easily remember how to use it.",
    22: "It is easy to learn to use it.",
    23: "I quickly became skillful with it.",
    24: "I am satisfied with it.",
    25: "I would recommend it to a friend.",
    26: "It is fun to use.",
    27: "It works the way I want it to work.",
    28: "It is wonderful.",
    29: "I feel I need to have it.",
    30: "It is pleasant to use.",
}


@dataclass(frozen=True)
class QuestionnaireScores:
    """Scores of a questionnaire and the answer columns each score came from.

    Attributes
    ----------
    table : StudyTable
        One row per participant x condition x task; measures named ``tlx_<subscale>`` and
        ``tlx_raw``, or ``use_<subscale>``.
    columns : mapping of str to tuple of str
        For each measure, the answer columns averaged into it.
    """

    table: StudyTable
    columns: Mapping[str, tuple[str, ...]]


def score_tlx(
    path: str | Path,
    scale: Literal[100, 20] = 100,
    performance_reversed: bool = False,
    prefix: str = "",
    participant_col: str = "participant",
    condition_col: str = "condition",
    task_col: str | None = None,
) -> QuestionnaireScores:
    """Score raw NASA-TLX answers.

    Parameters
    ----------
    path : str or Path
        CSV with the identifying columns and one column per subscale, named
        ``prefix + subscale`` (:data:`TLX_SUBSCALES`).
    scale : {100, 20}
        100: answers 0-100 in steps of 5; 20: raw marks 0-20 (scored times 5).
    performance_reversed : bool
        The form anchored performance "failure" (0) to "perfect" (top); score it reversed.
    prefix : str
        Prefix of the subscale columns, e.g. ``"tlx_"``.
    participant_col, condition_col, task_col : str
        Identifying columns (``task`` when present, by default).

    Returns
    -------
    QuestionnaireScores
        Measures ``tlx_mental`` ... ``tlx_frustration`` and ``tlx_raw``, all 0-100.

    Raises
    ------
    FormatError
        For a missing column, an empty or off-scale answer (with its line and the allowed
        values), or a repeated participant x condition x task.
    ConfigError
        For a scale other than 100 or 20.
    """
    if scale not in (100, 20):
        raise ConfigError(f"scale = {scale!r}", "score_tlx", "Use 100 (0-100 in steps of 5) or 20 (marks 0-20)")
    columns = {f"tlx_{name}": (prefix + name,) for name in TLX_SUBSCALES}
    step = 5.0 if scale == 100 else 1.0
    rows = []
    source = str(path)
    answers = [c for (c,) in columns.values()]
    for line, ids, cells in _answer_rows(source, *read_csv_rows(path), answers, participant_col, condition_col, task_col):
        values: dict[str, float | None] = {}
        for name in TLX_SUBSCALES:
            column = prefix + name
            answer = _answer(cells[column], column, line, source, 0.0, float(scale), step, _tlx_fix(scale))
            score = answer * (100.0 / scale)
            values[f"tlx_{name}"] = 100.0 - score if name == "performance" and performance_reversed else score
        values["tlx_raw"] = math.fsum(values[f"tlx_{n}"] for n in TLX_SUBSCALES) / len(TLX_SUBSCALES)
        rows.append(StudyRow(*ids, values, line))
    columns["tlx_raw"] = tuple(prefix + n for n in TLX_SUBSCALES)
    return QuestionnaireScores(StudyTable(tuple(rows), tuple(columns), source), columns)


def score_use(
    path: str | Path,
    points: int = 7,
    prefix: str = "use_",
    participant_col: str = "participant",
    condition_col: str = "condition",
    task_col: str | None = None,
) -> QuestionnaireScores:
    """Score USE questionnaire answers: the mean of each subscale's items.

    Parameters
    ----------
    path : str or Path
        CSV with the identifying columns and item columns ``prefix + number`` (1 to 30, see
        :data:`USE_SUBSCALES`); any subset of the items.
    points : int
        Points of the Likert scale (answers are integers 1 to ``points``), at least 2.
    prefix : str
        Prefix of the item columns.
    participant_col, condition_col, task_col : str
        Identifying columns (``task`` when present, by default).

    Returns
    -------
    QuestionnaireScores
        Measures ``use_<subscale>`` for each subscale with at least one item column.

    Raises
    ------
    FormatError
        For no item column at all, an empty or off-scale answer (with its line), a missing
        identifying column, or a repeated participant x condition x task.
    ConfigError
        For fewer than 2 points.
    """
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise ConfigError(f"points = {points!r}", "score_use", "Use the number of answer options, e.g. 7")
    header, answer_rows = read_csv_rows(path)
    columns = {
        f"use_{subscale}": tuple(f"{prefix}{i}" for i in items if f"{prefix}{i}" in header)
        for subscale, items in USE_SUBSCALES.items()
    }
    columns = {measure: items for measure, items in columns.items() if items}
    source = str(path)
    if not columns:
        raise FormatError(
            f"line 1: no USE item column ({prefix}1 ... {prefix}30)",
            source,
            "Name the item columns by their number in the USE questionnaire, e.g. use_9 for 'It is easy to use.'",
        )
    every_item = [c for items in columns.values() for c in items]
    fix = f"Answers are whole numbers from 1 (strongly disagree) to {points} (strongly agree)"
    rows = []
    for line, ids, cells in _answer_rows(source, header, answer_rows, every_item, participant_col, condition_col, task_col):
        answers = {c: _answer(cells[c], c, line, source, 1.0, float(points), 1.0, fix) for c in every_item}
        values = {m: math.fsum(answers[c] for c in items) / len(items) for m, items in columns.items()}
        rows.append(StudyRow(*ids, values, line))
    return QuestionnaireScores(StudyTable(tuple(rows), tuple(columns), source), columns)


def _tlx_fix(scale: int) -> str:
    if scale == 100:
        return "On the 100 scale answers are 0, 5, ..., 100; pass scale 20 for raw marks 0-20"
    return "On the 20 scale answers are the marks 0, 1, ..., 20; pass scale 100 for 0-100 answers"


def _answer(text: str, column: str, line: int, source: str, low: float, high: float, step: float, fix: str) -> float:
    """An answer on the grid ``low, low + step, ..., high``, or a FormatError naming its line."""
    value = parse_number(text, column, line, source)
    if value is None:
        raise FormatError(f"line {line}: {column} is not answered", source, "Fill in every answer, or drop the row")
    position = (value - low) / step
    if not (low <= value <= high and abs(position - round(position)) < 1e-9):
        raise FormatError(f"line {line}: {column} = {text} is not a valid answer", source, fix)
    return value


def _answer_rows(
    source: str,
    header: list[str],
    rows: list[tuple[int, dict[str, str]]],
    answer_columns: list[str],
    participant_col: str,
    condition_col: str,
    task_col: str | None,
) -> Iterator[tuple[int, tuple[str, str, str], dict[str, str]]]:
    """Yield ``(line, (participant, condition, task), cells)`` of each answer row, checked."""
    if task_col is None:
        task_col = "task" if "task" in header else None
    required = [c for c in (participant_col, condition_col, task_col) if c is not None] + answer_columns
    missing = [c for c in required if c not in header]
    if missing:
        raise FormatError(f"line 1: no column {missing} (columns: {', '.join(header)})", source, "Name the columns as documented")
    if not rows:
        raise FormatError("the file has a header but no answers", source, "Add one row per participant and condition")
    seen: dict[tuple[str, str, str], int] = {}
    for line, cells in rows:
        ids = (cells[participant_col], cells[condition_col], cells[task_col] if task_col else SINGLE_TASK)
        if not all(ids):
            raise FormatError(f"line {line}: an identifying cell is empty", source, "Fill in participant and condition")
        if ids in seen:
            raise FormatError(f"line {line} repeats the answers of line {seen[ids]} for {ids}", source, "Keep one row each")
        seen[ids] = line
        yield line, ids, cells

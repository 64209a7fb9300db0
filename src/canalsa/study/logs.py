"""Turn canalsa session logs into a results table: one row per participant x condition x task.

Every ``*.jsonl`` file under a folder is read with :meth:`canalsa.control.SessionLog.read_jsonl`
and summarised (:meth:`~canalsa.control.SessionLog.summary`). Who, in which condition, on which
task, is decided per field:

1. the log header's metadata ``participant``, ``condition``, ``task`` when present;
2. otherwise the file's path below the folder, after dropping a final ``session.jsonl`` (the
   name ``canalsa run`` / ``canalsa demo`` give the log in their output folder) or the
   ``.jsonl`` suffix:

   * ``<participant>/<condition>/<task>`` (e.g. ``P01/dynamic/relocation.jsonl`` or
     ``P01/dynamic/relocation/session.jsonl``);
   * ``<participant>/<task>``, the condition being the log's mapping name (metadata
     ``mapping``).

A task score is read from the ``summary.json`` beside a ``session.jsonl`` (or
``<name>.summary.json`` beside ``<name>.jsonl``), as ``canalsa run`` writes it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from ..control.session_log import SessionLog
from ..errors import ConfigError, FormatError
from .results import StudyRow, StudyTable
from .session_measures import summarize_session

__all__ = ["LOG_MEASURES", "SCORE_MEASURES", "LogImport", "identify_log", "import_logs"]

#: Measures taken from :class:`canalsa.study.session_measures.SessionSummary` (``completed`` as 0 or 1).
LOG_MEASURES = (
    "completed",
    "completion_time",
    "first_arrival_s",
    "total_time",
    "correction_time",
    "correction_share",
    "polled_correction_time",
    "correction_distance",
    "corrections",
    "excursions",
    "pauses",
    "reversals",
    "gripper_toggles",
    "stops",
    "safety_events",
)

#: Measures taken from a run's ``summary.json``, when one is found.
SCORE_MEASURES = ("score", "score_maximum")

_RUN_LOG_NAME = "session.jsonl"


@dataclass(frozen=True)
class LogImport:
    """Session logs turned into study rows.

    Attributes
    ----------
    table : StudyTable
        One row per log; measures :data:`LOG_MEASURES` (and :data:`SCORE_MEASURES` when any
        log has a score).
    files : tuple of Path
        The log of each row.
    mappings : tuple of str
        The mapping name recorded in each log.
    """

    table: StudyTable
    files: tuple[Path, ...]
    mappings: tuple[str, ...]


def identify_log(path: Path, root: Path, metadata: dict) -> tuple[str, str, str]:
    """Participant, condition and task of the log at ``path`` below ``root``.

    Parameters
    ----------
    path, root : Path
    metadata : dict
        The log header's metadata.

    Returns
    -------
    tuple of 3 str

    Raises
    ------
    FormatError
        If a field is neither in the metadata nor given by the path.
    """
    relative = path.relative_to(root)
    parts = list(relative.parts[:-1]) if relative.name == _RUN_LOG_NAME else [*relative.parts[:-1], relative.stem]
    from_path: dict[str, str] = {}
    if len(parts) == 3:
        from_path = dict(zip(("participant", "condition", "task"), parts))
    elif len(parts) == 2:
        from_path = {"participant": parts[0], "task": parts[1]}
        if isinstance(metadata.get("mapping"), str):
            from_path["condition"] = metadata["mapping"]
    fields = []
    for name in ("participant", "condition", "task"):
        value = metadata.get(name, from_path.get(name))
        if isinstance(value, bool) or not isinstance(value, (str, int)) or str(value) == "":
            raise FormatError(
                f"cannot tell the {name} of this log",
                str(path),
                "Put the logs at DIR/<participant>/<condition>/<task>.jsonl (or DIR/<participant>/<task>.jsonl, "
                f"the condition being the mapping), or record '{name}' in the log's metadata",
            )
        fields.append(str(value))
    return fields[0], fields[1], fields[2]


def import_logs(directory: str | Path, time_limit: float | None = None) -> LogImport:
    """Read every session log under ``directory`` into a results table.

    Parameters
    ----------
    directory : str or Path
    time_limit : float, optional
        The study's time limit per task, s. ``completion_time`` is the task time (first
        ``start`` to the first ``stop``, or to the end of the log when never stopped;
        :meth:`~canalsa.control.SessionLog.summary`); ``first_arrival_s`` the time of the first
        arrival at the far end. When given, a longer task time (or a run never started)
        counts as ``time_limit`` with ``completed = 0``.

    Returns
    -------
    LogImport
        Rows in sorted file order.

    Raises
    ------
    FormatError
        If the folder has no ``*.jsonl`` file, a log cannot be read or identified, a
        ``summary.json`` is malformed, or two logs claim the same participant x condition x task.
    ConfigError
        If ``time_limit`` is not a positive number of seconds.
    """
    root = Path(directory)
    if time_limit is not None and not (isinstance(time_limit, (int, float)) and 0.0 < time_limit < math.inf):
        raise ConfigError(f"time_limit = {time_limit!r}", "import_logs", "Give the limit in seconds, e.g. 480")
    if not root.is_dir():
        raise FormatError("not a folder", str(root), "Pass the folder that holds the session logs")
    paths = sorted(root.rglob("*.jsonl"))
    if not paths:
        raise FormatError("no session log (*.jsonl) in this folder", str(root), "Point at the folder of the study's logs")
    rows, mappings, owners = [], [], {}
    for path in paths:
        log = SessionLog.read_jsonl(path)
        key = identify_log(path, root, log.metadata)
        if key in owners:
            raise FormatError(
                f"participant {key[0]!r}, condition {key[1]!r}, task {key[2]!r} also comes from {owners[key]}",
                str(path),
                "Keep one log per participant, condition and task",
            )
        owners[key] = path
        values = _log_values(log, time_limit)
        score = _score(path)
        if score is not None:
            values.update(zip(SCORE_MEASURES, score))
        rows.append(StudyRow(*key, values))
        mappings.append(str(log.metadata.get("mapping", "")))
    has_score = any(row.values.get("score") is not None for row in rows)
    measures = LOG_MEASURES + (SCORE_MEASURES if has_score else ())
    rows = [StudyRow(r.participant, r.condition, r.task, {m: r.values.get(m) for m in measures}) for r in rows]
    table = StudyTable(tuple(rows), measures, str(root))
    return LogImport(table, tuple(paths), tuple(mappings))


def _log_values(log: SessionLog, time_limit: float | None) -> dict[str, float | None]:
    summary = summarize_session(log, time_limit)
    completion = summary.completion_time
    if time_limit is not None and completion is None:  # never started: it took all the time
        completion = float(time_limit)
    return {
        "completed": 1.0 if summary.completed else 0.0,
        "completion_time": completion,
        "first_arrival_s": summary.first_arrival_s,
        "total_time": summary.total_time,
        "correction_time": summary.correction_time,
        "correction_share": summary.correction_share,
        "polled_correction_time": summary.polled_correction_time,
        "correction_distance": summary.correction_distance,
        "corrections": float(summary.corrections),
        "excursions": float(summary.excursions),
        "pauses": float(summary.pauses),
        "reversals": float(summary.reversals),
        "gripper_toggles": float(summary.gripper_toggles),
        "stops": float(summary.stops),
        "safety_events": float(summary.safety_events),
    }


def _score(log_path: Path) -> tuple[float, float] | None:
    """``(value, maximum)`` of the task score in the run summary beside a log, if any."""
    if log_path.name == _RUN_LOG_NAME:
        summary_path = log_path.with_name("summary.json")
    else:
        summary_path = log_path.with_name(log_path.stem + ".summary.json")
    if not summary_path.is_file():
        return None
    try:
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise FormatError(f"cannot read the run summary ({exc})", str(summary_path)) from None
    score = summary.get("score") if isinstance(summary, dict) else None
    if score is None:
        return None
    try:
        value, maximum = float(score["value"]), float(score["maximum"])
    except (TypeError, KeyError, ValueError):
        raise FormatError("'score' has no numeric 'value' and 'maximum'", str(summary_path)) from None
    if not (math.isfinite(value) and math.isfinite(maximum)):
        raise FormatError("the score is not finite", str(summary_path))
    return value, maximum

"""The session log: every event of a run with its controller time, JSON Lines, and a summary.

The controller records events in memory (:meth:`SessionLog.record`); nothing touches a file
until :meth:`SessionLog.write_jsonl`. A written log has one JSON object per line:

* first ``{"event": "session", "t": 0.0, "format": "canalsa-session-log", "schema": 1, ...}``
  with the metadata (mapping, view, configuration, canal);
* then one line per event, in order, each with ``"event"`` and ``"t"`` (controller time, s);
* last ``{"event": "end", "t": ...}``: the controller time when the log was written.

``docs/controller.md`` lists the events and their fields. The paper's measures of a session
(completion time, correction time and share, ...) are computed from the log by
:func:`canalsa.study.session_measures.summarize_session`, on the study's side.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import IO, Any

from ..errors import FormatError
from ..files import write_text

__all__ = ["SESSION_LOG_SCHEMA_VERSION", "SessionLog"]

#: Version of the JSON Lines layout written by :meth:`SessionLog.write_jsonl`.
SESSION_LOG_SCHEMA_VERSION = 1

_FORMAT_MARKER = "canalsa-session-log"


class SessionLog:
    """Events of one controller session, in memory.

    Parameters
    ----------
    metadata : dict, optional
        Plain JSON-ready values describing the session (the controller fills in the mapping,
        view, configuration and canal).
    """

    def __init__(self, metadata: dict | None = None) -> None:
        self.metadata: dict = dict(metadata or {})
        self.events: list[dict[str, Any]] = []
        self.end_time = 0.0
        """Controller time of the latest tick, s (the controller keeps it up to date)."""

    def record(self, event: str, t: float, **fields: Any) -> None:
        """Append event ``event`` at controller time ``t`` (s) with JSON-ready ``fields``."""
        self.events.append({"event": event, "t": t, **fields})

    def of_kind(self, event: str) -> list[dict[str, Any]]:
        """The events named ``event``, in order."""
        return [e for e in self.events if e["event"] == event]

    def to_records(self) -> list[dict[str, Any]]:
        """Every line of the JSON Lines file, as dictionaries: header, events, end."""
        header = {
            "event": "session",
            "t": 0.0,
            "format": _FORMAT_MARKER,
            "schema": SESSION_LOG_SCHEMA_VERSION,
            **self.metadata,
        }
        return [header, *(dict(e) for e in self.events), {"event": "end", "t": self.end_time}]

    def write_jsonl(self, destination: str | Path | IO[str]) -> None:
        """Write the log as JSON Lines to a path (atomically) or an open text file.

        Raises
        ------
        OutputError
            When the file cannot be written (an existing file is then unchanged).
        ValueError
            If a field holds NaN or infinity (the controller never records such values).
        """
        lines = "".join(json.dumps(record, allow_nan=False) + "\n" for record in self.to_records())
        if hasattr(destination, "write"):
            destination.write(lines)
            return
        write_text(destination, lines)

    @classmethod
    def read_jsonl(cls, path: str | Path) -> "SessionLog":
        """Read a log written by :meth:`write_jsonl`.

        Raises
        ------
        FormatError
            If the file is missing, a line is not a JSON object with ``event`` and ``t``, the
            header is not a canalsa session log of this schema version, or there is no end line.
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise FormatError(f"cannot read the session log ({exc.strerror})", str(path)) from None
        records = []
        for number, line in enumerate(text.splitlines(), start=1):
            try:
                record = json.loads(line)
            except json.JSONDecodeError as exc:
                raise FormatError(f"line {number} is not JSON ({exc.msg})", str(path), "Rewrite the log") from None
            if not isinstance(record, dict) or "event" not in record or not isinstance(record.get("t"), (int, float)):
                raise FormatError(f"line {number} is not an event with 'event' and 't'", str(path))
            records.append(record)
        if not records or records[0].get("format") != _FORMAT_MARKER:
            raise FormatError("not a canalsa session log (no header line)", str(path), "Pass a file written by canalsa")
        if records[0].get("schema") != SESSION_LOG_SCHEMA_VERSION:
            raise FormatError(
                f"session log schema {records[0].get('schema')!r} is not supported "
                f"(this canalsa reads {SESSION_LOG_SCHEMA_VERSION})",
                str(path),
            )
        if records[-1]["event"] != "end":
            raise FormatError("the log has no end line (truncated?)", str(path), "Write it again")
        metadata = {k: v for k, v in records[0].items() if k not in ("event", "t", "format", "schema")}
        log = cls(metadata)
        log.events = records[1:-1]
        log.end_time = float(records[-1]["t"])
        return log

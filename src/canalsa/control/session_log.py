"""The session log: every event of a run with its controller time, JSON Lines, and a summary.

The controller records events in memory (:meth:`SessionLog.record`); nothing touches a file
until :meth:`SessionLog.write_jsonl`. A written log has one JSON object per line:

* first ``{"event": "session", "t": 0.0, "format": "canalsa-session-log", "schema": 1, ...}``
  with the metadata (mapping, view, configuration, canal);
* then one line per event, in order, each with ``"event"`` and ``"t"`` (controller time, s);
* last ``{"event": "end", "t": ...}``: the controller time when the log was written.

``docs/controller.md`` lists the events and their fields. :meth:`SessionLog.summary` computes the
paper's measures: completion time (the task time, start to stop), correction time and share,
correction distance, excursions.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from ..errors import FormatError
from ..files import write_text

__all__ = ["SESSION_LOG_SCHEMA_VERSION", "SessionLog", "SessionSummary"]

#: Version of the JSON Lines layout written by :meth:`SessionLog.write_jsonl`.
SESSION_LOG_SCHEMA_VERSION = 1

_FORMAT_MARKER = "canalsa-session-log"


@dataclass(frozen=True)
class SessionSummary:
    """The paper's measures of one session, from its log.

    Attributes
    ----------
    completed : bool
        Whether the task was ended with ``stop`` (within the time limit, when one is given),
        and the arm followed its commands throughout (no ``tracking_lost`` event).
    completion_time : float or None
        The task time, as the paper (and the GeoSACS authors' "Total task time") measure it:
        from the first ``start`` to the first ``stop`` after it, or to the end of the log when
        the run was never stopped; capped at the time limit when one is given. None if never
        started.
    first_arrival_s : float or None
        Time from the first ``start`` to the first arrival at the far end of the canal, s
        (None if never): the first trip only, not the task.
    total_time : float
        Time from the first ``start`` to the end of the log, s (0 if never started).
    correction_time : float
        Total duration of the corrections (stick held), s.
    correction_share : float
        ``correction_time / total_time``, in [0, 1] (0 when ``total_time`` is 0).
    correction_distance : float
        Total distance the target moved during corrections, m.
    corrections : int
        Number of corrections.
    excursions : int
        Number of times a correction took the target out of the canal.
    pauses, reversals, gripper_toggles, stops : int
        Numbers of those events (a disconnection counts as a pause).
    safety_events : int
        Number of safety episodes (rejected, clamped or stale input).
    tracking_losses : int
        Times the tracking watchdog tripped (the arm did not follow; the run was paused).
    incomplete_reason : str or None
        Why the session is not ``completed`` (None when it is).
    """

    completed: bool
    completion_time: float | None
    first_arrival_s: float | None
    total_time: float
    correction_time: float
    correction_share: float
    correction_distance: float
    corrections: int
    excursions: int
    pauses: int
    reversals: int
    gripper_toggles: int
    stops: int
    safety_events: int
    tracking_losses: int = 0
    incomplete_reason: str | None = None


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

    def summary(self, time_limit: float | None = None) -> SessionSummary:
        """The session's measures (see :class:`SessionSummary`).

        Parameters
        ----------
        time_limit : float, optional
            Limit of the task, s (the paper: 480): a longer task time counts as the limit and
            the task as not completed.
        """
        starts = self.of_kind("start")
        started = starts[0]["t"] if starts else None
        arrivals = [e["t"] for e in self.of_kind("at_end") if e.get("end") == "far" and started is not None
                    and e["t"] >= started]  # fmt: skip
        first_arrival = arrivals[0] - started if arrivals else None
        total = self.end_time - started if started is not None else 0.0
        stops = [e["t"] for e in self.of_kind("stop") if started is not None and e["t"] >= started]
        completion = (stops[0] - started if stops else total) if started is not None else None
        over_limit = completion is not None and time_limit is not None and completion > time_limit
        if over_limit:
            completion = float(time_limit)
        corrections = self.of_kind("correction")
        correction_time = math.fsum(e["duration"] for e in corrections)
        losses = self.of_kind("tracking_lost")
        if losses:
            reason = f"{losses[0].get('reason', 'tracking lost')} (at t = {losses[0]['t']:.2f} s)"
        elif started is None:
            reason = "never started"
        elif not stops:
            reason = "never stopped: the task was not ended"
        elif over_limit:
            reason = f"the task time is over the limit of {time_limit:g} s"
        else:
            reason = None
        return SessionSummary(
            completed=reason is None,
            completion_time=completion,
            first_arrival_s=first_arrival,
            total_time=total,
            correction_time=correction_time,
            correction_share=min(correction_time / total, 1.0) if total > 0.0 else 0.0,
            correction_distance=math.fsum(e["distance"] for e in corrections),
            corrections=len(corrections),
            excursions=len(self.of_kind("excursion_start")),
            pauses=len(self.of_kind("pause")),
            reversals=len(self.of_kind("reverse")),
            gripper_toggles=len(self.of_kind("gripper")),
            stops=len(self.of_kind("stop")),
            safety_events=len(self.of_kind("safety")),
            tracking_losses=len(losses),
            incomplete_reason=reason,
        )

"""The trips of a run, read from its session log's trajectory (for ``canalsa refine``).

:func:`executed_paths` takes the ``path`` records (:mod:`canalsa.control.trajectory_log`), checks
them (the canal's digest, finite values), and cuts them into trips: a trip is a stretch of
records with one direction and no jump of ``s`` (a reset). Only **complete** trips are used: from
one end of the canal to the other (start to far end, or far end back to start, within
:data:`END_TOLERANCE`), including the corrections made at the end where the trip arrived, before
the next press. A trip stopped or reversed midway says nothing about the rest of the canal and is
left out (and reported).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..core.canal import Canal
from ..core.canal_identity import canal_digest
from ..core.refine import ExecutedPath
from ..errors import FormatError
from .command import ControllerState
from .session_log import SessionLog
from .trajectory_log import TRAJECTORY_EVENT

__all__ = ["END_TOLERANCE", "LogTrips", "executed_paths"]

#: How close to an end of the canal a trip must start and arrive to count as complete, m.
END_TOLERANCE = 0.01

#: A change of ``s`` between two records larger than this is a jump (a reset), not motion, m.
_JUMP = 0.05

_STATES = frozenset(str(state) for state in ControllerState)
_NEW_LOG = (
    "Run the task again with this canalsa ('canalsa run CANAL ...' or 'canalsa demo'): its logs record "
    "the commanded trajectory that refine needs"
)


@dataclass(frozen=True)
class LogTrips:
    """The trips of one session log.

    Attributes
    ----------
    source : str
        The log's path.
    paths : list of ExecutedPath
        The complete trips, in the order driven.
    partial : list of str
        One line per trip left out (not from one end to the other).
    """

    source: str
    paths: list[ExecutedPath] = field(default_factory=list)
    partial: list[str] = field(default_factory=list)


def executed_paths(log: SessionLog, canal: Canal, source: str) -> LogTrips:
    """The complete trips of a session log on ``canal``.

    Parameters
    ----------
    log : SessionLog
        Read by :meth:`SessionLog.read_jsonl` (which refuses a truncated or non-JSON file).
    canal : Canal
        The canal the run used.
    source : str
        The log's name, for messages and the trips' sources.

    Raises
    ------
    FormatError
        If the log has no trajectory records (an older log), was made on another canal, or a
        record is malformed (missing fields, NaN): the message names the line.
    """
    _check_canal(log, canal, source)
    records = [(number, e) for number, e in enumerate(log.events, start=2) if e["event"] == TRAJECTORY_EVENT]
    if not records:
        raise FormatError("the log has no trajectory ('path') records: it predates them", source, _NEW_LOG)
    rows = [_row(e, number, source) for number, e in records]
    trips = LogTrips(source)
    for segment in _segments(rows):
        _add_trip(trips, segment, canal)
    return trips


def _check_canal(log: SessionLog, canal: Canal, source: str) -> None:
    recorded = (log.metadata.get("trajectory") or {}).get("canal_digest")
    if recorded is None:
        raise FormatError("the log does not say which canal it ran (no trajectory header)", source, _NEW_LOG)
    if recorded != canal_digest(canal):
        about = log.metadata.get("canal") or {}
        length = about.get("length")
        ran = f"{about.get('n_disks', '?')} disks, " + (f"{length:.3f} m" if isinstance(length, (int, float)) else "? m")
        raise FormatError(
            f"the log is of another canal ({ran}; this one has {canal.n_disks} disks, {canal.length:.3f} m)",
            source,
            "Refine the canal file the run used (canalsa run CANAL ...); a rebuilt or refined canal is another canal",
        )


def _row(event: dict, number: int, source: str) -> tuple:
    """``(t, s, qx, qy, correcting, direction)`` of one record, checked."""
    where = f"{source}:{number}"
    try:
        values = [float(event[name]) for name in ("t", "s", "rho", "phi")]
        position = [float(v) for v in event["p"]]
        state, direction = event["state"], event["dir"]
    except (KeyError, TypeError, ValueError) as exc:
        raise FormatError(f"trajectory record is incomplete ({exc!s})", where, "Rewrite the log, or leave this file out") from None
    if not all(math.isfinite(v) for v in values + position) or len(position) != 3:
        raise FormatError("trajectory record holds NaN, infinity or a bad position", where, "Leave this log out")
    if state not in _STATES or direction not in (1, -1):
        raise FormatError(f"trajectory record has state {state!r}, dir {direction!r}", where, "Leave this log out")
    t, s, rho, phi = values
    return t, s, rho * math.cos(phi), rho * math.sin(phi), state == ControllerState.CORRECTING, direction


def _segments(rows: list[tuple]) -> list[list[tuple]]:
    """Stretches of records with one direction and no jump in ``s``.

    A stretch that never moves along the canal (a direction pressed twice while waiting at an
    end) is no trip: it belongs to the trip before it (its corrections were made where that trip
    arrived), or, at the very beginning of the run, to none.
    """
    segments = [[rows[0]]]
    for row in rows[1:]:
        last = segments[-1][-1]
        if row[5] != last[5] or abs(row[1] - last[1]) > _JUMP:
            segments.append([row])
        else:
            segments[-1].append(row)
    kept: list[list[tuple]] = []
    for segment in segments:
        s = [row[1] for row in segment]
        if max(s) - min(s) > END_TOLERANCE:
            kept.append(segment)
        elif kept and abs(s[0] - kept[-1][-1][1]) <= _JUMP:
            kept[-1].extend(segment)
    return kept


def _add_trip(trips: LogTrips, segment: list[tuple], canal: Canal) -> None:
    s = np.array([row[1] for row in segment])
    direction = segment[0][5]
    begin, end = (0.0, canal.length) if direction > 0 else (canal.length, 0.0)
    way = "start to far end" if direction > 0 else "far end to start"
    starts = abs(s[0] - begin) <= END_TOLERANCE
    arrives = bool((np.abs(s - end) <= END_TOLERANCE).any())
    if not (starts and arrives and len(segment) >= 2):
        trips.partial.append(f"{way}, s {s[0]:.3f} to {s[-1]:.3f} m (t {segment[0][0]:.1f} to {segment[-1][0]:.1f} s)")
        return
    number = len(trips.paths) + 1
    trips.paths.append(
        ExecutedPath(
            source=f"{trips.source}, trip {number} ({way})",
            s=s,
            q=np.array([(row[2], row[3]) for row in segment]),
            correcting=np.array([row[4] for row in segment]),
            direction=direction,
        )
    )

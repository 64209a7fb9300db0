"""The paper's measures of one session, from its log: completion, corrections, excursions, ...

:func:`summarize_session` reads a :class:`~canalsa.control.SessionLog` (in memory, or read back
with :meth:`~canalsa.control.SessionLog.read_jsonl`) and gives a :class:`SessionSummary`. The
controller only records events; what they mean for a study is decided here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..control.session_log import SessionLog
from .correction_polling import polled_correction_time

__all__ = ["SessionSummary", "summarize_session"]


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
    polled_correction_time : float
        The correction time as the GeoSACS authors' node counts it, with its 0.2 s correction
        loop (:func:`~canalsa.study.correction_polling.polled_correction_time`), s: the
        measure of the paper's Table I.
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
    reaches : int
        Times the user held *reach* (``reach_start`` events).
    largest_reach : float
        Largest excess beyond the canal's edge during a reach, m (0 without reaches).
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
    reaches: int = 0
    largest_reach: float = 0.0
    polled_correction_time: float = 0.0


def summarize_session(log: SessionLog, time_limit: float | None = None) -> SessionSummary:
    """The measures of the session recorded in ``log`` (see :class:`SessionSummary`).

    Parameters
    ----------
    log : SessionLog
    time_limit : float, optional
        Limit of the task, s (the paper: 480): a longer task time counts as the limit and the
        task as not completed.
    """
    starts = log.of_kind("start")
    started = starts[0]["t"] if starts else None
    arrivals = [e["t"] for e in log.of_kind("at_end") if e.get("end") == "far" and started is not None
                and e["t"] >= started]  # fmt: skip
    first_arrival = arrivals[0] - started if arrivals else None
    total = log.end_time - started if started is not None else 0.0
    stops = [e["t"] for e in log.of_kind("stop") if started is not None and e["t"] >= started]
    completion = (stops[0] - started if stops else total) if started is not None else None
    over_limit = completion is not None and time_limit is not None and completion > time_limit
    if over_limit:
        completion = float(time_limit)
    corrections = log.of_kind("correction")
    correction_time = math.fsum(e["duration"] for e in corrections)
    losses = log.of_kind("tracking_lost")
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
        polled_correction_time=polled_correction_time([(e["start"], e["end"]) for e in corrections]),
        correction_distance=math.fsum(e["distance"] for e in corrections),
        corrections=len(corrections),
        excursions=len(log.of_kind("excursion_start")),
        pauses=len(log.of_kind("pause")),
        reversals=len(log.of_kind("reverse")),
        gripper_toggles=len(log.of_kind("gripper")),
        stops=len(log.of_kind("stop")),
        safety_events=len(log.of_kind("safety")),
        tracking_losses=len(losses),
        incomplete_reason=reason,
        reaches=len(log.of_kind("reach_start")),
        largest_reach=max((e["largest_excess"] for e in log.of_kind("reach_end")), default=0.0),
    )

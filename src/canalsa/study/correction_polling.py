"""Correction time as the GeoSACS authors' node counts it: a correction loop polled every 0.2 s.

The authors' baseline node (``geosacs/src/main.py``, ``correct_traj`` and
``correction_at_ends``) runs a correction as a loop: apply the stick's last displacement, clear
the "stick moved" flag, sleep 0.2 s, and go round again while a stick message arrived during
the sleep. The correction's duration, summed into the study's correction time, runs from the
request to the end of the first sleep after which no stick message had come. So, compared with
the time the stick is held (:attr:`SessionSummary.correction_time`):

* a correction lasts until the first poll after the stick is let go, plus that poll's sleep:
  its held time rounded up to whole periods, plus one period (0.2 to 0.4 s more);
* a release shorter than a period does not end it: two pushes less than 0.2 s apart are one
  correction.

:func:`polled_correction_time` applies that rule to the corrections of a session log, so that
the simulation's correction time is measured as the paper's was.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["GEOSACS_CORRECTION_PERIOD", "polled_correction_time"]

#: Sleep of the authors' correction loop (``rospy.sleep(0.2)``), s.
GEOSACS_CORRECTION_PERIOD = 0.2


def polled_correction_time(intervals: Sequence[tuple[float, float]], period: float = GEOSACS_CORRECTION_PERIOD) -> float:
    """Total correction time as a loop polled every ``period`` counts it (module docstring).

    Parameters
    ----------
    intervals : sequence of (start, end)
        When the stick was held, s, in time order (the session log's ``correction`` events).
    period : float
        The loop's period, s, > 0.

    Returns
    -------
    float
        s; at least the held time, and one to two periods more per merged correction.

    Raises
    ------
    ValueError
        If ``period`` is not positive, or an interval ends before it starts or before the
        previous one ends.
    """
    if not period > 0.0:
        raise ValueError(f"period = {period!r} s is not positive")
    total = 0.0
    start = end = None
    for begin, finish in intervals:
        if finish < begin or (end is not None and begin < end - 1e-9):
            raise ValueError(f"correction interval ({begin}, {finish}) is not after the previous one and ordered")
        if end is not None and begin - end < period:
            end = finish  # released for less than a poll: the loop never saw it
            continue
        if start is not None:
            total += _polled(start, end, period)
        start, end = begin, finish
    if start is not None:
        total += _polled(start, end, period)
    return total


def _polled(start: float, end: float, period: float) -> float:
    """One correction held from ``start`` to ``end``: whole polls while held, plus the last one."""
    polls = math.ceil((end - start) / period - 1e-9)
    return period * (max(polls, 0) + 1)

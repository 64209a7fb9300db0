"""The tool's rotation offset about its approach axis, turned by the rotate actions.

The commanded orientation is the disk's (learned from the demonstrations) turned by an offset
about the tool's approach axis (its local ``z``). While a rotate action is held the offset changes
at the configured rate; it is kept along the canal afterwards. Each hold is one ``rotation``
event in the session log.
"""

from __future__ import annotations

import math

from .session_log import SessionLog

__all__ = ["ToolRotation"]


class ToolRotation:
    """The rotation offset about the approach axis, rad, in ``[-pi, pi]``.

    Parameters
    ----------
    log : SessionLog
        Where the ``rotation`` events go.
    rate : float
        Turning rate while a rotate action is held, rad/s.
    """

    def __init__(self, log: SessionLog, rate: float) -> None:
        self._log = log
        self._rate = rate
        self._set_angle(0.0)
        self._total = 0.0
        self._hold: tuple[float, float] | None = None  # (start time, total angle at the start)

    @property
    def angle(self) -> float:
        """The offset, rad."""
        return self._angle

    def _set_angle(self, angle: float) -> None:
        """Set the offset and the sine and cosine of its half (read every tick, changed only here)."""
        self._angle = angle
        half = 0.5 * angle
        self._half_sin, self._half_cos = math.sin(half), math.cos(half)

    def turn(self, turn: int, dt: float, t: float) -> None:
        """Turn by ``turn`` (+1 clockwise, -1 counter-clockwise, 0 none) for ``dt`` s up to time ``t``.

        ``turn == 0`` ends a hold in progress (and logs it).
        """
        if turn:
            if self._hold is None:
                self._hold = (t, self._total)
            step = turn * self._rate * dt
            self._total += step
            self._set_angle(math.remainder(self.angle + step, math.tau))
        elif self._hold is not None:
            start, total = self._hold
            self._log.record("rotation", t, start=start, duration=t - start, angle=self._total - total)
            self._hold = None

    def orientation(self, quaternion: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
        """``quaternion`` (x, y, z, w) turned by the offset about its own ``z`` axis."""
        qx, qy, qz, qw = quaternion
        sz, cz = self._half_sin, self._half_cos
        return (qx * cz + qy * sz, qy * cz - qx * sz, qw * sz + qz * cz, qw * cz - qz * sz)

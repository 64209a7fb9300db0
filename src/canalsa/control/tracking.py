"""The tracking watchdog: trips when the arm stays away from its command for too long.

:class:`TrackingWatchdog` compares each measured pose with the pose commanded, and returns a
:class:`TrackingLoss` when the distance or the angle between them stayed above its limit for
longer than the grace time; the motion envelope (:mod:`canalsa.control.envelope`) then holds the
arm where it is. Pure: the caller passes ``dt``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.geometry import Vector3
from .controller_config import ControllerConfig

__all__ = ["TrackingLoss", "TrackingWatchdog"]

Quaternion = tuple[float, float, float, float]

#: Relative slack of the grace time (rounding, not time).
_SLACK = 1e-9


@dataclass(frozen=True)
class TrackingLoss:
    """What the tracking watchdog saw when it tripped.

    Attributes
    ----------
    position_error : float
        Distance between the measured and the commanded position, m.
    orientation_error : float
        Angle between the measured and the commanded orientation, rad.
    duration : float
        How long the error had been above a limit, s.
    position : tuple of 3 floats
        Measured position, m: where the arm is held.
    reason : str
        One line for the user, with the limits.
    """

    position_error: float
    orientation_error: float
    duration: float
    position: Vector3
    reason: str


class TrackingWatchdog:
    """Trips when the measured pose stays away from the command for longer than a grace time.

    Parameters
    ----------
    config : ControllerConfig
        ``tracking_position_limit`` (m), ``tracking_orientation_limit`` (rad) and
        ``tracking_grace`` (s).
    """

    def __init__(self, config: ControllerConfig) -> None:
        self._distance = config.tracking_position_limit
        self._angle = config.tracking_orientation_limit
        self._grace = config.tracking_grace
        # |q1 . q2| >= cos(limit / 2) means within the angle limit, for unit quaternions (with
        # a little margin: the exact angle decides near the limit).
        self._cos_half_angle = math.cos(min(self._angle, math.pi) / 2.0) + 1e-9 if self._angle < math.inf else -1.0
        self._over = 0.0
        self.largest_error = 0.0

    def restart(self) -> None:
        """Forget the time spent over the limits (after a hold or a resume)."""
        self._over = 0.0

    def observe(
        self, commanded: Vector3, commanded_q: Quaternion, measured: Vector3, measured_q: Quaternion, dt: float
    ) -> TrackingLoss | None:
        """Compare one measured pose with its command, ``dt`` seconds after the previous one.

        Returns a :class:`TrackingLoss` on the call that trips, None otherwise. A measured pose
        with NaN counts as infinitely far.
        """
        distance = math.dist(commanded, measured)
        if not math.isfinite(distance):
            distance = math.inf
        if distance > self.largest_error:
            self.largest_error = distance
        a, b = commanded_q, measured_q
        dot = abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3])
        if distance <= self._distance and dot >= self._cos_half_angle:  # fast path: no acos
            self._over = 0.0
            return None
        angle = _angle_between(commanded_q, measured_q)
        if distance <= self._distance and angle <= self._angle:
            self._over = 0.0
            return None
        if dt > 0.0:
            self._over += dt
        if self._over < self._grace * (1.0 - _SLACK):
            return None
        reason = (
            f"tracking lost: the arm stayed {100.0 * distance:.1f} cm and {math.degrees(angle):.0f}° from the command "
            f"for {self._over:.2f} s (limits {100.0 * self._distance:.3g} cm, {math.degrees(self._angle):.0f}°, "
            f"{self._grace:g} s); held where it is"
        )
        loss = TrackingLoss(distance, angle, self._over, tuple(measured), reason)
        self._over = 0.0
        return loss


def _angle_between(a: Quaternion, b: Quaternion) -> float:
    """Rotation angle between two unit quaternions, radians in [0, pi]; NaN input gives pi."""
    dot = abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3])
    norms = math.sqrt((a[0] ** 2 + a[1] ** 2 + a[2] ** 2 + a[3] ** 2) * (b[0] ** 2 + b[1] ** 2 + b[2] ** 2 + b[3] ** 2))
    if not (norms > 0.0 and math.isfinite(dot / norms)):
        return math.pi
    return 2.0 * math.acos(min(dot / norms, 1.0))

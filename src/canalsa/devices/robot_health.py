"""The robot's health as an input source: an unhealthy robot pauses the controller.

The controller pauses whenever an input reports ``connected=False`` and resumes only when the
user presses start (or pause) again. :class:`RobotHealthInput` reports the robot's health that
way, so a lost rosbridge connection or a stale measured pose pauses the run exactly like an
unplugged gamepad. Merge it with the user's inputs (:class:`canalsa.runner.MergedInput`).
"""

from __future__ import annotations

from typing import Protocol

from ..control.intent import Intent

__all__ = ["HealthReporting", "RobotHealthInput"]


class HealthReporting(Protocol):
    """A robot that knows whether it can be driven (e.g. :class:`RosbridgeRobot`)."""

    @property
    def healthy(self) -> bool: ...


_HEALTHY = Intent()
_UNHEALTHY = Intent(connected=False)


class RobotHealthInput:
    """An input source whose only signal is ``connected = robot.healthy``.

    Parameters
    ----------
    robot : HealthReporting
        Anything with a ``healthy`` property.

    Attributes
    ----------
    outages : int
        How often the robot went from healthy to unhealthy, as seen by :meth:`poll`.
    """

    def __init__(self, robot: HealthReporting):
        self.robot = robot
        self.outages = 0
        self._was_healthy = True

    def poll(self, now: float) -> Intent:
        """``Intent()`` while the robot is healthy, ``Intent(connected=False)`` while it is not."""
        healthy = bool(self.robot.healthy)
        if self._was_healthy and not healthy:
            self.outages += 1
        self._was_healthy = healthy
        return _HEALTHY if healthy else _UNHEALTHY

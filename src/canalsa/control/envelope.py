"""The motion envelope: the one gate between every producer of poses and every robot.

Every pose a robot receives (the approach to the canal, the run, home, teleoperated recording,
the hold at the end) passes through a :class:`MotionEnvelope` (the robot side of it is
:class:`canalsa.robots.GuardedRobot`). Pure: floats in, floats out, no clocks, no I/O; the
caller passes ``dt``.

* **Position**: clamped into the robot's :class:`~canalsa.control.workspace.Workspace`, then :class:`MotionLimiter` (speed
  ``max_speed``, acceleration ``max_acceleration``) with the per-command jump bound
  ``max_jump``: a command never moves more than ``min(max_speed * dt, max_jump)`` from the
  previous one, whatever ``dt``.
* **Orientation**: turned towards the target by at most ``min(max_angular_speed * dt,
  max_angular_jump)`` per command (slerp).
* **Malformed targets** (NaN, infinite, wrong length, zero quaternion): the last good target is
  kept (the command keeps braking towards it, no sudden stop).
* **Tracking watchdog** (:class:`~canalsa.control.tracking.TrackingWatchdog`): trips when the measured pose stays farther
  than ``tracking_position_limit`` or ``tracking_orientation_limit`` from the command for
  longer than ``tracking_grace``.

``docs/safety.md`` lists every limit with its default and what the user sees when it acts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.geometry import Vector3
from .controller_config import ControllerConfig
from .safety import MotionLimiter
from .tracking import TrackingLoss, TrackingWatchdog
from .workspace import PANDA_WORKSPACE, Workspace

__all__ = ["Workspace", "PANDA_WORKSPACE", "TrackingLoss", "TrackingWatchdog", "MotionEnvelope", "EnvelopeCounts"]

Quaternion = tuple[float, float, float, float]

#: Relative slack of the limits (rounding, not motion).
_SLACK = 1e-9

#: Time steps this short move nothing (as in :class:`MotionLimiter`: ``1 / dt`` would overflow).
_SHORTEST_DT = 1e-300



@dataclass(frozen=True)
class EnvelopeCounts:
    """How often each rule of the envelope acted.

    Attributes
    ----------
    speed_limited, acceleration_limited : int
        Commands whose speed (or jump) or velocity change was capped.
    turn_limited : int
        Commands whose rotation was capped by ``max_angular_speed`` or ``max_angular_jump``.
    workspace_clamped : int
        Commands pulled back into the workspace.
    rejected : int
        Malformed targets (NaN, infinite, wrong length, zero quaternion): the last good target
        was kept instead.
    """

    speed_limited: int = 0
    acceleration_limited: int = 0
    turn_limited: int = 0
    workspace_clamped: int = 0
    rejected: int = 0


class MotionEnvelope:
    """Speed, acceleration, jump and workspace limits on a stream of pose targets.

    Parameters
    ----------
    config : ControllerConfig
        The limits (``max_speed``, ``max_acceleration``, ``max_angular_speed``, ``max_jump``,
        ``max_angular_jump``), the watchdog's, and ``approach_speed`` (the catch-up speed after
        :meth:`restart`).
    workspace : Workspace
    position : tuple of 3 floats
        Where the arm is, metres.
    orientation : tuple of 4 floats
        Its orientation, scalar-last unit quaternion.

    Attributes
    ----------
    position, orientation : tuple
        The latest command.
    watchdog : TrackingWatchdog
    """

    def __init__(self, config: ControllerConfig, workspace: Workspace, position, orientation) -> None:
        self.config = config
        self.workspace = workspace
        self.watchdog = TrackingWatchdog(config)
        self._limiter = MotionLimiter((0.0, 0.0, 0.0), config.max_speed, config.max_acceleration, config.max_jump)
        self._turn_rate = config.max_angular_speed
        self._turn_jump = config.max_angular_jump
        self._turn_dt, self._turn_cos = math.nan, 1.0
        self.turn_limited = 0
        self.workspace_clamped = 0
        self.rejected = 0
        self.restart(position, orientation)

    def restart(self, position, orientation) -> None:
        """Start again from a pose (the arm's, after a reset, a hold or a resume), at rest.

        Until the commands have caught up with their targets, the speed limit is
        ``approach_speed``: a resumed run glides back to the controller's command.
        """
        p = _vector(position, 3)
        q = _vector(orientation, 4)
        if p is None:
            p = self._limiter.position
        q = _unit(q) if q is not None else None
        self.position = self.workspace.clamp(p)[0]
        self.orientation = q if q is not None else getattr(self, "orientation", (0.0, 0.0, 0.0, 1.0))
        self._limiter.hold(self.position)
        self._good_target = (self.position, self.orientation)
        self._limiter.max_speed = min(self.config.approach_speed, self.config.max_speed)
        self._catching_up = True
        self.watchdog.restart()

    def counts(self) -> EnvelopeCounts:
        """How often each rule acted so far."""
        limiter = self._limiter
        return EnvelopeCounts(
            limiter.speed_limited, limiter.acceleration_limited, self.turn_limited, self.workspace_clamped, self.rejected
        )

    def limit(self, position, orientation, dt: float) -> tuple[Vector3, Quaternion]:
        """The command to send for a target pose, ``dt`` seconds after the previous command.

        Parameters
        ----------
        position : sequence of 3 floats
            Target position, metres.
        orientation : sequence of 4 floats
            Target orientation, scalar-last quaternion (normalised here).
        dt : float
            Seconds; not a finite number above 1e-300: nothing moves.

        Returns
        -------
        position : tuple of 3 floats
        orientation : tuple of 4 floats
            Unit quaternion. Always finite and inside the workspace.
        """
        p = _vector(position, 3)
        q = _vector(orientation, 4)
        q = _unit(q) if q is not None else None
        if p is None or q is None:
            self.rejected += 1
            p, q = self._good_target  # keep going to the last good target: no sudden stop
        self._good_target = (p, q)
        if not (isinstance(dt, (int, float)) and dt > _SHORTEST_DT and math.isfinite(dt)):
            return self.position, self.orientation  # no time passes (or too little to divide by)
        target, clamped = self.workspace.clamp(p)
        limiter = self._limiter
        before = (limiter.speed_limited, limiter.acceleration_limited)
        previous = limiter.position
        moved = limiter.step(target, dt)
        inside, outside = self.workspace.clamp(moved)
        if outside:
            limiter.correct(inside, dt, previous)
        if clamped or outside:
            self.workspace_clamped += 1
        if self._catching_up and dt > 0.0 and (limiter.speed_limited, limiter.acceleration_limited) == before:
            self._catching_up = False
            limiter.max_speed = self.config.max_speed
        self.position = inside
        self.orientation = self._turn(q, dt)
        return self.position, self.orientation

    def watch(self, measured_position, measured_orientation, dt: float) -> TrackingLoss | None:
        """The tracking watchdog on the measured pose after the latest command (see :class:`TrackingWatchdog`)."""
        p = _vector(measured_position, 3) or (math.inf, math.inf, math.inf)
        q = _vector(measured_orientation, 4) or self.orientation
        return self.watchdog.observe(self.position, self.orientation, p, q, dt)

    def _turn(self, q: Quaternion, dt: float) -> Quaternion:
        """``q``, or the orientation turned from the previous one towards it by the allowed angle."""
        q0 = self.orientation
        if dt <= 0.0:
            return q0
        dot = q0[0] * q[0] + q0[1] * q[1] + q0[2] * q[2] + q0[3] * q[3]
        if dot < 0.0:
            q, dot = (-q[0], -q[1], -q[2], -q[3]), -dot
        allowed = min(self._turn_rate * dt, self._turn_jump)
        if dt != self._turn_dt:  # the cosine of half the allowed turn, once per time step length
            self._turn_dt, self._turn_cos = dt, math.cos(min(allowed, math.pi) / 2.0)
        if dot >= self._turn_cos + 1e-9:  # well within the allowed turn: no acos
            return q
        angle = 2.0 * math.acos(min(dot, 1.0))
        if angle <= allowed * (1.0 + _SLACK):
            return q
        self.turn_limited += 1
        return _slerp(q0, q, allowed / angle, angle / 2.0)


def _vector(values, size: int):
    """``values`` as a tuple of ``size`` (3 or 4) finite floats, or None."""
    try:
        if size == 3:
            x, y, z = values
            out = (float(x), float(y), float(z))
        else:
            x, y, z, w = values
            out = (float(x), float(y), float(z), float(w))
    except (TypeError, ValueError, OverflowError):
        return None
    for v in out:
        if v - v != 0.0:  # NaN or infinite
            return None
    return out


def _unit(q: Quaternion) -> Quaternion | None:
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if not 1e-6 < norm < math.inf:
        return None
    if abs(norm - 1.0) < 1e-12:
        return q
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


def _slerp(a: Quaternion, b: Quaternion, fraction: float, half_angle: float) -> Quaternion:
    """``fraction`` of the way from ``a`` to ``b`` (same hemisphere, ``half_angle`` between them)."""
    s = math.sin(half_angle)
    wa = math.sin((1.0 - fraction) * half_angle) / s
    wb = math.sin(fraction * half_angle) / s
    return _unit((wa * a[0] + wb * b[0], wa * a[1] + wb * b[1], wa * a[2] + wb * b[2], wa * a[3] + wb * b[3])) or a

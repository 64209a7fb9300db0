"""Safety of the controller: input checks, motion limits and the distance from the directrix.

* :class:`InputGuard` checks every tick's ``dt`` and stick before the controller uses them:
  a non-finite value is rejected, ``dt <= 0`` integrates nothing, a ``dt`` above ``max_dt`` is
  clamped, a stick value older than ``stick_timeout`` counts as released, and each case is
  counted (and logged once per episode).
* :class:`MotionLimiter` makes the commanded position follow the controller's target with its
  speed at most ``max_speed`` and its change of velocity per tick at most ``max_acceleration *
  dt``, braking ahead so that it settles on a held target.
* :func:`clamp_to_disk` keeps the commanded position within ``radius + overshoot`` of the disk
  centre at ``s``, measured in the disk plane.

``stop`` latches in the controller itself (:mod:`canalsa.control.controller`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.geometry import Vector3
from .controller_config import ControllerConfig
from .session_log import SessionLog

__all__ = ["SafetyCounts", "InputGuard", "MotionLimiter", "clamp_to_disk"]

#: Relative slack on the distance limit of :func:`clamp_to_disk` (rounding, not motion).
_DISTANCE_SLACK = 1e-9

#: Relative slack of the speed and acceleration limits: a command that meets them up to rounding
#: (one already limited upstream) passes unchanged.
_LIMIT_SLACK = 1e-12

#: Rounding of a position, metres: velocities differ by this over ``dt`` from rounding alone.
_ROUNDING = 1e-15

#: Time steps this short (s) integrate nothing in :class:`MotionLimiter`: ``1 / dt`` would overflow.
_SHORTEST_DT = 1e-300


@dataclass(frozen=True)
class SafetyCounts:
    """How often each safety rule acted since the controller was built.

    Attributes
    ----------
    nonfinite_inputs : int
        Ticks whose ``dt``, stick or stick age was NaN or infinite (rejected).
    nonpositive_dt : int
        Ticks with ``dt <= 0`` (nothing integrated).
    clamped_dt : int
        Ticks whose ``dt`` exceeded ``max_dt`` and was clamped to it.
    stale_stick : int
        Times a held stick went stale (older than ``stick_timeout``) and was treated as released.
    disconnections : int
        Times the device reported it was disconnected.
    speed_limited : int
        Ticks on which the commanded speed was capped at ``max_speed``.
    acceleration_limited : int
        Ticks on which the commanded velocity change was capped by ``max_acceleration``.
    distance_clamped : int
        Ticks on which the commanded position was pulled back within ``radius + overshoot``.
    """

    nonfinite_inputs: int = 0
    nonpositive_dt: int = 0
    clamped_dt: int = 0
    stale_stick: int = 0
    disconnections: int = 0
    speed_limited: int = 0
    acceleration_limited: int = 0
    distance_clamped: int = 0


class InputGuard:
    """Checks of ``dt``, the stick and the device connection, with counters.

    Parameters
    ----------
    config : ControllerConfig
    log : SessionLog
        Receives one ``safety`` event at the start of each episode (e.g. the first of a run of
        NaN sticks), never one per tick.
    """

    def __init__(self, config: ControllerConfig, log: SessionLog) -> None:
        self._max_dt = config.max_dt
        self._timeout = config.stick_timeout
        self._log = log
        self.nonfinite_inputs = 0
        self.nonpositive_dt = 0
        self.clamped_dt = 0
        self.stale_stick = 0
        self.disconnections = 0
        self._episodes: set[str] = set()
        self._connected = True

    def _episode(self, what: str, active: bool, t: float) -> None:
        """Log ``what`` when it starts; forget it when it stops."""
        if active:
            if what not in self._episodes:
                self._episodes.add(what)
                self._log.record("safety", t, what=what)
        elif what in self._episodes:
            self._episodes.discard(what)

    def check_dt(self, dt: float, t: float) -> float:
        """The time step to integrate, seconds, in ``[0, max_dt]``.

        ``dt`` that is not a finite number (NaN, inf, ``10**400``, text, an array) gives 0
        (counted as non-finite); ``dt <= 0`` gives 0;
        ``dt > max_dt`` gives ``max_dt`` (counted).
        """
        if type(dt) is not float:
            dt = _real_or_nan(dt)
        if 0.0 < dt <= self._max_dt:
            if self._episodes:
                self._episode("nonfinite_dt", False, t)
                self._episode("nonpositive_dt", False, t)
                self._episode("clamped_dt", False, t)
            return dt
        if not math.isfinite(dt):
            self.nonfinite_inputs += 1
            self._episode("nonfinite_dt", True, t)
            return 0.0
        if dt <= 0.0:
            self.nonpositive_dt += 1
            self._episode("nonpositive_dt", True, t)
            return 0.0
        self.clamped_dt += 1
        self._episode("clamped_dt", True, t)
        return self._max_dt

    def check_stick(self, stick: object, age: float, t: float) -> tuple[float, float]:
        """The stick to act on: ``(0, 0)`` if invalid or stale, else clipped to [-1, 1] per axis."""
        try:
            jx, jy = stick
            valid = math.isfinite(jx) and math.isfinite(jy) and math.isfinite(age)
        except (TypeError, ValueError):
            valid = False
        if not valid:
            self.nonfinite_inputs += 1
            self._episode("nonfinite_stick", True, t)
            return 0.0, 0.0
        if self._episodes:
            self._episode("nonfinite_stick", False, t)
        if jx == 0.0 and jy == 0.0:
            if self._episodes:
                self._episode("stale_stick", False, t)
            return 0.0, 0.0
        if not 0.0 <= age <= self._timeout:
            if "stale_stick" not in self._episodes:
                self.stale_stick += 1
            self._episode("stale_stick", True, t)
            return 0.0, 0.0
        if self._episodes:
            self._episode("stale_stick", False, t)
        return min(max(float(jx), -1.0), 1.0), min(max(float(jy), -1.0), 1.0)

    def check_connected(self, connected: bool, t: float) -> bool:
        """Whether the device is connected; counts and logs each disconnection and reconnection."""
        connected = bool(connected)
        if connected != self._connected:
            self._connected = connected
            if connected:
                self._log.record("reconnected", t)
            else:
                self.disconnections += 1
                self._log.record("disconnected", t)
        return connected


class MotionLimiter:
    """The commanded position, following a target within speed and acceleration limits.

    Each tick the limiter aims at the target's own velocity plus a catch-up term towards where
    the target was, capped at ``sqrt(2 a |lag|)`` so that it can always brake in time; then the
    change of velocity is capped at ``a dt`` and the speed at ``v_max``. While nothing is capped
    the command equals the target exactly.

    Parameters
    ----------
    position : tuple of 3 floats
        Initial position (the initial target), metres.
    max_speed : float
        ``v_max``, m/s, may be ``inf``.
    max_acceleration : float
        ``a``, m/s^2, may be ``inf``.
    max_jump : float
        Largest step between two commands, metres, whatever ``dt`` (the speed limit on a tick
        is ``min(v_max, max_jump / dt)``); ``inf`` (default) for none.

    Attributes
    ----------
    max_speed : float
        ``v_max``; may be changed between steps.
    """

    def __init__(self, position: Vector3, max_speed: float, max_acceleration: float, max_jump: float = math.inf) -> None:
        self.position = position
        self.velocity: Vector3 = (0.0, 0.0, 0.0)
        self._target = position
        self.max_speed = max_speed
        self._a_max = max_acceleration
        self._jump = max_jump
        self.speed_limited = 0
        self.acceleration_limited = 0

    def hold(self, position: Vector3) -> None:
        """Freeze at ``position`` with zero velocity, and take it as the target (after ``stop``)."""
        self.position = position
        self._target = position
        self.velocity = (0.0, 0.0, 0.0)

    def step(self, target: Vector3, dt: float) -> Vector3:
        """Move towards ``target`` over ``dt`` seconds; returns the new commanded position."""
        if not dt > _SHORTEST_DT:
            return self.position
        p, q, q0, v = self.position, target, self._target, self.velocity
        self._target = target
        inv = 1.0 / dt
        lag = (q0[0] - p[0], q0[1] - p[1], q0[2] - p[2])
        lag_norm = math.sqrt(lag[0] * lag[0] + lag[1] * lag[1] + lag[2] * lag[2])
        catch_up = inv
        clipped = False
        if lag_norm > 0.0:
            brake = math.sqrt(2.0 * self._a_max / lag_norm)  # sqrt(2 a |lag|) / |lag|
            if brake < catch_up:
                catch_up, clipped = brake, True
        wx = (q[0] - q0[0]) * inv + lag[0] * catch_up
        wy = (q[1] - q0[1]) * inv + lag[1] * catch_up
        wz = (q[2] - q0[2]) * inv + lag[2] * catch_up
        dvx, dvy, dvz = wx - v[0], wy - v[1], wz - v[2]
        change = math.sqrt(dvx * dvx + dvy * dvy + dvz * dvz)
        allowed = self._a_max * dt
        if change > allowed * (1.0 + _LIMIT_SLACK) + _ROUNDING * inv:
            scale = allowed / change
            wx, wy, wz = v[0] + dvx * scale, v[1] + dvy * scale, v[2] + dvz * scale
            clipped = True
            self.acceleration_limited += 1
        speed = math.sqrt(wx * wx + wy * wy + wz * wz)
        v_max = min(self.max_speed, self._jump * inv)
        if speed > v_max * (1.0 + _LIMIT_SLACK):
            scale = v_max / speed
            wx, wy, wz = wx * scale, wy * scale, wz * scale
            clipped = True
            self.speed_limited += 1
        if clipped:
            self.position = (p[0] + wx * dt, p[1] + wy * dt, p[2] + wz * dt)
        else:
            self.position = q
        self.velocity = (wx, wy, wz)
        return self.position

    def correct(self, position: Vector3, dt: float, previous: Vector3) -> None:
        """Replace the position just computed (after a distance clamp), keeping the velocity consistent."""
        self.position = position
        if dt > _SHORTEST_DT:
            self.velocity = tuple((a - b) / dt for a, b in zip(position, previous))


def clamp_to_disk(
    p: Vector3, center: Vector3, tangent: Vector3, limit: float
) -> tuple[Vector3, bool]:
    """Pull ``p`` within ``limit`` of the disk centre, measured in the disk plane.

    Parameters
    ----------
    p, center : tuple of 3 floats
        Point and disk centre, metres.
    tangent : tuple of 3 floats
        Unit disk normal.
    limit : float
        Largest in-plane distance, metres (``radius + overshoot``).

    Returns
    -------
    tuple
        The point (unchanged when within the limit; else its in-plane offset scaled down,
        its offset along the tangent kept) and whether it was changed.
    """
    d0, d1, d2 = p[0] - center[0], p[1] - center[1], p[2] - center[2]
    along = d0 * tangent[0] + d1 * tangent[1] + d2 * tangent[2]
    i0, i1, i2 = d0 - along * tangent[0], d1 - along * tangent[1], d2 - along * tangent[2]
    distance = math.sqrt(i0 * i0 + i1 * i1 + i2 * i2)
    if distance <= limit * (1.0 + _DISTANCE_SLACK):
        return p, False
    scale = limit / distance
    return (
        center[0] + along * tangent[0] + i0 * scale,
        center[1] + along * tangent[1] + i1 * scale,
        center[2] + along * tangent[2] + i2 * scale,
    ), True


def _real_or_nan(value: object) -> float:
    """``value`` as a float if it is a real number a float can hold, else NaN."""
    if isinstance(value, (str, bytes, bool)):
        return math.nan
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError):
        return math.nan

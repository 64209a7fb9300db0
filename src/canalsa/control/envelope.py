"""The motion envelope: the one gate between every producer of poses and every robot.

Every pose a robot receives (the approach to the canal, the run, home, teleoperated recording,
the hold at the end) passes through a :class:`MotionEnvelope` (the robot side of it is
:class:`canalsa.robots.GuardedRobot`). Pure: floats in, floats out, no clocks, no I/O; the
caller passes ``dt``.

* **Position**: clamped into the robot's :class:`Workspace`, then :class:`MotionLimiter` (speed
  ``max_speed``, acceleration ``max_acceleration``) with the per-command jump bound
  ``max_jump``: a command never moves more than ``min(max_speed * dt, max_jump)`` from the
  previous one, whatever ``dt``.
* **Orientation**: turned towards the target by at most ``min(max_angular_speed * dt,
  max_angular_jump)`` per command (slerp).
* **Malformed targets** (NaN, infinite, wrong length, zero quaternion): the last good target is
  kept (the command keeps braking towards it, no sudden stop).
* **Tracking watchdog** (:class:`TrackingWatchdog`): trips when the measured pose stays farther
  than ``tracking_position_limit`` or ``tracking_orientation_limit`` from the command for
  longer than ``tracking_grace``.

``docs/safety.md`` lists every limit with its default and what the user sees when it acts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ConfigError
from .controller_config import ControllerConfig
from .safety import MotionLimiter

__all__ = ["Workspace", "PANDA_WORKSPACE", "TrackingLoss", "TrackingWatchdog", "MotionEnvelope", "EnvelopeCounts"]

Vector3 = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]

#: Relative slack of the limits (rounding, not motion).
_SLACK = 1e-9

#: Time steps this short move nothing (as in :class:`MotionLimiter`: ``1 / dt`` would overflow).
_SHORTEST_DT = 1e-300


@dataclass(frozen=True)
class Workspace:
    """Where a robot's tool may be commanded: an axis-aligned box and a reach sphere.

    A point is inside when it is in the box **and** within ``reach`` of ``reach_center``. Both
    are convex, so clamping into one then the other stays inside both.

    Parameters
    ----------
    box_min, box_max : tuple of 3 floats
        Corners of the box, metres, robot base frame (``±inf`` leaves an axis open).
    reach_center : tuple of 3 floats
        Centre of the reach sphere, metres (e.g. the arm's shoulder).
    reach : float
        Radius of the reach sphere, metres (``inf``: no sphere).
    name : str
        For messages (``"Franka Panda"``).

    Raises
    ------
    ConfigError
        For a NaN value, an empty box, a non-positive reach, or a reach centre outside the box.
    """

    box_min: Vector3 = (-1.5, -1.5, -1.5)
    box_max: Vector3 = (1.5, 1.5, 1.5)
    reach_center: Vector3 = (0.0, 0.0, 0.0)
    reach: float = 1.5
    name: str = "robot"

    def __post_init__(self) -> None:
        where = f"workspace of the {self.name}"
        for field_name in ("box_min", "box_max", "reach_center"):
            values = getattr(self, field_name)
            try:
                values = tuple(float(v) for v in values)
            except (TypeError, ValueError):
                values = ()
            if len(values) != 3 or any(math.isnan(v) for v in values):
                raise ConfigError(f"{field_name} = {getattr(self, field_name)!r} is not 3 numbers", where)
            object.__setattr__(self, field_name, values)
        if not all(low < high for low, high in zip(self.box_min, self.box_max)):
            raise ConfigError(f"the box {self.box_min} .. {self.box_max} is empty", where, "Give box_min < box_max")
        if not (isinstance(self.reach, (int, float)) and self.reach > 0.0):
            raise ConfigError(f"reach = {self.reach!r} is not a positive distance in metres", where)
        object.__setattr__(self, "reach", float(self.reach))
        if not all(math.isfinite(c) for c in self.reach_center) or not self._in_box(self.reach_center):
            raise ConfigError(f"reach_center {self.reach_center} is not inside the box", where)

    def _in_box(self, p) -> bool:
        return all(low <= v <= high for low, v, high in zip(self.box_min, p, self.box_max))

    def problem(self, point) -> str:
        """Why ``point`` (3 floats, metres) is outside, or ``""`` when it is inside."""
        p = tuple(float(v) for v in point)
        if not all(math.isfinite(v) for v in p):
            return f"{p} is not a finite point"
        for axis, low, v, high in zip("xyz", self.box_min, p, self.box_max):
            if not low <= v <= high:
                return f"{axis} = {v:.4g} m is outside the {self.name}'s box [{low:.4g}, {high:.4g}] m"
        distance = math.dist(p, self.reach_center)
        if distance > self.reach * (1.0 + _SLACK):
            return f"it is {distance:.4g} m from the {self.name}'s shoulder, beyond its reach of {self.reach:.4g} m"
        return ""

    def clamp(self, p: Vector3) -> tuple[Vector3, bool]:
        """The nearest point of the box to ``p``, pulled towards the reach centre into the sphere.

        Returns the point and whether it moved.
        """
        lo, hi = self.box_min, self.box_max
        x, y, z = p
        moved = False
        if not lo[0] <= x <= hi[0] or not lo[1] <= y <= hi[1] or not lo[2] <= z <= hi[2]:
            x, y, z = min(max(x, lo[0]), hi[0]), min(max(y, lo[1]), hi[1]), min(max(z, lo[2]), hi[2])
            moved = True
        c = self.reach_center
        dx, dy, dz = x - c[0], y - c[1], z - c[2]
        distance = math.sqrt(dx * dx + dy * dy + dz * dz)
        if distance > self.reach:
            scale = self.reach / distance
            x, y, z = c[0] + dx * scale, c[1] + dy * scale, c[2] + dz * scale
            moved = True
        return (x, y, z), moved

    @classmethod
    def from_mapping(cls, mapping, where: str = "[workspace]", name: str = "robot") -> "Workspace":
        """From a TOML table with ``box_min``, ``box_max``, ``reach_center``, ``reach`` (all optional)."""
        from ..typed_config import config_from_mapping

        return config_from_mapping(cls, {"name": name, **dict(mapping)}, where)


#: The simulated Franka Panda's workspace: 0.855 m of reach from the shoulder (joint 2, 0.333 m
#: above the base) plus the hand to the tool centre point (0.105 m), above the table it stands on.
PANDA_WORKSPACE = Workspace(
    box_min=(-0.96, -0.96, 0.02), box_max=(0.96, 0.96, 1.3), reach_center=(0.0, 0.0, 0.333), reach=0.96,
    name="Franka Panda",
)  # fmt: skip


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


def _angle_between(a: Quaternion, b: Quaternion) -> float:
    """Rotation angle between two unit quaternions, radians in [0, pi]; NaN input gives pi."""
    dot = abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3])
    norms = math.sqrt((a[0] ** 2 + a[1] ** 2 + a[2] ** 2 + a[3] ** 2) * (b[0] ** 2 + b[1] ** 2 + b[2] ** 2 + b[3] ** 2))
    if not (norms > 0.0 and math.isfinite(dot / norms)):
        return math.pi
    return 2.0 * math.acos(min(dot / norms, 1.0))


def _slerp(a: Quaternion, b: Quaternion, fraction: float, half_angle: float) -> Quaternion:
    """``fraction`` of the way from ``a`` to ``b`` (same hemisphere, ``half_angle`` between them)."""
    s = math.sin(half_angle)
    wa = math.sin((1.0 - fraction) * half_angle) / s
    wb = math.sin(fraction * half_angle) / s
    return _unit((wa * a[0] + wb * b[0], wa * a[1] + wb * b[1], wa * a[2] + wb * b[2], wa * a[3] + wb * b[3])) or a

"""The tool's tilt offset: orientation mode's stick turns the tool about axes of the user's view.

In orientation mode the stick does not move the robot; it tilts the tool. The tilt is a rotation
offset kept in the **world** frame and applied on top of the orientation learned from the
demonstrations (already turned about the approach axis by :mod:`canalsa.control.tool_rotation`):

``orientation = tilt ∘ canal orientation at s ∘ Rz(rotation_offset)``

so a tool tilted 20° to the user's right stays tilted 20° to their right all along the canal,
whatever the canal's own orientation does. The stick's axes, with ``a`` the tool's approach axis
(its z axis) and ``r`` the user's right:

* **stick forward** turns the tool about the user's right axis ``r`` (positive sense): the tip of
  a tool pointing down swings away from the user; the tip of a tool pointing away from the user
  (a standing disk seen from the front, e.g. a brush on a wall) rises, as stick forward moves
  the robot up on such a disk;
* **stick right** turns the tool about ``a × r``, the axis in the user's forward–up plane
  perpendicular to the tip: the tip moves straight to the user's right. For a tool pointing
  down that is the user's forward axis; for a tool pointing away from the user it is the
  vertical. Within about 12° of the user's right–left line (``|a × r| < 0.2``) the tip cannot
  go much further right, and this turn slows down smoothly to nothing.

The turn is at most ``rate`` (rad/s) at full deflection (a diagonal is no faster) and the offset
stays within ``max_tilt`` (its rotation angle, rad) of the learned orientation: a push beyond it
slides along the bound, never faster than the rate. Each push is one ``tilt`` event in the
session log.
"""

from __future__ import annotations

import math

from ..core.geometry import Vector3, cross3, dot3
from .session_log import SessionLog

__all__ = ["ToolTilt", "tilt_axis", "quaternion_multiply", "quaternion_angle", "approach_axis"]

Quaternion = tuple[float, float, float, float]

#: The identity rotation, scalar-last.
IDENTITY: Quaternion = (0.0, 0.0, 0.0, 1.0)

#: Below this ``|a × r|`` (the tip within ~12° of the user's right–left line) stick right slows down.
_SIDEWAYS = 0.2


def quaternion_multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """The rotation ``a ∘ b`` (``b`` first), quaternions scalar-last ``(x, y, z, w)``."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quaternion_angle(q: Quaternion) -> float:
    """Rotation angle of the unit quaternion ``q``, rad, in ``[0, pi]``."""
    return 2.0 * math.atan2(math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]), abs(q[3]))


def approach_axis(q: Quaternion) -> Vector3:
    """The tool's approach axis (its local z) in world coordinates, for the unit quaternion ``q``."""
    x, y, z, w = q
    return (2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y))


def _rotation(vector: Vector3) -> Quaternion:
    """The rotation by ``|vector|`` rad about ``vector`` (a rotation vector), scalar-last."""
    angle = math.sqrt(dot3(vector, vector))
    if angle < 1e-12:
        return IDENTITY
    s = math.sin(0.5 * angle) / angle
    return (vector[0] * s, vector[1] * s, vector[2] * s, math.cos(0.5 * angle))


def _canonical(q: Quaternion) -> Quaternion:
    """``q`` normalised, with ``w >= 0``."""
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if q[3] < 0.0:
        norm = -norm
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


def _limited_to(q: Quaternion, angle: float) -> Quaternion:
    """``q`` (canonical) with its rotation angle cut to ``angle`` about the same axis."""
    v = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
    s = math.sin(0.5 * angle) / v
    return (q[0] * s, q[1] * s, q[2] * s, math.cos(0.5 * angle))


def tilt_axis(jx: float, jy: float, approach: Vector3, right: Vector3) -> Vector3:
    """The world rotation axis of the stick ``(jx, jy)``, scaled to length at most 1.

    Parameters
    ----------
    jx, jy : float
        Stick right and forward, each in [-1, 1].
    approach : tuple of 3 floats
        The tool's unit approach axis, world.
    right : tuple of 3 floats
        The user's unit right, world (horizontal).

    Returns
    -------
    tuple of 3 floats
        ``jx * k_right + jy * r`` with ``k_right = (a × r) / max(|a × r|, 0.2)``, shortened to
        unit length when longer: the angular velocity at full rate, as a fraction of the rate.
    """
    k = cross3(approach, right)
    scale = jx / max(math.sqrt(dot3(k, k)), _SIDEWAYS)
    w = (scale * k[0] + jy * right[0], scale * k[1] + jy * right[1], scale * k[2] + jy * right[2])
    length = math.sqrt(dot3(w, w))
    return (w[0] / length, w[1] / length, w[2] / length) if length > 1.0 else w


class ToolTilt:
    """The world-frame tilt offset of the tool, a unit quaternion ``(x, y, z, w)`` with ``w >= 0``.

    Parameters
    ----------
    log : SessionLog
        Where the ``tilt`` events go.
    rate : float
        Turning rate at full deflection, rad/s (>= 0).
    max_tilt : float
        Largest rotation angle of the offset, rad, in [0, pi].
    """

    def __init__(self, log: SessionLog, rate: float, max_tilt: float) -> None:
        self._log = log
        self._rate = rate
        self._max = max_tilt
        #: The offset, scalar-last, ``w >= 0``.
        self.offset: Quaternion = IDENTITY
        #: Its rotation angle: how far the offset turns the tool from the learned orientation, rad.
        self.angle = 0.0
        self._push: tuple[float, Quaternion] | None = None  # (start time, offset at the start)

    def push(self, jx: float, jy: float, dt: float, t: float, orientation: Quaternion, right: Vector3) -> None:
        """Tilt for ``dt`` s with the stick ``(jx, jy)``, the tool at ``orientation``, up to time ``t``.

        The first push after :meth:`finish` starts a new ``tilt`` event.
        """
        if self._push is None:
            self._push = (t, self.offset)
        omega = tilt_axis(jx, jy, approach_axis(orientation), right)
        step = self._rate * dt
        turn = _rotation((omega[0] * step, omega[1] * step, omega[2] * step))
        candidate = _canonical(quaternion_multiply(turn, self.offset))
        if quaternion_angle(candidate) > self._max:
            # Pulled back onto the bound about its own axis: the tilt slides along the bound. The
            # pull-back never lengthens the step (the bound is a geodesic ball of rotations).
            candidate = _limited_to(candidate, self._max)
        self.offset = candidate
        self.angle = quaternion_angle(candidate)

    def finish(self, t: float) -> None:
        """End the push in progress (if any) at time ``t`` and log it."""
        if self._push is None:
            return
        start, before = self._push
        turned = quaternion_angle(_canonical(quaternion_multiply(self.offset, _inverse(before))))
        self._log.record(
            "tilt", t, start=start, duration=t - start, angle=turned, tilt=self.angle, offset=list(self.offset)
        )
        self._push = None

    def orientation(self, quaternion: Quaternion) -> Quaternion:
        """``quaternion`` (x, y, z, w) turned by the offset in the world frame."""
        if self.offset == IDENTITY:
            return quaternion
        return quaternion_multiply(self.offset, quaternion)


def _inverse(q: Quaternion) -> Quaternion:
    return (-q[0], -q[1], -q[2], q[3])

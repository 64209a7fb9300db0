"""One cross-section of a canal: :class:`Disk`, and canal coordinates on it.

Canal coordinates of a point ``p`` on a disk are ``(rho, phi)``: ``rho`` is the distance from the
centre divided by the radius (1 on the boundary) and ``phi`` the angle from ``x_axis`` towards
``y_axis``. Plain floats throughout: the controller asks for them every tick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Disk", "point_on_disk", "coordinates_on_disk"]


@dataclass(frozen=True)
class Disk:
    """The canal's cross-section at one arc length.

    Attributes
    ----------
    s : float
        Arc length of the disk along the directrix, metres.
    index : int
        Index of the nearest stored disk.
    center, tangent, x_axis, y_axis : tuple of 3 floats
        Centre (metres) and unit vectors; ``x_axis`` and ``y_axis`` span the disk.
    radius : float
        Radius, metres.
    orientation : tuple of 4 floats
        Demonstrated tool orientation, scalar-last quaternion.
    """

    s: float
    index: int
    center: tuple[float, float, float]
    tangent: tuple[float, float, float]
    x_axis: tuple[float, float, float]
    y_axis: tuple[float, float, float]
    radius: float
    orientation: tuple[float, float, float, float]


def point_on_disk(disk: Disk, rho: float, phi: float) -> tuple[float, float, float]:
    """The point with canal coordinates ``(rho, phi)`` on ``disk``, world metres."""
    a = rho * disk.radius * math.cos(phi)
    b = rho * disk.radius * math.sin(phi)
    c, x, y = disk.center, disk.x_axis, disk.y_axis
    return (c[0] + a * x[0] + b * y[0], c[1] + a * x[1] + b * y[1], c[2] + a * x[2] + b * y[2])


def coordinates_on_disk(disk: Disk, p: tuple[float, float, float]) -> tuple[float, float]:
    """Canal coordinates ``(rho, phi)`` of ``p`` (3 floats) projected on the plane of ``disk``.

    ``phi`` is in ``(-pi, pi]``; a point at the centre has ``phi = 0``.
    """
    c, x, y = disk.center, disk.x_axis, disk.y_axis
    d = (p[0] - c[0], p[1] - c[1], p[2] - c[2])
    a = d[0] * x[0] + d[1] * x[1] + d[2] * x[2]
    b = d[0] * y[0] + d[1] * y[1] + d[2] * y[2]
    rho = math.hypot(a, b) / disk.radius
    phi = math.atan2(b, a) if rho > 0.0 else 0.0
    return rho, phi

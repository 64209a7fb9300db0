"""Where a robot's tool may be commanded: :class:`Workspace` (a box and a reach sphere).

The motion envelope (:mod:`canalsa.control.envelope`) clamps every command into it; the approach
and the canal placement check against it. Plain floats: it runs every tick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.geometry import Vector3
from ..errors import ConfigError, brief
from ..typed_config import is_number, is_real

__all__ = ["Workspace", "PANDA_WORKSPACE"]

#: Relative slack of the reach (rounding, not motion).
_SLACK = 1e-9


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
        if not (is_real(self.reach) and self.reach > 0.0 and (is_number(self.reach) or self.reach == math.inf)):
            raise ConfigError(f"reach = {brief(self.reach)} is not a positive distance in metres", where)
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



"""The pieces a study scene is made of: boxes, rectangles, openings, targets, and :class:`Scene`.

The three study scenes built from them are in :mod:`canalsa.tasks.scenes`. World frame, metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import ConfigError

__all__ = ["Box", "Rectangle", "Opening", "Target", "Scene"]

Vector = tuple[float, float, float]


def _fail(what: str, where: str) -> ConfigError:
    return ConfigError(what, where, "Fix the scene definition in canalsa/tasks/scenes.py")


def _unit(vector: Vector, where: str) -> np.ndarray:
    array = np.asarray(vector, dtype=float)
    if array.shape != (3,) or abs(np.linalg.norm(array) - 1.0) > 1e-9:
        raise _fail(f"{vector} is not a unit 3-vector", where)
    return array


@dataclass(frozen=True)
class Box:
    """An axis-aligned box: a table, a holder, a machine body, or an open-top container.

    Parameters
    ----------
    name : str
    center : tuple of 3 float
        Centre of the box, metres.
    size : tuple of 3 float
        Full edge lengths along x, y and z, metres.
    wall_thickness : float
        0 for a solid box. Greater than 0 for an open-top container (a basket): four walls and a
        floor of this thickness, no lid.
    """

    name: str
    center: Vector
    size: Vector
    wall_thickness: float = 0.0

    def __post_init__(self) -> None:
        if len(self.center) != 3 or len(self.size) != 3 or min(self.size) <= 0.0:
            raise _fail(f"center {self.center} / size {self.size} is not a 3-D box", f"box {self.name!r}")
        if not 0.0 <= self.wall_thickness < min(self.size) / 2:
            raise _fail(f"wall thickness {self.wall_thickness} does not fit the box", f"box {self.name!r}")

    @property
    def lower(self) -> np.ndarray:
        """Corner with the smallest coordinates, shape (3,), metres."""
        return np.asarray(self.center) - np.asarray(self.size) / 2

    @property
    def upper(self) -> np.ndarray:
        """Corner with the largest coordinates, shape (3,), metres."""
        return np.asarray(self.center) + np.asarray(self.size) / 2

    @property
    def top(self) -> float:
        """Height of the top face (a table top, a basket rim), metres."""
        return float(self.upper[2])

    def occupies(self, points: np.ndarray) -> np.ndarray:
        """Whether points lie inside the material of the box.

        Parameters
        ----------
        points : ndarray, shape (N, 3)

        Returns
        -------
        ndarray of bool, shape (N,)
            True inside a solid box, or inside the walls or floor of a container (its cavity is
            free space).
        """
        points = np.asarray(points, dtype=float)
        inside = np.all((points > self.lower) & (points < self.upper), axis=1)
        if self.wall_thickness == 0.0:
            return inside
        wall = self.wall_thickness
        cavity_lower = self.lower + np.array([wall, wall, wall])
        cavity_upper = self.upper - np.array([wall, wall, 0.0])
        in_cavity = np.all((points > cavity_lower) & (points < cavity_upper), axis=1)
        return inside & ~in_cavity


@dataclass(frozen=True)
class Rectangle:
    """A flat axis-aligned rectangle: a painting board face or a zone marked on a table.

    Parameters
    ----------
    name : str
    center : tuple of 3 float
        Centre, metres.
    normal : tuple of 3 float
        Unit world axis (signed) the visible side faces.
    size : tuple of 3 float
        Edge lengths along x, y and z, metres; 0 along the normal.
    """

    name: str
    center: Vector
    normal: Vector
    size: Vector

    def __post_init__(self) -> None:
        normal = _unit(self.normal, f"rectangle {self.name!r}")
        axis = int(np.argmax(np.abs(normal)))
        flat = [value == 0.0 for value in self.size]
        if abs(normal[axis]) != 1.0 or flat != [i == axis for i in range(3)]:
            raise _fail(
                f"normal {self.normal} and size {self.size} do not describe a flat axis-aligned rectangle",
                f"rectangle {self.name!r}",
            )

    def contains(self, points: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
        """Whether points lie in the rectangle's plane (within ``tolerance``) and inside its edges.

        Parameters
        ----------
        points : ndarray, shape (N, 3)
        tolerance : float
            Allowed distance from the plane, metres.

        Returns
        -------
        ndarray of bool, shape (N,)
        """
        offset = np.asarray(points, dtype=float) - np.asarray(self.center)
        half = np.asarray(self.size) / 2 + tolerance
        return np.all(np.abs(offset) <= half, axis=1)


@dataclass(frozen=True)
class Opening:
    """A circular opening into a cylindrical cavity cut out of a box: the washing machine's drum.

    Parameters
    ----------
    name : str
    center : tuple of 3 float
        Centre of the opening's circle, metres.
    normal : tuple of 3 float
        Unit vector the opening faces (pointing out of the cavity).
    radius : float
        Radius of the opening and the cavity, metres.
    depth : float
        Depth of the cavity behind the opening (along ``-normal``), metres.
    """

    name: str
    center: Vector
    normal: Vector
    radius: float
    depth: float

    def __post_init__(self) -> None:
        _unit(self.normal, f"opening {self.name!r}")
        if self.radius <= 0.0 or self.depth <= 0.0:
            raise _fail(f"radius {self.radius} and depth {self.depth} must be positive", f"opening {self.name!r}")

    def cavity_contains(self, points: np.ndarray) -> np.ndarray:
        """Whether points lie inside the cylindrical cavity behind the opening.

        Parameters
        ----------
        points : ndarray, shape (N, 3)

        Returns
        -------
        ndarray of bool, shape (N,)
        """
        offset = np.asarray(points, dtype=float) - np.asarray(self.center)
        normal = np.asarray(self.normal, dtype=float)
        behind = -offset @ normal
        radial = np.linalg.norm(offset + behind[:, None] * normal, axis=1)
        return (behind >= 0.0) & (behind < self.depth) & (radial < self.radius)


@dataclass(frozen=True)
class Target:
    """Where the demonstrations start or end, and how the tool arrives there.

    Parameters
    ----------
    name : str
    position : tuple of 3 float
        The tool centre point at the target, metres.
    approach : tuple of 3 float
        Unit direction in which the tool moves during its straight last stretch *into* the
        target; the tool also points along it (its z axis). A demonstration leaves its start
        along ``-approach``.
    tool_x : tuple of 3 float
        Unit x axis of the tool at the target, orthogonal to ``approach``; it fixes the roll.
    clearance : float
        Length of the straight stretch along ``approach`` before the target, metres: out of the
        basket, off the table, into the drum.
    """

    name: str
    position: Vector
    approach: Vector
    tool_x: Vector
    clearance: float

    def __post_init__(self) -> None:
        where = f"target {self.name!r}"
        approach = _unit(self.approach, where)
        tool_x = _unit(self.tool_x, where)
        if abs(float(np.dot(approach, tool_x))) > 1e-9:
            raise _fail(f"tool_x {self.tool_x} is not orthogonal to approach {self.approach}", where)
        if self.clearance <= 0.0:
            raise _fail(f"clearance {self.clearance} is not positive", where)

    @property
    def orientation(self) -> np.ndarray:
        """Tool orientation at the target, scalar-last quaternion, shape (4,).

        The rotation's columns are the tool axes in world coordinates:
        ``x = tool_x``, ``y = approach x tool_x``, ``z = approach``.
        """
        z = np.asarray(self.approach, dtype=float)
        x = np.asarray(self.tool_x, dtype=float)
        matrix = np.column_stack([x, np.cross(z, x), z])
        return Rotation.from_matrix(matrix).as_quat()

    @property
    def entry(self) -> np.ndarray:
        """Start of the straight stretch, ``position - clearance * approach``, shape (3,)."""
        return np.asarray(self.position) - self.clearance * np.asarray(self.approach)


@dataclass(frozen=True)
class Scene:
    """The fixed set-up of one study task.

    Parameters
    ----------
    task : str
        One of :data:`~canalsa.tasks.scenes.TASKS`.
    description : str
        One sentence on what the robot does.
    boxes : tuple of Box
        Fixed furniture and containers the tool must not pass through.
    objects : tuple of Box
        Things the robot carries, at their initial place (they move with the gripper).
    surfaces : tuple of Rectangle or Opening
        Named flat regions: pick and place zones, the board face, the drum door.
    start, goal : Target
        Where every demonstration of the task starts and ends.
    """

    task: str
    description: str
    boxes: tuple[Box, ...]
    objects: tuple[Box, ...]
    surfaces: tuple[Rectangle | Opening, ...]
    start: Target
    goal: Target

    def collides(self, points: np.ndarray) -> np.ndarray:
        """Whether points lie inside the material of a fixed box (outside every opening's cavity).

        Parameters
        ----------
        points : ndarray, shape (N, 3)

        Returns
        -------
        ndarray of bool, shape (N,)
        """
        points = np.asarray(points, dtype=float)
        occupied = np.zeros(len(points), dtype=bool)
        for box in self.boxes:
            occupied |= box.occupies(points)
        for surface in self.surfaces:
            if isinstance(surface, Opening):
                occupied &= ~surface.cavity_contains(points)
        return occupied

    def box(self, name: str) -> Box:
        """The fixed box called ``name``; ConfigError listing the names if there is none."""
        return self._named(self.boxes, name, "box")

    def surface(self, name: str) -> Rectangle | Opening:
        """The surface called ``name``; ConfigError listing the names if there is none."""
        return self._named(self.surfaces, name, "surface")

    def _named(self, items, name: str, kind: str):
        for item in items:
            if item.name == name:
                return item
        names = ", ".join(item.name for item in items) or "none"
        raise ConfigError(
            f"scene {self.task!r} has no {kind} called {name!r}",
            fix=f"Use one of: {names}",
        )


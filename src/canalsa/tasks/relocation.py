"""The simulated relocation task: three cubes from the right table into target zones on the left.

The cubes stand in a row along x at the demonstrations' grasp point on the right table; three
target zones are marked in a row along x at their place point on the left table. The row is
short enough that every cube is within the grasp reach (:data:`canalsa.tasks.movables.GRASP_REACH`)
of the canal's start disk. Score: the number of target zones holding a released cube (0-3).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .movables import Movable, Part
from .scenes import Rectangle, scene
from .score import TaskScore

__all__ = [
    "CUBE_EDGE",
    "CUBE_SPACING",
    "ZONE_SIZE",
    "ZONE_SPACING",
    "CUBES",
    "CUBE_SLOTS",
    "TARGET_ZONES",
    "RelocationRules",
]

SCENE = scene("relocation")

#: Edge of each cube, metres.
CUBE_EDGE = 0.04

#: Distance between neighbouring cubes' centres in the start row, metres.
CUBE_SPACING = 0.055

#: Edge of each square target zone, metres.
ZONE_SIZE = 0.045

#: Distance between neighbouring target zones' centres, metres.
ZONE_SPACING = 0.05

#: Random shift of a cube along / across the row at reset, at most, metres.
JITTER_ALONG, JITTER_ACROSS = 0.003, 0.005

#: Random turn of a cube about the vertical at reset, at most, radians.
YAW_JITTER = np.radians(10.0)

#: How far a cube's centre may be from resting on the left table and still count, metres.
RESTING_TOLERANCE = 0.01

_COLOURS = {
    "red": (0.85, 0.20, 0.15, 1.0),
    "green": (0.20, 0.65, 0.30, 1.0),
    "blue": (0.20, 0.40, 0.85, 1.0),
}

#: The three cubes (40 g each).
CUBES = tuple(
    Movable(f"{name}_cube", (Part("box", (CUBE_EDGE,) * 3, rgba=rgba),), mass=0.04, label=f"{name} cube")
    for name, rgba in _COLOURS.items()
)

_ROW = np.array([1.0, 0.0, 0.0])
_ACROSS = np.array([0.0, 1.0, 0.0])


def _row(center_xy: tuple[float, float], height: float, spacing: float) -> np.ndarray:
    center = np.array([center_xy[0], center_xy[1], height])
    return center + np.outer(np.arange(-1, 2) * spacing, _ROW)


#: Nominal cube centres, shape (3, 3), metres: a row through the demonstrations' grasp point.
CUBE_SLOTS = _row(SCENE.start.position[:2], SCENE.box("right_table").top + CUBE_EDGE / 2, CUBE_SPACING)

#: The target zones marked on the left table, a row through the demonstrations' place point.
TARGET_ZONES = tuple(
    Rectangle(f"target_{k}", center=tuple(center), normal=(0.0, 0.0, 1.0), size=(ZONE_SIZE, ZONE_SIZE, 0.0))
    for k, center in enumerate(_row(SCENE.goal.position[:2], SCENE.box("left_table").top, ZONE_SPACING))
)


class RelocationRules:
    """Start layout and score of the relocation task (see the module docstring)."""

    task = "relocation"
    scene = SCENE
    movables = CUBES
    observes = False

    def start_poses(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Cubes in a random order along the row, each shifted and turned a little.

        Parameters
        ----------
        rng : numpy.random.Generator

        Returns
        -------
        positions : ndarray, shape (3, 3)
            Cube centres, metres, resting on the right table.
        orientations : ndarray, shape (3, 4)
            Scalar-last quaternions (turns about the vertical).
        """
        order = rng.permutation(len(CUBES))
        along = rng.uniform(-JITTER_ALONG, JITTER_ALONG, len(CUBES))
        across = rng.uniform(-JITTER_ACROSS, JITTER_ACROSS, len(CUBES))
        yaw = rng.uniform(-YAW_JITTER, YAW_JITTER, len(CUBES))
        positions = CUBE_SLOTS[order] + np.outer(along, _ROW) + np.outer(across, _ACROSS)
        return positions, Rotation.from_euler("z", yaw[:, None]).as_quat()

    def reset(self) -> None:
        """Nothing is kept between ticks."""

    def observe(self, positions: np.ndarray, orientations: np.ndarray, held: int | None) -> None:
        """Nothing is tracked between ticks: the score depends on the current poses only."""

    def score(self, positions: np.ndarray, orientations: np.ndarray, held: int | None) -> TaskScore:
        """Target zones holding a released cube resting on the left table.

        A cube counts when it is not held, its centre is above a zone and at resting height on
        the table (within :data:`RESTING_TOLERANCE`), and no cube before it counted for that zone.

        Parameters
        ----------
        positions : ndarray, shape (3, 3)
            Cube centres, metres.
        orientations : ndarray, shape (3, 4)
            Scalar-last quaternions (unused: a cube rests at the same height on any face).
        held : int or None
            Index of the cube in the gripper.

        Returns
        -------
        TaskScore
            ``value`` 0-3; ``details`` 1.0 or 0.0 per cube name.
        """
        resting_z = SCENE.box("left_table").top + CUBE_EDGE / 2
        taken: set[int] = set()
        details = {}
        for index, (cube, center) in enumerate(zip(CUBES, positions)):
            resting = index != held and abs(center[2] - resting_z) <= RESTING_TOLERANCE
            zone = self._zone_under(center) if resting else None
            counts = zone is not None and zone not in taken
            if counts:
                taken.add(zone)
            details[cube.name] = 1.0 if counts else 0.0
        return TaskScore(value=float(len(taken)), maximum=float(len(TARGET_ZONES)), details=details)

    @staticmethod
    def _zone_under(center: np.ndarray) -> int | None:
        for k, zone in enumerate(TARGET_ZONES):
            on_plane = np.array([[center[0], center[1], zone.center[2]]])
            if zone.contains(on_plane)[0]:
                return k
        return None

"""The simulated laundry task: five rolled-up garments from the basket into the washing machine.

The clothes are rigid bodies: rolls (upright cylinders 6 cm across, 15 cm tall, 100 g), standing
in the basket around the demonstrations' grasp point (one on it, four at the corners of a 10 cm
square centred on it), so that each is within the grasp reach of the canal's start disk. The drum
is the scene's ``drum_door`` opening. Score: 2 per garment fully inside the drum, 1 per garment
hanging at the door (partly inside), 0 otherwise; at most 10.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from .movables import Movable, Part
from .scenes import Opening, scene
from .score import TaskScore

__all__ = ["GARMENTS", "GARMENT_SLOTS", "DRUM", "LaundryRules"]

SCENE = scene("laundry")

#: Diameter and height of a rolled garment, metres.
ROLL_DIAMETER, ROLL_LENGTH = 0.06, 0.15

#: Half the distance between the corner rolls along x and along y, metres.
SLOT_OFFSET = 0.05

#: Random shift of a roll at reset, at most, metres (per horizontal axis).
JITTER = 0.004

#: Points of a garment this far outside the drum's wall still count as inside: the wall's
#: thickness, so that a garment lying on the drum's (polygonal) wall is inside, metres.
WALL_TOLERANCE = 0.01

_COLOURS = {
    "white_shirt": (0.93, 0.93, 0.90, 1.0),
    "blue_jeans": (0.22, 0.32, 0.55, 1.0),
    "red_towel": (0.80, 0.22, 0.22, 1.0),
    "green_sweater": (0.30, 0.55, 0.35, 1.0),
    "yellow_shorts": (0.95, 0.78, 0.25, 1.0),
}

#: The five garments; body origin at the roll's centre, z along its axis.
GARMENTS = tuple(
    Movable(name, (Part("cylinder", (ROLL_DIAMETER, ROLL_DIAMETER, ROLL_LENGTH), rgba=rgba),), mass=0.1,
            label=name.replace("_", " "))
    for name, rgba in _COLOURS.items()
)

_BASKET = SCENE.box("basket")
_BASKET_FLOOR = float(_BASKET.lower[2] + _BASKET.wall_thickness)
_SQUARE = [(0.0, 0.0)] + [(sx * SLOT_OFFSET, sy * SLOT_OFFSET) for sx in (-1, 1) for sy in (-1, 1)]

#: Nominal roll centres, shape (5, 3), metres: the grasp point and the corners of a square
#: around it, the rolls standing on the basket's floor.
_MIDDLE = np.array([SCENE.start.position[0], SCENE.start.position[1], _BASKET_FLOOR + ROLL_LENGTH / 2])
GARMENT_SLOTS = _MIDDLE + np.array([[dx, dy, 0.0] for dx, dy in _SQUARE])

#: The drum: the scene's door opening and the cylindrical cavity behind it.
DRUM: Opening = SCENE.surface("drum_door")


class LaundryRules:
    """Start layout and score of the laundry task (see the module docstring)."""

    task = "laundry"
    scene = SCENE
    movables = GARMENTS
    observes = False

    def __init__(self) -> None:
        self._counted_drum = dataclasses.replace(
            DRUM, radius=DRUM.radius + WALL_TOLERANCE, depth=DRUM.depth + WALL_TOLERANCE
        )

    def start_poses(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Garments in random slots, upright, shifted a little and spun about their axis.

        Parameters
        ----------
        rng : numpy.random.Generator

        Returns
        -------
        positions : ndarray, shape (5, 3)
            Roll centres, metres, standing on the basket's floor.
        orientations : ndarray, shape (5, 4)
            Scalar-last quaternions (turns about the vertical).
        """
        order = rng.permutation(len(GARMENTS))
        shift = rng.uniform(-JITTER, JITTER, (len(GARMENTS), 2))
        positions = GARMENT_SLOTS[order] + np.c_[shift, np.zeros(len(GARMENTS))]
        spin = rng.uniform(-np.pi, np.pi, len(GARMENTS))
        return positions, Rotation.from_euler("z", spin[:, None]).as_quat()

    def reset(self) -> None:
        """Nothing is kept between ticks."""

    def observe(self, positions: np.ndarray, orientations: np.ndarray, held: int | None) -> None:
        """Nothing is tracked between ticks: the score depends on the current poses only."""

    def points(self, index: int, position: np.ndarray, orientation: np.ndarray) -> int:
        """Points of one garment: 2 fully in the drum, 1 partly (hanging at the door), else 0.

        Parameters
        ----------
        index : int
            Which garment.
        position : ndarray, shape (3,)
            Its centre, metres.
        orientation : ndarray, shape (4,)
            Scalar-last quaternion.

        Returns
        -------
        int
        """
        inside = self._counted_drum.cavity_contains(GARMENTS[index].sample_points(position, orientation))
        return 2 if inside.all() else 1 if inside.any() else 0

    def score(self, positions: np.ndarray, orientations: np.ndarray, held: int | None) -> TaskScore:
        """2 per released garment fully inside the drum, 1 per one hanging at the door.

        A garment in the gripper scores 0 until it is released.

        Returns
        -------
        TaskScore
            ``value`` 0-10; ``details``: points per garment name.
        """
        details = {
            garment.name: 0.0 if index == held else float(self.points(index, positions[index], orientations[index]))
            for index, garment in enumerate(GARMENTS)
        }
        return TaskScore(value=sum(details.values()), maximum=2.0 * len(GARMENTS), details=details)

"""Fixed geometry of the three study scenes: relocation, painting and laundry.

Every number here is a documented fact of the study set-up (see ``docs/tasks.md``), shared by the
synthetic demonstrations, the simulator scenes and the task metrics, so that they never disagree.

Frame: the robot base at the origin on the floor (``z = 0``), z up, the robot facing +x. The user
sits in front of the robot at :data:`USER_POSITION` looking back at it (:data:`USER_FACING` = -x),
so the robot's left (+y) is the user's right. All lengths are metres.

The pieces the scenes are made of are in :mod:`canalsa.tasks.scene_parts` (importable from here).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..vocabulary import TASKS
from .scene_parts import Box, Opening, Rectangle, Scene, Target

__all__ = [
    "TASKS",
    "USER_POSITION",
    "USER_FACING",
    "SHOULDER_POSITION",
    "Box",
    "Rectangle",
    "Opening",
    "Target",
    "Scene",
    "scene",
    "check_task",
]


#: Where the user (in a wheelchair) sits, metres, world frame.
USER_POSITION = (1.0, 0.0, 0.0)

#: Horizontal unit vector the user looks along: back towards the robot.
USER_FACING = (-1.0, 0.0, 0.0)

#: The Franka Panda's shoulder (joint 2) above the base; its reach is about 0.8 m from here.
SHOULDER_POSITION = (0.0, 0.0, 0.333)


# --- Relocation: a 5 cm cube from the right table (-y) to the left table (+y). ---------------
_TABLE_TOP = 0.40
_CUBE = 0.05

_RELOCATION = Scene(
    task="relocation",
    description="Pick a cube from the table on the robot's right and place it on the table on its left.",
    boxes=(
        Box("right_table", center=(0.45, -0.45, _TABLE_TOP / 2), size=(0.40, 0.40, _TABLE_TOP)),
        Box("left_table", center=(0.45, 0.45, _TABLE_TOP / 2), size=(0.40, 0.40, _TABLE_TOP)),
    ),
    objects=(Box("cube", center=(0.45, -0.45, _TABLE_TOP + _CUBE / 2), size=(_CUBE, _CUBE, _CUBE)),),
    surfaces=(
        Rectangle("pick_zone", center=(0.45, -0.45, _TABLE_TOP), normal=(0.0, 0.0, 1.0), size=(0.15, 0.15, 0.0)),
        Rectangle("place_zone", center=(0.45, 0.45, _TABLE_TOP), normal=(0.0, 0.0, 1.0), size=(0.15, 0.15, 0.0)),
    ),
    start=Target(
        "grasp",
        position=(0.45, -0.45, _TABLE_TOP + 0.03),
        approach=(0.0, 0.0, -1.0),
        tool_x=(float(np.cos(np.radians(-15.0))), float(np.sin(np.radians(-15.0))), 0.0),
        clearance=0.06,
    ),
    goal=Target(
        "place",
        position=(0.45, 0.45, _TABLE_TOP + 0.03),
        approach=(0.0, 0.0, -1.0),
        tool_x=(float(np.cos(np.radians(15.0))), float(np.sin(np.radians(15.0))), 0.0),
        clearance=0.06,
    ),
)

# --- Painting: a brush from its holder on the right table to a vertical board in front. -------
_PAINT_TABLE_TOP = 0.35
_BOARD_X = 0.70

_PAINTING = Scene(
    task="painting",
    description="Take a brush out of its holder on the robot's right and bring it to the board in front.",
    boxes=(
        Box("brush_table", center=(0.40, -0.40, _PAINT_TABLE_TOP / 2), size=(0.40, 0.30, _PAINT_TABLE_TOP)),
        Box("brush_holder", center=(0.40, -0.35, _PAINT_TABLE_TOP + 0.04), size=(0.10, 0.08, 0.08)),
        Box("board", center=(_BOARD_X + 0.01, 0.0, 0.75), size=(0.02, 0.60, 0.50)),
        Box("easel", center=(_BOARD_X + 0.04, 0.0, 0.25), size=(0.04, 0.10, 0.50)),
    ),
    objects=(Box("brush", center=(0.40, -0.35, 0.45), size=(0.02, 0.02, 0.18)),),
    surfaces=(
        Rectangle("board_face", center=(_BOARD_X, 0.0, 0.75), normal=(-1.0, 0.0, 0.0), size=(0.0, 0.60, 0.50)),
    ),
    start=Target(
        "brush_grasp",
        position=(0.40, -0.35, 0.47),
        approach=(0.0, 0.0, -1.0),
        tool_x=(1.0, 0.0, 0.0),
        clearance=0.10,
    ),
    goal=Target(
        "board_touch",
        position=(_BOARD_X - 0.02, 0.0, 0.65),
        approach=(1.0, 0.0, 0.0),
        tool_x=(0.0, 0.0, 1.0),
        clearance=0.06,
    ),
)

# --- Laundry: clothes from a basket on the floor into a front-loader whose door faces -y. -----
_DOOR_Y = 0.45

_LAUNDRY = Scene(
    task="laundry",
    description="Take clothes out of the basket on the floor and put them into the washing machine's drum.",
    boxes=(
        Box("basket", center=(0.35, -0.45, 0.15), size=(0.40, 0.30, 0.30), wall_thickness=0.01),
        Box("washing_machine", center=(0.55, _DOOR_Y + 0.30, 0.425), size=(0.60, 0.60, 0.85)),
    ),
    objects=(Box("clothes", center=(0.35, -0.45, 0.07), size=(0.20, 0.15, 0.12)),),
    surfaces=(Opening("drum_door", center=(0.55, _DOOR_Y, 0.45), normal=(0.0, -1.0, 0.0), radius=0.15, depth=0.45),),
    start=Target(
        "basket_grasp",
        position=(0.35, -0.45, 0.15),
        approach=(0.0, 0.0, -1.0),
        tool_x=(0.0, 1.0, 0.0),  # the hand (20 cm along the fingers' opening) lies along the basket's 40 cm
        clearance=0.20,
    ),
    goal=Target(
        "drum_inside",
        position=(0.55, _DOOR_Y + 0.05, 0.45),
        approach=(0.0, 1.0, 0.0),
        tool_x=(1.0, 0.0, 0.0),
        clearance=0.12,
    ),
)

_SCENES = {s.task: s for s in (_RELOCATION, _PAINTING, _LAUNDRY)}


def check_task(task: str) -> str:
    """Return ``task`` if it is one of :data:`TASKS`, else raise ConfigError listing them."""
    if task not in _SCENES:
        raise ConfigError(f"unknown task {task!r}", fix=f"Use one of: {', '.join(TASKS)}")
    return task


def scene(task: str) -> Scene:
    """The fixed scene of a study task.

    Parameters
    ----------
    task : str
        One of :data:`TASKS`.

    Returns
    -------
    Scene

    Raises
    ------
    ConfigError
        If ``task`` is not one of :data:`TASKS`.
    """
    return _SCENES[check_task(task)]

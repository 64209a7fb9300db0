"""MuJoCo scenes of the three study tasks, built from their fixed geometry.

:func:`add_task_scene` adds a study task to the ``mujoco.MjSpec`` of a
:class:`canalsa.robots.sim.SimRobot` before it is compiled (through the robot's ``scene`` hook;
:meth:`canalsa.sim_tasks.episode.TaskEpisode.add_to_spec` is that hook). It adds:

- the scene's furniture (:data:`canalsa.tasks.scenes.Scene.boxes`): solid boxes, open-top
  containers (a floor and four walls) and, for a box with an ``Opening`` on one face, a body with
  a square tunnel lined by a polygonal drum (:func:`add_drum_machine`, in
  :mod:`canalsa.sim_tasks.drum_machine`; boxes and cylinders are :mod:`canalsa.sim_tasks.mujoco_parts`);
- the task's fixtures: target-zone marks (relocation); paint pots, palette plate and paper sheet
  (painting);
- the movable objects (:mod:`canalsa.tasks.movables`), each a free body with a weld equality to
  the robot's hand, inactive until the simplified grasp switches it on
  (:class:`canalsa.sim_tasks.episode.TaskEpisode`).

Collision classes (MuJoCo ``contype`` / ``conaffinity`` bits): the robot's geoms are ``2 / 1``
(see :mod:`canalsa.robots.sim.model`), furniture ``1 / 1`` touches everything, movable objects
``4 / 5`` touch furniture and each other but never the robot (the simplified grasp needs no
finger contact), and the paint pots ``4 / 4`` touch only movable objects (the fingers close
through their rims). Marks and decorations do not collide.

MuJoCo quaternions are scalar-first; they are converted here, at the boundary.
"""

from __future__ import annotations

from ..robots.sim.cameras import look_at_orientation  # first: chooses MUJOCO_GL before mujoco loads
from ..robots.sim.model import HIDDEN_GEOM_GROUP

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from ..errors import ConfigError  # noqa: E402
from ..core.geometry import quaternions_xyzw_to_wxyz  # noqa: E402
from ..tasks import painting, relocation  # noqa: E402
from ..tasks.movables import Movable  # noqa: E402
from ..tasks.rules import TaskRules  # noqa: E402
from ..tasks.scenes import Box, Opening, Rectangle  # noqa: E402
from .drum_machine import add_drum_machine  # noqa: E402
from .mujoco_parts import CARRIED, DECORATION, FURNITURE, OBJECTS_ONLY, Contact, add_box, add_cylinder  # noqa: E402

__all__ = [
    "Contact",
    "FURNITURE",
    "CARRIED",
    "OBJECTS_ONLY",
    "DECORATION",
    "GRASP_WELD_PREFIX",
    "TASK_CAMERAS",
    "add_task_scene",
    "add_box",
    "add_furniture",
    "add_drum_machine",
    "add_movable",
]

#: Name of the weld equality that holds movable ``NAME`` in the hand: ``GRASP_WELD_PREFIX + NAME``.
GRASP_WELD_PREFIX = "grasp_"

#: Stiffness of the grasp weld (MuJoCo ``solref``: time constant 10 ms, critically damped).
GRASP_SOLREF = (0.01, 1.0)

#: Where the ``"task"`` camera of each scene is and what it looks at, metres: an overview that
#: shows the objects and their goal (for painting the front camera, at the user, sees only the
#: back of the board).
TASK_CAMERAS = {
    "relocation": ((1.15, 0.0, 1.25), (0.45, 0.0, 0.42)),
    "painting": ((0.0, -0.9, 1.3), (0.60, -0.10, 0.55)),
    "laundry": ((1.05, -0.85, 1.05), (0.45, 0.05, 0.35)),
}

_WOOD = (0.62, 0.47, 0.33, 1.0)
_DARK_WOOD = (0.40, 0.28, 0.18, 1.0)
_WHITE = (0.93, 0.94, 0.95, 1.0)
_WICKER = (0.74, 0.60, 0.40, 1.0)
_CERAMIC = (0.96, 0.96, 0.94, 1.0)
_PAPER = (0.99, 0.99, 0.97, 1.0)
_MARK = (0.98, 0.93, 0.55, 1.0)

_FURNITURE_COLOURS = {
    "right_table": _WOOD,
    "left_table": _WOOD,
    "brush_table": _WOOD,
    "brush_holder": _DARK_WOOD,
    "board": (0.85, 0.86, 0.84, 1.0),
    "easel": _DARK_WOOD,
    "basket": _WICKER,
    "washing_machine": _WHITE,
}

# Paint pots (on the brush holder) and palette plate, metres.
_POT_CAVITY, _POT_WALL, _POT_RIM_ABOVE_FLOOR = 0.02, 0.003, 0.02
_POT_DIAMETER = 0.028
_PLATE_DIAMETER, _PLATE_HEIGHT, _BLOB_DIAMETER = 0.12, 0.008, 0.024




def add_furniture(spec: mujoco.MjSpec, box: Box, rgba) -> None:
    """Add a fixed box: solid, or an open-top container (floor and four walls) if it has walls.

    Parameters
    ----------
    spec : mujoco.MjSpec
    box : Box
    rgba : sequence of 4 float
    """
    world = spec.worldbody
    if box.wall_thickness == 0.0:
        add_box(world, box.center, box.size, rgba, name=box.name)
        return
    t = box.wall_thickness
    (cx, cy, _), (sx, sy, sz) = box.center, box.size
    low = box.lower
    wall_height = sz - t
    wall_z = low[2] + t + wall_height / 2
    add_box(world, (cx, cy, low[2] + t / 2), (sx, sy, t), rgba, name=f"{box.name}_floor")
    for side, x in (("xmin", low[0] + t / 2), ("xmax", low[0] + sx - t / 2)):
        add_box(world, (x, cy, wall_z), (t, sy, wall_height), rgba, name=f"{box.name}_{side}")
    for side, y in (("ymin", low[1] + t / 2), ("ymax", low[1] + sy - t / 2)):
        add_box(world, (cx, y, wall_z), (sx - 2 * t, t, wall_height), rgba, name=f"{box.name}_{side}")



def add_movable(spec: mujoco.MjSpec, movable: Movable, position, orientation, hand_body: str) -> None:
    """Add a free body for a movable object and its (inactive) grasp weld to the hand.

    Parameters
    ----------
    spec : mujoco.MjSpec
    movable : Movable
    position : sequence of 3 float
        Initial body origin, metres (the reference configuration ``qpos0``).
    orientation : sequence of 4 float
        Initial orientation, scalar-last quaternion.
    hand_body : str
        The robot body the weld holds the object to.
    """
    body = spec.worldbody.add_body(
        name=movable.name, pos=list(position), quat=quaternions_xyzw_to_wxyz(np.asarray(orientation)).tolist()
    )
    body.add_freejoint(name=f"{movable.name}_free")
    volumes = np.array([np.prod(p.extent) * (np.pi / 4 if p.shape == "cylinder" else 1.0) for p in movable.parts])
    for k, (part, volume) in enumerate(zip(movable.parts, volumes)):
        half = part.half
        geom_type, size = (
            (mujoco.mjtGeom.mjGEOM_BOX, half.tolist())
            if part.shape == "box"
            else (mujoco.mjtGeom.mjGEOM_CYLINDER, [half[0], half[2], 0.0])
        )
        body.add_geom(
            name=f"{movable.name}_part{k}",
            type=geom_type,
            size=size,
            pos=list(part.offset),
            rgba=list(part.rgba),
            mass=movable.mass * volume / volumes.sum(),
            contype=CARRIED.contype,
            conaffinity=CARRIED.conaffinity,
        )
    # Weld data: anchor (in the hand), relative position and quaternion, torque scale, flag.
    # The episode writes the real relative pose when it switches the weld on.
    spec.add_equality(
        name=GRASP_WELD_PREFIX + movable.name,
        type=mujoco.mjtEq.mjEQ_WELD,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1=movable.name,
        name2=hand_body,
        active=False,
        solref=list(GRASP_SOLREF),
        data=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0],
    )


def _add_zone_marks(spec: mujoco.MjSpec, zones: tuple[Rectangle, ...]) -> None:
    for zone in zones:
        center = np.asarray(zone.center) + [0.0, 0.0, 0.0005]
        size = (zone.size[0], zone.size[1], 0.001)
        add_box(spec.worldbody, center, size, _MARK, DECORATION, name=f"{zone.name}_mark")


def _add_pots(spec: mujoco.MjSpec, holder_top: float) -> None:
    world = spec.worldbody
    rim = painting.POT_FLOOR + _POT_RIM_ABOVE_FLOOR
    outer = _POT_CAVITY + 2 * _POT_WALL
    for k, (x, y, floor) in enumerate(painting.POT_SLOTS):
        add_box(world, (x, y, (holder_top + floor) / 2), (outer, outer, floor - holder_top), _CERAMIC, OBJECTS_ONLY,
                name=f"pot{k}_floor", group=HIDDEN_GEOM_GROUP)
        wall_z = floor + _POT_RIM_ABOVE_FLOOR / 2
        offset = (_POT_CAVITY + _POT_WALL) / 2
        walls = [(-offset, 0, _POT_WALL, outer), (offset, 0, _POT_WALL, outer),
                 (0, -offset, outer, _POT_WALL), (0, offset, outer, _POT_WALL)]
        for side, (dx, dy, sx, sy) in enumerate(walls):
            add_box(world, (x + dx, y + dy, wall_z), (sx, sy, _POT_RIM_ABOVE_FLOOR), _CERAMIC, OBJECTS_ONLY,
                    name=f"pot{k}_wall{side}", group=HIDDEN_GEOM_GROUP)
        add_cylinder(world, (x, y, (holder_top + rim) / 2), _POT_DIAMETER, rim - holder_top, _CERAMIC, name=f"pot{k}")


def _add_plate(spec: mujoco.MjSpec) -> None:
    x, y, z = painting.PLATE_CENTER
    world = spec.worldbody
    plate_center = (x, y, z + _PLATE_HEIGHT / 2)
    add_cylinder(world, plate_center, _PLATE_DIAMETER, _PLATE_HEIGHT, _CERAMIC, FURNITURE, name="plate")
    for k, rgb in enumerate(painting.PAINT_COLOURS.values()):
        angle = 2 * np.pi * k / len(painting.PAINT_COLOURS)
        center = (x + 0.03 * np.cos(angle), y + 0.03 * np.sin(angle), z + _PLATE_HEIGHT + 0.001)
        add_cylinder(world, center, _BLOB_DIAMETER, 0.002, (*rgb, 1.0), name=f"plate_paint{k}")


def _add_sheet(spec: mujoco.MjSpec, sheet: Rectangle) -> None:
    normal = np.asarray(sheet.normal, dtype=float)
    thickness = 0.001
    center = np.asarray(sheet.center) + normal * thickness / 2
    size = np.asarray(sheet.size, dtype=float) + np.abs(normal) * thickness
    add_box(spec.worldbody, center, size, _PAPER, DECORATION, name="paper")


def _opening_on(box: Box, surfaces) -> Opening | None:
    """The opening whose centre lies on the surface of ``box``, if any."""
    for surface in surfaces:
        if isinstance(surface, Opening):
            center = np.asarray(surface.center)
            inside = np.all((center >= box.lower - 1e-9) & (center <= box.upper + 1e-9))
            on_face = np.any(np.isclose(center, box.lower) | np.isclose(center, box.upper))
            if inside and on_face:
                return surface
    return None


def _add_light_and_camera(spec: mujoco.MjSpec, task: str) -> None:
    """A light from the robot's right (the faces toward -x and -y, e.g. the board and the drum
    door, get no light from the robot model's top and fill lights) and the ``"task"`` camera."""
    spec.worldbody.add_light(
        name="task_side", pos=[-0.5, -1.2, 1.6], dir=[0.55, 0.55, -0.6], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.35, 0.35, 0.35], castshadow=False,
    )
    position, target = TASK_CAMERAS[task]
    orientation = look_at_orientation(np.asarray(position), np.asarray(target))
    quat = quaternions_xyzw_to_wxyz(orientation).tolist()
    spec.worldbody.add_camera(name="task", pos=list(position), quat=quat, fovy=55.0)


def _hand_body(spec: mujoco.MjSpec, ee_site: str) -> str:
    site = spec.site(ee_site)
    if site is None:
        raise ConfigError(
            f"the robot model has no end-effector site {ee_site!r}",
            "task scene",
            "Pass the robot's end-effector site name as ee_site",
        )
    return site.parent.name


def add_task_scene(
    spec: mujoco.MjSpec,
    rules: TaskRules,
    positions: np.ndarray,
    orientations: np.ndarray,
    ee_site: str = "ee",
) -> None:
    """Add a study task's scene to a robot's spec (use it as the ``scene`` hook of a SimRobot).

    Parameters
    ----------
    spec : mujoco.MjSpec
        The robot's spec, before compiling.
    rules : TaskRules
        The task (:func:`canalsa.tasks.rules.task_rules`).
    positions : ndarray, shape (N, 3)
        Start positions of ``rules.movables``, metres: their reference configuration ``qpos0``.
    orientations : ndarray, shape (N, 4)
        Start orientations, scalar-last quaternions.
    ee_site : str
        The robot's end-effector site; the grasp welds hold objects to the body carrying it.

    Raises
    ------
    ConfigError
        If the robot has no site ``ee_site``.
    """
    hand = _hand_body(spec, ee_site)
    fixed = rules.scene
    _add_light_and_camera(spec, rules.task)
    for box in fixed.boxes:
        colour = _FURNITURE_COLOURS.get(box.name, _WHITE)
        opening = _opening_on(box, fixed.surfaces)
        if opening is None:
            add_furniture(spec, box, colour)
        else:
            add_drum_machine(spec, box, opening, colour)
    if rules.task == "relocation":
        _add_zone_marks(spec, relocation.TARGET_ZONES)
    elif rules.task == "painting":
        _add_pots(spec, fixed.box("brush_holder").top)
        _add_plate(spec)
        _add_sheet(spec, painting.SHEET)
    for movable, position, orientation in zip(rules.movables, positions, orientations):
        add_movable(spec, movable, position, orientation, hand)

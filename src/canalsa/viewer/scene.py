"""The 3-D scene of the viewer: canal, robot, end-effector markers, mapping arrows, task objects.

:class:`SceneDrawing` adds everything to a viser server once and then moves it on
:meth:`SceneDrawing.update`. Scene node names (the keys of :attr:`SceneDrawing.handles`):

=========================  ==================================================================
``/canal/directrix``       the canal's centre curve
``/canal/rings``           the boundary of every k-th disk
``/canal/disks``           the same disks, translucent
``/current/ring``          the current disk's boundary, highlighted (with ``/current/fill``)
``/current/axes``          its correction axes ``x_s`` (red) and ``y_s`` (green), radius long
``/current/reach``         how far a reach may go on it (``radius + reach``), shown while reaching
``/mapping/arrows``        where stick right (orange) and forward (purple) move the tool; hidden in orientation mode
``/mapping/right_label``   and ``/mapping/forward_label``: their names at the arrow tips
``/ee/commanded``          the commanded tool pose (frame with an orange dot)
``/ee/actual``             the measured tool pose (frame with a blue dot)
``/robot``                 the robot model (URDF), posed by the measured joint positions
``/scene/...``             the task's boxes, surfaces and objects
=========================  ==================================================================

Quaternions arrive scalar-last ``(x, y, z, w)`` (canalsa's convention) and go to viser
scalar-first ``(w, x, y, z)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import viser
import yourdfpy
from viser.extras import ViserUrdf

from ..core.canal import Canal
from ..control.command import Command, ControlMode
from ..errors import ConfigError
from ..core.geometry import quaternions_xyzw_to_wxyz
from ..tasks.scenes import Box, Opening, Rectangle, Scene
from .disk_drawing import UNIT_CIRCLE, disk_fans, disk_wxyz, ring_segments
from .urdf import default_urdf_path, load_urdf

__all__ = [
    "DISKS_SHOWN",
    "ARROW_LENGTH",
    "LABEL_DISTANCE",
    "SceneDrawing",
    "default_urdf_path",
    "load_urdf",
    "ring_segments",
]

#: About how many disks of the canal are drawn (every k-th, k chosen to match).
DISKS_SHOWN = 40

#: Length of the stick-right and stick-forward arrows, metres.
ARROW_LENGTH = 0.15

#: Where each arrow's label sits, in arrow lengths from the tool: beyond the head, so the two
#: labels stay apart and off the tool whatever the view.
LABEL_DISTANCE = 1.35

_CANAL_BLUE = (40, 110, 200)
_CURRENT = (255, 170, 0)
_REACH = (214, 39, 40)
_RIGHT = (255, 127, 14)
_FORWARD = (148, 103, 189)
_X_AXIS = (214, 39, 40)
_Y_AXIS = (44, 160, 44)
_COMMANDED = (255, 127, 14)
_ACTUAL = (31, 119, 180)
_FURNITURE = (176, 150, 120)
_OBJECT = (220, 60, 60)
_SURFACE = (60, 180, 90)
_OPENING = (40, 40, 40)


def _object_colour(pose) -> tuple[int, int, int]:
    """RGB 0-255 of an object given as ``(position, orientation, size[, colour])`` (colour each
    in [0, 1]); the default object red without one."""
    if len(pose) < 4:
        return _OBJECT
    colour = np.clip(np.asarray(pose[3], dtype=float)[:3], 0.0, 1.0)
    if colour.shape != (3,) or not np.all(np.isfinite(colour)):
        raise ConfigError(f"object colour {pose[3]!r} is not three numbers in [0, 1]", "viewer scene_objects", "Give (r, g, b)")
    return tuple(int(round(255 * c)) for c in colour)



class SceneDrawing:
    """Everything the viewer draws in 3-D, added once, moved by :meth:`update`.

    Parameters
    ----------
    server : viser.ViserServer
    canal : Canal
    scene : Scene, optional
        The task set-up (:func:`canalsa.tasks.scene`): its boxes, surfaces and objects.
    urdf : yourdfpy.URDF, optional
        The robot model; without one only the end-effector markers show the robot.
    disk_every : int, optional
        Draw every k-th disk; by default about :data:`DISKS_SHOWN` of them.
    reach : float
        How far past the edge a reach may go, m (``ControllerConfig.reach``): the radius of the
        ring shown around the current disk while the user reaches.

    Attributes
    ----------
    handles : dict of str to viser.SceneNodeHandle
        The scene nodes by name (see the module notes).
    """

    def __init__(
        self,
        server: viser.ViserServer,
        canal: Canal,
        scene: Scene | None = None,
        urdf: yourdfpy.URDF | None = None,
        disk_every: int | None = None,
        reach: float = 0.15,
    ):
        self._reach = float(reach)
        if disk_every is not None and (isinstance(disk_every, bool) or not isinstance(disk_every, int) or disk_every < 1):
            raise ConfigError(f"disk_every = {disk_every!r} is not a positive integer", "viewer", "Use e.g. 5")
        self._server = server
        self._canal = canal
        self.disk_every = disk_every or max(1, math.ceil(canal.n_disks / DISKS_SHOWN))
        self.handles: dict[str, viser.SceneNodeHandle] = {}
        self._current_index = -1
        self._add_canal()
        self._add_markers()
        if scene is not None:
            self._add_task_scene(scene)
        self._urdf: ViserUrdf | None = None
        self._joint_limits = np.zeros((0, 2))
        if urdf is not None:
            self._add("/robot", server.scene.add_frame("/robot", show_axes=False, visible=False))
            self._urdf = ViserUrdf(server, urdf, root_node_name="/robot")
            limits = self._urdf.get_actuated_joint_limits().values()
            self._joint_limits = np.array([(lo or 0.0, hi or 0.0) for lo, hi in limits], dtype=float)

    @property
    def has_robot_model(self) -> bool:
        """Whether a robot model (URDF) is drawn."""
        return self._urdf is not None

    # -- static content ------------------------------------------------------------------------

    def _add(self, name: str, handle: viser.SceneNodeHandle) -> viser.SceneNodeHandle:
        self.handles[name] = handle
        return handle

    def _add_canal(self) -> None:
        scene, canal = self._server.scene, self._canal
        centers = canal.centers
        self._add(
            "/canal/directrix",
            scene.add_line_segments(
                "/canal/directrix", np.stack([centers[:-1], centers[1:]], axis=1), _CANAL_BLUE, thickness=0.004
            ),
        )
        shown = np.arange(0, canal.n_disks, self.disk_every)
        if shown[-1] != canal.n_disks - 1:
            shown = np.r_[shown, canal.n_disks - 1]
        args = canal.centers[shown], canal.x_axes[shown], canal.y_axes[shown], canal.radii[shown]
        self._add("/canal/rings", scene.add_line_segments("/canal/rings", ring_segments(*args), _CANAL_BLUE, thickness=0.0015))
        vertices, faces = disk_fans(*args)
        self._add(
            "/canal/disks",
            scene.add_mesh_simple(
                "/canal/disks", vertices, faces, color=_CANAL_BLUE, opacity=0.12, side="double", cast_shadow=False,
                receive_shadow=False,
            ),
        )
        self.disks_shown = shown
        """ndarray of int: indices of the drawn disks."""

    def _add_markers(self) -> None:
        scene = self._server.scene
        unit = UNIT_CIRCLE
        circle = np.stack([unit[:-1], unit[1:]], axis=1)
        self._add("/current", scene.add_frame("/current", show_axes=False))
        self._add("/current/ring", scene.add_line_segments("/current/ring", circle, _CURRENT, thickness=0.004))
        self._add("/current/reach", scene.add_line_segments("/current/reach", circle, _REACH, thickness=0.002))
        self.handles["/current/reach"].visible = False
        vertices, faces = disk_fans(np.zeros((1, 3)), np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]), np.ones(1))
        self._add(
            "/current/fill",
            scene.add_mesh_simple(
                "/current/fill", vertices, faces, color=_CURRENT, opacity=0.25, side="double", cast_shadow=False,
                receive_shadow=False,
            ),
        )
        zero = np.zeros((2, 2, 3))
        self._add(
            "/current/axes",
            scene.add_arrows(
                "/current/axes", zero, np.array([_X_AXIS, _Y_AXIS]), shaft_radius=0.002, head_radius=0.005,
                head_length=0.012,
            ),
        )
        self._add(
            "/mapping/arrows",
            scene.add_arrows(
                "/mapping/arrows", zero, np.array([_RIGHT, _FORWARD]), shaft_radius=0.007,
                head_radius=0.018, head_length=0.035,
            ),
        )
        self._add("/mapping/right_label", scene.add_label("/mapping/right_label", "stick right ▶", anchor="center-center"))
        self._add("/mapping/forward_label", scene.add_label("/mapping/forward_label", "stick forward ▲", anchor="center-center"))
        for name, colour in (("/ee/commanded", _COMMANDED), ("/ee/actual", _ACTUAL)):
            self._add(
                name,
                scene.add_frame(name, axes_length=0.05, axes_radius=0.003, origin_radius=0.012, origin_color=colour),
            )
        self.handles["/ee/actual"].visible = False
        for name in ("/current", "/mapping/arrows", "/mapping/right_label", "/mapping/forward_label", "/ee/commanded"):
            self.handles[name].visible = False

    def _add_task_scene(self, scene: Scene) -> None:
        for box in scene.boxes:
            self._add_box(f"/scene/boxes/{box.name}", box, _FURNITURE)
        for surface in scene.surfaces:
            self._add_surface(surface)
        for obj in scene.objects:
            self._add_box(f"/scene/objects/{obj.name}", obj, _OBJECT)

    def _add_box(self, name: str, box: Box, colour: tuple[int, int, int]) -> None:
        scene = self._server.scene
        if box.wall_thickness == 0.0:
            self._add(name, scene.add_box(name, colour, tuple(box.size), position=tuple(box.center)))
            return
        self._add(name, scene.add_frame(name, show_axes=False, position=tuple(box.center)))
        size, wall = np.asarray(box.size), box.wall_thickness
        parts = {
            "floor": ((0.0, 0.0, (wall - size[2]) / 2), (size[0], size[1], wall)),
            "wall_x_low": (((wall - size[0]) / 2, 0.0, 0.0), (wall, size[1], size[2])),
            "wall_x_high": (((size[0] - wall) / 2, 0.0, 0.0), (wall, size[1], size[2])),
            "wall_y_low": ((0.0, (wall - size[1]) / 2, 0.0), (size[0], wall, size[2])),
            "wall_y_high": ((0.0, (size[1] - wall) / 2, 0.0), (size[0], wall, size[2])),
        }
        for part, (offset, dimensions) in parts.items():
            scene.add_box(f"{name}/{part}", colour, dimensions, position=offset)

    def _add_surface(self, surface: Rectangle | Opening) -> None:
        scene, name = self._server.scene, f"/scene/surfaces/{surface.name}"
        if isinstance(surface, Rectangle):
            normal = np.asarray(surface.normal, dtype=float)
            dimensions = np.where(np.asarray(surface.size) == 0.0, 0.002, surface.size)
            centre = np.asarray(surface.center) + 0.001 * normal  # just in front of its table or board
            self._add(name, scene.add_box(name, _SURFACE, tuple(dimensions), opacity=0.6, position=tuple(centre)))
            return
        normal = np.asarray(surface.normal, dtype=float)
        helper = np.array([0.0, 0.0, 1.0]) if abs(normal[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        x = np.cross(helper, normal)
        x /= np.linalg.norm(x)
        y = np.cross(normal, x)
        centre = np.asarray(surface.center, dtype=float)[None] + 0.002 * normal
        vertices, faces = disk_fans(centre, x[None], y[None], np.array([surface.radius]))
        self._add(name, scene.add_mesh_simple(name, vertices, faces, color=_OPENING, side="double", opacity=0.85))

    # -- per-tick content ----------------------------------------------------------------------

    def update(self, command: Command, robot_state=None, scene_objects: Mapping | None = None) -> None:
        """Move the markers to ``command``, the robot to ``robot_state`` and the objects.

        Parameters
        ----------
        command : Command
        robot_state : RobotState, optional
            Measured pose, gripper and joint positions (:class:`canalsa.robots.RobotState`).
        scene_objects : mapping of str to tuple, optional
            Object name to ``(position, orientation)`` or ``(position, orientation, size[,
            colour])``: position shape (3,) metres, orientation scalar-last quaternion shape
            (4,), size the box's full edge lengths shape (3,) metres, colour RGB each in
            [0, 1]. The size (and colour) is needed the first time a name not in the task
            scene's objects appears.

        Raises
        ------
        ConfigError
            If the robot state's joint positions do not fit the robot model, or an unknown
            object comes without a size.
        """
        self._show_current_disk(command)
        self.handles["/current/reach"].visible = command.reaching
        self._show_mapping(command)
        commanded = self.handles["/ee/commanded"]
        commanded.position = command.position
        commanded.wxyz = quaternions_xyzw_to_wxyz(command.orientation)
        commanded.visible = True
        if robot_state is not None:
            self._show_robot(robot_state)
        if scene_objects:
            self._show_objects(scene_objects)

    def _show_current_disk(self, command: Command) -> None:
        if command.disk_index == self._current_index:
            return
        self._current_index = command.disk_index
        canal, i = self._canal, command.disk_index
        centre, radius = canal.centers[i], float(canal.radii[i])
        frame = self.handles["/current"]
        frame.position = centre
        frame.wxyz = disk_wxyz(canal.x_axes[i], canal.y_axes[i])
        frame.visible = True
        self.handles["/current/ring"].scale = radius
        self.handles["/current/fill"].scale = radius
        self.handles["/current/reach"].scale = radius + self._reach
        origin = [0.0, 0.0, 0.0]
        self.handles["/current/axes"].points = np.array([[origin, [radius, 0.0, 0.0]], [origin, [0.0, radius, 0.0]]])

    def _show_mapping(self, command: Command) -> None:
        start = np.asarray(command.position, dtype=float)
        right = ARROW_LENGTH * np.asarray(command.mapped_axes.displacement(1.0, 0.0), dtype=float)
        forward = ARROW_LENGTH * np.asarray(command.mapped_axes.displacement(0.0, 1.0), dtype=float)
        arrows = self.handles["/mapping/arrows"]
        arrows.points = np.array([[start, start + right], [start, start + forward]])
        moving = command.mode == ControlMode.POSITION  # in orientation mode the stick tilts the tool
        arrows.visible = moving
        for name, arrow in (("/mapping/right_label", right), ("/mapping/forward_label", forward)):
            self.handles[name].position = start + LABEL_DISTANCE * arrow
            self.handles[name].visible = moving

    def _show_robot(self, state) -> None:
        actual = self.handles["/ee/actual"]
        actual.position = np.asarray(state.position, dtype=float)
        actual.wxyz = quaternions_xyzw_to_wxyz(state.orientation)
        actual.visible = True
        if self._urdf is None:
            return
        self._urdf.update_cfg(self.joint_configuration(state.joint_positions, state.gripper))
        self.handles["/robot"].visible = True

    def joint_configuration(self, joint_positions: np.ndarray, gripper: float) -> np.ndarray:
        """The model's actuated joint values for measured arm joints and gripper closure.

        The arm joints come first in the model's actuated joints; any remaining ones are taken
        as gripper fingers, open (0) at their upper limit and closed (1) at their lower limit,
        as on the Franka Panda.

        Parameters
        ----------
        joint_positions : ndarray, shape (n_arm,)
        gripper : float
            Closure in [0, 1].

        Returns
        -------
        ndarray, shape (n_actuated,)
        """
        joints = np.asarray(joint_positions, dtype=float)
        n_fingers = len(self._joint_limits) - len(joints)
        if n_fingers < 0:
            raise ConfigError(
                f"the robot state has {len(joints)} joint positions, the robot model only "
                f"{len(self._joint_limits)} actuated joints",
                "viewer",
                "Pass the URDF of the robot that is running (Viewer(urdf=...))",
            )
        closure = min(max(float(gripper), 0.0), 1.0)
        lower, upper = self._joint_limits[len(joints) :].T
        return np.r_[joints, upper - closure * (upper - lower)]

    def _show_objects(self, scene_objects: Mapping) -> None:
        for name, pose in scene_objects.items():
            node = f"/scene/objects/{name}"
            if node not in self.handles:
                if len(pose) < 3:
                    raise ConfigError(
                        f"object {name!r} is not in the task scene and comes without a size",
                        "viewer scene_objects",
                        "Give it as (position, orientation, size) the first time",
                    )
                size = tuple(float(v) for v in pose[2])
                self._add(node, self._server.scene.add_box(node, _object_colour(pose), size))
            handle = self.handles[node]
            handle.position = np.asarray(pose[0], dtype=float)
            handle.wxyz = quaternions_xyzw_to_wxyz(pose[1])

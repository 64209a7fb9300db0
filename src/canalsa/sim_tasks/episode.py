"""One run of a study task in the simulator: seeded start layout, simplified grasp, score.

>>> episode = make_episode("relocation", seed=3)        # cubes shuffled with seed 3
>>> robot = GuardedRobot(SimRobot(scene=episode.add_to_spec))  # the task's scene, the envelope
>>> episode.attach(robot)
>>> # every control tick, after the robot moved:
>>> state = robot.command(command.position, command.orientation, command.gripper, dt)
>>> episode.step(state, command)
>>> episode.score()                                      # TaskScore(value=..., maximum=3.0, ...)

``TaskEpisode.simulated("relocation", seed=3)`` does the first three lines.

**Simplified grasp.** The gripper does not hold objects by friction. When the gripper is closed
(the command asks for closed *and* the fingers have closed at least half way) and holds nothing,
the object nearest to the tool centre point whose surface is within
:data:`~canalsa.tasks.movables.GRASP_REACH` (3 cm) is attached to the hand: a MuJoCo weld
equality between the object and the hand is switched on, holding the relative pose they had at
that instant. When the command opens the gripper the weld is switched off and the object falls
under physics. Objects never touch the robot's links (see :mod:`canalsa.sim_tasks.mujoco_scenes`), so
the fingers close through them. The rule is deterministic: the same motion gives the same grasps.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from ..robots.sim import PANDA, SimRobot  # first: chooses MUJOCO_GL before mujoco loads

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from ..core.canal import Canal  # noqa: E402
from ..control.controller_config import ControllerConfig  # noqa: E402
from ..errors import ConfigError  # noqa: E402
from ..core.geometry import quaternions_wxyz_to_xyzw, quaternions_xyzw_to_wxyz  # noqa: E402
from ..robots import GuardedRobot, RobotState  # noqa: E402
from ..tasks.movables import GRASP_REACH, nearest_within  # noqa: E402
from ..tasks.painting import PaintCanvas  # noqa: E402
from ..tasks.rules import TaskRules, task_rules  # noqa: E402
from ..tasks.scenes import TASKS  # noqa: E402
from ..tasks.score import TaskScore  # noqa: E402
from .mujoco_scenes import GRASP_WELD_PREFIX, add_task_scene  # noqa: E402

#: Column order taking MuJoCo's scalar-first quaternions to scalar-last.
_XYZW = [1, 2, 3, 0]

__all__ = ["TaskEpisode", "PaintingEpisode", "make_episode", "GRIPPER_CLOSED"]

#: A commanded or measured gripper closure at or above this counts as closed (0 open, 1 closed).
GRIPPER_CLOSED = 0.5

#: How long :meth:`TaskEpisode.approach_start` holds at the start, seconds.
SETTLE_TIME = 0.3


def make_episode(task: str, seed: int = 0, ee_site: str = PANDA.ee_site) -> "TaskEpisode":
    """The episode of a study task (a :class:`PaintingEpisode` for painting), not yet attached.

    Parameters
    ----------
    task : str
        One of :data:`canalsa.tasks.TASKS`.
    seed : int
        Seed of the start layout.
    ee_site : str
        The robot's end-effector site (the tool centre point; the grasp welds hold objects to
        the body carrying it).

    Raises
    ------
    ConfigError
        If ``task`` is not one of :data:`canalsa.tasks.TASKS`.
    """
    kind = PaintingEpisode if task == "painting" else TaskEpisode
    return kind(task, seed, ee_site)


class TaskEpisode:
    """A study task on a simulated robot: layout, grasps, task logic and score.

    Build the robot with :meth:`add_to_spec` as its scene hook, then :meth:`attach` it (or use
    :meth:`simulated`). Objects start at the layout of ``seed``; ``robot.reset()`` puts them
    back there (it is their reference configuration), :meth:`reset` also starts a new episode.

    Parameters
    ----------
    task : str
        One of :data:`canalsa.tasks.TASKS`.
    seed : int
        Seed of the start layout.
    ee_site : str
        The robot's end-effector site.

    Attributes
    ----------
    rules : TaskRules
        The task's objects, layout and score.
    seed : int
        Seed of the current layout.
    robot : SimRobot or None
        The attached robot.
    """

    def __init__(self, task: str, seed: int = 0, ee_site: str = PANDA.ee_site):
        self.rules: TaskRules = task_rules(task)
        self.seed = seed
        self.robot: SimRobot | None = None
        self._ee_site = ee_site
        self._start = self._layout(seed)
        self._held: int | None = None

    @classmethod
    def simulated(cls, task: str, seed: int = 0, **robot_options) -> "TaskEpisode":
        """A new :class:`SimRobot` with the task's scene, attached to a new episode.

        Parameters
        ----------
        task : str
            One of :data:`canalsa.tasks.TASKS`.
        seed : int
            Seed of the start layout.
        **robot_options
            Passed to :class:`SimRobot` (``ik=``, ``timestep=``, ``front_view=``, ...).
        """
        ee_site = robot_options.get("ee_site") or robot_options.get("description", PANDA).ee_site
        episode = make_episode(task, seed, ee_site)
        episode.attach(GuardedRobot(SimRobot(scene=episode.add_to_spec, **robot_options)))
        return episode

    def add_to_spec(self, spec: mujoco.MjSpec) -> None:
        """Scene hook for :class:`SimRobot`: furniture, fixtures and objects at the start layout."""
        add_task_scene(spec, self.rules, *self._start, ee_site=self._ee_site)

    def attach(self, robot: SimRobot) -> None:
        """Run this episode on ``robot``, built with :meth:`add_to_spec` as its scene hook.

        Raises
        ------
        ConfigError
            If the robot's model lacks the task's objects (it was built with another scene).
        """
        model = robot.model
        names = [movable.name for movable in self.rules.movables]
        missing = [name for name in names if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) < 0]
        if missing:
            raise ConfigError(
                f"the robot's scene has no {', '.join(missing)}",
                f"{self.rules.task} episode",
                "Build the robot with SimRobot(scene=episode.add_to_spec), or use TaskEpisode.simulated(task)",
            )
        self.robot = robot
        self._bodies = np.array([model.body(name).id for name in names])
        joints = model.body_jntadr[self._bodies]
        self._qpos = model.jnt_qposadr[joints]
        self._welds = np.array([model.equality(GRASP_WELD_PREFIX + name).id for name in names])
        self._held = None

    # --- the episode ------------------------------------------------------------------------

    def reset(self, seed: int | None = None) -> RobotState:
        """Start again: robot home, gripper open and empty, objects at the start layout.

        Parameters
        ----------
        seed : int, optional
            A new layout from this seed (the same seed gives the same layout); None keeps the
            current one.

        Returns
        -------
        RobotState
            The robot's state after the reset.
        """
        robot = self._robot()
        if seed is not None:
            self.seed = seed
            self._start = self._layout(seed)
        qpos0 = robot.model.qpos0
        for address, position, orientation in zip(self._qpos, *self._start):
            qpos0[address : address + 3] = position
            qpos0[address + 3 : address + 7] = quaternions_xyzw_to_wxyz(orientation)
        state = robot.reset()
        self.rules.reset()
        self._held = None
        return state

    def approach_entry(self, canal: Canal) -> float:
        """Where the approach joins ``canal``, m along it: the top of the start's straight stretch.

        A straight move from the home pose to the start can sweep the hand through furniture
        (in the laundry scene, through the basket's wall); joining the canal at the top of the
        start target's straight stretch, then going down the canal, clears it.
        """
        return min(self.rules.scene.start.clearance, canal.length)

    def approach_start(
        self,
        canal: Canal,
        dt: float = 0.01,
        config: ControllerConfig | None = None,
        should_stop: Callable[[], bool] | None = None,
    ) -> RobotState:
        """Drive the robot to the canal's start by a path that clears the furniture.

        Straight to the disk at :meth:`approach_entry`, turning the hand on the way, then down
        the canal to ``s = 0``, at the approach speeds of ``config``
        (:func:`canalsa.control.approach.approach_poses`), and holds there for a moment. The
        attached robot should be guarded (:class:`canalsa.robots.GuardedRobot`; the
        evaluation and the command line attach one), so the envelope limits these poses too.

        Parameters
        ----------
        canal : Canal
            The canal the controller will run (its start should be the task's start target).
        dt : float
            Command period, seconds.
        config : ControllerConfig, optional
            ``approach_speed`` and ``approach_angular_speed``; the defaults when omitted.
        should_stop : callable() -> bool, optional
            Polled before each command; when it is true the approach ends where the robot is
            (SIGINT and SIGTERM, :mod:`canalsa.stop_signals`).

        Returns
        -------
        RobotState
            At the start, gripper open (where the robot stopped, if it was stopped).
        """
        from ..control.approach import approach_poses

        robot = self._robot()
        state = robot.state()
        start = canal.disk_at(0.0)
        goal = (np.asarray(start.center), np.asarray(start.orientation))
        config = config if config is not None else ControllerConfig()
        poses = approach_poses(canal, (state.position, state.orientation), goal, config, dt, self.approach_entry(canal))
        poses += [goal] * int(round(SETTLE_TIME / dt))
        for position, orientation in poses:
            if should_stop is not None and should_stop():
                break
            state = robot.command(position, orientation, 0.0, dt)
            self.step(state, 0.0)
        return state

    def step(self, state: RobotState, command) -> None:
        """Update the task after one control tick: grasp or release, then the task's own logic.

        Parameters
        ----------
        state : RobotState
            What the robot returned from this tick's command.
        command : Command or float
            The controller's command on this tick (its ``gripper`` is used), or just the
            commanded gripper closure (0 open, 1 closed).
        """
        data = self._robot().data
        gripper = float(getattr(command, "gripper", command))
        if self._held is not None and not data.eq_active[self._welds[self._held]]:
            self._held = None  # the robot was reset behind the episode's back
        if self._held is not None and gripper < GRIPPER_CLOSED:
            data.eq_active[self._welds[self._held]] = 0
            self._held = None
        elif self._held is None and gripper >= GRIPPER_CLOSED and state.gripper >= GRIPPER_CLOSED:
            self._grasp(state.position)
        if self.rules.observes:
            self.rules.observe(*self.body_poses(), self._held)

    def score(self) -> TaskScore:
        """The task's success measure now (objects in the gripper do not count)."""
        return self.rules.score(*self.body_poses(), self._held)

    @property
    def done(self) -> bool:
        """Whether the score has reached its maximum."""
        return self.score().complete

    @property
    def held(self) -> str | None:
        """Name of the object in the gripper, or None."""
        return None if self._held is None else self.rules.movables[self._held].name

    def object_poses(self) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, float, float]]]:
        """Bounding box and colour of every object now, by name (what the viewer draws).

        Returns
        -------
        dict of str to (center, orientation, size, colour)
            ``center`` shape (3,), metres; ``orientation`` shape (4,), scalar-last quaternion;
            ``size`` shape (3,), full edge lengths along the object's axes, metres; ``colour``
            RGB of its first part, each in [0, 1] (as in the simulation and its camera).
        """
        positions, orientations = self.body_poses()
        boxes = {}
        for movable, position, orientation in zip(self.rules.movables, positions, orientations):
            offset, size = movable.bounding_box
            centre = position + Rotation.from_quat(orientation).apply(offset)
            boxes[movable.name] = (centre, orientation, size, tuple(movable.parts[0].rgba[:3]))
        return boxes

    def body_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the objects are, in the order of ``rules.movables``.

        Returns
        -------
        positions : ndarray, shape (N, 3)
            Body origins, metres (a brush's origin is its bristle tip).
        orientations : ndarray, shape (N, 4)
            Scalar-last quaternions.
        """
        data = self._robot().data
        return data.xpos[self._bodies], data.xquat[self._bodies][:, _XYZW]  # fancy indexing: copies

    # --- internals --------------------------------------------------------------------------

    def _robot(self) -> SimRobot:
        if self.robot is None:
            raise ConfigError(
                f"the {self.rules.task} episode has no robot",
                f"{self.rules.task} episode",
                "Build SimRobot(scene=episode.add_to_spec) and call episode.attach(robot) first",
            )
        return self.robot

    def _layout(self, seed: int) -> tuple[np.ndarray, np.ndarray]:
        return self.rules.start_poses(np.random.default_rng([seed, TASKS.index(self.rules.task)]))

    def _grasp(self, tool_position: np.ndarray) -> None:
        positions, orientations = self.body_poses()
        index = nearest_within(self.rules.movables, tool_position, positions, orientations, GRASP_REACH)
        if index is None:
            return
        model, data = self.robot.model, self.robot.data
        weld = self._welds[index]
        hand = model.eq_obj2id[weld]
        hand_rotation = Rotation.from_quat(quaternions_wxyz_to_xyzw(data.xquat[hand]))
        object_rotation = Rotation.from_quat(orientations[index])
        # Weld data: anchor = the object's origin in the hand frame, relative position 0 in the
        # object frame, relative orientation = the hand seen from the object, torque scale 1.
        anchor = hand_rotation.inv().apply(positions[index] - data.xpos[hand])
        relative = quaternions_xyzw_to_wxyz((object_rotation.inv() * hand_rotation).as_quat())
        model.eq_data[weld] = [*anchor, 0.0, 0.0, 0.0, *relative, 1.0, 0.0]
        data.eq_active[weld] = 1
        self._held = index


class PaintingEpisode(TaskEpisode):
    """The painting task's episode: also the painting (:attr:`canvas`, :meth:`save_png`)."""

    def __init__(self, task: str = "painting", seed: int = 0, ee_site: str = PANDA.ee_site):
        if task != "painting":
            raise ConfigError(f"a PaintingEpisode runs the painting task, not {task!r}", "PaintingEpisode",
                              "Use make_episode(task)")
        super().__init__(task, seed, ee_site)

    @property
    def canvas(self) -> PaintCanvas:
        """The painting on the sheet so far."""
        return self.rules.canvas

    def save_png(self, path: str | Path) -> Path:
        """Write the painting as a PNG file (as seen from the painted side); returns the path."""
        return self.canvas.save_png(path)

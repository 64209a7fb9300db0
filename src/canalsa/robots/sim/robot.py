"""The simulated robot: a MuJoCo arm with a gripper that follows end-effector pose commands.

:class:`SimRobot` implements :class:`canalsa.robots.Robot`. Each :meth:`SimRobot.command` sets the
target pose and gripper, then advances the simulation by ``dt`` of simulated time: physics steps
at ``1 / timestep`` (default 500 Hz) and, at the IK rate (default 100 Hz), one differential-IK
solve (:mod:`canalsa.robots.sim.ik`; closed-form damped least squares by default, mink's QP on
request) that moves the joint targets of the position actuators.
The simulation never reads a clock; its time is ``state().time``.

A rejected command (non-finite or malformed values) never raises: the robot holds its last good
target for ``dt`` and its state says ``ok=False`` with the reason, until the next good command.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import math

import mink
import mujoco
import numpy as np

from ...errors import ConfigError
from .. import RobotState
from ..command_checks import MAX_COMMAND_DT, checked_pose, dt_problem
from .cameras import FRONT_VIEW, CameraView, Cameras
from .data_views import DataViews
from .ik import DifferentialIK, IKFailure, IKSettings
from .model import PANDA, RobotDescription, SceneHook, build_spec, compile_model

__all__ = ["SimRobot", "MAX_COMMAND_DT"]

#: Scalar-first (MuJoCo) to scalar-last quaternion order.
_XYZW = np.array([1, 2, 3, 0])


class SimRobot:
    """A simulated robot arm in MuJoCo, tracking end-effector poses with differential IK.

    Parameters
    ----------
    model_path : str or Path, optional
        URDF or MJCF of the robot; default: the Franka Panda of ``pybullet_data``.
    description : RobotDescription
        Joint names, home posture, limits, gains, gripper and end-effector site of that model
        (default :data:`~canalsa.robots.sim.model.PANDA`).
    ee_site : str, optional
        End-effector site name, overriding ``description.ee_site``.
    scene : callable(mujoco.MjSpec) -> None, optional
        Adds tables, objects, boards to the spec before it is compiled (see
        :func:`~canalsa.robots.sim.model.build_spec`).
    ik : IKSettings
        Controller rate, task costs and QP solver of the differential IK.
    timestep : float
        Physics time step, seconds, at most 0.002 (500 Hz).
    front_view : CameraView
        Pose of the fixed ``"front"`` camera.

    Attributes
    ----------
    spec : mujoco.MjSpec
        The spec the model was compiled from.
    model : mujoco.MjModel
    data : mujoco.MjData
        Live simulation state (read it; do not step it behind the robot's back).
    cameras : Cameras
        Offscreen renderer of the model's cameras.
    """

    def __init__(
        self,
        model_path: str | Path | None = None,
        description: RobotDescription = PANDA,
        ee_site: str | None = None,
        scene: SceneHook | None = None,
        ik: IKSettings = IKSettings(),
        timestep: float = 0.002,
        front_view: CameraView = FRONT_VIEW,
    ):
        if ee_site is not None:
            description = dataclasses.replace(description, ee_site=ee_site)
        if ik.period < timestep:
            raise ConfigError(
                f"IK rate {ik.rate} Hz is faster than the physics rate {1 / timestep:.0f} Hz",
                "SimRobot",
                "Lower IKSettings.rate or the physics timestep",
            )
        self.description = description
        self.spec = build_spec(description, model_path, scene, timestep, front_view)
        self.model = compile_model(self.spec)
        self.data = mujoco.MjData(self.model)
        self.cameras = Cameras(self.model, self.data)
        self._check_home()
        self._ik = DifferentialIK(self.model, description, description.ee_site, ik)
        self._site = self.model.site(description.ee_site).id
        self._site_wxyz = np.zeros(4)
        self._arm_qpos = self._ik.arm_qpos
        self._views = DataViews(self.data, self._site)
        self._timestep = self.model.opt.timestep
        self._arm_actuators = np.array([self.model.actuator(f"{name}_position").id for name in description.arm_joints])
        gains = self.model.actuator_gainprm[self._arm_actuators, 0]
        self._velocity_lead = -self.model.actuator_biasprm[self._arm_actuators, 2] / gains
        self._ctrl_range = self.model.actuator_ctrlrange[self._arm_actuators]
        if description.finger_joints:
            fingers = [self.model.joint(name).qposadr[0] for name in description.finger_joints]
            self._finger_qpos = np.array(fingers, dtype=np.intp)
            self._gripper_actuator = self.model.actuator("gripper").id
        self.reset()

    # --- the Robot protocol -----------------------------------------------------------------

    def reset(self) -> RobotState:
        """Home posture, gripper open, time 0, target = the home pose; returns the state."""
        mujoco.mj_resetData(self.model, self.data)
        home = np.asarray(self.description.home, dtype=float)
        self.data.qpos[self._arm_qpos] = home
        self.data.ctrl[self._arm_actuators] = home
        self._gripper_target = 0.0
        if self.description.finger_joints:
            self.data.qpos[self._finger_qpos] = self.description.finger_open
            self.data.ctrl[self._gripper_actuator] = self.description.finger_open
        mujoco.mj_forward(self.model, self.data)
        self._ik.reset(home)
        self._target_position, self._target_orientation = self._site_pose()
        self._end_time = 0.0
        self._next_ik_time = 0.0
        self._error = ""
        return self.state()

    def command(self, position: np.ndarray, orientation: np.ndarray, gripper: float, dt: float) -> RobotState:
        """Pursue a pose and gripper closure for ``dt`` seconds of simulated time.

        Parameters
        ----------
        position : ndarray, shape (3,)
            Target end-effector position, metres, robot base frame.
        orientation : ndarray, shape (4,)
            Target orientation, scalar-last quaternion ``(x, y, z, w)``; normalised here.
        gripper : float
            Target closure, 0 open to 1 closed; clipped to [0, 1].
        dt : float
            Simulated time to advance, seconds, in [0, :data:`MAX_COMMAND_DT`].

        Returns
        -------
        RobotState
            ``ok=False`` with the reason if the command was rejected: the robot then held its
            previous target for ``dt`` (or did not move, if ``dt`` itself was invalid).
        """
        problem = dt_problem(dt, "the robot did not move")
        if problem:
            self._error = problem
            return self.state()
        target = checked_pose(position, orientation, gripper)
        if isinstance(target, str):
            self._error = target
        else:
            self._target_position = target.position
            self._target_orientation = target.orientation
            self._gripper_target = target.gripper
            self._ik.set_target(self._target_position, self._target_orientation)
            self._error = ""
        self._advance(float(dt))
        return self.state()

    def state(self) -> RobotState:
        """The measured state now (no time passes)."""
        views = self._views
        position, orientation = self._site_pose()
        # in plain floats: the sums NumPy's dot products computed, in the same order
        x, y, z = position.tolist()
        tx, ty, tz = self._target_position.tolist()
        # angle of the rotation between two unit quaternions: 2 acos |<q_target, q>|
        a, b = self._target_orientation.tolist(), orientation.tolist()
        cosine = min(abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]), 1.0)
        dx, dy, dz = tx - x, ty - y, tz - z
        return RobotState(
            position=position,
            orientation=orientation,
            gripper=self._measured_closure(),
            joint_positions=views.qpos[self._arm_qpos],
            time=views.data.time,
            position_error=math.sqrt(dx * dx + dy * dy + dz * dz),
            orientation_error=2.0 * math.acos(cosine),
            ok=not self._error,
            error=self._error,
        )

    # --- simulation -------------------------------------------------------------------------

    def step(self, dt: float) -> RobotState:
        """Advance ``dt`` seconds holding the current targets (e.g. to let the scene settle)."""
        problem = dt_problem(dt, "the robot did not move")
        if problem:
            self._error = problem
        else:
            self._advance(float(dt))
        return self.state()

    def reach_solver(self):
        """A static IK solver of this arm in this scene, for reachability checks before moving.

        Returns
        -------
        canalsa.robots.sim.reach.ReachSolver
        """
        from .reach import ReachSolver

        return ReachSolver(self.description, self.model)

    def render(self, camera: str = "front", width: int = 640, height: int = 480) -> np.ndarray:
        """Camera image of the current state, shape (height, width, 3), uint8; see :class:`Cameras`."""
        return self.cameras.render(camera, width, height)

    def close(self) -> None:
        """Free the rendering contexts."""
        self.cameras.close()

    @property
    def time(self) -> float:
        """Simulated time since :meth:`reset`, seconds."""
        return float(self.data.time)

    @property
    def workspace(self):
        """Where the tool may be commanded (the description's), or None for the default."""
        return self.description.workspace

    @property
    def joint_targets(self) -> np.ndarray:
        """The IK's arm configuration, shape (n_arm,), radians: what the servos pursue."""
        return self._ik.configuration.q[self._arm_qpos].copy()

    @property
    def joint_limits(self) -> np.ndarray:
        """Arm joint ranges, shape (n_arm, 2), radians."""
        return np.array([self.model.joint(name).range for name in self.description.arm_joints])

    def _check_home(self) -> None:
        limits = self.joint_limits
        home = np.asarray(self.description.home)
        outside = np.flatnonzero((home < limits[:, 0]) | (home > limits[:, 1]))
        if len(outside):
            k = int(outside[0])
            raise ConfigError(
                f"home position {home[k]} rad of joint {self.description.arm_joints[k]!r} is outside its range "
                f"[{limits[k, 0]:.4g}, {limits[k, 1]:.4g}] rad",
                f"RobotDescription {self.description.name!r}",
                "Fix the home posture, or the joint range (an MJCF file without <compiler angle=\"radian\"/> "
                "gives ranges in degrees)",
            )

    def _advance(self, dt: float) -> None:
        """Step the physics ``dt`` further, with an IK solve every IK period (at its start)."""
        self._end_time += dt
        data, timestep = self._views.data, self._timestep
        half = 0.5 * timestep
        while data.time < self._end_time - half:
            if data.time >= self._next_ik_time - half:
                self._control_tick()
                self._next_ik_time += self._ik.settings.period
            # the steps up to the next IK solve or the end, in one call: as many as stepping one
            # at a time while the time is half a step short of either
            bound = min(self._end_time, self._next_ik_time) - half
            self._physics(max(1, math.ceil((bound - data.time) / timestep)))

    def _physics(self, steps: int) -> None:
        """``steps`` MuJoCo steps holding the actuator targets."""
        mujoco.mj_step(self.model, self.data, steps)

    def _control_tick(self) -> None:
        views = self._views
        try:
            positions, velocities = self._ik.solve(views.qpos[self._arm_qpos])
        except (mink.NoSolutionFound, IKFailure) as exc:
            self._error = f"IK found no solution ({exc}); holding the previous joint targets"
        else:
            # Velocity feed-forward: kp (ctrl - q) - kv dq = kp (q* - q) + kv (v* - dq).
            ctrl = positions + self._velocity_lead * velocities
            np.maximum(ctrl, self._ctrl_range[:, 0], out=ctrl)
            views.ctrl[self._arm_actuators] = np.minimum(ctrl, self._ctrl_range[:, 1], out=ctrl)
        if self.description.finger_joints:
            open_, closed = self.description.finger_open, self.description.finger_closed
            views.ctrl[self._gripper_actuator] = open_ + self._gripper_target * (closed - open_)

    def _site_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The end-effector site's position (3,), m, and scalar-last orientation (4,): new arrays."""
        wxyz = self._site_wxyz
        mujoco.mju_mat2Quat(wxyz, self._views.site_xmat)
        return self._views.site_xpos.copy(), wxyz[_XYZW]  # fancy indexing: a copy

    def _measured_closure(self) -> float:
        if not self.description.finger_joints:
            return 0.0
        open_, closed = self.description.finger_open, self.description.finger_closed
        closure = (float(self._views.qpos[self._finger_qpos[0]]) - open_) / (closed - open_)
        return min(max(closure, 0.0), 1.0)

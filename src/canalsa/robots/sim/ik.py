"""Differential inverse kinematics: from a commanded end-effector pose to joint targets.

At every controller tick (default 100 Hz) :meth:`DifferentialIK.solve` finds the joint
velocity ``v`` that best reduces, in the weighted least-squares sense,

- the end-effector pose error (``mink.FrameTask`` on the end-effector site: position and
  orientation, costs :attr:`IKSettings.position_cost` and :attr:`IKSettings.orientation_cost`),
- the distance to the home posture (``mink.PostureTask``, small cost: it only settles the
  redundant elbow),

subject to the joint limits and joint velocity limits, with every joint that is not an arm joint
(gripper fingers, objects of the scene) frozen. Two solvers:

- ``solver="dls"`` (default): the same weighted, Levenberg-Marquardt-damped least squares solved
  in closed form on the arm's 7 joints (``mujoco.mj_jacSite`` for the Jacobian, one 7 x 7 linear
  solve), then the step is scaled down uniformly until every joint is within its velocity limit
  (the Cartesian direction of the motion is kept) and clipped to 95 % of the distance to each
  joint limit. About 20 times faster than the QP, and the same where no limit is active, which is
  everywhere in the study's tasks;
- any qpsolvers backend (e.g. ``"daqp"``): mink's quadratic program with the limits as
  inequality constraints (``mink.FrameTask``, ``mink.PostureTask``, ``mink.ConfigurationLimit``,
  ``mink.VelocityLimit``): exact at the limits, slower.

The IK configuration is integrated by ``v * dt`` and its arm joints are the
targets of the position actuators. It is re-seeded from the measured joints when the two drift
apart by more than :attr:`IKSettings.resync_threshold` (the arm was blocked by a contact), so the
targets never run away from the real arm.
"""

from __future__ import annotations

from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from ...errors import ConfigError
from .data_views import DataViews
from .dls import NOT_FINITE, NOT_POSITIVE_DEFINITE, dls_step, largest_gap
from .model import RobotDescription

__all__ = ["IKSettings", "DifferentialIK", "IKFailure", "DLS_SOLVER"]

#: The closed-form damped-least-squares solver's name in :attr:`IKSettings.solver`.
DLS_SOLVER = "dls"

#: Scalar-last to scalar-first (MuJoCo) quaternion order.
_WXYZ = np.array([3, 0, 1, 2])

#: Fraction of the distance to a joint limit one step may cover (mink's ConfigurationLimit gain).
_LIMIT_GAIN = 0.95


class IKFailure(RuntimeError):
    """The IK found no usable step (non-finite solution); the caller holds the previous targets."""


@dataclass(frozen=True)
class IKSettings:
    """Settings of the differential IK.

    Parameters
    ----------
    rate : float
        Controller (IK) rate, Hz.
    position_cost : float
        Weight of the end-effector position error, per metre.
    orientation_cost : float
        Weight of the end-effector orientation error, per radian.
    posture_cost : float
        Weight of the distance to the home posture, per radian; keep it small.
    damping : float
        Levenberg-Marquardt damping of the QP (regularises near singularities).
    solver : str
        ``"dls"`` (closed-form damped least squares, the default) or a qpsolvers backend for
        mink's QP (``"daqp"`` is installed with mink).
    resync_threshold : float
        Largest allowed gap between IK and measured arm joints, radians, before the IK
        configuration is re-seeded from the measurement.
    """

    rate: float = 100.0
    position_cost: float = 1.0
    orientation_cost: float = 0.5
    posture_cost: float = 1e-2
    damping: float = 1e-3
    solver: str = DLS_SOLVER
    resync_threshold: float = 0.3

    def __post_init__(self) -> None:
        values = (self.rate, self.position_cost, self.orientation_cost, self.posture_cost, self.resync_threshold)
        if not all(np.isfinite(v) and v > 0 for v in values) or not (np.isfinite(self.damping) and self.damping >= 0):
            raise ConfigError(
                f"IK settings must be positive and finite, got {self}",
                "IKSettings",
                "Use positive rate, costs and resync_threshold, and damping >= 0",
            )

    @property
    def period(self) -> float:
        """Controller period, seconds."""
        return 1.0 / self.rate


class DifferentialIK:
    """Differential IK of one robot arm in a compiled model (damped least squares or mink's QP).

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled scene (the IK keeps its own ``MjData``).
    description : RobotDescription
        Arm joints, home posture, velocity limits.
    ee_site : str
        Name of the end-effector site tracked.
    settings : IKSettings
    """

    def __init__(self, model: mujoco.MjModel, description: RobotDescription, ee_site: str, settings: IKSettings):
        self.settings = settings
        joints = [model.joint(name) for name in description.arm_joints]
        # as np.intp, not MuJoCo's int32: NumPy indexes with intp arrays several times faster
        self.arm_qpos = np.array([model.jnt_qposadr[j.id] for j in joints], dtype=np.intp)
        self.arm_dofs = np.array([model.jnt_dofadr[j.id] for j in joints], dtype=np.intp)
        self._arm_range = model.jnt_range[[j.id for j in joints]]
        self.configuration = mink.Configuration(model)
        self.home = model.qpos0.copy()
        self.home[self.arm_qpos] = description.home
        self.frame_task = mink.FrameTask(
            frame_name=ee_site,
            frame_type="site",
            position_cost=settings.position_cost,
            orientation_cost=settings.orientation_cost,
            lm_damping=1.0,  # as in mink's arm examples: keeps v bounded when the target is out of reach
        )
        self.posture_task = mink.PostureTask(model, cost=settings.posture_cost)
        self.limits = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(model, dict(zip(description.arm_joints, description.velocity_limits))),
        ]
        other_dofs = sorted(set(range(model.nv)) - set(self.arm_dofs.tolist()))
        self.constraints = [mink.DofFreezingTask(model, other_dofs)] if other_dofs else []
        self._prepare_dls(model, description, ee_site)
        self.reset(description.home)

    def reset(self, arm_positions: np.ndarray) -> None:
        """Put the IK configuration at ``arm_positions`` (shape (n_arm,), rad), target = its pose."""
        q = self.home.copy()
        q[self.arm_qpos] = arm_positions
        self.configuration.update(q)
        self.posture_task.set_target(self.home)
        self.frame_task.set_target_from_configuration(self.configuration)
        pose = self.configuration.get_transform_frame_to_world(self.frame_task.frame_name, "site")
        self._target_wxyz = np.array(pose.wxyz_xyz[:4])
        self._target_position = np.array(pose.wxyz_xyz[4:])

    def set_target(self, position: np.ndarray, orientation: np.ndarray) -> None:
        """Commanded end-effector pose: position (3,) metres, orientation (4,) scalar-last unit."""
        self._target_wxyz = np.asarray(orientation, dtype=float)[_WXYZ]  # fancy indexing: a copy
        self._target_position = np.array(position, dtype=float)
        if self.settings.solver != DLS_SOLVER:
            self.frame_task.set_target(mink.SE3(wxyz_xyz=np.concatenate([self._target_wxyz, self._target_position])))

    def solve(self, measured_arm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One controller tick: solve, integrate over :attr:`IKSettings.period`, return targets.

        Parameters
        ----------
        measured_arm : ndarray, shape (n_arm,)
            Measured arm joint positions, radians.

        Returns
        -------
        positions : ndarray, shape (n_arm,)
            Joint targets for the position actuators, radians, within the joint limits.
        velocities : ndarray, shape (n_arm,)
            Joint velocities of this tick, rad/s, within the velocity limits.

        Raises
        ------
        mink.NoSolutionFound
            If the QP solver fails (the caller holds the previous targets).
        IKFailure
            If the damped least squares gives a non-finite step.
        """
        qpos = self._views.qpos
        if largest_gap(qpos, self.arm_qpos, measured_arm) > self.settings.resync_threshold:
            q = qpos.copy()
            q[self.arm_qpos] = np.clip(measured_arm, self._arm_range[:, 0], self._arm_range[:, 1])
            self.configuration.update(q)
        if self.settings.solver == DLS_SOLVER:
            return self._solve_dls()
        velocity = mink.solve_ik(
            self.configuration,
            [self.frame_task, self.posture_task],
            self.settings.period,
            solver=self.settings.solver,
            damping=self.settings.damping,
            limits=self.limits,
            constraints=self.constraints,
        )
        self.configuration.integrate_inplace(velocity, self.settings.period)
        return self.configuration.q[self.arm_qpos].copy(), velocity[self.arm_dofs]


    # --- closed-form damped least squares -------------------------------------------------------
    def _prepare_dls(self, model: mujoco.MjModel, description: RobotDescription, ee_site: str) -> None:
        self._model = model
        self._site = model.site(ee_site).id
        self._views = DataViews(self.configuration.data, self._site)
        self._jac_position = np.zeros((3, model.nv))
        self._jac_rotation = np.zeros((3, model.nv))
        self._site_wxyz = np.zeros(4)
        self._step = np.zeros(len(self.arm_qpos))
        self._weights = np.array([self.settings.position_cost] * 3 + [self.settings.orientation_cost] * 3)
        self._step_limits = np.asarray(description.velocity_limits, dtype=float) * self.settings.period
        self._low_gain = _LIMIT_GAIN * self._arm_range[:, 0]
        self._high_gain = _LIMIT_GAIN * self._arm_range[:, 1]
        self._home_arm = self.home[self.arm_qpos].copy()

    def _solve_dls(self) -> tuple[np.ndarray, np.ndarray]:
        """Weighted, Levenberg-Marquardt-damped least squares on the arm joints (module docstring).

        Minimises ``|W (J dq - e)|^2 + p^2 |dq - (q_home - q)|^2 + (damping + lm |W e|^2) |dq|^2``
        with ``W = diag(position_cost, orientation_cost)``, ``e`` the pose error (position, then
        rotation vector, world frame), ``p`` the posture cost, ``lm = 1`` (mink's FrameTask
        damping); then limits the step ``dq`` (module docstring) and integrates ``q += dq``
        (:func:`canalsa.robots.sim.dls.dls_step`, compiled).
        """
        model, views, settings = self._model, self._views, self.settings
        data, qpos = views.data, views.qpos
        mujoco.mj_jacSite(model, data, self._jac_position, self._jac_rotation, self._site)
        mujoco.mju_mat2Quat(self._site_wxyz, views.site_xmat)
        status = dls_step(
            qpos, self.arm_qpos, self.arm_dofs, self._jac_position, self._jac_rotation,
            views.site_xpos, self._site_wxyz, self._target_position, self._target_wxyz,
            self._weights, settings.posture_cost, settings.damping, self._home_arm,
            self._step_limits, self._low_gain, self._high_gain, _LIMIT_GAIN, self._step,
        )  # fmt: skip
        if status == NOT_POSITIVE_DEFINITE:
            raise IKFailure("the damped least-squares system is not positive definite")
        if status == NOT_FINITE:
            raise IKFailure("the damped least squares gave a non-finite step")
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        return qpos[self.arm_qpos], self._step / settings.period

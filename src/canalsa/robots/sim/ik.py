"""Differential inverse kinematics with mink: from a commanded end-effector pose to joint targets.

At every controller tick (default 100 Hz) :meth:`DifferentialIK.solve` solves one quadratic
program for the joint velocity ``v`` that best reduces, in the weighted least-squares sense,

- the end-effector pose error (``mink.FrameTask`` on the end-effector site: position and
  orientation, costs :attr:`IKSettings.position_cost` and :attr:`IKSettings.orientation_cost`),
- the distance to the home posture (``mink.PostureTask``, small cost: it only settles the
  redundant elbow),

subject to the joint limits (``mink.ConfigurationLimit``) and joint velocity limits
(``mink.VelocityLimit``), with every joint that is not an arm joint (gripper fingers, objects of
the scene) frozen. The IK configuration is integrated by ``v * dt`` and its arm joints are the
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
from ...core.geometry import quaternions_xyzw_to_wxyz
from .model import RobotDescription

__all__ = ["IKSettings", "DifferentialIK"]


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
        qpsolvers backend (``"daqp"`` is installed with mink).
    resync_threshold : float
        Largest allowed gap between IK and measured arm joints, radians, before the IK
        configuration is re-seeded from the measurement.
    """

    rate: float = 100.0
    position_cost: float = 1.0
    orientation_cost: float = 0.5
    posture_cost: float = 1e-2
    damping: float = 1e-3
    solver: str = "daqp"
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
    """mink differential IK of one robot arm in a compiled model.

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
        self.arm_qpos = np.array([model.jnt_qposadr[j.id] for j in joints])
        self.arm_dofs = np.array([model.jnt_dofadr[j.id] for j in joints])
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
        self.reset(description.home)

    def reset(self, arm_positions: np.ndarray) -> None:
        """Put the IK configuration at ``arm_positions`` (shape (n_arm,), rad), target = its pose."""
        q = self.home.copy()
        q[self.arm_qpos] = arm_positions
        self.configuration.update(q)
        self.posture_task.set_target(self.home)
        self.frame_task.set_target_from_configuration(self.configuration)

    def set_target(self, position: np.ndarray, orientation: np.ndarray) -> None:
        """Commanded end-effector pose: position (3,) metres, orientation (4,) scalar-last unit."""
        wxyz_xyz = np.concatenate([quaternions_xyzw_to_wxyz(orientation), position])
        self.frame_task.set_target(mink.SE3(wxyz_xyz=wxyz_xyz))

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
        """
        q = self.configuration.q.copy()
        if np.max(np.abs(q[self.arm_qpos] - measured_arm)) > self.settings.resync_threshold:
            q[self.arm_qpos] = np.clip(measured_arm, self._arm_range[:, 0], self._arm_range[:, 1])
            self.configuration.update(q)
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


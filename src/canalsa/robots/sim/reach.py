"""Can the arm reach the whole canal? Inverse kinematics along every disk before moving.

:func:`check_reach` solves position + orientation IK (mink, joint limits enforced) for the
centre of disks spaced at most ``step`` apart and for ``boundary_points`` points on each one's
rim, with the disk's tool orientation, each solve seeded by the previous one so the arm's
branch stays continuous along the canal. A pose is *reachable* when the solved end effector is
within ``position_tolerance`` and ``orientation_tolerance`` of it. The report says which
stretches of arc length are out of reach and by how far — what the run loop prints before
refusing to start, and what ``canalsa place`` maximises.
"""

from __future__ import annotations

from dataclasses import dataclass

import mink
import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from ...core.canal import Canal
from ...core.geometry import quaternions_xyzw_to_wxyz
from .model import PANDA, RobotDescription, build_spec, compile_model

__all__ = ["ReachReport", "ReachSolver", "check_reach"]


@dataclass(frozen=True, eq=False)
class ReachReport:
    """Reachability of the poses checked along a canal.

    Attributes
    ----------
    s : ndarray, shape (M,)
        Arc length of each checked pose's disk, metres.
    on_rim : ndarray, shape (M,), bool
        Whether the pose is on the disk's rim (else its centre).
    position_errors : ndarray, shape (M,)
        Distance from the best IK solution's end effector to the pose, metres.
    orientation_errors : ndarray, shape (M,)
        Angle between the solution's tool orientation and the pose's, radians.
    position_tolerance : float
        Metres.
    orientation_tolerance : float
        Radians.
    """

    s: np.ndarray
    on_rim: np.ndarray
    position_errors: np.ndarray
    orientation_errors: np.ndarray
    position_tolerance: float
    orientation_tolerance: float

    @property
    def reachable(self) -> np.ndarray:
        """Shape (M,), bool: within both tolerances."""
        return (self.position_errors <= self.position_tolerance) & (
            self.orientation_errors <= self.orientation_tolerance
        )

    @property
    def share(self) -> float:
        """Fraction of the checked poses that are reachable, in [0, 1]."""
        return float(np.mean(self.reachable))

    @property
    def all_reachable(self) -> bool:
        return bool(np.all(self.reachable))

    def unreachable_ranges(self) -> list[tuple[float, float, float]]:
        """Stretches ``(s_start, s_end, worst position error)`` of the canal with an unreachable pose."""
        bad_s = np.unique(self.s[~self.reachable])
        if bad_s.size == 0:
            return []
        checked = np.unique(self.s)
        spacing = np.max(np.diff(checked)) if checked.size > 1 else 0.0
        ranges: list[list[float]] = [[bad_s[0], bad_s[0]]]
        for value in bad_s[1:]:
            if value - ranges[-1][1] <= spacing * 1.01:
                ranges[-1][1] = value
            else:
                ranges.append([value, value])
        result = []
        for start, end in ranges:
            inside = (self.s >= start) & (self.s <= end)
            result.append((float(start), float(end), float(np.max(self.position_errors[inside]))))
        return result

    def describe(self) -> str:
        """One line: the reachable share and, if any, the stretches out of reach."""
        text = f"{100.0 * self.share:.1f} % of {self.s.size} checked poses reachable"
        ranges = self.unreachable_ranges()
        if ranges:
            parts = [f"s = {a:.3f}–{b:.3f} m (up to {1000.0 * e:.0f} mm away)" for a, b, e in ranges[:4]]
            more = f" and {len(ranges) - 4} more" if len(ranges) > 4 else ""
            text += "; out of reach: " + ", ".join(parts) + more
        return text


class ReachSolver:
    """Static position + orientation IK of an arm model (no physics, no scene).

    Parameters
    ----------
    description : RobotDescription
        The arm (default: the simulated Panda).
    model : mujoco.MjModel, optional
        A compiled model containing the arm; by default the arm alone is built.
    """

    def __init__(self, description: RobotDescription = PANDA, model: mujoco.MjModel | None = None):
        self.description = description
        self.model = model if model is not None else compile_model(build_spec(description))
        joints = [self.model.joint(name) for name in description.arm_joints]
        self.arm_qpos = np.array([self.model.jnt_qposadr[j.id] for j in joints])
        self.configuration = mink.Configuration(self.model)
        self.home = self.model.qpos0.copy()
        self.home[self.arm_qpos] = description.home
        self.task = mink.FrameTask(description.ee_site, "site", position_cost=1.0, orientation_cost=0.3, lm_damping=1e-2)
        self.limits = [mink.ConfigurationLimit(self.model)]
        other = sorted(set(range(self.model.nv)) - {int(self.model.jnt_dofadr[j.id]) for j in joints})
        self.constraints = [mink.DofFreezingTask(self.model, other)] if other else []

    def solve(
        self, position: np.ndarray, orientation: np.ndarray, seed: np.ndarray | None = None, iterations: int = 40
    ) -> tuple[np.ndarray, float, float]:
        """The best joint configuration found for one pose.

        Parameters
        ----------
        position : ndarray, shape (3,)
            Metres, base frame.
        orientation : ndarray, shape (4,)
            Scalar-last unit quaternion.
        seed : ndarray, shape (nq,), optional
            Start configuration (default: home).
        iterations : int
            Most Gauss–Newton steps.

        Returns
        -------
        q : ndarray, shape (nq,)
        position_error : float
            Metres.
        orientation_error : float
            Radians.
        """
        self.configuration.update(self.home if seed is None else seed)
        wxyz_xyz = np.concatenate([quaternions_xyzw_to_wxyz(np.asarray(orientation, float)), position])
        self.task.set_target(mink.SE3(wxyz_xyz=wxyz_xyz))
        target = Rotation.from_quat(orientation)
        best = np.inf
        for _ in range(iterations):
            errors = self._errors(position, target)
            if errors[0] < 2e-4 and errors[1] < 2e-3:
                break
            progress = best - (errors[0] + 0.1 * errors[1])
            if progress < 1e-4 * best:  # stuck at the edge of the workspace: that is the answer
                break
            best = min(best, errors[0] + 0.1 * errors[1])
            velocity = mink.solve_ik(
                self.configuration, [self.task], 1.0, "daqp", damping=1e-3, limits=self.limits,
                constraints=self.constraints,
            )  # fmt: skip
            self.configuration.integrate_inplace(velocity, 1.0)
        errors = self._errors(position, target)
        return self.configuration.q.copy(), errors[0], errors[1]

    def _errors(self, position: np.ndarray, target: Rotation) -> tuple[float, float]:
        pose = self.configuration.get_transform_frame_to_world(self.description.ee_site, "site")
        reached = pose.translation()
        wxyz = pose.rotation().wxyz
        rotation = Rotation.from_quat([wxyz[1], wxyz[2], wxyz[3], wxyz[0]])
        return float(np.linalg.norm(reached - position)), float((rotation.inv() * target).magnitude())


def check_reach(
    canal: Canal,
    solver: ReachSolver | None = None,
    step: float = 0.02,
    boundary_points: int = 4,
    position_tolerance: float = 0.005,
    orientation_tolerance: float = 0.05,
) -> ReachReport:
    """IK along the canal: disk centres every ``step`` metres and points on their rims.

    Parameters
    ----------
    canal : Canal
        In the robot's base frame.
    solver : ReachSolver, optional
        Default: the simulated Panda alone.
    step : float
        Largest arc-length spacing of the checked disks, metres (the last disk is always checked).
    boundary_points : int
        Rim points per checked disk, evenly spread in angle (0 checks centres only).
    position_tolerance : float
        Metres.
    orientation_tolerance : float
        Radians.

    Returns
    -------
    ReachReport
    """
    solver = solver or ReachSolver()
    count = max(2, int(np.ceil(canal.length / step)) + 1)
    samples = np.linspace(0.0, canal.length, count)
    rows: list[tuple[float, bool, float, float]] = []
    seed = None
    for s in samples:
        disk = canal.disk_at(float(s))
        center = np.asarray(disk.center)
        orientation = np.asarray(disk.orientation)
        q, position_error, orientation_error = solver.solve(center, orientation, seed)
        seed = q if position_error < 0.05 else seed
        rows.append((float(s), False, position_error, orientation_error))
        for k in range(boundary_points):
            phi = 2.0 * np.pi * k / boundary_points
            rim = center + disk.radius * (np.cos(phi) * np.asarray(disk.x_axis) + np.sin(phi) * np.asarray(disk.y_axis))
            _, rim_position_error, rim_orientation_error = solver.solve(rim, orientation, q, iterations=20)
            rows.append((float(s), True, rim_position_error, rim_orientation_error))
    s_values, on_rim, position_errors, orientation_errors = (np.array(column) for column in zip(*rows))
    return ReachReport(
        s_values, on_rim.astype(bool), position_errors, orientation_errors, position_tolerance, orientation_tolerance
    )

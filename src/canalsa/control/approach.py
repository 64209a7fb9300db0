"""The approach to the canal's start: the checks before moving, and a speed-limited path.

Pure: the run loop (:meth:`canalsa.runner.Runner.approach`) sends the poses through the motion
envelope to the robot.

* :func:`check_approach` refuses, before anything moves, a canal that leaves the robot's
  workspace, and a canal whose entry is farther from the arm than ``approach_max_distance``
  (unless a far approach is asked for: ``--approach-far``).
* :func:`approach_poses` goes straight from the arm to the canal's entry (its start, or a disk
  further along, such as the top of a task's straight stretch that clears the furniture), then
  along the canal to its start. Each leg starts and ends at rest; its speed ramps up over
  :data:`APPROACH_RAMP` to at most ``approach_speed`` (m/s) and ``approach_angular_speed``
  (rad/s), so its duration follows from its length and turn.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from ..core.canal import Canal
from ..errors import SafetyError
from .controller_config import ControllerConfig
from .envelope import Workspace

__all__ = ["APPROACH_RAMP", "check_approach", "approach_poses", "motion_profile"]

#: Time over which the approach's speed ramps up at the start of a leg and down at its end, s.
APPROACH_RAMP = 0.5

Pose = tuple[np.ndarray, np.ndarray]


def check_approach(
    canal: Canal,
    arm_position,
    workspace: Workspace,
    config: ControllerConfig,
    entry_s: float = 0.0,
    allow_far: bool = False,
) -> None:
    """Refuse an approach that must not start.

    Parameters
    ----------
    canal : Canal
    arm_position : array_like, shape (3,)
        Where the arm is, metres.
    workspace : Workspace
        The robot's.
    config : ControllerConfig
        ``approach_max_distance``, m.
    entry_s : float
        Arc length where the approach joins the canal, m (0: its start).
    allow_far : bool
        Accept an entry farther than ``approach_max_distance`` (``--approach-far``).

    Raises
    ------
    SafetyError
        For a disk centre outside the workspace (the first one is named), or an entry too far.
    """
    for index, center in enumerate(canal.centers):
        problem = workspace.problem(center)
        if problem:
            raise SafetyError(
                f"the canal leaves the robot's workspace at disk {index} (s = {canal.s[index]:.3f} m): {problem}",
                "approach",
                "Build it from demonstrations recorded on this robot, in metres in its base frame, "
                "or set the robot's workspace (docs/safety.md)",
            )
    entry = np.asarray(canal.disk_at(entry_s).center)
    distance = float(np.linalg.norm(entry - np.asarray(arm_position, dtype=float)))
    if distance > config.approach_max_distance and not allow_far:
        raise SafetyError(
            f"the canal's start is {distance:.3f} m from the arm, farther than approach_max_distance "
            f"= {config.approach_max_distance:g} m",
            "approach",
            "Move the arm nearer to the start, or pass --approach-far to let it drive there "
            f"at {config.approach_speed:g} m/s",
        )


def motion_profile(rate: float, dt: float, ramp: float = APPROACH_RAMP) -> np.ndarray:
    """Fractions ``u`` of a move at rest at both ends, one per ``dt``, the last exactly 1.

    The rate of ``u`` ramps up linearly over ``ramp`` seconds to at most ``rate`` (1/s), stays
    there, and ramps down (a trapezoid; a triangle when the move is too short to reach it).

    Parameters
    ----------
    rate : float
        Largest ``du/dt``, 1/s (the top speed over the move's length).
    dt : float
        Seconds between samples.
    ramp : float
        Seconds to reach ``rate`` from rest.

    Returns
    -------
    ndarray, shape (n,)
        Increasing fractions in (0, 1]; empty for an infinite rate (nothing to move).
    """
    if not math.isfinite(rate):
        return np.empty(0)
    acceleration = rate / ramp
    if rate * ramp >= 1.0:  # never reaches the top rate: accelerate to half-way, then brake
        ramp = math.sqrt(1.0 / acceleration)
        rate = acceleration * ramp
        duration = 2.0 * ramp
    else:
        duration = 1.0 / rate + ramp
    t = dt * np.arange(1, max(1, math.ceil(duration / dt - 1e-9)) + 1)
    t = np.minimum(t, duration)
    u = np.where(
        t < ramp,
        0.5 * acceleration * t**2,
        np.where(
            t <= duration - ramp,
            0.5 * acceleration * ramp**2 + rate * (t - ramp),
            1.0 - 0.5 * acceleration * (duration - t) ** 2,
        ),
    )
    u[-1] = 1.0
    return np.clip(u, 0.0, 1.0)


def _straight(start: Pose, goal: Pose, config: ControllerConfig, dt: float) -> list[Pose]:
    """From ``start`` to ``goal`` on a straight line, turning by slerp, at the approach speeds."""
    p0, p1 = np.asarray(start[0], dtype=float), np.asarray(goal[0], dtype=float)
    rotations = Rotation.from_quat([start[1], goal[1]])
    length = float(np.linalg.norm(p1 - p0))
    angle = float((rotations[0].inv() * rotations[1]).magnitude())
    rate = min(
        config.approach_speed / length if length > 0.0 else math.inf,
        config.approach_angular_speed / angle if angle > 0.0 else math.inf,
    )
    u = motion_profile(rate, dt)
    if len(u) == 0:
        return []
    turned = Slerp([0.0, 1.0], rotations)(u).as_quat()
    return [(p0 + f * (p1 - p0), q) for f, q in zip(u, turned)]


def _along(canal: Canal, s0: float, config: ControllerConfig, dt: float) -> list[Pose]:
    """Along the directrix from ``s0`` back to the start, with the disks' orientations."""
    if s0 <= 0.0:
        return []
    poses = []
    for s in s0 * (1.0 - motion_profile(config.approach_speed / s0, dt)):
        disk = canal.disk_at(float(s))
        poses.append((np.asarray(disk.center), np.asarray(disk.orientation)))
    return poses


def approach_poses(
    canal: Canal, start: Pose, goal: Pose, config: ControllerConfig, dt: float, entry_s: float = 0.0
) -> list[Pose]:
    """The poses of the approach, one per ``dt``, from the arm's pose to the canal's start.

    Parameters
    ----------
    canal : Canal
    start : (ndarray (3,), ndarray (4,))
        The arm's position (m) and scalar-last orientation.
    goal : (ndarray (3,), ndarray (4,))
        The controller's first command (the canal's start).
    config : ControllerConfig
        ``approach_speed`` (m/s) and ``approach_angular_speed`` (rad/s).
    dt : float
        Command period, s.
    entry_s : float
        Where the approach joins the canal, m along it: straight to the disk there, then along
        the canal to its start.

    Returns
    -------
    list of (ndarray (3,), ndarray (4,))
        Ending at ``goal`` (empty when the arm is there already).
    """
    entry_s = min(max(float(entry_s), 0.0), canal.length)
    entry = canal.disk_at(entry_s)
    poses = _straight(start, (np.asarray(entry.center), np.asarray(entry.orientation)), config, dt)
    poses += _along(canal, entry_s, config, dt)
    last = poses[-1] if poses else start
    return poses + _straight(last, goal, config, dt)

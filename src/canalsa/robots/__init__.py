"""Robots that execute the controller's commands: the :class:`Robot` protocol and its state.

Every robot, simulated (:mod:`canalsa.robots.sim`) or real (a ROS bridge), implements
:class:`Robot`: the caller owns the clock and passes ``dt``, the robot moves toward the commanded
end-effector pose for that long and reports a :class:`RobotState`. Poses are in the robot base
frame (z up), metres, with scalar-last ``(x, y, z, w)`` quaternions.

A robot never raises on a bad command during the control loop: it holds its last good target and
reports ``ok=False`` with the reason in ``error`` (see :class:`RobotState`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from ..core.geometry import read_only

__all__ = ["Robot", "RobotState", "GuardedRobot", "guarded"]


@dataclass(frozen=True, eq=False)
class RobotState:
    """What a robot measured at one instant.

    Parameters
    ----------
    position : ndarray, shape (3,)
        Measured end-effector position, metres, robot base frame.
    orientation : ndarray, shape (4,)
        Measured end-effector orientation, scalar-last unit quaternion ``(x, y, z, w)``.
    gripper : float
        Measured gripper closure in [0, 1], the command's convention: 0 open, 1 closed.
    joint_positions : ndarray, shape (n_joints,)
        Measured arm joint positions, radians (metres for prismatic joints), gripper excluded.
    time : float
        Robot time in seconds since :meth:`Robot.reset` (simulated time for a simulation).
    position_error : float
        Tracking error: distance between the last accepted commanded position and the measured
        one, metres (0 before the first command).
    orientation_error : float
        Tracking error: angle between the last accepted commanded orientation and the measured
        one, radians in [0, pi].
    ok : bool
        False when the last command was rejected (non-finite or malformed) or the robot failed;
        the robot then holds its last good target.
    error : str
        Why ``ok`` is False, and what to do; empty when ``ok``.
    """

    position: np.ndarray
    orientation: np.ndarray
    gripper: float
    joint_positions: np.ndarray
    time: float
    position_error: float = 0.0
    orientation_error: float = 0.0
    ok: bool = True
    error: str = ""

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "position", read_only(self.position, shape=(3,)))
        set_(self, "orientation", read_only(self.orientation, shape=(4,)))
        set_(self, "joint_positions", read_only(self.joint_positions))
        set_(self, "gripper", float(self.gripper))
        set_(self, "time", float(self.time))
        set_(self, "position_error", float(self.position_error))
        set_(self, "orientation_error", float(self.orientation_error))


@runtime_checkable
class Robot(Protocol):
    """A robot arm with a gripper that follows end-effector pose commands.

    Implementations: :class:`canalsa.robots.sim.SimRobot` (MuJoCo) and, later, bridges to real
    robots. All poses are in the robot base frame; quaternions are scalar-last ``(x, y, z, w)``.
    """

    def reset(self) -> RobotState:
        """Return to the home configuration, time 0, gripper open; return the new state."""
        ...

    def command(self, position: np.ndarray, orientation: np.ndarray, gripper: float, dt: float) -> RobotState:
        """Move toward a commanded pose for ``dt`` seconds and return the state reached.

        Parameters
        ----------
        position : ndarray, shape (3,)
            Commanded end-effector position, metres.
        orientation : ndarray, shape (4,)
            Commanded end-effector orientation, scalar-last quaternion ``(x, y, z, w)``;
            normalised by the robot.
        gripper : float
            Commanded closure in [0, 1]: 0 open, 1 closed.
        dt : float
            How long to pursue this command, seconds (>= 0). A simulation advances its
            simulated time by ``dt``; a real robot returns after ``dt`` of wall time.

        Returns
        -------
        RobotState
            With ``ok=False`` and the reason in ``error`` if the command was rejected; the robot
            then holds its last good target for ``dt``.
        """
        ...

    def state(self) -> RobotState:
        """The latest measured state, without moving the robot."""
        ...


from .guarded import GuardedRobot, guarded  # noqa: E402  (it uses Robot and RobotState)

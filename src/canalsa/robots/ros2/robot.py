"""A ROS 2 arm driven natively (rclpy), through the :class:`~canalsa.robots.Robot` protocol.

:class:`Ros2Robot` is the rosbridge robot on a native ROS 2 transport
(:class:`~canalsa.robots.ros2.client.Ros2Client`): the same topics, pacing, gripper handling,
health rules and camera, so everything ``docs/ros.md`` says of the rosbridge robot holds. What
differs:

* commands are best effort, keep last 1 (configurable); the gripper is reliable;
* incompatible QoS between canalsa and the driver makes the robot unhealthy, with the fix;
* ``output = "twist"`` streams ``geometry_msgs/TwistStamped`` velocities (MoveIt Servo's
  ``delta_twist_cmds``) instead of poses: ``v = gain · (target − measured)``, capped, and zero
  whenever the robot is unhealthy — a velocity computed from a stale pose is never sent.

A dead driver shows as a stale measured pose: the controller pauses, and resumes only when the
user presses start once the pose flows again.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import RobotConnectionError
from ..rosbridge.messages import header
from ..rosbridge.robot import RosbridgeRobot
from .client import Ros2Client
from .config import Ros2Config

__all__ = ["Ros2Robot", "twist_toward"]


def twist_toward(
    measured_position: np.ndarray,
    measured_orientation: np.ndarray,
    target_position: np.ndarray,
    target_orientation: np.ndarray,
    gain: float,
    max_linear: float,
    max_angular: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The capped proportional velocity that brings a measured pose to a target.

    Parameters
    ----------
    measured_position, target_position : ndarray, shape (3,)
        Metres, base frame.
    measured_orientation, target_orientation : ndarray, shape (4,)
        Unit quaternions ``(x, y, z, w)``.
    gain : float
        1/s.
    max_linear : float
        m/s.
    max_angular : float
        rad/s.

    Returns
    -------
    linear : ndarray, shape (3,)
        m/s, base frame, norm at most ``max_linear``.
    angular : ndarray, shape (3,)
        rad/s, base frame, norm at most ``max_angular``.
    """
    linear = gain * (np.asarray(target_position, float) - np.asarray(measured_position, float))
    error = Rotation.from_quat(target_orientation) * Rotation.from_quat(measured_orientation).inv()
    angular = gain * error.as_rotvec()
    return _capped(linear, max_linear), _capped(angular, max_angular)


def _capped(vector: np.ndarray, limit: float) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    return vector * (limit / norm) if norm > limit else vector


def _vector(values: np.ndarray) -> dict:
    return {"x": float(values[0]), "y": float(values[1]), "z": float(values[2])}


class Ros2Robot(RosbridgeRobot):
    """A robot arm on a ROS 2 graph, following end-effector pose (or velocity) commands.

    Parameters
    ----------
    config : Ros2Config
        Topics and ROS 2 options.
    client : Ros2Client, optional
        Built from ``config`` by default; closed in :meth:`close`.
    clock, sleep, wall_time : callable
        As for :class:`~canalsa.robots.rosbridge.RosbridgeRobot`.

    Raises
    ------
    MissingDependencyError
        If rclpy is missing.
    RobotConnectionError
        If no measured pose arrives within ``connect_timeout`` (the message names a QoS
        mismatch when there is one).
    """

    def __init__(
        self,
        config: Ros2Config = Ros2Config(),
        client: Ros2Client | None = None,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
        wall_time: Callable[[], float] = time.time,
    ):
        self.options = config.options
        topics = config.topics
        if client is None:
            best_effort = {topics.command_topic, self.options.twist_topic}
            client = Ros2Client(
                domain_id=self.options.domain_id,
                best_effort_publish=best_effort if self.options.command_reliability == "best_effort" else (),
                reliable_subscribe={topics.gripper_topic, topics.joy_topic},
            )
        super().__init__(topics, client=client, clock=clock, sleep=sleep, wall_time=wall_time)

    def _open(self) -> None:
        if self.options.output == "pose":
            super()._open()
            return
        config, client = self.config, self.client
        client.connect()
        client.advertise(self.options.twist_topic, "geometry_msgs/TwistStamped")
        if config.gripper_type != "none":
            client.advertise(config.gripper_topic, config.gripper_type)
        client.subscribe(config.pose_topic, config.pose_type, self._on_pose)
        if config.camera_topic:
            client.subscribe(config.camera_topic, "sensor_msgs/CompressedImage", self._on_camera, queue_length=1)

    def health_problem(self) -> str:
        """QoS mismatches first (they never heal by themselves), then silence or staleness."""
        problems = list(self.client.qos_problems)
        if problems:
            return "; ".join(problems) + " (the controller pauses; press start once it is fixed)"
        return super().health_problem()

    def reset(self):
        """Wait for a measured pose and make it the target (see the rosbridge robot).

        A QoS mismatch seen while waiting is named in the error.
        """
        try:
            return super().reset()
        except RobotConnectionError as exc:
            problems = list(self.client.qos_problems)
            if not problems:
                raise
            raise RobotConnectionError(f"{exc.what}; {'; '.join(problems)}", exc.where, exc.fix) from None

    def _publish_when_due(self) -> None:
        if self.options.output == "pose":
            super()._publish_when_due()
            return
        now = self._clock()
        if now + 1e-9 < self._next_publish:
            return
        self._next_publish = max(self._next_publish + 1.0 / self.config.command_rate, now)
        linear = angular = np.zeros(3)
        if not self.health_problem():
            with self._lock:
                pose = self._pose
            options = self.options
            linear, angular = twist_toward(
                pose.position,
                pose.orientation,
                self._target_position,
                self._target_orientation,
                options.twist_gain,
                options.twist_max_linear,
                options.twist_max_angular,
            )
        message = {
            "header": header(self.config.frame_id, self._wall_time(), 2),
            "twist": {"linear": _vector(linear), "angular": _vector(angular)},
        }
        if self.client.publish(self.options.twist_topic, message):
            self.published += 1

"""Real robots on a native ROS 2 graph (rclpy; ``pip install 'canalsa[ros2]'``, no ROS install).

* :mod:`~canalsa.robots.ros2.config`: the ``[ros2]`` table (the rosbridge topics + ROS 2 options).
* :mod:`~canalsa.robots.ros2.client`: :class:`Ros2Client`, a node with QoS per role.
* :mod:`~canalsa.robots.ros2.messages`: rclpy messages to and from plain dicts.
* :mod:`~canalsa.robots.ros2.robot`: :class:`Ros2Robot`, the :class:`~canalsa.robots.Robot`.

See ``docs/ros.md``.
"""

from .client import Ros2Client
from .config import OUTPUTS, Ros2Config, Ros2Options, load_ros2_config
from .robot import Ros2Robot, twist_toward

__all__ = ["OUTPUTS", "Ros2Client", "Ros2Config", "Ros2Options", "Ros2Robot", "load_ros2_config", "twist_toward"]

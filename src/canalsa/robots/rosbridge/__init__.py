"""Real robots through ``rosbridge_server``: any ROS 1 or ROS 2 arm, no ROS on this machine.

* :mod:`~canalsa.robots.rosbridge.config`: topics, rates and limits (TOML, GeoSACS defaults).
* :mod:`~canalsa.robots.rosbridge.client`: the WebSocket connection (``roslibpy``), reconnecting.
* :mod:`~canalsa.robots.rosbridge.messages`: ROS messages to and from canalsa's values.
* :mod:`~canalsa.robots.rosbridge.robot`: :class:`RosbridgeRobot`, the :class:`~canalsa.robots.Robot`.

The input sources that read the same connection live with the other devices:
:class:`~canalsa.devices.ros_joy.JoyInput` (a ROS joystick) and
:class:`~canalsa.devices.robot_health.RobotHealthInput` (pausing on a lost robot).

Example::

    from canalsa.robots.rosbridge import RosbridgeRobot, load_rosbridge_config

    robot = RosbridgeRobot(load_rosbridge_config("robot.toml", url="ws://lio:9090"))
    state = robot.command(robot.state().position, robot.state().orientation, gripper=0.0, dt=0.02)

See ``docs/ros.md``.
"""

from .client import RosbridgeClient
from .config import (
    GRIPPER_MESSAGE_TYPES,
    POSE_MESSAGE_TYPES,
    XPAD_BUTTONS,
    JoyLayout,
    RosbridgeConfig,
    load_rosbridge_config,
    parse_url,
)
from .robot import MAX_COMMAND_DT, MeasuredPose, RosbridgeRobot

__all__ = [
    "GRIPPER_MESSAGE_TYPES",
    "MAX_COMMAND_DT",
    "POSE_MESSAGE_TYPES",
    "XPAD_BUTTONS",
    "JoyLayout",
    "MeasuredPose",
    "RosbridgeClient",
    "RosbridgeConfig",
    "RosbridgeRobot",
    "load_rosbridge_config",
    "parse_url",
]

"""Settings of the native ROS 2 robot: the rosbridge robot's topics plus ROS 2 choices.

One TOML file can describe a robot for both transports: the ``[ros2]`` table takes every key of
``[rosbridge]`` (topics, rates, health limits, gripper; ``docs/ros.md``) except ``url``,
``ros_version`` and ``reconnect_max_delay``, plus the keys of :class:`Ros2Options`::

    [ros2]
    domain_id = 0
    frame_id = "base_link"
    pose_topic = "/franka/ee_pose"
    command_topic = "/servo_node/pose_target_cmds"   # MoveIt Servo, pose commands
    gripper_type = "none"

    [joy]
    left_stick_axes = [0, 1]

``output = "twist"`` sends ``geometry_msgs/TwistStamped`` velocity commands on
``twist_topic`` instead of poses (MoveIt Servo's ``delta_twist_cmds``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from ...typed_config import config_from_mapping, is_number
from ...errors import ConfigError, brief
from ...control.envelope import Workspace
from ..rosbridge.config import JoyLayout, RosbridgeConfig, read_robot_toml

__all__ = ["OUTPUTS", "Ros2Options", "Ros2Config", "load_ros2_config"]

#: What the robot publishes: poses on ``command_topic`` or velocities on ``twist_topic``.
OUTPUTS = ("pose", "twist")

_NOT_FOR_ROS2 = ("url", "ros_version", "reconnect_max_delay", "joy")
_TABLES = ("ros2", "rosbridge", "joy", "workspace")


@dataclass(frozen=True)
class Ros2Options:
    """What only native ROS 2 has.

    Parameters
    ----------
    domain_id : int or None
        ROS domain, 0–232; None takes ``ROS_DOMAIN_ID`` (default 0).
    command_reliability : {"best_effort", "reliable"}
        QoS of the commands (keep last 1 either way). Best effort suits control; choose
        reliable for a driver whose subscriber insists on it (canalsa reports the mismatch).
    output : {"pose", "twist"}
        ``pose``: ``geometry_msgs/PoseStamped`` targets on ``command_topic``. ``twist``:
        ``geometry_msgs/TwistStamped`` on ``twist_topic``, the velocity that closes the gap
        between the measured pose and the target in ``1 / twist_gain`` seconds, capped.
    twist_topic : str
        Where velocity commands go (MoveIt Servo: ``/servo_node/delta_twist_cmds``).
    twist_gain : float
        Proportional gain of the velocity command, 1/s.
    twist_max_linear : float
        Largest commanded linear speed, m/s.
    twist_max_angular : float
        Largest commanded angular speed, rad/s.
    """

    domain_id: int | None = None
    command_reliability: str = "best_effort"
    output: str = "pose"
    twist_topic: str = "/servo_node/delta_twist_cmds"
    twist_gain: float = 4.0
    twist_max_linear: float = 0.25
    twist_max_angular: float = 1.0

    def __post_init__(self) -> None:
        where = "[ros2]"
        if self.domain_id is not None and not 0 <= self.domain_id <= 232:
            raise ConfigError(f"domain_id = {self.domain_id} is out of range", where, "Use 0 to 232")
        if self.command_reliability not in ("best_effort", "reliable"):
            raise ConfigError(
                f"command_reliability = {self.command_reliability!r} is not best_effort or reliable", where
            )
        if self.output not in OUTPUTS:
            raise ConfigError(f"output = {self.output!r} is not one of {list(OUTPUTS)}", where)
        if not self.twist_topic.startswith("/"):
            raise ConfigError(f"twist_topic = {self.twist_topic!r} is not a topic name", where, "Start it with /")
        for name, high in (("twist_gain", 100.0), ("twist_max_linear", 2.0), ("twist_max_angular", 10.0)):
            value = getattr(self, name)
            if not (is_number(value) and 0.0 < value <= high):
                raise ConfigError(f"{name} = {brief(value)} is out of range", where, f"Use a value in (0, {high:g}]")


@dataclass(frozen=True)
class Ros2Config:
    """Topics (shared with the rosbridge robot) and the ROS 2 options.

    Parameters
    ----------
    topics : RosbridgeConfig
        Topics, rates, health limits, gripper and ``[joy]`` layout; ``ros_version`` is 2 and
        ``url`` unused.
    options : Ros2Options
    """

    topics: RosbridgeConfig = field(default_factory=lambda: RosbridgeConfig(ros_version=2))
    options: Ros2Options = field(default_factory=Ros2Options)


def load_ros2_config(path: str | Path | None = None, domain_id: int | None = None) -> Ros2Config:
    """Read the ``[ros2]`` and ``[joy]`` tables of a robot TOML file, or the defaults.

    Parameters
    ----------
    path : path, optional
        The file; a ``[rosbridge]`` table in it is allowed and ignored.
    domain_id : int, optional
        Overrides the file's ``domain_id``.

    Raises
    ------
    ConfigError
        For a missing or invalid file, an unknown table or key, or a value out of range.
    """
    document = read_robot_toml(path, _TABLES, "Put the settings under [ros2] and [joy]")
    table = document.table("ros2")
    refused = sorted(set(table) & set(_NOT_FOR_ROS2))
    if refused:
        raise ConfigError(f"{refused} do not apply to ROS 2", document.where("ros2", refused[0]), "Remove them from [ros2]")
    option_names = {f.name for f in dataclasses.fields(Ros2Options)}
    label, locate = document.label("ros2"), document.locator("ros2")
    options = config_from_mapping(Ros2Options, {k: v for k, v in table.items() if k in option_names}, label, locate)
    if domain_id is not None:
        options = dataclasses.replace(options, domain_id=domain_id)
    shared = {k: v for k, v in table.items() if k not in option_names}
    topics = config_from_mapping(RosbridgeConfig, {**shared, "ros_version": 2}, label, locate)
    joy = document.dataclass(JoyLayout, "joy")
    workspace = Workspace.from_mapping(document.table("workspace"), document.label("workspace"))
    return Ros2Config(dataclasses.replace(topics, joy=joy, workspace=workspace), options)

"""Settings of the rosbridge robot: URL, topics, rates, health limits, and the Joy layout.

The defaults are those of a GeoSACS set-up (F&P Lio on ROS 1), so canalsa can take the place of
GeoSACS's main node without a configuration file: commanded poses on ``/commanded_pose`` in the
frame ``LIO_base_link``, ``"toggle_gripper"`` strings on ``/gripper_state``, the measured pose
on ``/lio_1c/pose``. A TOML file changes any of them::

    [rosbridge]
    url = "ws://192.168.1.20:9090"
    ros_version = 2
    frame_id = "base_link"
    pose_topic = "/franka/ee_pose"
    gripper_type = "std_msgs/Float64"
    gripper_open_value = 0.08      # metres of opening sent for "open"
    gripper_closed_value = 0.0
    camera_topic = "/camera/color/image_raw/compressed"

    [workspace]                    # where the tool may be commanded (docs/safety.md)
    box_min = [-0.2, -0.8, 0.0]
    box_max = [0.9, 0.8, 1.2]
    reach_center = [0.0, 0.0, 0.33]
    reach = 0.9

    [joy]                          # sensor_msgs/Joy indices of your joystick driver
    left_stick_axes = [0, 1]
    buttons = { a = 0, b = 1, start = 7 }

``docs/ros.md`` lists every key with its default.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit

from ...typed_config import TomlDocument, is_number
from ...control.envelope import Workspace
from ...devices.buttons import BUTTONS
from ...errors import ConfigError

__all__ = [
    "POSE_MESSAGE_TYPES",
    "GRIPPER_MESSAGE_TYPES",
    "XPAD_BUTTONS",
    "JoyLayout",
    "RosbridgeConfig",
    "load_rosbridge_config",
    "read_robot_toml",
    "parse_url",
]

#: Message types accepted for the measured pose (ROS 1 names; rosbridge on ROS 2 accepts them too).
POSE_MESSAGE_TYPES = (
    "geometry_msgs/PoseStamped",
    "geometry_msgs/PoseWithCovarianceStamped",
    "geometry_msgs/TransformStamped",
)

#: How the gripper is commanded: a toggle string, a number, or not at all (``"none"``).
GRIPPER_MESSAGE_TYPES = ("std_msgs/String", "std_msgs/Float64", "none")

#: ``sensor_msgs/Joy`` button indices of an Xbox pad with the Linux ``xpad`` driver and the ROS
#: ``joy`` node, by SDL GameController name (the names profiles use).
XPAD_BUTTONS = {
    "a": 0,
    "b": 1,
    "x": 2,
    "y": 3,
    "leftshoulder": 4,
    "rightshoulder": 5,
    "back": 6,
    "start": 7,
    "guide": 8,
    "leftstick": 9,
    "rightstick": 10,
}

_TABLES = ("rosbridge", "ros2", "joy", "workspace")  # [ros2] is read by the ROS 2 robot


@dataclass(frozen=True)
class JoyLayout:
    """Where a joystick's sticks and buttons are in ``sensor_msgs/Joy`` messages.

    Parameters
    ----------
    left_stick_axes, right_stick_axes : tuple of 2 ints
        Indices in ``axes`` of each stick's horizontal and vertical axis.
    x_sign, y_sign : float
        +1 or -1: the sign that makes the horizontal axis positive to the right and the vertical
        one positive forward. The ROS ``joy`` node reports left and up as positive, hence -1, +1.
    buttons : dict of str to int
        Index in ``buttons`` of each SDL button name (see
        :data:`canalsa.devices.profile.BUTTONS`); the profile's bindings use these names.
        Default: :data:`XPAD_BUTTONS`. Triggers and the D-pad are axes in ``joy`` and cannot be
        bound.
    repeats : bool
        Whether the joystick driver republishes Joy messages while nothing changes (ROS 2
        ``joy`` does by default, ROS 1 ``joy`` with ``autorepeat_rate`` > 0). Only then can a
        silent driver be told from a stick held still: the stick's age is then the time since
        the last message, and the controller releases a stick older than its
        ``stick_timeout``.
    """

    left_stick_axes: tuple[int, int] = (0, 1)
    right_stick_axes: tuple[int, int] = (3, 4)
    x_sign: float = -1.0
    y_sign: float = 1.0
    buttons: dict[str, int] = field(default_factory=lambda: dict(XPAD_BUTTONS))
    repeats: bool = False

    def __post_init__(self) -> None:
        where = "[joy]"
        for name in ("left_stick_axes", "right_stick_axes"):
            if any(index < 0 for index in getattr(self, name)):
                raise ConfigError(
                    f"{name} = {list(getattr(self, name))} has a negative index", where, "Use indices >= 0"
                )
        for name in ("x_sign", "y_sign"):
            if getattr(self, name) not in (1.0, -1.0):
                raise ConfigError(f"{name} = {getattr(self, name)} is not +1 or -1", where)
        if not isinstance(self.buttons, dict):
            raise ConfigError(
                f"buttons = {self.buttons!r} is not a table", where, "Write buttons = { a = 0, start = 7 }"
            )
        for name, index in self.buttons.items():
            if name not in BUTTONS:
                raise ConfigError(f"buttons: unknown button {name!r}", where, f"Use SDL names: {', '.join(BUTTONS)}")
            if isinstance(index, bool) or not isinstance(index, int) or index < 0:
                raise ConfigError(f"buttons: {name} = {index!r} is not an index >= 0", where)


@dataclass(frozen=True)
class RosbridgeConfig:
    """How canalsa talks to a robot through ``rosbridge_server``.

    Parameters
    ----------
    url : str
        The rosbridge WebSocket, ``ws://HOST:PORT`` (``wss://`` for TLS); port 9090 by default.
    ros_version : {1, 2}
        ROS of the robot: decides the header of published messages (``seq`` and
        ``secs``/``nsecs`` in ROS 1, ``sec``/``nanosec`` in ROS 2).
    frame_id : str
        Frame of the commanded poses: the robot base frame.
    command_topic : str
        Where ``geometry_msgs/PoseStamped`` commands are published.
    command_rate : float
        Most commands published per second, Hz; faster control ticks are thinned out.
    pose_topic : str
        The robot's measured end-effector pose.
    pose_type : str
        One of :data:`POSE_MESSAGE_TYPES`.
    stale_after : float
        A measured pose older than this, seconds, makes the robot unhealthy (the controller
        pauses).
    gripper_topic : str
        Where gripper commands are published.
    gripper_type : str
        One of :data:`GRIPPER_MESSAGE_TYPES`. ``std_msgs/String``: ``gripper_toggle_text`` each
        time the commanded gripper changes between open and closed; ``std_msgs/Float64``: the
        closure mapped linearly from ``gripper_open_value`` (open) to ``gripper_closed_value``
        (closed), each time it changes; ``none``: no gripper commands.
    gripper_toggle_text : str
        The toggle message (GeoSACS: ``toggle_gripper``).
    gripper_open_value, gripper_closed_value : float
        Float64 values for open and closed (e.g. an opening in metres, or 0 and 1).
    camera_topic : str
        A ``sensor_msgs/CompressedImage`` topic shown in the viewer; empty for none.
    joy_topic : str
        The ``sensor_msgs/Joy`` topic read by ``--input joy``.
    connect_timeout : float
        Seconds to wait for the connection and for the first measured pose.
    reconnect_max_delay : float
        Longest wait between two reconnection attempts, seconds.
    joy : JoyLayout
        The ``[joy]`` table.
    workspace : Workspace
        The ``[workspace]`` table: where the motion envelope lets the tool go (default: 1.5 m
        around the base; set it for your arm).
    """

    url: str = "ws://localhost:9090"
    ros_version: int = 1
    frame_id: str = "LIO_base_link"
    command_topic: str = "/commanded_pose"
    command_rate: float = 50.0
    pose_topic: str = "/lio_1c/pose"
    pose_type: str = "geometry_msgs/PoseStamped"
    stale_after: float = 0.5
    gripper_topic: str = "/gripper_state"
    gripper_type: str = "std_msgs/String"
    gripper_toggle_text: str = "toggle_gripper"
    gripper_open_value: float = 0.0
    gripper_closed_value: float = 1.0
    camera_topic: str = ""
    joy_topic: str = "/joy"
    connect_timeout: float = 5.0
    reconnect_max_delay: float = 2.0
    joy: JoyLayout = field(default_factory=JoyLayout)
    workspace: Workspace = field(default_factory=Workspace)

    def __post_init__(self) -> None:
        where = "[rosbridge]"
        parse_url(self.url)
        if self.ros_version not in (1, 2):
            raise ConfigError(f"ros_version = {self.ros_version!r} is not 1 or 2", where)
        if self.pose_type not in POSE_MESSAGE_TYPES:
            raise ConfigError(
                f"pose_type = {self.pose_type!r} is not supported", where, f"Use one of {list(POSE_MESSAGE_TYPES)}"
            )
        if self.gripper_type not in GRIPPER_MESSAGE_TYPES:
            raise ConfigError(
                f"gripper_type = {self.gripper_type!r} is not supported",
                where,
                f"Use one of {list(GRIPPER_MESSAGE_TYPES)}",
            )
        for name in ("command_topic", "pose_topic", "gripper_topic", "joy_topic", "camera_topic"):
            topic = getattr(self, name)
            optional = name == "camera_topic"
            if not (topic.startswith("/") or (optional and topic == "")):
                raise ConfigError(
                    f"{name} = {topic!r} is not a topic name", where, "Write it with a leading slash, e.g. /joy"
                )
        for name, low, high in (
            ("command_rate", 1.0, 1000.0),
            ("stale_after", 0.01, 60.0),
            ("connect_timeout", 0.1, 600.0),
            ("reconnect_max_delay", 0.05, 600.0),
        ):
            value = getattr(self, name)
            if not low <= value <= high:
                raise ConfigError(f"{name} = {value} is out of range", where, f"Use a value from {low:g} to {high:g}")
        values = (self.gripper_open_value, self.gripper_closed_value)
        if not all(is_number(v) for v in values) or values[0] == values[1]:
            raise ConfigError(
                f"gripper_open_value = {values[0]} and gripper_closed_value = {values[1]} must be finite and differ",
                where,
            )
        if not isinstance(self.joy, JoyLayout):
            raise ConfigError("joy settings belong in their own [joy] table", where, "Move them under [joy]")
        if not isinstance(self.workspace, Workspace):
            raise ConfigError(
                "workspace settings belong in their own [workspace] table", where, "Move them under [workspace]"
            )


def parse_url(url: str) -> tuple[str, int]:
    """Host and port of a rosbridge URL ``ws://HOST:PORT`` (port 9090 if omitted).

    Raises
    ------
    ConfigError
        For another scheme, a missing host or a bad port.
    """
    fix = "Give the robot's rosbridge as ws://HOST:9090"
    try:
        parts = urlsplit(url)
        port = parts.port
    except (ValueError, AttributeError) as exc:
        raise ConfigError(f"{url!r} is not a URL ({exc})", "--url", fix) from None
    if parts.scheme not in ("ws", "wss") or not parts.hostname:
        raise ConfigError(f"{url!r} is not a ws:// or wss:// URL with a host", "--url", fix)
    return parts.hostname, 9090 if port is None else port


def read_robot_toml(path: str | Path | None, tables: tuple[str, ...], fix: str) -> TomlDocument:
    """The robot TOML file ``path`` (``--config``; None: an empty one), with only the tables ``tables``.

    Raises
    ------
    ConfigError
        For a missing or unreadable file, a TOML syntax error, or a table or key at the top level
        that is not one of ``tables`` (``fix`` says where the settings go).
    """
    if path is None:
        return TomlDocument("", "robot configuration")
    document = TomlDocument.read(path, "robot configuration", "Check the path given to --config")
    unknown = sorted(set(document.data) - set(tables))
    if unknown:
        raise ConfigError(f"unknown table(s) or key(s) {unknown}", document.where(unknown[0]), fix)
    return document


def load_rosbridge_config(path: str | Path | None = None, url: str | None = None) -> RosbridgeConfig:
    """Read the settings from a TOML file (tables ``[rosbridge]`` and ``[joy]``), or the defaults.

    Parameters
    ----------
    path : path, optional
        The file; None gives the GeoSACS-compatible defaults.
    url : str, optional
        Overrides the file's ``url`` (the ``--url`` option).

    Raises
    ------
    ConfigError
        For a missing or invalid file, an unknown table or key, or a value out of range.
    """
    document = read_robot_toml(path, _TABLES, "Put the settings under [rosbridge] and [joy]")
    joy = document.dataclass(JoyLayout, "joy")
    workspace = Workspace.from_mapping(document.table("workspace"), document.label("workspace"))
    config = document.dataclass(RosbridgeConfig, "rosbridge", overrides=None if url is None else {"url": url})
    return dataclasses.replace(config, joy=joy, workspace=workspace)

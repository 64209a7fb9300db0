"""Choose and open the robot a run drives: ``--robot sim``, ``rosbridge`` or ``ros2``.

:func:`make_robot` is what the command line calls; each kind is imported only when chosen, so
the simulator's MuJoCo is not loaded for a real robot, nor ``roslibpy`` or ``rclpy`` for the
simulator.
"""

from __future__ import annotations

from pathlib import Path

from ..control.controller_config import ControllerConfig
from ..errors import ConfigError
from .guarded import GuardedRobot

__all__ = ["ROBOT_KINDS", "make_robot"]

#: Values of ``--robot``.
ROBOT_KINDS = ("sim", "rosbridge", "ros2")


def make_robot(
    kind: str,
    url: str | None = None,
    config_path: str | Path | None = None,
    scene=None,
    limits: ControllerConfig | None = None,
) -> GuardedRobot:
    """Open a robot, behind the motion envelope.

    Parameters
    ----------
    kind : {"sim", "rosbridge", "ros2"}
        The simulated Panda, a real robot behind ``rosbridge_server``, or a real robot on a
        native ROS 2 graph.
    url : str, optional
        ``ws://HOST:PORT`` of the rosbridge server (overrides the configuration file's ``url``).
    config_path : path, optional
        TOML file with ``[rosbridge]``, ``[ros2]`` and ``[joy]`` tables (``docs/ros.md``);
        defaults without.
    scene : callable(mujoco.MjSpec) -> None, optional
        Task scene added to the simulation (``--robot sim`` only).
    limits : ControllerConfig, optional
        The motion envelope's limits (default: the defaults).

    Returns
    -------
    GuardedRobot
        Connected and reset, every command limited and watched
        (:class:`~canalsa.robots.guarded.GuardedRobot`); close it with ``robot.close()``.

    Raises
    ------
    ConfigError
        For an unknown kind, options that do not apply to it, an unreachable robot or a bad
        configuration file.
    """
    if kind == "sim":
        if url is not None or config_path is not None:
            raise ConfigError(
                "--url and --config are for --robot rosbridge", "--robot sim", "Drop them, or use --robot rosbridge"
            )
        from .sim import SimRobot

        return GuardedRobot(SimRobot(scene=scene), limits)
    if kind == "rosbridge":
        if scene is not None:
            raise ConfigError(
                "a simulated task scene cannot be added to a real robot", "--robot rosbridge", "Drop --task"
            )
        from .rosbridge import RosbridgeRobot, load_rosbridge_config

        return GuardedRobot(RosbridgeRobot(load_rosbridge_config(config_path, url=url)), limits)
    if kind == "ros2":
        if scene is not None or url is not None:
            raise ConfigError(
                "--url and simulated task scenes are not for a ROS 2 robot", "--robot ros2", "Drop --url and --task"
            )
        from .ros2 import Ros2Robot, load_ros2_config

        return GuardedRobot(Ros2Robot(load_ros2_config(config_path)), limits)
    raise ConfigError(f"unknown robot {kind!r}", "--robot", f"Use one of {', '.join(ROBOT_KINDS)}")

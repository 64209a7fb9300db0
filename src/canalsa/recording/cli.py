"""``canalsa record``: record a demonstration from a real robot or by teleoperating the simulator.

``record_command`` is a typer command function; the ``canalsa`` application mounts it as
``record``. User mistakes raise :class:`~canalsa.errors.CanalsaError`, which the application
prints as one line.
"""

from __future__ import annotations

import contextlib
import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import typer
from rich.console import Console

from ..cli_vocabulary import checked_choice, force_option, output_option, user_option
from ..errors import CanalsaError, ConfigError
from ..files import check_new_output, check_writable_folder
from ..stop_signals import current_stop_signals
from ..vocabulary import VIEW_NAMES

if TYPE_CHECKING:
    from .partial import PartialRecording

__all__ = ["RECORD_INPUTS", "record_command", "check_output"]

#: Values of ``--input`` for recording, besides ``script:FILE``.
RECORD_INPUTS = ("auto", "keyboard", "gamepad", "joy")

_SUFFIXES = (".csv", ".npz")

console = Console()


def check_output(path: Path, force: bool) -> None:
    """Refuse a path that would lose something or cannot be written, before the robot moves.

    Another suffix than .csv/.npz, a folder, an existing file without ``force``, a missing
    folder, or a folder that is not writable (read-only, full, a file in the way).
    """
    if path.suffix.lower() not in _SUFFIXES:
        raise ConfigError(f"cannot write a demonstration to {path.name!r}", "-o", "Use a name ending in .csv or .npz")
    check_new_output(path, force=force)
    if not path.parent.is_dir():
        raise ConfigError(f"folder {path.parent} does not exist", "-o", "Create it first")
    check_writable_folder(path.parent)


def _open_inputs(kind: str, profile: Optional[str], stack: contextlib.ExitStack, client=None, config=None):
    """The input that starts and stops the recording (and drives the simulator)."""
    if kind == "joy":
        if client is None:
            raise ConfigError(
                "--input joy reads /joy from the robot's ROS graph", "--input", "Use it with --robot rosbridge or ros2"
            )
        from ..devices import load_profile
        from ..devices.ros_joy import JoyInput

        return JoyInput.subscribed(client, load_profile(profile or "xbox"), config.joy, config.joy_topic)
    if kind not in RECORD_INPUTS and not kind.startswith("script:"):
        raise ConfigError(
            f"unknown input {kind!r} for recording", "--input", f"Use one of {', '.join(RECORD_INPUTS)}, or script:FILE"
        )
    from ..launch import LaunchOptions, open_inputs

    inputs = open_inputs(LaunchOptions(input=kind, profile=profile), stack)
    if inputs is None:
        raise ConfigError(
            "no keyboard (standard input is not a terminal) and no gamepad to start and stop the recording",
            "--input",
            "Run in a terminal, plug in a gamepad, or give --input script:FILE",
        )
    return inputs


def _save(demo, output: Path) -> None:
    from ..formats import save_demonstration

    save_demonstration(demo, output)
    console.print(
        f"wrote [bold]{output}[/bold]: {demo.n_samples} samples, {demo.times[-1]:.2f} s, path {demo.path_length:.3f} m"
    )


def record_command(
    output: Path = output_option("Demonstration file to write (.csv or .npz)."),
    robot: str = typer.Option(
        "sim", help="sim (teleoperate the simulated arm), rosbridge or ros2 (a real robot moved by hand)."
    ),
    url: Optional[str] = typer.Option(None, help="rosbridge server, ws://HOST:9090 (--robot rosbridge)."),
    config: Optional[Path] = typer.Option(
        None, help="Robot settings (TOML, tables rosbridge, ros2 and joy; see docs/ros.md)."
    ),
    topic: Optional[str] = typer.Option(None, help="Measured pose topic (default /lio_1c/pose or the config's)."),
    gripper_topic: Optional[str] = typer.Option(None, help="Also record the gripper from this topic."),
    input: str = typer.Option(
        "auto", "--input", help="auto, keyboard, gamepad, joy (rosbridge, ros2) or script:FILE."
    ),
    profile: Optional[str] = typer.Option(None, help="Gamepad profile name or .toml file."),
    user: str = user_option(help="Where you sit (--robot sim): front, left, right or rear."),
    force: bool = force_option(),
    allow_gaps: bool = typer.Option(
        False, "--allow-gaps", help="Save a recording even if samples were skipped or the robot's clock jumped."
    ),
) -> None:
    """Record a demonstration: start and stop with Enter or the pad's start button.

    --robot rosbridge / ros2: move the arm by hand (kinesthetic teaching); its pose topic is recorded.

    --robot sim: the stick (W A S D) moves the simulated arm right/left and away/towards you.

    Hold rotate-right, or press change-direction (R) once, to move it up/down instead; G: gripper.

    Samples are streamed to OUTPUT-STEM.partial.csv while recording; it is deleted once the
    recording is saved, and kept (the command says where) if anything goes wrong.

    Ctrl-C (SIGINT) or SIGTERM stops a recording in progress and saves it (exit status 130/143).
    """
    if robot not in ("sim", "rosbridge", "ros2"):
        raise ConfigError(f"unknown robot {robot!r}", "--robot", "Use --robot sim, rosbridge or ros2")
    if robot == "sim" and (url is not None or config is not None or topic is not None or gripper_topic is not None):
        raise ConfigError("--url, --config, --topic and --gripper-topic are for a real robot", "--robot sim")
    if robot == "ros2" and url is not None:
        raise ConfigError("--url is for --robot rosbridge", "--robot ros2", "Drop --url")
    from .partial import PartialRecording

    user = checked_choice(user, VIEW_NAMES, "--user", "seat")
    check_output(output, force)
    partial = PartialRecording(output, with_gripper=robot == "sim" or gripper_topic is not None)
    with current_stop_signals().deferred():  # from before the robot is reached until the file is written
        try:
            with contextlib.ExitStack() as stack:
                if robot == "sim":
                    demo = _record_sim(output, input, profile, user, stack, partial)
                else:
                    connect = _rosbridge_client if robot == "rosbridge" else _ros2_client
                    client, topics = connect(url, config, topic, gripper_topic, stack)
                    demo = _record_from_client(client, topics, output, gripper_topic is not None, input, profile,
                                               stack, partial, allow_gaps)  # fmt: skip
            if demo is not None:  # None: a stop signal came before the recording started
                _save(demo, output)
        except BaseException as exc:
            _keep_partial(partial, exc)
            raise
        partial.discard()


def _keep_partial(partial: PartialRecording, exc: BaseException) -> None:
    """After a failure: keep the partial file if it holds samples and say where, else delete it."""
    if partial.samples == 0:
        partial.discard()
        return
    partial.close()
    kept = f"{partial.samples} recorded samples are kept in {partial.path}"
    if isinstance(exc, CanalsaError):
        exc.fix = f"{exc.fix + '. ' if exc.fix else ''}{kept[0].upper()}{kept[1:]}"
        exc.args = (exc._compose(),)
    else:
        Console(stderr=True).print(f"{'interrupted' if isinstance(exc, KeyboardInterrupt) else 'failed'}: {kept}",
                                   highlight=False, soft_wrap=True)  # fmt: skip


def _rosbridge_client(url, config_path, topic, gripper_topic, stack):
    """A connected rosbridge client and the topic settings to record from."""
    from ..robots.rosbridge import RosbridgeClient, load_rosbridge_config

    config = _with_topics(load_rosbridge_config(config_path, url=url), topic, gripper_topic, "[rosbridge]")
    client = RosbridgeClient(config.url, config.connect_timeout, config.reconnect_max_delay)
    stack.callback(client.close)
    client.connect()
    console.print(f"connected to {config.url}")
    return client, config


def _ros2_client(url, config_path, topic, gripper_topic, stack):
    """A ROS 2 client on the configured domain and the topic settings to record from."""
    from ..robots.ros2 import Ros2Client, load_ros2_config

    ros2 = load_ros2_config(config_path)
    config = _with_topics(ros2.topics, topic, gripper_topic, "[ros2]")
    client = Ros2Client(ros2.options.domain_id, reliable_subscribe={config.gripper_topic, config.joy_topic})
    stack.callback(client.close)
    client.connect()
    console.print(f"joined {client.description}")
    return client, config


def _with_topics(config, topic, gripper_topic, table: str):
    changes = {"pose_topic": topic, "gripper_topic": gripper_topic}
    config = dataclasses.replace(config, **{k: v for k, v in changes.items() if v is not None})
    if gripper_topic is not None and config.gripper_type == "none":
        raise ConfigError(
            "--gripper-topic needs a gripper_type", table, "Set gripper_type to std_msgs/String or std_msgs/Float64"
        )
    return config


def _record_from_client(client, config, output, record_gripper, input, profile, stack, partial, allow_gaps):
    from .rosbridge_feed import RosbridgeFeed
    from .session import record_from_rosbridge

    feed = RosbridgeFeed(client, config, source=str(output), record_gripper=record_gripper, sink=partial.write)
    inputs = _open_inputs(input, profile, stack, client, config)
    signals = current_stop_signals()
    signals.check()  # a signal while connecting: nothing recorded
    return record_from_rosbridge(feed, client, inputs, print_line=console.print, partial=partial,
                                 allow_gaps=allow_gaps, should_stop=lambda: signals.requested)  # fmt: skip


def _record_sim(output, input, profile, user, stack, partial):
    from ..robots.sim import SimRobot  # first: it chooses MuJoCo's OpenGL backend

    from ..core.mapping import ViewFrame
    from .session import record_from_sim

    view = ViewFrame.from_name(user)
    inputs = _open_inputs(input, profile, stack)
    robot = SimRobot()
    stack.callback(robot.close)
    realtime = not input.startswith("script:")
    signals = current_stop_signals()
    signals.check()  # a signal during the start-up: nothing commanded
    return record_from_sim(robot, inputs, view, source=str(output), print_line=console.print, realtime=realtime,
                           partial=partial, should_stop=lambda: signals.requested)  # fmt: skip

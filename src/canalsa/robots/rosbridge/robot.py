"""A real robot behind ``rosbridge_server``, driven through the :class:`~canalsa.robots.Robot` protocol.

:class:`RosbridgeRobot` publishes the commanded end-effector pose as ``geometry_msgs/PoseStamped``
(at most ``command_rate`` times a second, whatever the control rate), the gripper as toggle
strings or numbers, and reads the measured pose and, optionally, a camera. ROS and canalsa both
write quaternions ``(x, y, z, w)``.

Health: the robot is *healthy* while the connection is open and the measured pose is fresher
than ``stale_after``. While it is not, :meth:`RosbridgeRobot.command` does not take new targets
(it keeps streaming the last good one while connected), :class:`~canalsa.robots.RobotState`
says ``ok=False`` with the reason, and :class:`~canalsa.devices.robot_health.RobotHealthInput`
makes the controller pause. The connection comes back by itself; the run resumes only when the
user presses start again.

The robot cannot be sent home by software: :meth:`RosbridgeRobot.reset` takes the pose where
the robot is as the target, and the run loop's approach brings it to the canal's start.
"""

from __future__ import annotations

import io
import math
import threading
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ...errors import ConfigError, FormatError, RobotConnectionError
from .. import RobotState
from ..command_checks import MAX_COMMAND_DT, checked_pose, dt_problem
from .client import RosbridgeClient
from .config import RosbridgeConfig
from .messages import gripper_message, pose_stamped_message, read_compressed_image, read_pose

__all__ = ["MAX_COMMAND_DT", "MeasuredPose", "RosbridgeRobot"]

_EPSILON = 1e-9


@dataclass(frozen=True, eq=False)
class MeasuredPose:
    """The latest measured pose.

    Parameters
    ----------
    position : ndarray, shape (3,)
        Metres, robot base frame.
    orientation : ndarray, shape (4,)
        Unit quaternion ``(x, y, z, w)``.
    stamp : float or None
        The message's header stamp, seconds (robot clock), None if unstamped.
    received : float
        When it arrived, seconds on the robot object's clock.
    """

    position: np.ndarray
    orientation: np.ndarray
    stamp: float | None
    received: float


class RosbridgeRobot:
    """A robot arm reached through rosbridge, following end-effector pose commands.

    Parameters
    ----------
    config : RosbridgeConfig
        URL, topics, rates and limits (GeoSACS-compatible defaults).
    client : RosbridgeClient, optional
        A client to use (it is connected if it is not yet); by default one for ``config.url``.
        The robot closes it in :meth:`close`.
    clock : callable() -> float
        Monotonic clock, seconds: pose ages, command pacing and throttling.
    sleep : callable(float) -> None
        How :meth:`command` waits out its ``dt``.
    wall_time : callable() -> float
        Seconds since the epoch, for the header stamps of published messages.

    Raises
    ------
    RobotConnectionError
        If the server cannot be reached, or no measured pose arrives within
        ``config.connect_timeout``.

    Attributes
    ----------
    bad_messages : int
        Pose and camera messages that could not be read (they are ignored).
    published : int
        Pose commands sent.
    """

    def __init__(
        self,
        config: RosbridgeConfig = RosbridgeConfig(),
        client: RosbridgeClient | None = None,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
        wall_time: Callable[[], float] = time.time,
    ):
        self.config = config
        self.client = client or RosbridgeClient(config.url, config.connect_timeout, config.reconnect_max_delay)
        self._clock = clock
        self._sleep = sleep
        self._wall_time = wall_time
        self._lock = threading.Lock()
        self._first_pose = threading.Event()
        self._pose: MeasuredPose | None = None
        self._last_bad = ""
        self._camera: tuple[str, bytes] | None = None
        self._decoded: tuple[bytes, np.ndarray] | None = None
        self.bad_messages = 0
        self.published = 0
        try:
            self._open()
            self.reset()
        except BaseException:
            self.client.close()
            raise

    def _open(self) -> None:
        config, client = self.config, self.client
        client.connect()
        client.advertise(config.command_topic, "geometry_msgs/PoseStamped")
        if config.gripper_type != "none":
            client.advertise(config.gripper_topic, config.gripper_type)
        client.subscribe(config.pose_topic, config.pose_type, self._on_pose)
        if config.camera_topic:
            client.subscribe(config.camera_topic, "sensor_msgs/CompressedImage", self._on_camera, queue_length=1)

    # --- the Robot protocol -----------------------------------------------------------------

    def reset(self) -> RobotState:
        """Wait for a measured pose and make it the target; gripper taken as open; time 0.

        Nothing is sent: a real robot is not moved home by software.

        Raises
        ------
        RobotConnectionError
            If no pose arrives within ``connect_timeout``.
        """
        config = self.config
        if not self._first_pose.wait(config.connect_timeout):
            raise RobotConnectionError(
                f"no {config.pose_type} arrived on {config.pose_topic} within {config.connect_timeout:g} s",
                self.where,
                "Check that the robot driver publishes it (rostopic echo / ros2 topic echo), or set pose_topic "
                "and pose_type in the [rosbridge] table of --config",
            )
        with self._lock:
            pose = self._pose
        self._target_position = pose.position
        self._target_orientation = pose.orientation
        self._gripper = 0.0
        self._error = ""
        now = self._clock()
        self._reset_time = now
        self._next_publish = now
        self._deadline = now
        return self.state()

    def command(self, position: np.ndarray, orientation: np.ndarray, gripper: float, dt: float) -> RobotState:
        """Stream a pose and gripper target for ``dt`` seconds of wall time.

        Parameters
        ----------
        position : ndarray, shape (3,)
            Target end-effector position, metres, in ``frame_id``.
        orientation : ndarray, shape (4,)
            Target orientation ``(x, y, z, w)``; normalised here.
        gripper : float
            Target closure, 0 open to 1 closed; clipped to [0, 1].
        dt : float
            Seconds, in [0, :data:`MAX_COMMAND_DT`]. Calls are paced to one ``dt`` apart: the
            call returns ``dt`` after the previous one returned, or at once if the caller is
            late.

        Returns
        -------
        RobotState
            ``ok=False`` with the reason when the command was rejected (non-finite values, a
            bad ``dt``) or the robot is unhealthy; the last good target is then kept.
        """
        problem = dt_problem(dt, "nothing was sent")
        if problem:
            self._error = problem
            return self.state()
        target = checked_pose(position, orientation, gripper)
        if self.health_problem():
            self._error = ""  # state() reports the health problem; the target is held
        elif isinstance(target, str):
            self._error = target
        else:
            self._target_position = target.position
            self._target_orientation = target.orientation
            self._command_gripper(target.gripper)
            self._error = ""
        self._publish_when_due()
        self._wait(float(dt))
        return self.state()

    def state(self) -> RobotState:
        """The latest measured pose, with ``ok=False`` while unhealthy or after a rejected command.

        ``gripper`` is the commanded closure (GeoSACS-style set-ups do not report the gripper);
        ``joint_positions`` is empty (joints are not read); ``time`` is seconds since
        :meth:`reset`.
        """
        with self._lock:
            pose = self._pose
        health = self.health_problem()
        if health:
            health += "; holding the last target"
        error = "; ".join(text for text in (health, self._error) if text)
        dot = abs(float(np.dot(self._target_orientation, pose.orientation)))
        return RobotState(
            position=pose.position,
            orientation=pose.orientation,
            gripper=self._gripper,
            joint_positions=np.empty(0),
            time=self._clock() - self._reset_time,
            position_error=float(np.linalg.norm(self._target_position - pose.position)),
            orientation_error=2.0 * math.acos(min(1.0, dot)),
            ok=not error,
            error=error,
        )

    @property
    def workspace(self):
        """Where the tool may be commanded (``[workspace]`` of the configuration)."""
        return self.config.workspace

    # --- health -----------------------------------------------------------------------------

    @property
    def where(self) -> str:
        """The robot's address, for messages: the rosbridge URL (or the transport's description)."""
        return getattr(self.client, "description", self.config.url)

    @property
    def connected(self) -> bool:
        """Whether the rosbridge connection is open."""
        return self.client.connected

    @property
    def pose_age(self) -> float:
        """Seconds since the latest measured pose arrived (infinite before the first)."""
        with self._lock:
            pose = self._pose
        return math.inf if pose is None else self._clock() - pose.received

    def health_problem(self) -> str:
        """Why the robot cannot be driven now, with what to do; empty when healthy."""
        config = self.config
        resume = "the controller pauses; press start to resume once it is back"
        if not self.client.connected:
            return f"connection to {self.where} lost, reconnecting automatically ({resume})"
        age = self.pose_age
        if age > config.stale_after:
            with self._lock:
                bad = f"; its last message was unusable: {self._last_bad}" if self._last_bad else ""
            return (
                f"measured pose on {config.pose_topic} is {age:.2f} s old (limit {config.stale_after:g} s){bad}; "
                f"check the robot driver ({resume})"
            )
        return ""

    @property
    def healthy(self) -> bool:
        """Connected, with a fresh measured pose."""
        return not self.health_problem()

    # --- camera -----------------------------------------------------------------------------

    @property
    def camera_jpeg(self) -> bytes | None:
        """The latest compressed camera image as received (JPEG or PNG bytes), or None."""
        with self._lock:
            return None if self._camera is None else self._camera[1]

    def render(self, camera: str = "front", width: int = 640, height: int = 480) -> np.ndarray | None:
        """The latest camera image, decoded and resized, for the viewer.

        Parameters
        ----------
        camera : str
            Ignored: the robot has one camera, ``camera_topic`` (the argument keeps the
            simulated robot's signature, which the run loop calls).
        width, height : int
            Size of the returned image, pixels.

        Returns
        -------
        ndarray, shape (height, width, 3), dtype uint8, or None
            None before the first image, without ``camera_topic``, or if the image cannot be
            decoded (counted in :attr:`bad_messages`).
        """
        data = self.camera_jpeg
        if data is None:
            return None
        if self._decoded is None or self._decoded[0] is not data:
            from PIL import Image, UnidentifiedImageError

            try:
                with Image.open(io.BytesIO(data)) as image:
                    self._decoded = data, np.asarray(image.convert("RGB").resize((width, height)))
            except (UnidentifiedImageError, OSError, ValueError):
                with self._lock:
                    self.bad_messages += 1
                return None
        return self._decoded[1]

    # --- life cycle -------------------------------------------------------------------------

    def close(self) -> None:
        """Stop publishing and subscribing and close the connection (idempotent)."""
        self.client.close()

    def __enter__(self) -> "RosbridgeRobot":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- internals --------------------------------------------------------------------------

    def _command_gripper(self, closure: float) -> None:
        config = self.config
        if config.gripper_type == "none":
            self._gripper = closure
            return
        if config.gripper_type == "std_msgs/String":
            changed = (closure >= 0.5) != (self._gripper >= 0.5)
            closure = 1.0 if closure >= 0.5 else 0.0
        else:
            changed = abs(closure - self._gripper) > 1e-6
        if changed and self.client.publish(config.gripper_topic, gripper_message(closure, config)):
            self._gripper = closure

    def _publish_when_due(self) -> None:
        now = self._clock()
        if now + _EPSILON < self._next_publish:
            return
        self._next_publish = max(self._next_publish + 1.0 / self.config.command_rate, now)
        message = pose_stamped_message(
            self._target_position,
            self._target_orientation,
            self.config.frame_id,
            self._wall_time(),
            self.config.ros_version,
        )
        if self.client.publish(self.config.command_topic, message):
            self.published += 1

    def _wait(self, dt: float) -> None:
        now = self._clock()
        self._deadline = max(self._deadline + dt, now)
        if self._deadline - now > 0.0:
            self._sleep(self._deadline - now)

    def _on_pose(self, message: dict) -> None:
        try:
            position, orientation, stamp = read_pose(message, self.config.pose_type)
        except FormatError as exc:
            with self._lock:
                self.bad_messages += 1
                self._last_bad = exc.what
            return
        with self._lock:
            self._pose = MeasuredPose(position, orientation, stamp, self._clock())
            self._last_bad = ""
        self._first_pose.set()

    def _on_camera(self, message: dict) -> None:
        try:
            image = read_compressed_image(message)
        except FormatError:
            with self._lock:
                self.bad_messages += 1
            return
        with self._lock:
            self._camera = image

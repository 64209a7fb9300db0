"""ROS messages as rosbridge sends them (JSON objects) to and from canalsa's values.

rosbridge writes every message as a JSON object with the fields of its ROS type. Quaternions
are ``(x, y, z, w)`` in ROS as in canalsa, so no reordering happens here. Time stamps are
``{secs, nsecs}`` in ROS 1 and ``{sec, nanosec}`` in ROS 2; both are read, and the robot's
``ros_version`` decides which is written. ``uint8[]`` fields (image data) arrive base64-encoded.

Readers raise :class:`~canalsa.errors.FormatError` for a message they cannot use; the
subscribers catch it, count the message as bad and keep the previous value.
"""

from __future__ import annotations

import base64
import math
from typing import Any

import numpy as np

from ...errors import FormatError
from .config import RosbridgeConfig

__all__ = [
    "header",
    "stamp_seconds",
    "pose_stamped_message",
    "read_pose",
    "gripper_message",
    "read_gripper",
    "read_compressed_image",
    "read_joy",
]


def header(frame_id: str, stamp: float, ros_version: int) -> dict:
    """A ``std_msgs/Header`` for ``stamp`` seconds since the epoch, in the robot's ROS dialect."""
    whole = math.floor(stamp)
    nanos = min(int(round((stamp - whole) * 1e9)), 999_999_999)
    if ros_version == 1:
        return {"seq": 0, "stamp": {"secs": whole, "nsecs": nanos}, "frame_id": frame_id}
    return {"stamp": {"sec": whole, "nanosec": nanos}, "frame_id": frame_id}


def stamp_seconds(message: Any) -> float | None:
    """Seconds of a message's ``header.stamp`` (ROS 1 or 2), or None if absent or zero."""
    try:
        stamp = message["header"]["stamp"]
        if "secs" in stamp:
            seconds = stamp["secs"] + stamp["nsecs"] * 1e-9
        else:
            seconds = stamp["sec"] + stamp["nanosec"] * 1e-9
        seconds = float(seconds)
    except (KeyError, TypeError, ValueError):
        return None
    return seconds if math.isfinite(seconds) and seconds > 0.0 else None


def pose_stamped_message(
    position: np.ndarray, orientation: np.ndarray, frame_id: str, stamp: float, ros_version: int
) -> dict:
    """A ``geometry_msgs/PoseStamped``.

    Parameters
    ----------
    position : ndarray, shape (3,)
        Metres, in ``frame_id``.
    orientation : ndarray, shape (4,)
        Unit quaternion ``(x, y, z, w)``.
    frame_id : str
    stamp : float
        Seconds since the epoch.
    ros_version : {1, 2}
    """
    x, y, z = (float(v) for v in position)
    qx, qy, qz, qw = (float(v) for v in orientation)
    return {
        "header": header(frame_id, stamp, ros_version),
        "pose": {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}},
    }


def _pose_parts(message: Any, msg_type: str) -> tuple[Any, Any]:
    if msg_type == "geometry_msgs/PoseStamped":
        return message["pose"]["position"], message["pose"]["orientation"]
    if msg_type == "geometry_msgs/PoseWithCovarianceStamped":
        return message["pose"]["pose"]["position"], message["pose"]["pose"]["orientation"]
    return message["transform"]["translation"], message["transform"]["rotation"]


def read_pose(message: Any, msg_type: str) -> tuple[np.ndarray, np.ndarray, float | None]:
    """Position, orientation and header stamp of a pose message.

    Parameters
    ----------
    message : dict
        A message of type ``msg_type`` (one of
        :data:`~canalsa.robots.rosbridge.config.POSE_MESSAGE_TYPES`).
    msg_type : str

    Returns
    -------
    position : ndarray, shape (3,)
        Metres.
    orientation : ndarray, shape (4,)
        Unit quaternion ``(x, y, z, w)`` (normalised here).
    stamp : float or None
        Header stamp, seconds, or None if the publisher left it zero.

    Raises
    ------
    FormatError
        If a field is missing, not a number, not finite, or the quaternion has zero norm.
    """
    try:
        position, orientation = _pose_parts(message, msg_type)
        p = np.array([position["x"], position["y"], position["z"]], dtype=float)
        q = np.array([orientation["x"], orientation["y"], orientation["z"], orientation["w"]], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise FormatError(f"not a {msg_type} message (missing or bad field {exc})") from None
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(q))):
        raise FormatError(f"{msg_type} with a NaN or infinite value: position {p.tolist()}, orientation {q.tolist()}")
    norm = float(np.linalg.norm(q))
    if norm < 1e-6:
        raise FormatError(f"{msg_type} with a zero quaternion")
    return p, q / norm, stamp_seconds(message)


def gripper_message(closure: float, config: RosbridgeConfig) -> dict:
    """The gripper command for a new commanded closure (0 open, 1 closed).

    ``std_msgs/String``: the toggle text (sent only when the state changes, by the caller);
    ``std_msgs/Float64``: the closure mapped onto ``[gripper_open_value, gripper_closed_value]``.
    """
    if config.gripper_type == "std_msgs/String":
        return {"data": config.gripper_toggle_text}
    span = config.gripper_closed_value - config.gripper_open_value
    return {"data": config.gripper_open_value + float(closure) * span}


def read_gripper(message: Any, config: RosbridgeConfig, previous: float) -> float:
    """The gripper closure (0 open, 1 closed) after a message on the gripper topic.

    ``std_msgs/String``: the toggle text flips ``previous`` between 0 and 1 (other texts leave it);
    ``std_msgs/Float64``: the value mapped back from ``[open_value, closed_value]`` to [0, 1].

    Raises
    ------
    FormatError
        For a message without a usable ``data`` field.
    """
    try:
        data = message["data"]
    except (KeyError, TypeError):
        raise FormatError(f"gripper message without 'data': {message!r}") from None
    if config.gripper_type == "std_msgs/String":
        if not isinstance(data, str):
            raise FormatError(f"gripper message data {data!r} is not a string")
        return 1.0 - previous if data == config.gripper_toggle_text else previous
    if isinstance(data, bool) or not isinstance(data, (int, float)) or not math.isfinite(data):
        raise FormatError(f"gripper message data {data!r} is not a finite number")
    span = config.gripper_closed_value - config.gripper_open_value
    return float(np.clip((data - config.gripper_open_value) / span, 0.0, 1.0))


def read_compressed_image(message: Any) -> tuple[str, bytes]:
    """Format (``"jpeg"``, ``"png"``, ...) and bytes of a ``sensor_msgs/CompressedImage``.

    Raises
    ------
    FormatError
        If ``data`` is neither base64 text nor a list of bytes.
    """
    try:
        data = message["data"]
        kind = str(message.get("format", ""))
        payload = base64.b64decode(data, validate=True) if isinstance(data, str) else bytes(data)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise FormatError(f"not a sensor_msgs/CompressedImage ({type(exc).__name__}: {exc})") from None
    return kind, payload


def read_joy(message: Any) -> tuple[tuple[float, ...], tuple[int, ...]]:
    """``axes`` and ``buttons`` of a ``sensor_msgs/Joy``.

    Raises
    ------
    FormatError
        If either is missing, not a list of numbers, or an axis is not finite.
    """
    try:
        axes = tuple(float(a) for a in message["axes"])
        buttons = tuple(int(b) for b in message["buttons"])
    except (KeyError, TypeError, ValueError, OverflowError) as exc:  # Overflow: 10**400, 1e400
        raise FormatError(f"not a sensor_msgs/Joy ({type(exc).__name__}: {exc})") from None
    if not all(math.isfinite(a) for a in axes):
        raise FormatError(f"sensor_msgs/Joy with a non-finite axis: {list(axes)}")
    return axes, buttons

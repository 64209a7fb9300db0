"""ROS 1 and ROS 2 bags, read with ``rosbags`` (no ROS installation needed).

One pose topic of the bag becomes one demonstration. Accepted message types are
``geometry_msgs/msg/PoseStamped``, ``PoseWithCovarianceStamped`` and ``TransformStamped``.
Samples are sorted by their header stamps; ``times`` are seconds since the earliest stamp.
ROS quaternions are already scalar-last ``(x, y, z, w)``. ``rosbags`` is the optional extra
``canalsa[bags]`` and is imported only when a bag is read.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..core.demos import Demonstration
from ..errors import CanalsaError, FormatError, MissingDependencyError

__all__ = ["POSE_MESSAGE_TYPES", "read_rosbag"]

# For each accepted message type: the message's position and orientation sub-messages.
_POSE_PARTS: dict[str, Callable[[Any], tuple[Any, Any]]] = {
    "geometry_msgs/msg/PoseStamped": lambda msg: (msg.pose.position, msg.pose.orientation),
    "geometry_msgs/msg/PoseWithCovarianceStamped": lambda msg: (msg.pose.pose.position, msg.pose.pose.orientation),
    "geometry_msgs/msg/TransformStamped": lambda msg: (msg.transform.translation, msg.transform.rotation),
}

#: Message types read as poses.
POSE_MESSAGE_TYPES = tuple(_POSE_PARTS)

_ROS2_STORAGE_SUFFIXES = (".db3", ".mcap")


def read_rosbag(path: Path, topic: str | None = None) -> list[Demonstration]:
    """Read the poses of one topic of a ROS bag.

    Parameters
    ----------
    path : Path
        A ROS 1 ``.bag`` file, a ROS 2 bag directory (holding ``metadata.yaml``), or the
        ``.db3`` / ``.mcap`` file inside such a directory.
    topic : str, optional
        The pose topic. May be omitted when the bag has exactly one pose topic.

    Returns
    -------
    list of Demonstration
        One demonstration with positions (m), orientations and times (s), ``source`` the path.

    Raises
    ------
    MissingDependencyError
        When ``rosbags`` (the extra ``canalsa[bags]``) is not installed.
    FormatError
        When the bag is unreadable, the topic is missing or
        ambiguous (the message lists the pose topics), or all header stamps are equal.
    DemonstrationError
        When the poses are unusable (too few, NaN, not moving, ...).
    """
    AnyReader, default_typestore = _import_rosbags()
    where = str(path)
    try:
        with AnyReader([_bag_location(path)], default_typestore=default_typestore) as reader:
            name, msgtype = _chosen_topic(reader.topics, topic, where)
            stamps, positions, orientations = _read_poses(reader, name, msgtype)
    except CanalsaError:
        raise
    except Exception as exc:  # any parser failure means an unreadable bag
        raise FormatError(
            f"cannot read the ROS bag ({type(exc).__name__}: {exc})",
            where,
            "The bag may be truncated, damaged or still being recorded; re-index it (ROS 1) or record it again",
        ) from exc
    order = np.argsort(stamps, kind="stable")
    stamps = stamps[order]
    if len(stamps) > 1 and stamps[0] == stamps[-1]:
        raise FormatError(
            f"all {len(stamps)} messages on {name} have the same header stamp",
            where,
            "The publisher does not stamp its poses; record them with header.stamp set",
        )
    times = (stamps - stamps[0]) * 1e-9
    return [Demonstration(positions[order], orientations[order], times=times, source=where)]


def _import_rosbags() -> tuple[Any, Any]:
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError as exc:
        raise MissingDependencyError(
            "reading ROS bags needs the rosbags package", fix="Install it with: pip install 'canalsa[bags]'"
        ) from exc
    # Used for ROS 2 bags recorded without embedded message definitions (before ROS 2 Iron).
    return AnyReader, get_typestore(Stores.LATEST)


def _bag_location(path: Path) -> Path:
    """The path ``rosbags`` opens: the ``.bag`` file or the ROS 2 bag directory."""
    if path.is_dir() or path.suffix == ".bag":
        return path
    if path.suffix in _ROS2_STORAGE_SUFFIXES:
        if (path.parent / "metadata.yaml").is_file():
            return path.parent
        raise FormatError(
            "is a ROS 2 storage file without metadata.yaml beside it",
            str(path),
            "Pass the bag directory that holds metadata.yaml and this file",
        )
    raise FormatError(
        f"suffix {path.suffix!r} is not a ROS bag's",
        str(path),
        "A ROS 1 bag must end in .bag; a ROS 2 bag is a directory with metadata.yaml",
    )


def _chosen_topic(topics: dict[str, Any], topic: str | None, where: str) -> tuple[str, str]:
    """The topic to read and its message type."""
    pose_topics = sorted(name for name, info in topics.items() if info.msgtype in _POSE_PARTS)
    listing = f"pose topics in the bag: {pose_topics or 'none'}; all topics: {sorted(topics)}"
    if topic is None:
        if len(pose_topics) != 1:
            raise FormatError(
                f"{'no' if not pose_topics else 'several'} pose topics ({listing})",
                where,
                "Name the topic with topic= (--topic on the command line)",
            )
        topic = pose_topics[0]
    if topic not in topics:
        raise FormatError(f"no topic {topic!r} ({listing})", where, "Name one of the pose topics")
    msgtype = topics[topic].msgtype
    if msgtype not in _POSE_PARTS:
        raise FormatError(
            f"topic {topic!r} carries {msgtype}, not a pose ({listing})",
            where,
            f"Name a topic of type {', '.join(POSE_MESSAGE_TYPES)}",
        )
    return topic, msgtype


def _read_poses(reader: Any, topic: str, msgtype: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Header stamps (ns, shape (M,)), positions (M, 3) and quaternions (M, 4) of a topic."""
    parts = _POSE_PARTS[msgtype]
    connections = [connection for connection in reader.connections if connection.topic == topic]
    stamps, positions, orientations = [], [], []
    for connection, _, raw in reader.messages(connections=connections):
        message = reader.deserialize(raw, connection.msgtype)
        position, orientation = parts(message)
        stamps.append(message.header.stamp.sec * 1_000_000_000 + message.header.stamp.nanosec)
        positions.append((position.x, position.y, position.z))
        orientations.append((orientation.x, orientation.y, orientation.z, orientation.w))
    return (
        np.array(stamps, dtype=np.int64),
        np.array(positions, dtype=float).reshape(-1, 3),
        np.array(orientations, dtype=float).reshape(-1, 4),
    )

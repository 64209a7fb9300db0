"""One ROS 2 participant (an rclpy node) with the publish/subscribe calls canalsa's ROS code uses.

:class:`Ros2Client` offers the interface of
:class:`~canalsa.robots.rosbridge.client.RosbridgeClient` — ``connect``, ``advertise``,
``publish``, ``subscribe``, ``connected``, ``close`` with messages as plain dicts — over native
ROS 2 (rclpy and the middleware installed with it, Fast DDS by default). So the robot, the
recorder and the ``/joy`` input work unchanged on either transport.

What it decides for the middleware:

* **Quality of service per role.** Commanded poses are *best effort, keep last 1*: a late pose
  is worthless and must never be replayed. The measured pose and the camera are subscribed
  best effort, depth 1 (which matches any publisher). The gripper and ``/joy`` are *reliable*
  (a lost toggle or button press changes what the robot does). ``command_reliability =
  "reliable"`` serves a driver that only accepts reliable commands.
* **Its own context and executor thread.** Each client owns an ``rclpy.Context`` (so several
  clients, and a test's nodes, can live in one process) and spins it on a daemon thread;
  callbacks run there and must be quick. :meth:`close` stops the thread, destroys the node and
  shuts the context down.
* **QoS mismatches are reported**, not silent: the middleware's incompatible-QoS events are
  kept in :attr:`qos_problems` with what to change, and the robot reports them as unhealthy.

rclpy is the optional extra ``canalsa[ros2]`` (pip-installable ROS 2 Jazzy), imported when a
client connects.
"""

from __future__ import annotations

import itertools
import threading
from typing import Any, Callable

from ...errors import FormatError, MissingDependencyError, RobotConnectionError
from .messages import message_class, message_from_dict, message_to_dict

__all__ = ["Ros2Client"]

_NAMES = itertools.count()


def _rclpy():
    try:
        import rclpy
        import rclpy.executors
        import rclpy.qos
    except ImportError as exc:
        raise MissingDependencyError(
            f"the ROS 2 robot needs rclpy ({exc})",
            "--robot ros2",
            "Install it: pip install 'canalsa[ros2]' (or source a ROS 2 installation)",
        ) from None
    return rclpy


class Ros2Client:
    """A node on a ROS 2 graph, with dict messages.

    Parameters
    ----------
    domain_id : int or None
        ROS domain (0–232); None uses ``ROS_DOMAIN_ID`` or 0.
    best_effort_publish : collection of str
        Topics published best effort, keep last 1 (commands); others are reliable, depth 10.
    reliable_subscribe : collection of str
        Topics subscribed reliable, depth 10 (gripper, joy); others best effort, depth 1.
    node_name : str
        Base name of the node; a number is appended so names are unique in the process.

    Attributes
    ----------
    dropped : int
        Messages that could not be published (client closed, or a message that does not fit
        its type).
    qos_problems : list of str
        Incompatible-QoS events seen, one line each with what to change.
    """

    def __init__(
        self,
        domain_id: int | None = None,
        best_effort_publish=(),
        reliable_subscribe=(),
        node_name: str = "canalsa",
    ):
        self.domain_id = domain_id
        self.best_effort_publish = frozenset(best_effort_publish)
        self.reliable_subscribe = frozenset(reliable_subscribe)
        self.node_name = f"{node_name}_{next(_NAMES)}"
        self.dropped = 0
        self.qos_problems: list[str] = []
        self._publishers: dict[str, tuple[Any, str]] = {}
        self._lock = threading.Lock()
        self._context = None
        self._node = None
        self._executor = None
        self._thread: threading.Thread | None = None
        self._closed = False

    @property
    def description(self) -> str:
        """Where this client talks, for messages: ``ROS 2 domain N``."""
        return f"ROS 2 domain {self.domain_id if self.domain_id is not None else 'default'}"

    # --- life cycle -------------------------------------------------------------------------

    def connect(self) -> "Ros2Client":
        """Create the context, the node and the executor thread (idempotent)."""
        if self._node is not None:
            return self
        rclpy = _rclpy()
        context = rclpy.Context()
        kwargs = {} if self.domain_id is None else {"domain_id": int(self.domain_id)}
        try:
            rclpy.init(context=context, **kwargs)
            self._node = rclpy.create_node(self.node_name, context=context)
        except Exception as exc:  # rclpy raises its own RCLError types for a bad domain or middleware
            raise RobotConnectionError(
                f"ROS 2 could not start ({exc})", self.description, "Check ROS_DOMAIN_ID and the RMW"
            ) from None
        self._context = context
        self._executor = rclpy.executors.SingleThreadedExecutor(context=context)
        self._executor.add_node(self._node)
        self._thread = threading.Thread(target=self._spin, name=self.node_name, daemon=True)
        self._thread.start()
        return self

    def _spin(self) -> None:
        from rclpy.executors import ExternalShutdownException

        try:
            while not self._closed and self._context.ok():
                self._executor.spin_once(timeout_sec=0.05)
        except (ExternalShutdownException, KeyboardInterrupt):
            pass
        except Exception:  # the context was shut down under the executor by close()
            if not self._closed:
                raise

    @property
    def connected(self) -> bool:
        """Whether the node is up (ROS 2 has no connection to lose; a dead peer shows as silence)."""
        return self._node is not None and not self._closed and self._context.ok()

    def close(self) -> None:
        """Stop the executor thread, destroy the node, shut the context down (idempotent)."""
        if self._closed:
            return
        self._closed = True
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        if self._node is not None:
            self._executor.shutdown(timeout_sec=1.0)
            self._node.destroy_node()
            self._context.try_shutdown()

    def __enter__(self) -> "Ros2Client":
        return self.connect()

    def __exit__(self, *exc) -> None:
        self.close()

    # --- topics -----------------------------------------------------------------------------

    def _qos(self, reliable: bool):
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=10 if reliable else 1,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.VOLATILE,
        )

    def _require_node(self):
        if self._node is None:
            raise RuntimeError("Ros2Client: call connect() before advertising or subscribing")
        return self._node

    def advertise(self, topic: str, msg_type: str) -> None:
        """Create a publisher of ``msg_type`` on ``topic`` with the QoS of its role."""
        from rclpy.event_handler import PublisherEventCallbacks

        node = self._require_node()
        reliable = topic not in self.best_effort_publish
        fix = (
            f'set command_reliability = "reliable" in the [ros2] table for {topic}'
            if not reliable
            else f"make the subscriber of {topic} reliable"
        )
        events = PublisherEventCallbacks(incompatible_qos=lambda info: self._qos_problem(topic, "subscriber", info, fix))
        publisher = node.create_publisher(message_class(msg_type), topic, self._qos(reliable), event_callbacks=events)
        self._publishers[topic] = (publisher, msg_type)

    def publish(self, topic: str, message: dict) -> bool:
        """Publish a dict message on an advertised topic; False (and counted) if it cannot go."""
        entry = self._publishers.get(topic)
        if entry is None:
            raise RuntimeError(f"Ros2Client.publish: topic {topic} was not advertised. Call advertise() first")
        if not self.connected:
            self.dropped += 1
            return False
        publisher, msg_type = entry
        try:
            publisher.publish(message_from_dict(msg_type, message))
        except FormatError:
            self.dropped += 1
            return False
        return True

    def subscribe(self, topic: str, msg_type: str, callback: Callable[[dict], None], queue_length: int = 0) -> None:
        """Call ``callback(dict)`` for every message on ``topic`` (on the executor thread)."""
        from rclpy.event_handler import SubscriptionEventCallbacks

        node = self._require_node()
        reliable = topic in self.reliable_subscribe
        fix = f"make the publisher of {topic} reliable" if reliable else "check the publisher's QoS"
        events = SubscriptionEventCallbacks(
            incompatible_qos=lambda info: self._qos_problem(topic, "publisher", info, fix)
        )
        node.create_subscription(
            message_class(msg_type),
            topic,
            lambda message: callback(message_to_dict(message)),
            self._qos(reliable),
            event_callbacks=events,
        )

    def _qos_problem(self, topic: str, peer: str, info: Any, fix: str) -> None:
        policy = getattr(info.last_policy_kind, "name", str(info.last_policy_kind))
        line = f"{topic}: a {peer} with an incompatible QoS ({policy}) cannot be matched; {fix}"
        with self._lock:
            if line not in self.qos_problems:
                self.qos_problems.append(line)

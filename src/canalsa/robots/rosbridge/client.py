"""The connection to ``rosbridge_server``: connect, advertise, publish, subscribe, reconnect.

A thin layer over ``roslibpy`` (pure Python, no ROS installation). It uses roslibpy's
``asyncio`` transport, whose event loop runs in one background thread shared by every client of
the process and can be connected and closed any number of times (Twisted's reactor, roslibpy's
default, cannot be restarted once stopped).

What this layer adds to roslibpy:

* a clear :class:`~canalsa.errors.RobotConnectionError` when the robot cannot be reached;
* reconnection with a short back-off (roslibpy's default grows to an hour), after which every
  subscription is renewed at once and every publisher advertised again with its next message
  (roslibpy's own renewal waits a second and queues one more renewal per failed attempt, so a
  long outage would end in a burst of duplicates);
* messages published while the connection is down are **dropped** and counted, never queued:
  roslibpy would send every queued pose at once on reconnection, and a robot must not replay
  old commands;
* :meth:`RosbridgeClient.close` stops reconnection attempts, including one already scheduled.

Subscriber callbacks run on roslibpy's thread: they must be quick and must not raise.
``roslibpy`` is the optional extra ``canalsa[ros]``, imported when a client connects.
"""

from __future__ import annotations

import logging
import threading
from types import ModuleType
from typing import Any, Callable

from ...errors import ConfigError, MissingDependencyError, RobotConnectionError
from .config import parse_url

__all__ = ["RosbridgeClient"]


def _roslibpy() -> ModuleType:
    try:
        import roslibpy
    except ImportError as exc:
        raise MissingDependencyError(
            f"the rosbridge robot needs roslibpy ({exc})", "--robot rosbridge", "Install it: pip install 'canalsa[ros]'"
        ) from None
    return roslibpy


# Connection trouble is reported through RobotState.error; keep roslibpy's and autobahn's log
# records (one per reconnection attempt) off the user's terminal unless the application
# configures logging itself.
for _name in ("roslibpy", "autobahn", "txaio"):
    logging.getLogger(_name).addHandler(logging.NullHandler())


class RosbridgeClient:
    """One WebSocket connection to a rosbridge server.

    Parameters
    ----------
    url : str
        ``ws://HOST:PORT`` of ``rosbridge_server`` (``rosbridge_websocket``).
    connect_timeout : float
        Seconds :meth:`connect` waits for the connection.
    reconnect_max_delay : float
        Longest wait between reconnection attempts, seconds; the first retry comes after at
        most a quarter second.

    Attributes
    ----------
    dropped : int
        Messages not sent because the connection was down.
    disconnections : int
        Times an open connection was lost.
    """

    def __init__(self, url: str, connect_timeout: float = 5.0, reconnect_max_delay: float = 2.0):
        parse_url(url)
        self.url = url
        self.connect_timeout = connect_timeout
        self.reconnect_max_delay = reconnect_max_delay
        self.dropped = 0
        self.disconnections = 0
        self._roslibpy: ModuleType | None = None
        self._ros: Any = None  # roslibpy.Ros
        self._publishers: dict[str, Any] = {}  # topic -> roslibpy.Topic
        self._subscriptions: list[tuple[Any, Callable[[dict], None]]] = []  # (roslibpy.Topic, callback)
        self._ever_connected = False
        self._lock = threading.Lock()
        self._open = False
        self._closed = False

    # -- connection ---------------------------------------------------------------------------

    def connect(self) -> "RosbridgeClient":
        """Open the connection and wait for it (at most ``connect_timeout`` seconds).

        Raises
        ------
        RobotConnectionError
            If the server does not answer in time (nothing keeps trying in the background).
        """
        if self._ros is not None:
            return self
        roslibpy = self._roslibpy = _roslibpy()
        ros = roslibpy.Ros(self.url, transport="asyncio")
        ros.factory.initialDelay = min(0.25, self.reconnect_max_delay)
        ros.factory.maxDelay = self.reconnect_max_delay
        ros.on("ready", self._on_ready)
        ros.on("close", self._on_close)
        self._ros = ros
        try:
            ros.run(timeout=self.connect_timeout)
        except roslibpy.core.RosTimeoutError:
            self.close()
            raise RobotConnectionError(
                f"no rosbridge server answered at {self.url} within {self.connect_timeout:g} s",
                "--url",
                "Start it on the robot (ROS 1: roslaunch rosbridge_server rosbridge_websocket.launch; "
                "ROS 2: ros2 launch rosbridge_server rosbridge_websocket_launch.xml) and check the host, "
                "the port (9090) and the firewall",
            ) from None
        with self._lock:  # in case the first "ready" came before the listener was registered
            self._ever_connected = self._open = True
        return self

    @property
    def connected(self) -> bool:
        """Whether the WebSocket is open now."""
        return self._ros is not None and not self._closed and bool(self._ros.is_connected)

    def close(self) -> None:
        """Unsubscribe, unadvertise, close the connection and stop reconnecting (idempotent)."""
        if self._closed or self._ros is None:
            self._closed = True
            return
        self._closed = True
        ros = self._ros
        ros.factory.maxRetries = 0  # no further attempts; one already scheduled is closed on ready
        if ros.is_connected:
            for subscription, _ in self._subscriptions:
                subscription.unsubscribe()
            for publisher in self._publishers.values():
                publisher.unadvertise()
            ros.close()
        self._subscriptions.clear()
        self._publishers.clear()

    def __enter__(self) -> "RosbridgeClient":
        return self.connect()

    def __exit__(self, *exc) -> None:
        self.close()

    def _on_ready(self, proto) -> None:
        if self._closed:
            proto.send_close()
            return
        with self._lock:
            reconnection = self._ever_connected
            self._ever_connected = self._open = True
            subscriptions = list(self._subscriptions)
        if reconnection:
            for subscription, callback in subscriptions:
                subscription.unsubscribe()  # forget the old subscription id, then subscribe anew
                subscription.subscribe(callback)

    def _on_close(self, _proto) -> None:
        with self._lock:
            if self._open:
                self.disconnections += 1
            self._open = False

    # -- topics -------------------------------------------------------------------------------

    def advertise(self, topic: str, msg_type: str) -> None:
        """Announce that this client publishes ``msg_type`` messages on ``topic``."""
        if topic not in self._publishers:
            self._publishers[topic] = self._roslibpy.Topic(
                self._require_ros(), topic, msg_type, reconnect_on_close=False
            )
        self._publishers[topic].advertise()

    def publish(self, topic: str, message: dict) -> bool:
        """Send a message on an advertised topic now; False (and counted) if disconnected.

        Raises
        ------
        RuntimeError
            If ``topic`` was not advertised.
        """
        publisher = self._publishers.get(topic)
        if publisher is None:
            raise RuntimeError(f"RosbridgeClient.publish: topic {topic} was not advertised. Call advertise() first")
        if not self.connected:
            self.dropped += 1
            return False
        publisher.publish(self._roslibpy.Message(message))
        return True

    def subscribe(self, topic: str, msg_type: str, callback: Callable[[dict], None], queue_length: int = 0) -> None:
        """Call ``callback(message)`` (on roslibpy's thread) for every message on ``topic``.

        ``queue_length = 1`` asks the server to drop all but the latest pending message (for
        large messages such as images). One subscription per topic.

        Raises
        ------
        RuntimeError
            If ``topic`` is already subscribed by this client, or the client is not connected.
        """
        ros = self._require_ros()
        if any(s.name == topic for s, _ in self._subscriptions):
            raise RuntimeError(f"RosbridgeClient.subscribe: topic {topic} is subscribed twice. Use different topics")
        subscription = self._roslibpy.Topic(ros, topic, msg_type, queue_length=queue_length, reconnect_on_close=False)
        with self._lock:
            self._subscriptions.append((subscription, callback))
        subscription.subscribe(callback)

    def _require_ros(self) -> Any:
        if self._ros is None or self._closed:
            raise RuntimeError("RosbridgeClient: the client is not connected. Call connect() first")
        return self._ros

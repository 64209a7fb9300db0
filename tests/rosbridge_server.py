"""A small rosbridge server for tests: the rosbridge v2 JSON protocol over WebSocket, on 127.0.0.1.

:class:`FakeRosbridge` speaks the part of the protocol that clients use for topics: ``advertise``,
``unadvertise``, ``publish``, ``subscribe``, ``unsubscribe``; ``call_service`` gets a failed
``service_response`` (there are no services here) and an unknown op gets a ``status`` error, as
``rosbridge_server`` answers. It records everything clients publish, publishes fake messages
(a measured pose, Joy, a camera image) to the clients that subscribed, and can drop every
connection and refuse new ones for a while, to test reconnection.

The server runs its own asyncio loop in a background thread (``websockets``); every method is
called from the test's thread. Use it as a context manager, or call :meth:`start` and
:meth:`stop`.
"""

from __future__ import annotations

import asyncio
import json
import threading
import time
from dataclasses import dataclass
from http import HTTPStatus
from typing import Any, Callable

from websockets.asyncio.server import ServerConnection, serve

__all__ = ["Published", "FakeRosbridge", "PoseFeeder", "pose_stamped", "ros_stamp", "wait_until"]


@dataclass(frozen=True)
class Published:
    """One message a client published: its topic, content and arrival time (``time.monotonic``)."""

    topic: str
    msg: dict
    received: float


def wait_until(condition: Callable[[], bool], timeout: float = 60.0, what: str = "condition") -> None:
    """Poll ``condition`` every 10 ms until it holds; raise AssertionError after ``timeout`` seconds.

    ``timeout`` only guards against a hang: a loaded machine may take long to reach the state.
    """
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.01)


def ros_stamp(seconds: float, ros_version: int = 1) -> dict:
    """A ROS time stamp as rosbridge writes it: ``secs``/``nsecs`` (ROS 1) or ``sec``/``nanosec``."""
    whole = int(seconds)
    nanos = int(round((seconds - whole) * 1e9))
    return {"secs": whole, "nsecs": nanos} if ros_version == 1 else {"sec": whole, "nanosec": nanos}


def pose_stamped(position, orientation=(0.0, 0.0, 0.0, 1.0), stamp: float = 0.0, frame_id: str = "base") -> dict:
    """A ``geometry_msgs/PoseStamped`` message (ROS 1 header), quaternion ``(x, y, z, w)``."""
    x, y, z = (float(v) for v in position)
    qx, qy, qz, qw = (float(v) for v in orientation)
    return {
        "header": {"seq": 0, "stamp": ros_stamp(stamp), "frame_id": frame_id},
        "pose": {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}},
    }


class FakeRosbridge:
    """A rosbridge WebSocket server on 127.0.0.1 and a free port.

    Attributes
    ----------
    advertised : dict
        Topic name to message type, for every ``advertise`` received (kept after unadvertise).
    ops : list of dict
        Every message received from clients, in order.
    connections_made : int
        WebSocket connections accepted so far.
    connections_refused : int
        Connection attempts turned away while refusing (see :meth:`drop_connections`).
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._published: list[Published] = []
        self._subscribers: dict[str, set[ServerConnection]] = {}
        self._connections: set[ServerConnection] = set()
        self._accepting = True
        self.advertised: dict[str, str] = {}
        self.ops: list[dict] = []
        self.connections_made = 0
        self.connections_refused = 0
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._stopped: asyncio.Event | None = None
        self.port = 0

    # -- life cycle ---------------------------------------------------------------------------

    @property
    def url(self) -> str:
        """``ws://127.0.0.1:PORT``."""
        return f"ws://127.0.0.1:{self.port}"

    def start(self) -> "FakeRosbridge":
        """Start serving in a background thread; returns once the port is bound."""
        self._thread = threading.Thread(target=self._run, name="fake-rosbridge", daemon=True)
        self._thread.start()
        if not self._ready.wait(5.0):
            raise RuntimeError("the fake rosbridge server did not start")
        return self

    def stop(self) -> None:
        """Close every connection, stop serving and join the thread."""
        if self._loop is not None and self._stopped is not None:
            self._loop.call_soon_threadsafe(self._stopped.set)
        if self._thread is not None:
            self._thread.join(5.0)
            self._thread = None

    def __enter__(self) -> "FakeRosbridge":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def _run(self) -> None:
        asyncio.run(self._serve())

    async def _serve(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._stopped = asyncio.Event()
        async with serve(self._handle, "127.0.0.1", 0, process_request=self._admit, ping_interval=None) as server:
            self.port = server.sockets[0].getsockname()[1]
            self._ready.set()
            await self._stopped.wait()
            for connection in list(self._connections):
                await connection.close()

    # -- what clients sent --------------------------------------------------------------------

    def published(self, topic: str | None = None) -> list[Published]:
        """Messages clients published, all or on one topic, in arrival order."""
        with self._lock:
            return [p for p in self._published if topic is None or p.topic == topic]

    def subscribed(self, topic: str) -> bool:
        """Whether a connected client is subscribed to ``topic``."""
        with self._lock:
            return bool(self._subscribers.get(topic))

    @property
    def client_count(self) -> int:
        """Open client connections."""
        with self._lock:
            return len(self._connections)

    # -- acting as the robot side --------------------------------------------------------------

    def publish(self, topic: str, msg: dict) -> int:
        """Send ``msg`` on ``topic`` to every subscribed client; returns how many got it."""
        with self._lock:
            targets = list(self._subscribers.get(topic, ()))
        frame = json.dumps({"op": "publish", "topic": topic, "msg": msg})
        for connection in targets:
            asyncio.run_coroutine_threadsafe(self._send(connection, frame), self._loop).result(5.0)
        return len(targets)

    def drop_connections(self, refuse: bool = True) -> None:
        """Close every client connection; with ``refuse``, turn new ones away until :meth:`accept`."""
        with self._lock:
            self._accepting = not refuse
            targets = list(self._connections)
        for connection in targets:
            asyncio.run_coroutine_threadsafe(connection.close(), self._loop).result(5.0)

    def accept(self) -> None:
        """Accept connections again after :meth:`drop_connections`."""
        with self._lock:
            self._accepting = True

    # -- protocol -----------------------------------------------------------------------------

    def _admit(self, connection: ServerConnection, request: Any):
        with self._lock:
            accepting = self._accepting
            self.connections_refused += not accepting
        if not accepting:
            return connection.respond(HTTPStatus.SERVICE_UNAVAILABLE, "the test refuses connections\n")
        return None

    async def _handle(self, connection: ServerConnection) -> None:
        with self._lock:
            self._connections.add(connection)
            self.connections_made += 1
        try:
            async for frame in connection:
                await self._dispatch(connection, json.loads(frame))
        except Exception:  # a client vanishing mid-frame ends its connection, nothing else
            pass
        finally:
            with self._lock:
                self._connections.discard(connection)
                for subscribers in self._subscribers.values():
                    subscribers.discard(connection)

    async def _dispatch(self, connection: ServerConnection, message: dict) -> None:
        op = message.get("op")
        with self._lock:
            self.ops.append(message)
            if op == "advertise":
                self.advertised[message["topic"]] = message["type"]
            elif op == "publish":
                self._published.append(Published(message["topic"], message["msg"], time.monotonic()))
            elif op == "subscribe":
                self._subscribers.setdefault(message["topic"], set()).add(connection)
            elif op == "unsubscribe":
                self._subscribers.get(message["topic"], set()).discard(connection)
        if op == "call_service":
            reply = {
                "op": "service_response",
                "id": message.get("id"),
                "service": message.get("service"),
                "values": "no services in the test server",
                "result": False,
            }
            await self._send(connection, json.dumps(reply))
        elif op not in ("advertise", "unadvertise", "publish", "subscribe", "unsubscribe"):
            reply = {"op": "status", "level": "error", "id": message.get("id"), "msg": f"unknown op {op!r}"}
            await self._send(connection, json.dumps(reply))

    @staticmethod
    async def _send(connection: ServerConnection, frame: str) -> None:
        try:
            await connection.send(frame)
        except Exception:  # the client went away: the message is lost, as on a real network
            pass


class PoseFeeder:
    """Publishes stamped poses on a topic from a background thread, like a robot driver.

    Parameters
    ----------
    server : FakeRosbridge
    topic : str
    period : float
        Seconds between messages (wall clock).
    position : callable(int) -> sequence of 3 floats
        Position of the k-th message, metres.
    stamp0, stamp_step : float
        Header stamp of message k is ``stamp0 + k * stamp_step`` seconds.
    stamp : callable(int) -> float, optional
        Header stamp of message k instead (a clock that jumps).
    """

    def __init__(
        self,
        server: FakeRosbridge,
        topic: str = "/lio_1c/pose",
        period: float = 0.01,
        position: Callable[[int], Any] = lambda k: (0.4, 0.0, 0.3),
        stamp0: float = 1000.0,
        stamp_step: float = 0.01,
        stamp: Callable[[int], float] | None = None,
    ):
        self.server, self.topic, self.period = server, topic, period
        self.position = position
        self.stamp = stamp if stamp is not None else (lambda k: stamp0 + k * stamp_step)
        self.sent = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="pose-feeder", daemon=True)

    def start(self) -> "PoseFeeder":
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(5.0)

    def __enter__(self) -> "PoseFeeder":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def _run(self) -> None:
        k = 0
        while not self._stop.wait(self.period):
            if not self.server.subscribed(self.topic):
                continue
            msg = pose_stamped(self.position(k), stamp=self.stamp(k))
            if self.server.publish(self.topic, msg):
                k += 1
                self.sent = k

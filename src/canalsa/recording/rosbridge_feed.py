"""Feeding a recorder from a robot's topics through rosbridge (kinesthetic demonstrations).

:class:`RosbridgeFeed` subscribes to the measured pose topic and, optionally, to a gripper topic,
and passes every pose to a :class:`~canalsa.recording.recorder.DemonstrationRecorder` with the
gripper state of that moment. Nothing is published: the person moves the arm by hand (gravity
compensation, teach mode) and whatever toggles the gripper on the robot side is recorded.

Time stamps are the messages' header stamps (the robot's clock). If the first pose message has
no stamp, the whole recording uses the arrival times instead; a later message without a stamp
in a stamped recording is rejected.

The subscriber callbacks run on the client's thread; the recorder is only touched under a lock.
"""

from __future__ import annotations

import threading
import time
from typing import Callable

from ..control.intent import Intent
from ..core.demos import Demonstration
from ..errors import FormatError
from ..robots.rosbridge.client import RosbridgeClient
from ..robots.rosbridge.config import RosbridgeConfig
from ..robots.rosbridge.messages import read_gripper, read_pose
from .recorder import DemonstrationRecorder, RecorderState, SampleSink

__all__ = ["RosbridgeFeed"]


class RosbridgeFeed:
    """A recorder fed by a rosbridge pose topic (and a gripper topic).

    Parameters
    ----------
    client : RosbridgeClient
        Connected.
    config : RosbridgeConfig
        ``pose_topic`` and ``pose_type`` are read; with ``record_gripper``, also
        ``gripper_topic``, ``gripper_type`` (String toggles or Float64 values) and its values.
    source : str
        Name of the demonstration (the output file).
    record_gripper : bool
        Whether to subscribe to the gripper topic and record the gripper (starts open).
    clock : callable() -> float
        Seconds, for unstamped messages.
    sink : callable, optional
        Called with every stored sample (:data:`~canalsa.recording.recorder.SampleSink`), on
        the client's thread.

    Attributes
    ----------
    messages : int
        Pose messages received (recording or not).
    bad_messages : int
        Pose and gripper messages that could not be read.
    """

    def __init__(
        self,
        client: RosbridgeClient,
        config: RosbridgeConfig,
        source: str = "recording",
        record_gripper: bool = False,
        clock: Callable[[], float] = time.monotonic,
        sink: SampleSink | None = None,
    ):
        self.config = config
        self.recorder = DemonstrationRecorder(source, with_gripper=record_gripper, sink=sink)
        self.messages = 0
        self.bad_messages = 0
        self._clock = clock
        self._lock = threading.Lock()
        self._first = threading.Event()
        self._stamped: bool | None = None
        self._gripper = 0.0
        client.subscribe(config.pose_topic, config.pose_type, self._on_pose)
        if record_gripper:
            client.subscribe(config.gripper_topic, config.gripper_type, self._on_gripper)

    def wait_for_pose(self, timeout: float) -> bool:
        """Whether a pose message arrived within ``timeout`` seconds."""
        return self._first.wait(timeout)

    @property
    def state(self) -> RecorderState:
        with self._lock:
            return self.recorder.state

    @property
    def n_samples(self) -> int:
        with self._lock:
            return self.recorder.n_samples

    def handle(self, intent: Intent) -> bool:
        """Start or stop from the user's intent; whether the state changed."""
        with self._lock:
            return self.recorder.handle(intent)

    def stop(self) -> None:
        """End the recording now."""
        with self._lock:
            self.recorder.stop()

    def gap_report(self) -> str:
        """Skipped samples and clock jumps so far (see :meth:`DemonstrationRecorder.gap_report`)."""
        with self._lock:
            return self.recorder.gap_report() if self.recorder.has_gaps else ""

    def demonstration(self, allow_gaps: bool = False) -> Demonstration:
        """The recorded demonstration (see :meth:`DemonstrationRecorder.demonstration`)."""
        with self._lock:
            return self.recorder.demonstration(allow_gaps)

    def _on_pose(self, message: dict) -> None:
        arrived = self._clock()
        try:
            position, orientation, stamp = read_pose(message, self.config.pose_type)
        except FormatError:
            with self._lock:
                self.bad_messages += 1
            return
        with self._lock:
            self.messages += 1
            if self._stamped is None:
                self._stamped = stamp is not None
            if self._stamped and stamp is None:
                self.bad_messages += 1
            else:
                gripper = self._gripper if self.recorder.with_gripper else None
                self.recorder.add(stamp if self._stamped else arrived, position, orientation, gripper)
        self._first.set()

    def _on_gripper(self, message: dict) -> None:
        with self._lock:
            try:
                self._gripper = read_gripper(message, self.config, self._gripper)
            except FormatError:
                self.bad_messages += 1

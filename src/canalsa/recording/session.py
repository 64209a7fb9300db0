"""The recording loops: read the user's input, start and stop, collect samples until the stop.

* :func:`record_from_rosbridge`: a kinesthetic demonstration on a real robot, poses from a topic.
* :func:`record_from_sim`: teleoperating the simulated arm (:class:`~canalsa.recording.teleop.Teleop`).

Both end when the user stops the recording (``start`` again, or ``stop``), when a scripted
input has played its last step (the recording then stops there), or when ``should_stop()`` says
so (SIGINT and SIGTERM, :mod:`canalsa.stop_signals`): a recording in progress then stops and is
returned, one not started yet returns None. Both print what happens through ``print_line``.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable

from ..control.intent import Intent
from ..core.demos import Demonstration
from ..errors import ConfigError, RobotConnectionError
from ..core.mapping import ViewFrame
from ..robots import guarded
from ..robots.rosbridge.client import RosbridgeClient
from ..runner import InputSource
from .partial import PartialRecording
from .recorder import DemonstrationRecorder, RecorderState
from .rosbridge_feed import RosbridgeFeed
from .teleop import Teleop, TeleopConfig

__all__ = ["record_from_rosbridge", "record_from_sim"]

_STARTED = "recording: press start again (Enter) or stop (Space) to finish"


def _script_ended(inputs: InputSource, state: RecorderState) -> bool:
    """Whether a finite input (a script) is over; raises if it never started the recording."""
    if not getattr(inputs, "finished", False):
        return False
    if state is RecorderState.WAITING:
        raise ConfigError(
            "the input script ended before the recording started",
            "--input",
            'Add a step such as {"t": 0.5, "press": ["start"]}',
        )
    return True


def _signalled(should_stop: Callable[[], bool] | None, stop: Callable[[], None], state: RecorderState) -> bool:
    """Whether a stop signal ends the loop; a recording in progress is stopped first."""
    if should_stop is None or not should_stop():
        return False
    if state is RecorderState.RECORDING:
        stop()
    return True


def _report(state: RecorderState, samples: int, print_line: Callable[[str], None], gaps: str = "") -> None:
    if state is RecorderState.RECORDING:
        print_line(_STARTED)
    elif state is RecorderState.STOPPED:
        print_line(f"stopped after {samples} samples" + (f"; {gaps}" if gaps else ""))


class _PartialWatch:
    """Says once, through ``print_line``, that the partial recording file could not be written."""

    def __init__(self, partial: PartialRecording | None, print_line: Callable[[str], None]):
        self.partial = partial
        self.print_line = print_line
        self.said = False

    @property
    def sink(self):
        return None if self.partial is None else self.partial.write

    def check(self) -> None:
        if not self.said and self.partial is not None and self.partial.error is not None:
            self.print_line(f"warning: {self.partial.error}")
            self.said = True


def record_from_rosbridge(
    feed: RosbridgeFeed,
    client: RosbridgeClient,
    inputs: InputSource,
    print_line: Callable[[str], None] = print,
    poll_rate: float = 50.0,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
    partial: PartialRecording | None = None,
    allow_gaps: bool = False,
    should_stop: Callable[[], bool] | None = None,
) -> Demonstration | None:
    """Record until the user stops, polling ``inputs`` ``poll_rate`` times a second.

    Parameters
    ----------
    feed : RosbridgeFeed
        Subscribed to the pose (and gripper) topic.
    client : RosbridgeClient
        Its connection, watched to report drops (the recording goes on; samples resume when
        the connection is back).
    inputs : InputSource
        Start and stop come from its ``start`` and ``stop`` actions.
    partial : PartialRecording, optional
        The file the feed streams samples to (its ``sink``); a write failure is reported once.
    allow_gaps : bool
        Return a recording with skipped samples or clock jumps instead of refusing it.
    should_stop : callable() -> bool, optional
        Polled every loop: a stop signal (see the module notes).

    Returns
    -------
    Demonstration or None
        None if a stop signal came before the recording started.

    Raises
    ------
    RobotConnectionError
        If no pose arrives within ``connect_timeout``.
    ConfigError
        If a script ends before starting.
    DemonstrationError
        If too few usable samples were recorded, or there are gaps and not ``allow_gaps``.
    """
    config = feed.config
    watch = _PartialWatch(partial, print_line)
    if not feed.wait_for_pose(config.connect_timeout):
        raise RobotConnectionError(
            f"no {config.pose_type} arrived on {config.pose_topic} within {config.connect_timeout:g} s",
            getattr(client, "description", config.url),
            "Check the topic name (--topic) and that the robot driver publishes it",
        )
    print_line(f"receiving {config.pose_topic}; press start (Enter, or the pad's start button) to record")
    connected = True
    while True:
        if feed.handle(inputs.poll(clock())):
            _report(feed.state, feed.n_samples, print_line, feed.gap_report())
        if feed.state is RecorderState.STOPPED:
            break
        if _signalled(should_stop, feed.stop, feed.state):
            if feed.state is not RecorderState.STOPPED:
                return None
            _report(feed.state, feed.n_samples, print_line, feed.gap_report())
            break
        if _script_ended(inputs, feed.state):
            feed.stop()
            _report(feed.state, feed.n_samples, print_line, feed.gap_report())
            break
        watch.check()
        if client.connected != connected:
            connected = client.connected
            print_line("connection to the robot back" if connected else "connection to the robot lost; reconnecting")
        sleep(1.0 / poll_rate)
    watch.check()
    return feed.demonstration(allow_gaps)


def record_from_sim(
    robot,
    inputs: InputSource,
    view: ViewFrame,
    source: str = "recording",
    print_line: Callable[[str], None] = print,
    realtime: bool = True,
    control_rate: float = 100.0,
    teleop: TeleopConfig = TeleopConfig(),
    partial: PartialRecording | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Demonstration | None:
    """Teleoperate the simulated arm and record its measured poses and the gripper.

    Parameters
    ----------
    robot : SimRobot
        Reset here. Its simulated time is the clock of ``inputs`` and of the samples. Driven
        through the motion envelope (:func:`canalsa.robots.guarded`): when the arm stops
        following the stick, it is held where it is until ``start`` is pressed (that press
        resumes; it does not stop the recording).
    inputs : InputSource
        Stick and buttons (see :mod:`canalsa.recording.teleop`); ``start`` and ``stop`` start and
        stop the recording.
    view : ViewFrame
        Where the user is.
    source : str
        Name of the demonstration.
    realtime : bool
        Pace the loop to the wall clock (a person at the controls); False runs as fast as
        possible (scripts).
    control_rate : float
        Commands per simulated second, Hz.
    teleop : TeleopConfig
    partial : PartialRecording, optional
        Every recorded sample is streamed to it; a write failure is reported once.
    should_stop : callable() -> bool, optional
        Polled every tick: a stop signal (see the module notes). The arm is then told to hold
        where it is.

    Returns
    -------
    Demonstration or None
        None if a stop signal came before the recording started.

    Raises
    ------
    ConfigError
        If a script ends before starting the recording.
    DemonstrationError
        If too few usable samples were recorded.
    """
    robot = guarded(robot)
    state = robot.reset()
    driver = Teleop(view, state.position, state.orientation, teleop)
    watch = _PartialWatch(partial, print_line)
    recorder = DemonstrationRecorder(source, with_gripper=True, sink=watch.sink)
    dt = 1.0 / control_rate
    next_tick = time.monotonic()
    print_line("simulator ready; press start (Enter, or the pad's start button) to record")
    while True:
        intent: Intent = inputs.poll(robot.time)
        if robot.tracking_loss is not None and intent.start:
            state = robot.resume()
            driver.position = state.position.copy()
            print_line("resumed")
            intent = dataclasses.replace(intent, start=False)
        if recorder.handle(intent):
            _report(recorder.state, recorder.n_samples, print_line)
        if recorder.state is RecorderState.STOPPED:
            break
        if _signalled(should_stop, recorder.stop, recorder.state):
            robot.command(state.position, state.orientation, state.gripper, 0.0)  # hold
            if recorder.state is not RecorderState.STOPPED:
                return None
            _report(recorder.state, recorder.n_samples, print_line)
            break
        if _script_ended(inputs, recorder.state):
            recorder.stop()
            _report(recorder.state, recorder.n_samples, print_line)
            break
        height_mode = driver.height_mode
        position, orientation, gripper = driver.tick(dt, intent, state.position)
        if driver.height_mode != height_mode:
            print_line("stick forward/back: " + ("up/down" if driver.height_mode else "away/towards you"))
        held = robot.tracking_loss is not None
        state = robot.command(position, orientation, gripper, dt)
        if not held and robot.tracking_loss is not None:
            print_line(f"{robot.tracking_loss.reason}: press start (Enter) to resume")
        recorder.add(state.time, state.position, state.orientation, gripper)
        watch.check()
        if realtime:
            next_tick += dt
            delay = next_tick - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_tick = time.monotonic()
    return recorder.demonstration()

"""The run loop: input → controller → robot → task, viewer and log, at a fixed control rate.

This is the edge of the system where clocks, devices and the simulator meet the pure core. One
:meth:`Runner.tick` reads every input source, ticks the controller with the control period, sends
the command to the robot and lets the task, the viewer and the log see the result (the log also
gets the commanded trajectory, :mod:`canalsa.control.trajectory_log`).

The robot is always driven through the motion envelope (:class:`canalsa.robots.GuardedRobot`):
a robot given unguarded is wrapped with the controller's limits. When its tracking watchdog
trips, the run pauses (``pause`` event with reason ``tracking_lost``, and a ``tracking_lost``
event with the errors), the arm is held where it is, and only ``start`` resumes.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .control import Command, Intent, SharedController
from .control.trajectory_log import TrajectoryRecorder
from .errors import ConfigError, SafetyError
from .files import write_text
from .robots import Robot, RobotState, guarded
from .run_inputs import AutoPilot, InputSource, MergedInput, ViewerInput
from .study.session_measures import summarize_session
from .stop_signals import StopSignals, current_stop_signals

__all__ = ["InputSource", "AutoPilot", "MergedInput", "RunConfig", "RunResult", "Runner"]



@dataclass(frozen=True)
class RunConfig:
    """How the run loop runs.

    Attributes
    ----------
    control_rate : float
        Controller and robot command rate, Hz.
    realtime : bool
        Pace the loop to the wall clock; False runs as fast as the machine allows (headless).
    camera : str
        The robot camera shown in the viewer (``front``: where the user sits); the viewer
        asks for a frame only as often as it shows one (rendering is costly).
    web_only : bool
        The viewer's page is the only input: closing it pauses the robot. With another device
        (a gamepad, the keyboard) the page may stay closed.
    """

    control_rate: float = 100.0
    realtime: bool = True
    camera: str = "front"
    web_only: bool = False

    def __post_init__(self) -> None:
        if not 1.0 <= self.control_rate <= 2000.0:
            raise ConfigError(f"control_rate = {self.control_rate} Hz is out of range", "RunConfig", "Use 1 to 2000 Hz")


@dataclass(frozen=True)
class RunResult:
    """What a run did: its length, last command, task score and where the files went.

    ``tracking_loss`` is the watchdog's reason the last time the arm stopped following its
    commands (None if it always followed).
    """

    ticks: int
    simulated_seconds: float
    wall_seconds: float
    last_command: Command
    robot_state: RobotState
    score: Any = None
    files: dict[str, str] = field(default_factory=dict)
    max_tracking_error: float = 0.0
    tracking_loss: str | None = None

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.simulated_seconds / max(self.wall_seconds, 1e-9)


class Runner:
    """Connects the controller to a robot, an input source, and optionally a task and a viewer.

    Parameters
    ----------
    controller : SharedController
    robot : Robot
        Driven through the motion envelope: wrapped in a :class:`~canalsa.robots.GuardedRobot`
        with the controller's limits unless it is one already.
    inputs : InputSource
    episode : optional
        A task episode with ``step(robot_state, command)`` and ``score()``.
    viewer : optional
        A started :class:`canalsa.viewer.Viewer`.
    config : RunConfig, optional
    clock : callable() -> float
        Wall clock, seconds (``time.monotonic``).
    speaker : optional
        A :class:`canalsa.feedback.Speaker`: the run's events are spoken (it never blocks).
        With a viewer, the events are also shown on its pages with a sound each
        (:meth:`canalsa.viewer.Viewer.show_event`).
    signals : StopSignals, optional
        SIGINT and SIGTERM handling (:mod:`canalsa.stop_signals`); by default the command
        line's, or the runner's own, installed only while it commands the robot.
    """

    def __init__(
        self,
        controller: SharedController,
        robot: Robot,
        inputs: InputSource,
        episode: Any = None,
        viewer: Any = None,
        config: RunConfig | None = None,
        clock: Callable[[], float] = time.monotonic,
        speaker: Any = None,
        signals: StopSignals | None = None,
    ):
        self.controller = controller
        self.robot = guarded(robot, controller.config)
        self.config = config or RunConfig()
        if viewer is not None:
            inputs = MergedInput([inputs, ViewerInput(viewer, pauses_when_closed=self.config.web_only)])
        self.inputs = inputs
        self.episode = episode
        self.viewer = viewer
        self._clock = clock
        self.signals = signals if signals is not None else current_stop_signals()
        self._stop_requested = False
        self.ticks = 0
        self.max_tracking_error = 0.0
        self.tracking_loss: str | None = None
        self.robot_state = self.robot.reset()
        self.command: Command | None = None
        self._trajectory = TrajectoryRecorder(controller.log, controller.canal)
        self.speaker = speaker
        self._events = None
        self._show_event = getattr(viewer, "show_event", None)
        if speaker is not None or self._show_event is not None:
            from .feedback import FeedbackEvents

            self._events = FeedbackEvents()

    @property
    def dt(self) -> float:
        """Control period, seconds."""
        return 1.0 / self.config.control_rate

    def request_stop(self, *_: object) -> None:
        """Ask the loop to end after the current tick, as SIGINT and SIGTERM do."""
        self._stop_requested = True

    @property
    def stop_requested(self) -> bool:
        """Whether :meth:`request_stop` was called or a stop signal arrived."""
        return self._stop_requested or self.signals.requested

    def tick(self, now: float) -> Command:
        """One control period: input, controller, robot, task, viewer."""
        dt = self.dt
        intent = self.inputs.poll(now)
        device_connected = intent.connected
        held = self.robot.tracking_loss is not None
        if held and intent.start:
            self.robot_state = self.robot.resume()
            self.controller.log.record("tracking_resumed", self.controller.time)
            held = False
        if held:
            intent = Intent(stop=intent.stop)  # held after a tracking loss: only start and stop act
        elif not self.robot_state.ok and intent.connected:
            # A robot that reports a problem pauses the run, like a disconnected device.
            intent = dataclasses.replace(intent, connected=False)
        command = self.controller.tick(dt, intent)
        self._trajectory.observe(command)
        if self._events is not None:
            lost = self.robot.tracking_loss is not None
            for event in self._events.observe(command, connected=device_connected, tracking_lost=lost):
                if self.speaker is not None:
                    self.speaker.say(event)
                if self._show_event is not None:
                    self._show_event(event)
        observe = getattr(self.inputs, "observe", None)
        if observe is not None:
            observe(command)
        self.robot_state = self.robot.command(command.position, command.orientation, command.gripper, dt)
        if not held and self.robot.tracking_loss is not None:
            self._tracking_lost()
        self.max_tracking_error = max(self.max_tracking_error, float(self.robot_state.position_error))
        if self.episode is not None:
            self.episode.step(self.robot_state, command)
        if self.viewer is not None:
            self._show(command, now)
        self.command = command
        self.ticks += 1
        return command

    def approach(self, entry_s: float = 0.0, allow_far: bool = False, settle: float = 0.5) -> RobotState:
        """Bring the robot from where it is to the canal's start pose before the run begins.

        First refuses a canal outside the robot's workspace and an entry farther from the arm
        than ``approach_max_distance`` (unless ``allow_far``); then drives straight to the disk
        at ``entry_s`` and along the canal to its start, at the approach speeds
        (:mod:`canalsa.control.approach`): the duration follows from the distance. The gripper
        stays as it is. The controller is not ticked: the approach is not part of the session.

        Parameters
        ----------
        entry_s : float
            Where the approach joins the canal, m along it (a task's path that clears its
            furniture: :meth:`canalsa.sim_tasks.episode.TaskEpisode.approach_entry`).
        allow_far : bool
            Accept a far entry (``--approach-far``); the speed limits hold all the same.
        settle : float
            Seconds to hold at the start at the end.

        Raises
        ------
        ConfigError
            If the robot is not ready.
        SafetyError
            For a canal outside the workspace, a start too far away, or when the arm stops
            following (the tracking watchdog; the arm is then held where it is).
        """
        from .control.approach import approach_poses, check_approach

        controller = self.controller
        goal = controller.current_command()
        start = self.robot_state
        if not start.ok:
            raise ConfigError(
                f"the robot is not ready ({start.error})", "approach to the canal's start", "Check the robot and retry"
            )
        check_approach(controller.canal, start.position, self.robot.workspace, controller.config, entry_s, allow_far)
        poses = approach_poses(
            controller.canal,
            (start.position, start.orientation),
            (np.asarray(goal.position), np.asarray(goal.orientation)),
            controller.config,
            self.dt,
            entry_s,
        )
        poses += [poses[-1] if poses else (goal.position, goal.orientation)] * int(round(settle / self.dt))
        with self.signals.deferred():
            for position, orientation in poses:
                if self.stop_requested:  # SIGINT/SIGTERM: stop where the robot is; run() logs it
                    break
                self.robot_state = self.robot.command(position, orientation, start.gripper, self.dt)
                if self.episode is not None:
                    self.episode.step(self.robot_state, start.gripper)
                loss = self.robot.tracking_loss
                if loss is not None:
                    raise SafetyError(
                        f"{loss.reason}, during the approach to the canal's start",
                        "approach",
                        "Check that nothing blocks the arm and that it is the robot the canal was made for, "
                        "then run again",
                    )
        return self.robot_state

    def _tracking_lost(self) -> None:
        """The watchdog tripped on this tick: log it, pause the controller (the arm is held)."""
        loss = self.robot.tracking_loss
        self.tracking_loss = loss.reason
        controller = self.controller
        controller.log.record(
            "tracking_lost",
            controller.time,
            position_error=loss.position_error,
            orientation_error=loss.orientation_error,
            duration=loss.duration,
            reason=loss.reason,
        )
        controller.pause("tracking_lost")

    def _show(self, command: Command, now: float) -> None:
        render = getattr(self.robot, "render", None)
        image = None if render is None else (lambda: render(self.config.camera, 256, 192))
        score = self.episode.score() if self.episode is not None else None
        objects = self.episode.object_poses() if hasattr(self.episode, "object_poses") else None
        self.viewer.update(command, self.robot_state, objects, score, self.controller.time, image)

    def run(
        self,
        duration: float | None = None,
        until: Callable[[], bool] | None = None,
        on_first_tick: Callable[[], None] | None = None,
    ) -> RunResult:
        """Tick until ``duration`` simulated seconds, ``until()`` is true, or a stop is requested.

        SIGINT and SIGTERM end the loop cleanly after the current tick: the controller's stop
        latches and the robot is told to hold where it is (:mod:`canalsa.stop_signals`).
        ``on_first_tick`` is called once the first tick is done (the command line prints its
        "running" line there).
        """
        started = self._clock()
        with self.signals.deferred():
            try:
                self._loop(duration, until, started, on_first_tick)
            finally:
                if self.stop_requested:
                    # A signal ends the run as the stop button would: latched and in the log.
                    self.command = self.controller.tick(self.dt, Intent(stop=True))
                    self._trajectory.observe(self.command)
                self._hold()
            return RunResult(
                ticks=self.ticks,
                simulated_seconds=self.controller.time,
                wall_seconds=self._clock() - started,
                last_command=self.command if self.command is not None else self.controller.current_command(),
                robot_state=self.robot_state,
                score=self.episode.score() if self.episode is not None else None,
                max_tracking_error=self.max_tracking_error,
                tracking_loss=self.tracking_loss,
            )

    def _loop(
        self,
        duration: float | None,
        until: Callable[[], bool] | None,
        started: float,
        on_first_tick: Callable[[], None] | None,
    ) -> None:
        """Tick at the control rate (paced to the wall clock when real time) until told to end."""
        next_tick = started
        while not self.stop_requested:
            if duration is not None and self.controller.time >= duration - 1e-9:
                break
            if until is not None and until():
                break
            now = self._clock() if self.config.realtime else started + self.ticks * self.dt
            self.tick(now)
            if self.ticks == 1 and on_first_tick is not None:
                on_first_tick()
            if self.config.realtime:
                next_tick += self.dt
                delay = next_tick - self._clock()
                if delay > 0:
                    time.sleep(delay)
                else:
                    next_tick = self._clock()

    def _hold(self) -> None:
        """Command the robot to stay where it is (after the loop ends, however it ends)."""
        self.robot_state = self.robot.hold()

    def write_outputs(self, out: Path, result: RunResult) -> dict[str, str]:
        """Write the session log, its summary and the task's artefacts into ``out``, atomically.

        ``out`` should be the run's own folder (:func:`canalsa.launch.run_folder`): the files have
        fixed names and replace any of the same name.
        """
        files = {"session_log": str(out / "session.jsonl"), "summary": str(out / "summary.json")}
        self.controller.log.write_jsonl(files["session_log"])
        summary = _plain(summarize_session(self.controller.log))
        summary.update(
            ticks=result.ticks,
            simulated_seconds=result.simulated_seconds,
            real_time_factor=result.real_time_factor,
            max_tracking_error_m=result.max_tracking_error,
            score=_plain(result.score),
            final_state=str(result.last_command.state),
        )
        write_text(files["summary"], json.dumps(summary, indent=2, default=str) + "\n")
        save_png = getattr(self.episode, "save_png", None)
        if save_png is not None:
            files["painting"] = str(out / "painting.png")
            save_png(files["painting"])
        return files



def _plain(value: Any) -> Any:
    """A JSON-ready copy of a dataclass, mapping or value."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {k: _plain(v) for k, v in dataclasses.asdict(value).items()}
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value

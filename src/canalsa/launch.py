"""Assemble a run from command-line choices: canal, mapping, user, input, robot, task, viewer.

The command line (``canalsa demo`` and ``canalsa run``) calls :func:`launch`; everything here is
wiring of parts that live in their own modules.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .core.canal import Canal
from .control import ControllerConfig, SharedController
from .errors import ConfigError, MissingDependencyError, OutputError
from .files import check_writable_folder, new_run_folder
from .core.mapping import ViewFrame, mapping_from_name
from .runner import AutoPilot, InputSource, MergedInput, RunConfig, RunResult, Runner
from .stop_signals import current_stop_signals

__all__ = ["LaunchOptions", "INPUT_KINDS", "open_inputs", "run_folder", "launch"]

#: Values of ``--input`` besides ``script:FILE``.
INPUT_KINDS = ("auto", "gamepad", "keyboard", "web", "autopilot", "joy")


@dataclass(frozen=True)
class LaunchOptions:
    """Choices of one run, as the command line gives them.

    Attributes
    ----------
    task : str or None
        Study task whose scene is simulated (``relocation``, ``painting``, ``laundry``), or None.
    input : str
        ``auto``, ``gamepad``, ``keyboard``, ``web``, ``autopilot`` or ``script:FILE``.
    mapping : str
        ``dynamic``, ``fixed`` or ``view-aligned``.
    user : str
        Where the user sits: ``front``, ``left``, ``right`` or ``rear``.
    profile : str or None
        Gamepad profile name or file; None picks one for the connected pad.
    host, port : str, int
        Where the viewer listens (127.0.0.1 unless exposed on purpose).
    headless : bool
        No viewer; the loop runs as fast as the machine allows.
    duration : float or None
        Simulated seconds to run; None runs until the autopilot finishes or Ctrl-C.
    out : Path
        Folder below which the run gets a folder of its own (:func:`run_folder`) for the
        session log, the summary and the painting.
    seed : int
        Seed of the task's randomised start.
    robot : str
        ``sim`` (MuJoCo Panda), ``rosbridge`` (a real robot through rosbridge) or ``ros2`` (a
        real robot on a native ROS 2 graph).
    url : str or None
        The rosbridge server, ``ws://HOST:9090``.
    robot_config : Path or None
        Robot settings TOML (``docs/ros.md``).
    approach_far : bool
        Let the approach drive to a canal whose start is farther from the arm than
        ``approach_max_distance`` (``--approach-far``; the speed limits hold all the same).
    name : str
        What runs when there is no task, e.g. the canal file's stem: names the run folder.
    participant : str or None
        A study participant: the run goes to ``out/<participant>/<condition>/<task>``, the
        layout ``canalsa study import-log`` reads, and the log header records all three.
    condition : str or None
        The study condition (default: the mapping name); only with ``participant``.
    allow_unreachable : bool
        Run even when the reachability check finds part of the canal out of the arm's reach.
    speech : bool
        Speak the run's events, whatever the profile's ``[speech]`` table says about
        ``enabled`` (its voice, rate and events still apply).
    """

    task: str | None = None
    input: str = "auto"
    mapping: str = "dynamic"
    user: str = "front"
    profile: str | None = None
    host: str = "127.0.0.1"
    port: int = 8080
    headless: bool = False
    duration: float | None = None
    out: Path = Path("out")
    seed: int = 0
    robot: str = "sim"
    url: str | None = None
    robot_config: Path | None = None
    approach_far: bool = False
    name: str = "run"
    participant: str | None = None
    condition: str | None = None
    allow_unreachable: bool = False
    speech: bool = False

    def __post_init__(self) -> None:
        if self.input not in INPUT_KINDS and not self.input.startswith("script:"):
            raise ConfigError(
                f"unknown input {self.input!r}", "--input", f"Use one of {', '.join(INPUT_KINDS)}, or script:FILE"
            )
        if self.duration is not None and not self.duration > 0:
            raise ConfigError(f"duration {self.duration} is not positive", "--duration", "Give seconds, e.g. 60")
        if self.input == "joy" and self.robot not in ("rosbridge", "ros2"):
            raise ConfigError(
                "--input joy reads /joy from the robot's ROS graph", "--input", "Use it with --robot rosbridge or ros2"
            )
        if self.task is not None and self.robot != "sim":
            raise ConfigError(
                "task scenes exist only in the simulator", "--task", f"Drop --task with --robot {self.robot}"
            )
        if self.headless and self.input == "web":
            raise ConfigError("--input web needs the viewer", "--headless", "Drop --headless or pick another input")
        if self.condition is not None and self.participant is None:
            raise ConfigError("--condition is part of a study layout", "--condition", "Give --participant too")
        for option, value in (("--participant", self.participant), ("--condition", self.condition)):
            if value is not None and (not value.strip() or any(c in value for c in "/\\") or value in (".", "..")):
                raise ConfigError(f"{value!r} cannot name a folder", option, "Use letters, digits, - and _, e.g. P01")

    @property
    def study_fields(self) -> dict[str, str]:
        """``participant``, ``condition`` and ``task`` of a study run (empty without a participant)."""
        if self.participant is None:
            return {}
        return {"participant": self.participant, "condition": self.condition or self.mapping,
                "task": self.task or self.name}  # fmt: skip


def run_folder(options: LaunchOptions) -> Path:
    """Create the run's own folder below ``options.out`` and prove it writable; returns it.

    ``out/<participant>/<condition>/<task>`` for a study run, else
    ``out/<date>T<time>_<task or name>``; a suffix ``-2``, ``-3``, ... when it exists already, so
    nothing is ever overwritten.

    Raises
    ------
    OutputError
        When the folder cannot be created or written (read-only, full, a file in the way).
    """
    fields = options.study_fields
    layout = (fields["participant"], fields["condition"], fields["task"]) if fields else None
    folder = new_run_folder(options.out, options.task or options.name, layout)
    try:
        return check_writable_folder(folder)
    except OutputError:
        with contextlib.suppress(OSError):
            folder.rmdir()
        raise


def _gamepad(profile: str | None, required: bool) -> InputSource | None:
    try:
        from .devices import Gamepad, list_gamepads, load_profile, suggest_profile
    except ImportError as exc:
        if required:
            raise MissingDependencyError(
                f"gamepad support is not installed ({exc})", "--input gamepad", "pip install 'canalsa[gamepad]'"
            ) from None
        return None
    pads = list_gamepads()
    if not pads and not required:
        return None
    name = profile or (suggest_profile(pads[0]) if pads else "xbox")
    return Gamepad(load_profile(name))


def open_inputs(
    options: LaunchOptions, stack: contextlib.ExitStack, canal: Canal | None = None, robot=None
) -> InputSource | None:
    """The input source the options ask for; None means only the viewer's on-screen controls.

    Devices are registered on ``stack`` so that they are closed however the run ends. The
    autopilot carries objects where ``canal``'s demonstrations did; ``robot`` is needed for
    ``joy`` (it reads ``/joy`` through the robot's rosbridge or ROS 2 connection).
    """
    kind = options.input
    if kind.startswith("script:"):
        from .devices import ScriptedInput

        return ScriptedInput(Path(kind.removeprefix("script:")))
    if kind == "autopilot":
        return _autopilot(canal, options.task)
    if kind == "joy":
        from .devices import load_profile
        from .devices.ros_joy import JoyInput

        layout, topic = robot.config.joy, robot.config.joy_topic
        return JoyInput.subscribed(robot.client, load_profile(options.profile or "xbox"), layout, topic)
    if kind == "gamepad":
        return _register(stack, _gamepad(options.profile, required=True))
    if kind == "keyboard":
        from .devices import TerminalKeyboard

        return _register(stack, TerminalKeyboard())
    if kind == "web":
        return None
    # auto: a connected gamepad, plus the terminal keyboard when there is one; headless and
    # without a device, the autopilot runs the canal so the whole loop is seen.
    sources = [s for s in (_register(stack, _gamepad(options.profile, required=False)),) if s is not None]
    if not options.headless and os.isatty(sys.stdin.fileno()):
        from .devices import TerminalKeyboard

        sources.append(_register(stack, TerminalKeyboard()))
    if options.headless and not sources:
        return _autopilot(canal, options.task)
    if not sources:
        return None
    return sources[0] if len(sources) == 1 else MergedInput(sources)


def _autopilot(canal: Canal | None, task: str | None) -> AutoPilot:
    return AutoPilot() if canal is None else AutoPilot.for_canal(canal, task)


def _register(stack: contextlib.ExitStack, source):
    if source is not None and hasattr(source, "close"):
        stack.callback(source.close)
    return source


def _viewer_scene(task: str | None, episode):
    """The task scene for the viewer; its objects come from the running episode instead."""
    if task is None:
        return None
    from .tasks import scene

    task_scene = scene(task)
    return task_scene if episode is None else dataclasses.replace(task_scene, objects=())


def _camera_for(task: str | None) -> str:
    """The camera the viewer shows: the user's view, or the task overview where the user's
    view is blocked (in the painting scene the front camera sees the back of the board)."""
    return "task" if task == "painting" else "front"


class _NoInput:
    def poll(self, now: float):
        from .control import Intent

        return Intent()


def _sources(inputs) -> list:
    """The input sources inside ``inputs`` (itself, or the members of a MergedInput)."""
    if inputs is None:
        return []
    return list(getattr(inputs, "sources", [inputs]))


def _terminal_keyboard():
    from .devices import TerminalKeyboard

    return TerminalKeyboard


def person_at_controls(inputs) -> bool:
    """Whether a person drives (a pad, the keyboard, /joy), as opposed to a script or the autopilot."""
    from .devices.scripted import ScriptedInput

    return any(not isinstance(source, (AutoPilot, ScriptedInput)) for source in _sources(inputs))


def key_help_line() -> str:
    """The terminal keys in one line, e.g. ``keys: W / ↑ stick forward · ... · Space stop``."""
    from .devices.keyboard import keyboard_help

    return "keys: " + " · ".join(f"{keys} {meaning}" for keys, meaning in keyboard_help())


def check_reachable(canal: Canal, robot, allowed: bool, print_line: Callable[[str], None]) -> None:
    """Refuse, before the first command, a canal partly out of reach of a robot with a model.

    Robots without a kinematic model (``reach_solver``) are not checked here; the motion
    envelope's workspace bounds still apply to them.

    Raises
    ------
    ConfigError
        Naming the stretches of arc length out of reach and how far, unless ``allowed``.
    """
    solver_for = getattr(robot, "reach_solver", None)
    if solver_for is None:
        return
    from .robots.sim.reach import check_reach

    report = check_reach(canal, solver_for(), step=0.05, boundary_points=4)
    if report.all_reachable:
        return
    if allowed:
        print_line(f"warning: part of the canal is out of reach ({report.describe()}); running anyway")
        return
    raise ConfigError(
        f"part of the canal is out of the arm's reach: {report.describe()}",
        "reachability check",
        "Place it with 'canalsa place CANAL --robot sim -o placed.npz', or pass --allow-unreachable",
    )
def _speaker(options: LaunchOptions, stack: contextlib.ExitStack, print_line: Callable[[str], None]):
    """The spoken-feedback speaker the profile or ``--speech`` asks for, or None."""
    from .devices import load_profile

    settings = load_profile(options.profile or "xbox").speech
    if options.speech:
        settings = dataclasses.replace(settings, enabled=True)
    if not settings.enabled:
        return None
    from .feedback import Speaker
    from .feedback.speech import espeak_program

    espeak_program()  # a clear error now rather than silence later
    speaker = Speaker(settings)
    stack.callback(speaker.close)
    print_line(f"spoken feedback on (voice {settings.voice}, {settings.rate} words a minute)")
    return speaker


def launch(
    canal: Canal,
    options: LaunchOptions,
    print_line: Callable[[str], None] = print,
    controller_config: ControllerConfig | None = None,
) -> tuple[RunResult, dict[str, str]]:
    """Run the canal on the chosen robot with the chosen inputs; returns the result and files.

    The run's folder is created and checked writable first, before the robot moves; a run
    that fails before writing anything leaves no empty folder behind.

    SIGINT and SIGTERM (:mod:`canalsa.stop_signals`) are deferred from before the robot is
    created until the log is written: during the start-up (devices, viewer) they end the launch
    before anything is commanded; during the approach and the run they stop the arm, hold it
    and write the log. Progress lines go to ``print_line``: ``approaching the canal's start``
    before the first command, ``running: ...`` after the run loop's first tick.
    """
    if options.input.startswith("script:"):
        from .devices import load_script

        load_script(options.input.removeprefix("script:"))  # a wrong script fails before anything starts
    view = ViewFrame.from_name(options.user)
    controller = SharedController(canal, mapping_from_name(options.mapping), view, controller_config)
    controller.log.metadata.update(options.study_fields)
    folder = run_folder(options)
    print_line(f"output folder: {folder}")
    try:
        return _launch_in(folder, controller, canal, options, view, print_line)
    except BaseException:
        with contextlib.suppress(OSError):
            folder.rmdir()  # only when still empty: a partial run's files stay
        raise


def _launch_in(folder: Path, controller, canal: Canal, options: LaunchOptions, view, print_line):
    from .robots.factory import make_robot

    episode = None
    scene_hook = None
    if options.task is not None:
        from .sim_tasks.episode import make_episode

        episode = make_episode(options.task, seed=options.seed)
        scene_hook = episode.add_to_spec
    signals = current_stop_signals()
    with contextlib.ExitStack() as stack, signals.deferred():
        robot = make_robot(options.robot, options.url, options.robot_config, scene=scene_hook, limits=controller.config)
        stack.callback(robot.close)
        check_reachable(canal, robot, options.allow_unreachable, print_line)
        if episode is not None:
            episode.attach(robot)
        user_inputs = open_inputs(options, stack, canal, robot)
        people = person_at_controls(user_inputs)
        if any(isinstance(source, _terminal_keyboard()) for source in _sources(user_inputs)):
            print_line(key_help_line())
        # The autopilot and scripts end the run when they are done, unless a duration is given.
        until = (lambda: user_inputs.finished) if hasattr(user_inputs, "finished") else None
        inputs = user_inputs or _NoInput()
        if hasattr(robot, "healthy"):
            # A real robot: a lost connection or a stale pose pauses the controller.
            from .devices.robot_health import RobotHealthInput

            inputs = MergedInput([inputs, RobotHealthInput(robot)])
        viewer = None
        if not options.headless:
            from .viewer import Viewer

            viewer = Viewer(
                canal,
                host=options.host,
                port=options.port,
                profile=options.profile or "xbox",
                scene=_viewer_scene(options.task, episode),
                view=view,
                show_robot=options.robot == "sim",
                reach=controller.config.reach,
                camera_rate=1.0,  # software rendering of the camera costs ~0.1 s a frame
            ).start()
            stack.callback(viewer.stop)
            print_line(f"viewer: open {viewer.url} in a browser (Ctrl-C to end)")
            if viewer.token is not None:
                print_line(f"access token: {viewer.token} (enter it in the page to control the robot)")
        speaker = _speaker(options, stack, print_line)
        runner = Runner(
            controller,
            robot,
            inputs,
            speaker=speaker,
            episode=episode,
            viewer=viewer,
            config=RunConfig(
                # A person at a pad or the keyboard needs real time, with or without the viewer.
                realtime=people or not options.headless,
                camera=_camera_for(options.task),
                web_only=user_inputs is None,
            ),
            signals=signals,
        )
        if options.duration is None and until is None and options.headless:
            raise ConfigError(
                "a headless run with this input never ends by itself", "--duration", "Give --duration SECONDS"
            )
        signals.check()  # a signal during the start-up: nothing was commanded, nothing to write
        print_line("approaching the canal's start")
        # A task knows where to join its canal so that the approach clears its furniture.
        entry_s = episode.approach_entry(canal) if episode is not None else 0.0
        runner.approach(entry_s=entry_s, allow_far=options.approach_far)
        running = "running: Ctrl-C (SIGINT) or SIGTERM stops the arm and writes the log"
        result = runner.run(duration=options.duration, until=until, on_first_tick=lambda: print_line(running))
        files = runner.write_outputs(folder, result)
    return result, files

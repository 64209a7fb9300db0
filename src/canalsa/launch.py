"""Assemble a run from command-line choices: canal, mapping, user, input, robot, task, viewer.

The command line (``canalsa demo`` and ``canalsa run``) calls :func:`launch`; everything here is
wiring of parts that live in their own modules.
"""

from __future__ import annotations

import contextlib
import dataclasses
from pathlib import Path
from typing import Callable

from .core.canal import Canal
from .control import ControllerConfig, SharedController
from .errors import ConfigError
from .core.mapping import ViewFrame, mapping_from_name
from .launch_inputs import NoInput, key_help_line, open_inputs, person_at_controls, uses_terminal_keyboard
from .launch_options import INPUT_KINDS, LaunchOptions, run_folder
from .runner import MergedInput, RunConfig, RunResult, Runner
from .stop_signals import current_stop_signals

__all__ = ["LaunchOptions", "INPUT_KINDS", "open_inputs", "run_folder", "launch"]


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
        if uses_terminal_keyboard(user_inputs):
            print_line(key_help_line())
        # The autopilot and scripts end the run when they are done, unless a duration is given.
        until = (lambda: user_inputs.finished) if hasattr(user_inputs, "finished") else None
        inputs = user_inputs or NoInput()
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

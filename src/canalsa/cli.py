"""The ``canalsa`` command.

User mistakes (a missing file, a bad demonstration, a wrong option) print one clear line and
exit with status 1; they never show a traceback. SIGINT and SIGTERM end a command with one line
and status 130 or 143, after holding the arm and writing the log where a run had begun
(:mod:`canalsa.stop_signals`).
"""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.markup import escape

from .cli_vocabulary import (
    VocabularyGroup,
    checked_choice,
    folder_option,
    force_option,
    mapping_option,
    output_option,
    seed_option,
    task_option,
    user_option,
)
from .cli_summaries import canal_run_summary, canal_summary, read_line
from .cli_summaries import demonstration_agreement, smoothing_margin_summary, smoothing_radius_summary  # noqa: F401 (their old home)
from .errors import CanalsaError, OutputError
from .stop_signals import Interrupted, StopSignals, current_stop_signals
from .vocabulary import MAPPING_NAMES, TASKS, VIEW_NAMES

app = typer.Typer(
    cls=VocabularyGroup,
    rich_markup_mode=None,  # plain help: no "<bool>" on flags, "[speech]" shown as typed, ~60 ms faster
    add_completion=False,
    no_args_is_help=True,
    help="canalsa: shared-autonomy control of assistive robot arms with canal surfaces.",
)
console = Console()
errors = Console(stderr=True)


def _print_version(value: bool) -> None:
    if value:
        from ._version import version_line

        console.print(version_line())
        raise typer.Exit()


@app.callback()
def _options(
    version: bool = typer.Option(
        False, "--version", callback=_print_version, is_eager=True, help="Print canalsa's version and exit."
    ),
) -> None:
    """canalsa: shared-autonomy control of assistive robot arms with canal surfaces."""


def _mount_sub_apps() -> None:
    from .study.cli import study_app

    from .evaluation.cli import calibrate_command, eval_command
    from .recording.cli import record_command
    from .place_cli import place_command
    from .refine_cli import refine_command

    app.add_typer(study_app, name="study", help="Statistics and mapping analysis for user studies.")
    app.command("record")(record_command)
    app.command("eval")(eval_command)
    app.command("calibrate")(calibrate_command)
    app.command("place")(place_command)
    app.command("refine")(refine_command)


@app.command()
def build(
    demos: list[Path] = typer.Argument(..., help="Demonstration files (GeoSACS/canalsa .npz, .csv, TLGC .mat, ROS bags)."),
    output: Path = output_option("Where to write the canal (.npz)."),
    spacing: float = typer.Option(0.005, help="Distance between disks along the canal, metres."),
    format: Optional[str] = typer.Option(None, "--format", help="Force the file format instead of detecting it."),
    topic: Optional[str] = typer.Option(None, help="ROS bag topic with geometry_msgs/PoseStamped."),
    smooth: bool = typer.Option(True, help="Align the ends with the horizontal/vertical and remove disk crossings."),
    force: bool = force_option("Overwrite the output canal if it exists."),
    place: Optional[str] = typer.Option(
        None, help='Move the canal into another arm\'s frame: "x y z yaw" (metres; radians, or degrees as 90deg).'
    ),
) -> None:
    """Build a canal from two or more demonstrations and save it."""
    from .core.canal_config import CanalConfig
    from .files import check_new_output
    from .formats import load_demonstrations

    if output.suffix.lower() != ".npz":
        raise OutputError(f"a canal is saved as .npz, not {output.suffix or 'without suffix'!r}", str(output),
                          "Give -o a name ending in .npz, e.g. canal.npz")  # fmt: skip
    check_new_output(output, force, inputs=demos)
    placement = None
    if place is not None:
        from .core.placement import Placement

        placement = Placement.parse(place)
    if format is not None:
        from .formats import FORMATS

        format = checked_choice(format, FORMATS, "--format", "format")
    demonstrations = load_demonstrations(demos, format=format, topic=topic)
    console.print(read_line(demos, format, demonstrations))
    canal, seconds = _built_canal(demonstrations, CanalConfig(spacing=spacing), smooth)
    if placement is not None:
        from .core.placement import place_canal

        canal = place_canal(canal, placement)
    canal.save(output)
    console.print(canal_summary(canal, seconds))
    console.print(f"saved [bold]{output}[/bold]")


@app.command()
def info(
    canal_file: Path = typer.Argument(..., help="A canal saved by 'canalsa build'."),
    robot: Optional[str] = typer.Option(None, help="Also check the canal is within this arm's reach: sim."),
) -> None:
    """Print the summary of a saved canal (and, with --robot sim, how much of it the arm reaches)."""
    from .core.canal import Canal

    canal = Canal.load(canal_file)
    console.print(canal_summary(canal))
    if robot is not None:
        from .place_cli import PLACE_ROBOTS

        if robot not in PLACE_ROBOTS:
            from .errors import ConfigError

            raise ConfigError(f"no kinematic model for robot {robot!r}", "--robot", "Use --robot sim")
        from .robots.sim.reach import check_reach

        console.print(f"reach ({robot}): {check_reach(canal).describe()}")


@app.command()
def plot(
    canal_files: list[Path] = typer.Argument(..., help="A canal saved by 'canalsa build' (with --compare: OLD NEW)."),
    output: Path = output_option("Image file to write (.png, .pdf, .svg)."),
    disks: int = typer.Option(20, help="Number of disks to draw."),
    compare: bool = typer.Option(False, "--compare", help="Show how canal NEW differs from OLD (e.g. after 'canalsa refine')."),
    force: bool = force_option("Overwrite the image if it exists."),
) -> None:
    """Draw a canal in 3-D: demonstrations, directrix, disks and correction axes (or compare two)."""
    from .core.canal import Canal
    from .errors import ConfigError
    from .files import check_new_output
    from .plotting import plot_canal, plot_comparison

    if len(canal_files) != (2 if compare else 1):
        raise ConfigError(f"{len(canal_files)} canal files given", "canalsa plot",
                          "Give one canal, or --compare OLD NEW")  # fmt: skip
    check_new_output(output, force, inputs=canal_files)
    if compare:
        old, new = canal_files
        plot_comparison(Canal.load(old), Canal.load(new), output, disks=disks, title=f"{old.name} → {new.name}")
    else:
        plot_canal(Canal.load(canal_files[0]), output, disks=disks, title=canal_files[0].name)
    console.print(f"wrote [bold]{output}[/bold]")


@app.command()
def controls(
    profile: str = typer.Option("xbox", help="A bundled profile name (xbox, dualsense, ps5_access, generic) or a .toml file."),
    output: Path = output_option("Image to write (.png, .pdf, .svg)."),
    force: bool = force_option("Overwrite the image if it exists."),
) -> None:
    """Render a printable cheat sheet of a controller profile's buttons."""
    from .devices import load_profile, render_cheat_sheet
    from .files import check_new_output

    check_new_output(output, force)
    render_cheat_sheet(load_profile(profile), output)
    console.print(f"wrote [bold]{output}[/bold]")


@app.command()
def tasks(
    out: Path = folder_option(Path("out"), "Folder for the canals (TASK.npz) and plots (TASK.png)."),
    force: bool = force_option("Overwrite the canals and plots if they exist."),
) -> None:
    """Build the canals of the three bundled study tasks, summarise them and plot them."""
    from .files import check_new_output
    from .plotting import plot_canal
    from .vocabulary import TASKS

    for task in TASKS:
        for suffix in (".npz", ".png"):
            check_new_output(out / f"{task}{suffix}", force)
    for task in TASKS:
        canal, seconds = _bundled_canal(task)
        canal_path = canal.save(out / f"{task}.npz")
        plot_path = plot_canal(canal, out / f"{task}.png", title=f"{task} canal")
        console.rule(f"[bold]{task}")
        console.print(canal_summary(canal, seconds))
        console.print(f"wrote {canal_path} and {plot_path}")


def _built_canal(demonstrations, config=None, smooth: bool = True):
    """The canal of ``demonstrations``, smoothed unless asked not to, and the seconds it took."""
    from .core.build import build_canal
    from .core.smoothing import smooth_canal

    started = time.perf_counter()
    canal = build_canal(demonstrations, config)
    if smooth:
        canal = smooth_canal(canal).canal
    return canal, time.perf_counter() - started


def _bundled_canal(task: str):
    from .tasks import bundled_demonstrations

    return _built_canal(bundled_demonstrations(task))


_INPUT_HELP = (
    "auto, gamepad, keyboard, web, autopilot, joy (ROS /joy) or script:FILE. auto: a connected gamepad "
    "and the terminal's keys; without either, the viewer's on-screen joystick (web), or the autopilot "
    "with --headless."
)
_MAPPING_HELP = "Input mapping: dynamic, fixed, geosacs-axes or view-aligned."
_DURATION_HELP = "Simulated seconds to run."
_DURATION_DEFAULT = "none: until Ctrl-C, or the autopilot or script ends"
_APPROACH_FAR_HELP = "Drive to a canal whose start is more than 0.5 m from the arm (still speed-limited)."
_OUT_HELP = "Folder below which each run gets a new folder of its own (session log, summary, painting)."
_PARTICIPANT_HELP = "Study participant (e.g. P01): the run goes to OUTPUT/PARTICIPANT/CONDITION/TASK."
_CONDITION_HELP = "Study condition (default: the mapping name); with --participant."
_SPEECH_HELP = "Speak the run's events (espeak-ng); the profile's [speech] table sets voice, rate and events."


def _launch(canal, task: str | None, **choices) -> None:
    from .launch import LaunchOptions, launch

    choices["mapping"] = checked_choice(choices["mapping"], MAPPING_NAMES, "--mapping", "input mapping")
    choices["user"] = checked_choice(choices["user"], VIEW_NAMES, "--user", "seat")
    if "robot" in choices:  # before the run folder is made
        from .robots.factory import ROBOT_KINDS

        choices["robot"] = checked_choice(choices["robot"], ROBOT_KINDS, "--robot", "robot")
    options = LaunchOptions(task=task, **choices)
    with current_stop_signals().deferred():  # a signal in the run ends the command after these lines
        result, files = launch(canal, options, print_line=console.print)
        console.print(canal_run_summary(result))
        for name, path in files.items():
            console.print(f"wrote {name}: {path}")


@app.command()
def demo(
    task: str = task_option("relocation", "The bundled task: relocation, painting or laundry."),
    input: str = typer.Option("auto", "--input", help=_INPUT_HELP),
    mapping: str = mapping_option("dynamic", _MAPPING_HELP),
    user: str = user_option(),
    profile: Optional[str] = typer.Option(None, help="Gamepad profile name or .toml file."),
    host: str = typer.Option("127.0.0.1", help="Viewer address; any other needs the printed access token to control."),
    port: int = typer.Option(8080, help="Viewer port."),
    headless: bool = typer.Option(False, "--headless", help="No viewer; run as fast as possible."),
    duration: Optional[float] = typer.Option(None, help=_DURATION_HELP, show_default=_DURATION_DEFAULT),
    out: Path = folder_option(Path("out"), _OUT_HELP),
    seed: int = seed_option("Seed of the task's randomised start (object layout)."),
    approach_far: bool = typer.Option(False, "--approach-far", help=_APPROACH_FAR_HELP),
    participant: Optional[str] = typer.Option(None, help=_PARTICIPANT_HELP),
    condition: Optional[str] = typer.Option(None, metavar="CONDITION", help=_CONDITION_HELP),
    speech: bool = typer.Option(False, "--speech", help=_SPEECH_HELP),
) -> None:
    """Run a bundled study task on the simulated robot with the browser viewer."""
    task = checked_choice(task, TASKS, "--task", "task")
    canal, _ = _bundled_canal(task)
    _launch(canal, task, input=input, mapping=mapping, user=user, profile=profile, host=host, port=port,
            headless=headless, duration=duration, out=out, seed=seed, approach_far=approach_far, speech=speech,
            participant=participant, condition=condition)  # fmt: skip


@app.command()
def run(
    canal_file: Path = typer.Argument(..., help="A canal saved by 'canalsa build'."),
    robot: str = typer.Option("sim", help="The robot: sim, rosbridge or ros2."),
    url: Optional[str] = typer.Option(None, help="rosbridge server ws://HOST:9090 (--robot rosbridge)."),
    config: Optional[Path] = typer.Option(None, help="Robot settings TOML (docs/ros.md)."),
    task: Optional[str] = task_option(None, "Show this bundled task's scene (--robot sim): relocation, painting or laundry."),
    input: str = typer.Option("auto", "--input", help=_INPUT_HELP),
    mapping: str = mapping_option("dynamic", _MAPPING_HELP),
    user: str = user_option(),
    profile: Optional[str] = typer.Option(None, help="Gamepad profile name or .toml file."),
    host: str = typer.Option("127.0.0.1", help="Viewer address; any other needs the printed access token to control."),
    port: int = typer.Option(8080, help="Viewer port."),
    headless: bool = typer.Option(False, "--headless", help="No viewer; run as fast as possible."),
    duration: Optional[float] = typer.Option(None, help=_DURATION_HELP, show_default=_DURATION_DEFAULT),
    out: Path = folder_option(Path("out"), _OUT_HELP),
    seed: int = seed_option("Seed of the task scene's randomised start (with --task)."),
    approach_far: bool = typer.Option(False, "--approach-far", help=_APPROACH_FAR_HELP),
    allow_unreachable: bool = typer.Option(
        False, "--allow-unreachable", help="Run even if part of the canal is out of the arm's reach (sim check)."
    ),
    speech: bool = typer.Option(False, "--speech", help=_SPEECH_HELP),
    participant: Optional[str] = typer.Option(None, help=_PARTICIPANT_HELP),
    condition: Optional[str] = typer.Option(None, metavar="CONDITION", help=_CONDITION_HELP),
) -> None:
    """Run your own canal on the simulated robot or a real one (rosbridge or native ROS 2)."""
    from .core.canal import Canal

    task = None if task is None else checked_choice(task, TASKS, "--task", "task")
    _launch(Canal.load(canal_file), task, seed=seed, robot=robot, url=url, robot_config=config, input=input, mapping=mapping, user=user, profile=profile, host=host,
            port=port, headless=headless, duration=duration, out=out, approach_far=approach_far,
            allow_unreachable=allow_unreachable, speech=speech, name=canal_file.stem, participant=participant,
            condition=condition)  # fmt: skip


_mount_sub_apps()


def main(argv: list[str] | None = None, signals: StopSignals | None = None) -> int:
    """Entry point of the console script; returns the exit status.

    Usage errors are reported by typer (status 2); canalsa's own errors print one line
    (status 1); SIGINT and SIGTERM print one line (status 130 and 143).

    Parameters
    ----------
    argv : list of str, optional
        The arguments; by default the process's.
    signals : StopSignals, optional
        Handlers the entry point installed before its imports; by default installed here.
    """
    signals = signals or StopSignals(ends_command=True)
    with signals:
        try:
            status, error = _run_app(argv)
        except Interrupted as exc:
            errors.print(exc.message, highlight=False, soft_wrap=True)
            return exc.exit_status
        if signals.requested:  # the command also ended on a signal: one line says both
            name = signal.Signals(signals.signum).name
            line = Interrupted(signals.signum, during_startup=False).message if error is None else f"{error} (stopped by {name})"
            _print_error(line, error is not None)
            return 128 + signals.signum
    if error is not None:
        _print_error(error, True)
    return status


def _run_app(argv: list[str] | None) -> tuple[int, str | None]:
    """The exit status of the command, and canalsa's error message if it ended on one."""
    try:
        app(args=argv, prog_name="canalsa")
    except SystemExit as exc:
        return (exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)), None
    except CanalsaError as exc:
        return 1, str(exc)
    return 0, None


def _print_error(line: str, is_error: bool) -> None:
    prefix = "[bold red]error:[/bold red] " if is_error else ""
    errors.print(prefix + escape(line), highlight=False, soft_wrap=True)


if __name__ == "__main__":
    sys.exit(main())

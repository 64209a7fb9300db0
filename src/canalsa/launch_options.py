"""The choices of one run as the command line gives them (:class:`LaunchOptions`), and its folder."""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path

from .errors import ConfigError, OutputError
from .files import check_writable_folder, new_run_folder

__all__ = ["INPUT_KINDS", "LaunchOptions", "run_folder"]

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

"""The viewer's side panel: controller state, task score and timer, camera image, cheat sheet.

:class:`StatusPanel` adds the widgets once; :meth:`StatusPanel.show_status` and
:meth:`StatusPanel.show_camera` change them (the viewer calls them at a few hertz). The cheat
sheet lists the active gamepad profile's buttons with what they do, the browser keyboard's keys,
and shows the drawn pad (:func:`canalsa.devices.cheatsheet.cheat_sheet_figure`).
"""

from __future__ import annotations

import math

import numpy as np
import viser
from matplotlib.backends.backend_agg import FigureCanvasAgg

from ..control.command import Command, ControlMode, ControllerState
from ..devices.cheatsheet import cheat_sheet_figure
from ..devices.keyboard import keyboard_help
from ..devices.buttons import ACTION_LABELS, button_label
from ..devices.profile import Profile
from ..errors import ConfigError

__all__ = ["StatusPanel", "status_markdown", "cheat_sheet_markdown", "cheat_sheet_image", "format_score", "format_timer"]

#: Dots per inch of the drawn cheat sheet in the panel (an A4 landscape figure: ~820 x 580 px).
CHEAT_SHEET_DPI = 70

#: Lines of the status text (see :func:`status_markdown`).
STATUS_LINES = 7

#: Width of the left panel (camera and cheat sheet), pixels.
LEFT_PANEL_WIDTH = 380

_STATE_TEXT = {
    ControllerState.IDLE: "○ waiting for start",
    ControllerState.RUNNING: "● running",
    ControllerState.CORRECTING: "◉ correcting",
    ControllerState.ORIENTING: "⟲ tilting the tool",
    ControllerState.PAUSED: "❚❚ paused",
    ControllerState.AT_END: "● at the end",
    ControllerState.STOPPED: "■ STOPPED",
}


def format_timer(seconds: float) -> str:
    """``mm:ss`` (or ``h:mm:ss`` from one hour) of a duration in seconds; ``--:--`` if not finite."""
    if not math.isfinite(seconds):
        return "--:--"
    whole = int(max(seconds, 0.0))
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes:02d}:{secs:02d}"


def format_score(score) -> str:
    """A task score as the page shows it: ``value / maximum`` of a
    :class:`~canalsa.tasks.TaskScore` (``"2 / 3"``, ``"1.5 / 10"``), a number or text as given,
    ``–`` for None."""
    if score is None:
        return "–"
    value, maximum = getattr(score, "value", None), getattr(score, "maximum", None)
    if isinstance(value, (int, float)) and isinstance(maximum, (int, float)):
        return f"{value:g} / {maximum:g}"
    return f"{score:g}" if isinstance(score, float) else str(score)


def status_markdown(
    command: Command, canal_length: float, score=None, timer: float | None = None, alert: str | None = None
) -> str:
    """The status text (Markdown) of one command, always :data:`STATUS_LINES` short lines.

    A fixed number of lines keeps the on-screen joystick below it from moving under the user's
    finger when, say, the target leaves the canal.

    Parameters
    ----------
    command : Command
    canal_length : float
        Length of the canal, metres, for the progress.
    score : TaskScore, number or str, optional
        The task's score so far (:func:`format_score`: a TaskScore as ``"2 / 3"``).
    timer : float, optional
        Task time, seconds.
    alert : str, optional
        What the robot reports as wrong (``RobotState.error``, e.g. the tracking watchdog's
        "tracking lost … press start to resume"): shown on the state line instead of the heading.

    Returns
    -------
    str
    """
    progress = 100.0 * command.s / canal_length if canal_length > 0 else 0.0
    heading = "towards the end" if command.direction > 0 else "back to the start"
    gripper = "closed" if command.gripper >= 0.5 else "open"
    if command.reaching:
        canal = "⤢ **REACHING** past the edge, slowly"  # one line, as the others
    else:
        canal = "⚠ **OUTSIDE**: glides back on release" if command.out_of_canal else "inside"
    state = _STATE_TEXT.get(command.state, str(command.state))
    lines = [
        f"**State:** {state} · ⚠ **{alert}**" if alert else f"**State:** {state}, {heading}",
        f"**Progress:** {progress:.0f} % ({command.s:.2f} of {canal_length:.2f} m)",
        f"**Speed level:** {command.speed_level + 1} ({100.0 * command.speed:.1f} cm/s now)",
        f"**Gripper:** {gripper} · **Tool turned:** {math.degrees(command.rotation_offset):+.0f}°, "
        f"**tilted:** {math.degrees(command.tilt):.0f}°",
        _stick_line(command),
        f"**Canal:** {canal}",
        f"**Score:** {format_score(score)} · "
        f"**Time:** {'–' if timer is None else format_timer(float(timer))}",
    ]
    return "  \n".join(lines)


def _stick_line(command: Command) -> str:
    """What the stick does now: the mode, and in position mode the mapping's case (one short line)."""
    if command.mode == ControlMode.ORIENTATION:
        return "**Stick:** ⟲ **tilts the tool** (orientation mode)"
    return f"**Stick:** moves the robot ({command.mapping_case})"


def cheat_sheet_markdown(profile: Profile | None) -> str:
    """The cheat sheet as Markdown: the profile's buttons (if any), the stick and the keyboard."""
    parts = []
    if profile is not None:
        rows = [f"| {profile.stick.side} stick | move the robot on the disk (see the arrows) |"]
        for binding in profile.buttons:
            mode = {"hold": " (hold)", "toggle": " (press on / off)"}.get(binding.mode, "")
            rows.append(f"| {button_label(binding.button, profile.layout)} | {ACTION_LABELS[binding.action]}{mode} |")
        parts.append(f"**Gamepad: {profile.name}**\n\n| Button | Does |\n|---|---|\n" + "\n".join(rows))
    keys = "\n".join(f"| {keys} | {meaning} |" for keys, meaning in keyboard_help())
    parts.append(
        "**Keyboard** (click the 3-D view first; the keys press the on-screen buttons)\n\n"
        "| Key | Does |\n|---|---|\n" + keys
    )
    parts.append(
        "**Arrows in the 3-D view:** orange = where *stick right* moves the robot, purple = "
        "*stick forward*. Let go and the robot carries on along the task. In **orientation mode** "
        "(the mode button, key M) the stick tilts the tool instead: right turns its tip to your right, "
        "forward turns it away from you (or up, for a tool pointing away); the robot holds its place "
        "while the stick is pushed."
    )
    return "\n\n".join(parts)


def cheat_sheet_image(profile: Profile, dpi: int = CHEAT_SHEET_DPI) -> np.ndarray:
    """The drawn cheat sheet of ``profile`` as an image, shape (H, W, 3), uint8."""
    figure = cheat_sheet_figure(profile)
    figure.set_dpi(dpi)
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    return np.array(canvas.buffer_rgba())[..., :3]


def _check_image(image) -> np.ndarray:
    array = np.asarray(image)
    if array.ndim != 3 or array.shape[2] != 3 or array.dtype != np.uint8 or min(array.shape[:2]) < 1:
        raise ConfigError(
            f"camera image has shape {array.shape} and dtype {array.dtype}",
            "viewer",
            "Pass an (H, W, 3) uint8 RGB array, e.g. SimRobot.render('front')",
        )
    return array


class StatusPanel:
    """The status, camera and cheat-sheet widgets of the GUI.

    Parameters
    ----------
    server : viser.ViserServer
    canal_length : float
        Metres, for the progress.
    profile : Profile, optional
        The gamepad profile in use; without one the cheat sheet lists the keyboard only.

    Notes
    -----
    The status goes at the top of the main (right) panel; the camera image and the cheat sheet
    go into a second panel docked on the left.

    Attributes
    ----------
    status : viser.GuiMarkdownHandle
    camera : viser.GuiImageHandle
        Hidden until the first image.
    cheat_sheet : viser.GuiMarkdownHandle
    drawing : viser.GuiImageHandle or None
        The drawn gamepad, with a profile.
    """

    def __init__(self, server: viser.ViserServer, canal_length: float, profile: Profile | None = None):
        gui = server.gui
        self._canal_length = canal_length
        waiting = ["**State:** waiting for the controller"] + ["&nbsp;"] * (STATUS_LINES - 1)
        self.status = gui.add_markdown("  \n".join(waiting))
        self._status_text = ""
        left = gui.add_panel()
        with left.add_tab("Camera & help"):
            self.camera = gui.add_image(
                np.zeros((4, 4, 3), dtype=np.uint8), label="front camera", format="jpeg", jpeg_quality=80, visible=False
            )
            self.cheat_sheet = gui.add_markdown(cheat_sheet_markdown(profile))
            self.drawing = None
            if profile is not None:
                with gui.add_folder("Gamepad drawing", expand_by_default=False):
                    self.drawing = gui.add_image(cheat_sheet_image(profile), format="png")
        left.dock_left()
        left.set_width(LEFT_PANEL_WIDTH)

    def show_status(self, command: Command, score=None, timer: float | None = None, alert: str | None = None) -> None:
        """Show the state, progress, speed, gripper, score and timer of ``command``, and an alert."""
        text = status_markdown(command, self._canal_length, score, timer, alert)
        if text != self._status_text:
            self._status_text = text
            self.status.content = text

    def show_camera(self, image: np.ndarray) -> None:
        """Show a camera image, shape (H, W, 3), uint8.

        Raises
        ------
        ConfigError
            For another shape or dtype.
        """
        self.camera.image = _check_image(image)
        self.camera.visible = True

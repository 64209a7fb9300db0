"""The input devices of a run, opened from ``--input``: gamepad, keyboard, /joy, script, autopilot."""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

from .core.canal import Canal
from .errors import MissingDependencyError
from .launch_options import LaunchOptions
from .runner import AutoPilot, InputSource, MergedInput

__all__ = ["NoInput", "key_help_line", "open_inputs", "person_at_controls", "uses_terminal_keyboard"]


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


class NoInput:
    """No input: the controller sees an empty intent (only the viewer's controls, if any, act)."""

    def poll(self, now: float):
        from .control import Intent

        return Intent()


def _sources(inputs) -> list:
    """The input sources inside ``inputs`` (itself, or the members of a MergedInput)."""
    if inputs is None:
        return []
    return list(getattr(inputs, "sources", [inputs]))


def uses_terminal_keyboard(inputs) -> bool:
    """Whether the terminal keyboard is one of ``inputs`` (then the keys are shown)."""
    from .devices import TerminalKeyboard

    return any(isinstance(source, TerminalKeyboard) for source in _sources(inputs))


def person_at_controls(inputs) -> bool:
    """Whether a person drives (a pad, the keyboard, /joy), as opposed to a script or the autopilot."""
    from .devices.scripted import ScriptedInput

    return any(not isinstance(source, (AutoPilot, ScriptedInput)) for source in _sources(inputs))


def key_help_line() -> str:
    """The terminal keys in one line, e.g. ``keys: W / ↑ stick forward · ... · Space stop``."""
    from .devices.keyboard import keyboard_help

    return "keys: " + " · ".join(f"{keys} {meaning}" for keys, meaning in keyboard_help())

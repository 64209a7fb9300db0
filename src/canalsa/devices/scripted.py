"""Scripted input: replay a recorded or hand-written sequence of timed steps (``--input script:FILE``).

The file is JSON Lines, one step per line, times in seconds from the start of the run::

    # relocation: start, correct to the right for a second, close the gripper
    {"t": 0.0, "press": ["start"]}
    {"t": 2.0, "stick": [0.5, 0.0]}
    {"t": 3.0, "stick": [0.0, 0.0], "press": ["gripper_toggle"]}
    {"t": 4.0, "hold": ["rotate_cw"]}
    {"t": 4.5, "hold": []}
    {"t": 6.0, "connected": false}

Keys of a step (all but ``t`` optional):

* ``t``: time of the step, s, not before the previous step's;
* ``stick``: ``[jx, jy]`` from ``t`` on, each in [-1, 1] (already shaped: no deadzone or curve
  is applied), jx positive right, jy positive forward/up;
* ``press``: press actions fired once, on the first poll at or after ``t``;
* ``hold``: the held actions from ``t`` on (``[]`` releases them);
* ``connected``: whether the device is plugged in from ``t`` on.

What a step does not mention stays as it was. Blank lines and lines starting with ``#`` are
ignored. :class:`ScriptRecorder` writes the same format from a stream of Intents.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, TextIO

from ..control.intent import HELD_ACTIONS, PRESS_ACTIONS, Intent
from ..errors import ConfigError
from ..files import read_user_text

__all__ = ["ScriptStep", "parse_script", "load_script", "ScriptedInput", "ScriptRecorder"]

_STEP_KEYS = ("t", "stick", "press", "hold", "connected")


@dataclass(frozen=True)
class ScriptStep:
    """One step of an input script (see the module notes for the meaning of each field).

    Parameters
    ----------
    t : float
        Seconds from the start of the run.
    stick : tuple of 2 floats, optional
    press : tuple of str
    hold : tuple of str, optional
    connected : bool, optional
    line : int
        Line of the step in its file (0 when built in code).
    """

    t: float
    stick: tuple[float, float] | None = None
    press: tuple[str, ...] = ()
    hold: tuple[str, ...] | None = None
    connected: bool | None = None
    line: int = 0


def load_script(path: str | Path) -> tuple[ScriptStep, ...]:
    """Read an input script file.

    Raises
    ------
    ConfigError
        Missing file, or a step that is wrong (the message gives ``file:line``).
    """
    path = Path(path)
    text = read_user_text(path, "input script", "Check the path given to --input script:FILE")
    return parse_script(text, str(path))


def parse_script(text: str, source: str = "<script>") -> tuple[ScriptStep, ...]:
    """Parse the text of an input script; ``source`` names it in error messages."""
    steps: list[ScriptStep] = []
    for number, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        where = f"{source}:{number}"
        try:
            data = json.loads(stripped)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"not valid JSON ({exc.msg} at column {exc.colno})", where, _FIX) from None
        step = _parse_step(data, where, number)
        if steps and step.t < steps[-1].t:
            raise ConfigError(
                f"time t = {step.t} goes back (the previous step is at t = {steps[-1].t})",
                where,
                "Sort the steps by time",
            )
        steps.append(step)
    if not steps:
        raise ConfigError("the script has no steps", source, _FIX)
    return tuple(steps)


_FIX = 'Write one JSON object per line, like {"t": 1.0, "stick": [0.5, 0], "press": ["start"]}'


def _parse_step(data: Any, where: str, number: int) -> ScriptStep:
    if not isinstance(data, dict):
        raise ConfigError(f"expected a JSON object, got {data!r}", where, _FIX)
    unknown = sorted(set(data) - set(_STEP_KEYS))
    if unknown:
        raise ConfigError(f"unknown key(s) {unknown}", where, f"Use only {list(_STEP_KEYS)}")
    if "t" not in data:
        raise ConfigError("the step has no time 't'", where, _FIX)
    t = data["t"]
    if not _is_number(t) or t < 0:
        raise ConfigError(f"time t = {t!r} is not a number >= 0 (seconds)", where)
    stick = data.get("stick")
    if stick is not None:
        if not (isinstance(stick, list) and len(stick) == 2 and all(_is_number(v) and -1 <= v <= 1 for v in stick)):
            raise ConfigError(f"stick {stick!r} is not [jx, jy] with both in [-1, 1]", where)
        stick = (float(stick[0]), float(stick[1]))
    connected = data.get("connected")
    if connected is not None and not isinstance(connected, bool):
        raise ConfigError(f"connected = {connected!r} is not true or false", where)
    hold = data.get("hold")
    return ScriptStep(
        t=float(t),
        stick=stick,
        press=_action_list(data.get("press", []), PRESS_ACTIONS, "press", where),
        hold=None if hold is None else _action_list(hold, HELD_ACTIONS, "hold", where),
        connected=connected,
        line=number,
    )


def _action_list(value: Any, allowed: tuple[str, ...], key: str, where: str) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise ConfigError(f"{key} = {value!r} is not a list of action names", where, f"Use e.g. [\"{allowed[0]}\"]")
    for name in value:
        if name not in allowed:
            raise ConfigError(f"{key}: unknown action {name!r}", where, f"{key} takes {list(allowed)}")
    return tuple(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


class ScriptedInput:
    """Replays an input script as Intents.

    Parameters
    ----------
    script : path or iterable of ScriptStep
        A script file or steps built in code (in time order).
    t0 : float, optional
        The caller's time at which the script's ``t = 0`` falls; by default the ``now`` of the
        first :meth:`poll`.
    """

    def __init__(self, script: str | Path | Iterable[ScriptStep], t0: float | None = None):
        self.steps = load_script(script) if isinstance(script, (str, Path)) else tuple(script)
        if not self.steps:
            raise ConfigError("the script has no steps", "ScriptedInput")
        self.t0 = t0
        self._next = 0
        self._stick = (0.0, 0.0)
        self._hold: tuple[str, ...] = ()
        self._connected = True

    @property
    def duration(self) -> float:
        """Time of the last step, seconds from the script's start."""
        return self.steps[-1].t

    @property
    def finished(self) -> bool:
        """Whether every step has been replayed."""
        return self._next >= len(self.steps)

    def poll(self, now: float) -> Intent:
        """The Intent at the caller's time ``now``, seconds."""
        if self.t0 is None:
            self.t0 = now
        elapsed = now - self.t0
        pressed: list[str] = []
        while self._next < len(self.steps) and self.steps[self._next].t <= elapsed:
            step = self.steps[self._next]
            self._next += 1
            if step.stick is not None:
                self._stick = step.stick
            if step.hold is not None:
                self._hold = step.hold
            if step.connected is not None:
                self._connected = step.connected
            pressed += [name for name in step.press if name not in pressed]
        if not self._connected:
            return Intent.from_actions(connected=False)
        return Intent.from_actions(self._stick, tuple(pressed), self._hold)


class ScriptRecorder:
    """Writes Intents as an input script that :class:`ScriptedInput` replays.

    A line is written only when something changes: a press, the stick, the held actions or the
    connection. Times are relative to the first :meth:`record`.

    Parameters
    ----------
    stream : text file
        Where the JSON lines go (opened by the caller).
    """

    def __init__(self, stream: TextIO):
        self.stream = stream
        self._t0: float | None = None
        self._last = Intent()

    def record(self, now: float, intent: Intent) -> None:
        """Record ``intent`` as polled at the caller's time ``now``, seconds."""
        if self._t0 is None:
            self._t0 = now
        step: dict[str, Any] = {"t": round(now - self._t0, 6)}
        stick = (float(intent.stick[0]), float(intent.stick[1]))
        if stick != tuple(self._last.stick):
            step["stick"] = list(stick)
        pressed = [name for name in PRESS_ACTIONS if getattr(intent, name)]
        if pressed:
            step["press"] = pressed
        held = [name for name in HELD_ACTIONS if getattr(intent, name)]
        if held != [name for name in HELD_ACTIONS if getattr(self._last, name)]:
            step["hold"] = held
        if intent.connected != self._last.connected:
            step["connected"] = intent.connected
        self._last = intent
        if len(step) > 1:
            self.stream.write(json.dumps(step) + "\n")

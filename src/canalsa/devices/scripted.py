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
* ``stick``: ``[jx, jy]`` from ``t`` on, each a finite number in [-1, 1] (already shaped: no
  deadzone or curve is applied), jx positive right, jy positive forward/up;
* ``press``: press actions fired once, on the first poll at or after ``t``;
* ``hold``: the held actions from ``t`` on (``[]`` releases them);
* ``connected``: whether the device is plugged in from ``t`` on.

What a step does not mention stays as it was. Blank lines and lines starting with ``#`` are
ignored. Every value is checked when the file is read, as an :class:`~canalsa.control.Intent`
checks it: a wrong one is a :class:`~canalsa.errors.ConfigError` that names ``FILE:LINE``, says
what is wrong and what to write instead (a 400-digit number, NaN, a stick of 5, a button that
is not an action name or not a list, ``connected`` that is not true or false). :class:`ScriptRecorder` writes the same format from a stream of Intents.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, TextIO

from ..control.intent import HELD_ACTIONS, PRESS_ACTIONS, Intent
from ..errors import CanalsaError, ConfigError, InputError, InputTypeError, brief
from ..files import read_user_text
from ..typed_config import is_number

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
        except (RecursionError, ValueError) as exc:  # nested too deeply, a number too long
            raise ConfigError(f"not a usable JSON line ({type(exc).__name__})", where, _FIX) from None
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
        raise ConfigError(f"expected a JSON object, got {brief(data)}", where, _FIX)
    unknown = sorted(set(data) - set(_STEP_KEYS))
    if unknown:
        raise ConfigError(f"unknown key(s) {unknown}", where, f"Use only {list(_STEP_KEYS)}")
    if "t" not in data:
        raise ConfigError("the step has no time 't'", where, _FIX)
    t = data["t"]
    if not is_number(t) or t < 0:
        raise ConfigError(f"time t = {brief(t)} is not a finite number >= 0", where, "Give seconds from the start")
    stick = data.get("stick")
    if stick is not None:
        stick = _stick(stick, where)
    connected = data.get("connected")
    if connected is not None and not isinstance(connected, bool):
        raise ConfigError(f"connected = {brief(connected)} is not true or false", where, "Write true or false")
    hold = data.get("hold")
    return ScriptStep(
        t=float(t),
        stick=stick,
        press=_action_list(data.get("press", []), PRESS_ACTIONS, "press", where),
        hold=None if hold is None else _action_list(hold, HELD_ACTIONS, "hold", where),
        connected=connected,
        line=number,
    )


def _stick(value: Any, where: str) -> tuple[float, float]:
    """The stick of a step, checked as an Intent checks it."""
    fix = "Write the stick as [jx, jy], two numbers each in [-1, 1]"
    if not isinstance(value, list) or len(value) != 2:
        raise ConfigError(f"stick = {brief(value)} is not a list of two numbers", where, fix)
    try:
        return Intent(stick=tuple(value)).stick
    except (InputError, InputTypeError) as exc:
        raise ConfigError(exc.what, where, fix) from None


def _action_list(value: Any, allowed: tuple[str, ...], key: str, where: str) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise ConfigError(f"{key} = {brief(value)} is not a list of action names", where, f"Use e.g. [\"{allowed[0]}\"]")
    for name in value:
        if not isinstance(name, str) or name not in allowed:
            raise ConfigError(f"{key}: unknown action {brief(name)}", where, f"{key} takes {list(allowed)}")
    return tuple(value)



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
        self.steps = load_script(script) if isinstance(script, (str, Path)) else _checked_steps(tuple(script))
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


def _checked_steps(steps: tuple[ScriptStep, ...]) -> tuple[ScriptStep, ...]:
    """Steps built in code, checked as a file's are (so a wrong one fails here, not mid-run)."""
    for index, step in enumerate(steps):
        where = f"ScriptedInput step {index}"
        if not is_number(step.t) or step.t < 0 or (index and step.t < steps[index - 1].t):
            raise ConfigError(f"time t = {brief(step.t)} is not a finite number >= 0 in time order", where)
        try:
            Intent.from_actions(step.stick or (0.0, 0.0), step.press, step.hold or ())
            Intent(connected=True if step.connected is None else step.connected)
        except CanalsaError as exc:  # an Intent's own check, or an unknown action name
            raise ConfigError(exc.what, where, exc.fix) from None
    return steps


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

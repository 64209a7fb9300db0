"""Keyboard input: one key table for the terminal and the browser page.

Keys are named as the web's ``KeyboardEvent.key`` names them (``"ArrowUp"``, ``"Enter"``,
``" "`` for Space, lower-case letters), so the browser page sends the same names the terminal
reader decodes. :data:`STICK_KEYS` and :data:`ACTION_KEYS` are the table; :func:`keyboard_help`
prints it.

A keyboard has no stick and, in a terminal, no key-up events: the terminal repeats a held key
instead. :class:`KeyboardInput` therefore treats each key event as "held for ``hold_time``" (a
repeat extends the hold), and ignores repeats of the toggling actions (pause, reverse, gripper, mode)
so that holding G does not open and close the gripper over and over. The browser page calls
:meth:`KeyboardInput.release` on key-up. :class:`TerminalKeyboard` reads a terminal in cbreak mode
without blocking; Ctrl-C still interrupts.
"""

from __future__ import annotations

import math
import os
import select
import sys
import termios
import tty

from ..errors import ConfigError
from .buttons import ACTION_LABELS
from ..control.intent import HELD_ACTIONS, Intent

__all__ = [
    "STICK_KEYS",
    "ACTION_KEYS",
    "KEY_LABELS",
    "HOLD_TIME",
    "REPEAT_WINDOW",
    "keyboard_help",
    "TerminalKeyDecoder",
    "KeyboardInput",
    "TerminalKeyboard",
]

#: Keys that push the stick: (jx, jy), jx positive right, jy positive forward.
STICK_KEYS = {
    "ArrowUp": (0.0, 1.0),
    "w": (0.0, 1.0),
    "ArrowDown": (0.0, -1.0),
    "s": (0.0, -1.0),
    "ArrowLeft": (-1.0, 0.0),
    "a": (-1.0, 0.0),
    "ArrowRight": (1.0, 0.0),
    "d": (1.0, 0.0),
}

#: Keys that trigger Intent actions.
ACTION_KEYS = {
    "Enter": "start",
    " ": "stop",
    "p": "pause_toggle",
    "r": "reverse",
    "g": "gripper_toggle",
    "+": "speed_up",
    "=": "speed_up",  # the + key without Shift
    "-": "speed_down",
    "q": "rotate_ccw",
    "e": "rotate_cw",
    "h": "home",
    "f": "reach",
    "m": "mode_toggle",
}

#: How keys are written for people.
KEY_LABELS = {" ": "Space", "ArrowUp": "↑", "ArrowDown": "↓", "ArrowLeft": "←", "ArrowRight": "→"}

#: Seconds a key event holds the stick (or a rotation): longer than a terminal's repeat interval.
HOLD_TIME = 0.3

#: Seconds within which a second event of the same toggling key counts as a repeat, not a press:
#: longer than a terminal's delay before it starts repeating (typically 0.25–0.6 s).
REPEAT_WINDOW = 0.6

_TOGGLES = ("pause_toggle", "reverse", "gripper_toggle", "mode_toggle")
_HELD = HELD_ACTIONS
_ARROWS = {"A": "ArrowUp", "B": "ArrowDown", "C": "ArrowRight", "D": "ArrowLeft"}


def keyboard_help() -> list[tuple[str, str]]:
    """The key table for people: ``(keys, meaning)`` pairs, e.g. ``("W / ↑", "stick forward")``."""
    rows = [
        ("W / ↑", "stick forward (away from you / up)"),
        ("S / ↓", "stick back (towards you / down)"),
        ("A / ←", "stick left"),
        ("D / →", "stick right"),
    ]
    by_action: dict[str, list[str]] = {}
    for key, action in ACTION_KEYS.items():
        by_action.setdefault(action, []).append(KEY_LABELS.get(key, key.upper() if len(key) == 1 else key))
    rows += [(" / ".join(keys), ACTION_LABELS[action]) for action, keys in by_action.items()]
    return rows


class TerminalKeyDecoder:
    """Turns the bytes a terminal sends into key names, keeping incomplete escape sequences."""

    def __init__(self) -> None:
        self._pending = b""

    def feed(self, data: bytes) -> list[str]:
        """Key names in ``data`` (arrow escape sequences, Enter, Space, printable characters)."""
        buffer = self._pending + data
        self._pending = b""
        keys: list[str] = []
        i = 0
        while i < len(buffer):
            byte = buffer[i]
            if byte == 0x1B:
                consumed, key = self._escape(buffer[i:])
                if consumed == 0:  # incomplete: wait for the rest
                    self._pending = buffer[i:]
                    break
                if key:
                    keys.append(key)
                i += consumed
                continue
            if byte in (0x0D, 0x0A):
                keys.append("Enter")
            elif 0x20 <= byte < 0x7F:
                keys.append(chr(byte).lower())
            i += 1
        return keys

    @staticmethod
    def _escape(data: bytes) -> tuple[int, str | None]:
        """Length and key of the escape sequence at the start of ``data`` (0 if incomplete)."""
        if len(data) < 2:
            return 0, None
        if data[1:2] == b"O":  # SS3: application cursor keys
            if len(data) < 3:
                return 0, None
            return 3, _ARROWS.get(chr(data[2]))
        if data[1:2] != b"[":
            return 1, None  # a lone Escape: ignored
        for end in range(2, len(data)):  # CSI: parameters, then a final byte 0x40-0x7E
            if 0x40 <= data[end] <= 0x7E:
                return end + 1, _ARROWS.get(chr(data[end]))
        return 0, None


class KeyboardInput:
    """Key events to Intents, with timed holds (see the module notes).

    Parameters
    ----------
    hold_time : float
        Seconds a key event holds the stick or a rotation.
    repeat_window : float
        Seconds within which events of the same toggling key are one press.
    """

    def __init__(self, hold_time: float = HOLD_TIME, repeat_window: float = REPEAT_WINDOW):
        if not (hold_time > 0 and repeat_window >= 0):
            raise ConfigError(f"hold_time {hold_time} must be > 0 and repeat_window {repeat_window} >= 0", "keyboard input")
        self.hold_time = hold_time
        self.repeat_window = repeat_window
        self._until: dict[str, float] = {}  # stick or rotation key -> end of its hold
        self._last_seen: dict[str, float] = {}  # toggling key -> time of its last event
        self._pressed: list[str] = []
        self._decoder = TerminalKeyDecoder()

    def press(self, key: str, now: float) -> None:
        """A key event (first press or repeat) at time ``now``, seconds. Unknown keys are ignored."""
        action = ACTION_KEYS.get(key)
        if key in STICK_KEYS or action in _HELD:
            self._until[key] = now + self.hold_time
        elif action in _TOGGLES:
            last = self._last_seen.get(key)
            self._last_seen[key] = now
            if last is None or now - last > self.repeat_window:
                self._fire(action)
        elif action is not None:
            self._fire(action)

    def release(self, key: str) -> None:
        """The key went up (the browser page knows; a terminal does not)."""
        self._until.pop(key, None)
        self._last_seen.pop(key, None)

    def feed_bytes(self, data: bytes, now: float) -> None:
        """Bytes read from a terminal at time ``now``."""
        for key in self._decoder.feed(data):
            self.press(key, now)

    def poll(self, now: float) -> Intent:
        """The Intent at time ``now``: stick from the held direction keys, actions since last poll."""
        held_keys = [key for key, until in self._until.items() if until > now]
        jx = sum(STICK_KEYS[k][0] for k in held_keys if k in STICK_KEYS)
        jy = sum(STICK_KEYS[k][1] for k in held_keys if k in STICK_KEYS)
        jx, jy = max(-1.0, min(1.0, jx)), max(-1.0, min(1.0, jy))
        length = math.hypot(jx, jy)
        if length > 1.0:
            jx, jy = jx / length, jy / length
        held = frozenset(ACTION_KEYS[k] for k in held_keys if k in ACTION_KEYS)
        pressed = tuple(self._pressed)
        self._pressed.clear()
        self._until = {k: until for k, until in self._until.items() if until > now}
        return Intent.from_actions((jx, jy), pressed, held, connected=True)

    def _fire(self, action: str) -> None:
        if action not in self._pressed:
            self._pressed.append(action)


class TerminalKeyboard:
    """Reads the keyboard from a terminal without blocking (cbreak mode, no echo).

    Parameters
    ----------
    fd : int, optional
        File descriptor of the terminal; standard input by default.
    keys : KeyboardInput, optional
        Where the decoded keys go; a default one otherwise.

    Raises
    ------
    ConfigError
        If ``fd`` is not a terminal (for example when input is piped or in CI).
    """

    def __init__(self, fd: int | None = None, keys: KeyboardInput | None = None):
        self.fd = sys.stdin.fileno() if fd is None else fd
        if not os.isatty(self.fd):
            raise ConfigError(
                "standard input is not a terminal",
                "keyboard input",
                "Run in a terminal, or use the browser page (--input web) or a script (--input script:FILE)",
            )
        self.keys = keys or KeyboardInput()
        self._saved = termios.tcgetattr(self.fd)
        mode = termios.tcgetattr(self.fd)
        mode[tty.LFLAG] &= ~(termios.ECHO | termios.ICANON)  # keys at once, not echoed; ISIG kept
        mode[tty.CC][termios.VMIN] = 1
        mode[tty.CC][termios.VTIME] = 0
        termios.tcsetattr(self.fd, termios.TCSANOW, mode)

    def poll(self, now: float) -> Intent:
        """Read what was typed since the last call and return the Intent at ``now``."""
        while select.select([self.fd], [], [], 0.0)[0]:
            data = os.read(self.fd, 1024)
            if not data:
                break
            self.keys.feed_bytes(data, now)
        return self.keys.poll(now)

    def close(self) -> None:
        """Give the terminal its previous mode back (idempotent)."""
        if self._saved is not None:
            termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            self._saved = None

    def __enter__(self) -> "TerminalKeyboard":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

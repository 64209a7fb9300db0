"""What the user asks for on one tick: the stick and the semantic actions.

Devices (gamepad, keyboard, browser joystick, simulated users) turn their buttons and axes into an
:class:`Intent`; the controller reads one per tick. ``Intent()`` means "nothing pressed".
"""

from __future__ import annotations

import math
import numbers
import operator
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, InputError, InputTypeError, brief

__all__ = ["Intent", "PRESS_ACTIONS", "HELD_ACTIONS", "STICK_TOLERANCE"]

#: Actions that fire once, on the tick they are pressed.
PRESS_ACTIONS = (
    "start", "stop", "pause_toggle", "reverse", "gripper_toggle", "speed_up", "speed_down", "home", "mode_toggle",
)

#: Actions that last as long as they are held.
HELD_ACTIONS = ("rotate_cw", "rotate_ccw", "reach")

#: How far beyond ±1 a stick value may be (rounding in a device's shaping); it is clipped to ±1.
STICK_TOLERANCE = 1e-6

_FLAGS = ("connected",) + PRESS_ACTIONS + HELD_ACTIONS
_RELEASED = (0.0, 0.0)  # the default stick (checked once, here)
_flags = operator.attrgetter(*_FLAGS)
_BOOL_SET = {bool}
_WHERE = "Intent"


@dataclass(frozen=True, slots=True)
class Intent:
    """The user's input on one tick.

    Parameters
    ----------
    stick : pair of real numbers
        ``(jx, jy)``: stick right and stick forward (or up), after the device's deadzone and
        response curve, each in [-1, 1] (up to :data:`STICK_TOLERANCE` beyond is clipped).
        ``(0, 0)`` means released; any other value means the user is correcting. Stored as a
        tuple of two floats.
    stick_age : float
        How long ago the device reported this stick value, seconds (finite, >= 0), in the
        controller's time (the caller's clock). A value older than
        ``ControllerConfig.stick_timeout`` counts as released. Devices that report every tick
        leave it at 0.
    connected : bool
        False when the device reports it is disconnected: the controller pauses the robot.
    start, stop, pause_toggle, reverse, gripper_toggle, speed_up, speed_down, home : bool
        Actions pressed on this tick (one tick per press).
    mode_toggle : bool
        Pressed on this tick: switch the stick between moving the robot (position mode) and
        tilting the tool (orientation mode).
    rotate_cw, rotate_ccw : bool
        Held actions: rotate the tool about its approach axis while true.
    reach : bool
        Held action: while true the stick may push the target past the canal's edge, up to
        ``ControllerConfig.reach``, at the reduced reach speed; the robot does not advance.

    Raises
    ------
    InputTypeError
        (a ``TypeError``) A button or ``connected`` that is not a bool (numpy bools are taken),
        a stick that is not two real numbers, an age that is not a real number.
    InputError
        (a ``ValueError``) A stick value or an age that is not finite, a stick value beyond
        ±1 (plus :data:`STICK_TOLERANCE`), a negative age.

    Notes
    -----
    Every value is checked here, at the device's call, so a broken device fails where it is,
    never inside ``tick``. Devices clamp what their hardware may overshoot before building an
    Intent. The controller still rejects (and counts) a non-finite stick or age that reaches it
    by another way, so the control loop never commands NaN.
    """

    stick: tuple[float, float] = _RELEASED
    stick_age: float = 0.0
    connected: bool = True
    start: bool = False
    stop: bool = False
    pause_toggle: bool = False
    reverse: bool = False
    gripper_toggle: bool = False
    speed_up: bool = False
    speed_down: bool = False
    home: bool = False
    mode_toggle: bool = False
    rotate_cw: bool = False
    rotate_ccw: bool = False
    reach: bool = False

    def __post_init__(self) -> None:
        if _BOOL_SET != set(map(type, _flags(self))):  # fast path: all of them bools
            for name in _FLAGS:
                object.__setattr__(self, name, _checked_flag(name, getattr(self, name)))
        stick = self.stick
        if stick is not _RELEASED and not (
            type(stick) is tuple and len(stick) == 2 and type(stick[0]) is float and type(stick[1]) is float
            and -1.0 <= stick[0] <= 1.0 and -1.0 <= stick[1] <= 1.0
        ):  # fmt: skip
            object.__setattr__(self, "stick", _checked_stick(stick))
        age = self.stick_age
        if not (type(age) is float and 0.0 <= age < math.inf):
            object.__setattr__(self, "stick_age", _checked_age(age))

    @classmethod
    def from_actions(
        cls,
        stick: tuple[float, float] = (0.0, 0.0),
        pressed: tuple[str, ...] | frozenset[str] = (),
        held: tuple[str, ...] | frozenset[str] = (),
        stick_age: float = 0.0,
        connected: bool = True,
    ) -> "Intent":
        """Build an intent from action names, as devices collect them.

        Parameters
        ----------
        stick : tuple of 2 floats
        pressed : iterable of str
            Names from :data:`PRESS_ACTIONS` pressed since the last tick.
        held : iterable of str
            Names from :data:`HELD_ACTIONS` held now.
        stick_age : float
        connected : bool

        Raises
        ------
        ConfigError
            For an unknown action name.
        """
        flags = {}
        for names, allowed in ((pressed, PRESS_ACTIONS), (held, HELD_ACTIONS)):
            for name in names:
                if name not in allowed:
                    raise ConfigError(
                        f"unknown action {name!r}", "Intent.from_actions", f"Use one of {list(allowed)}"
                    )
                flags[name] = True
        return cls(stick=stick, stick_age=stick_age, connected=connected, **flags)


def _checked_flag(name: str, value: object) -> bool:
    if value is True or value is False:
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    raise InputTypeError(
        f"{name} = {brief(value)} is not a bool", _WHERE, "A button (and connected) is True or False"
    )


def _checked_stick(stick: object) -> tuple[float, float]:
    fix = "Give the stick as two numbers (jx, jy), each in [-1, 1]"
    if isinstance(stick, (str, bytes)) or not hasattr(stick, "__len__") or len(stick) != 2:
        raise InputTypeError(f"stick = {brief(stick)} is not a pair of numbers", _WHERE, fix)
    checked = []
    for axis, value in zip(("jx", "jy"), stick):
        number = _real(f"stick {axis}", value, fix)
        if not abs(number) <= 1.0 + STICK_TOLERANCE:
            raise InputError(f"stick {axis} = {brief(value)} is beyond full deflection (±1)", _WHERE, fix)
        checked.append(min(max(number, -1.0), 1.0))
    return checked[0], checked[1]


def _checked_age(age: object) -> float:
    fix = "Give the seconds since the device reported the stick, >= 0 (0 for a fresh value)"
    number = _real("stick_age", age, fix)
    if number < 0.0:
        raise InputError(f"stick_age = {brief(age)} s is negative", _WHERE, fix)
    return number


def _real(name: str, value: object, fix: str) -> float:
    """``value`` as a finite float, or a clear error."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} = {brief(value)} is not a number", _WHERE, fix)
    try:
        number = float(value)
    except OverflowError:
        raise InputError(f"{name} = {brief(value)} is too large", _WHERE, fix) from None
    if not math.isfinite(number):
        raise InputError(f"{name} = {brief(value)} is not finite", _WHERE, fix)
    return number


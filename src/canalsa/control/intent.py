"""What the user asks for on one tick: the stick and the semantic actions.

Devices (gamepad, keyboard, browser joystick, simulated users) turn their buttons and axes into an
:class:`Intent`; the controller reads one per tick. ``Intent()`` means "nothing pressed".
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError

__all__ = ["Intent", "PRESS_ACTIONS", "HELD_ACTIONS"]

#: Actions that fire once, on the tick they are pressed.
PRESS_ACTIONS = ("start", "stop", "pause_toggle", "reverse", "gripper_toggle", "speed_up", "speed_down", "home")

#: Actions that last as long as they are held.
HELD_ACTIONS = ("rotate_cw", "rotate_ccw")


@dataclass(frozen=True, slots=True)
class Intent:
    """The user's input on one tick.

    Parameters
    ----------
    stick : tuple of 2 floats
        ``(jx, jy)``: stick right and stick forward (or up), after the device's deadzone and
        response curve, each in [-1, 1] (the controller clips larger values). ``(0, 0)`` means
        released; any other value means the user is correcting.
    stick_age : float
        How long ago the device reported this stick value, seconds, in the controller's time
        (the caller's clock). A value older than ``ControllerConfig.stick_timeout`` counts as
        released. Devices that report every tick leave it at 0.
    connected : bool
        False when the device reports it is disconnected: the controller pauses the robot.
    start, stop, pause_toggle, reverse, gripper_toggle, speed_up, speed_down, home : bool
        Actions pressed on this tick (one tick per press).
    rotate_cw, rotate_ccw : bool
        Held actions: rotate the tool about its approach axis while true.

    Notes
    -----
    Values are not checked here: the controller rejects (and counts) a non-finite stick or age,
    so a broken device can never crash the control loop.
    """

    stick: tuple[float, float] = (0.0, 0.0)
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
    rotate_cw: bool = False
    rotate_ccw: bool = False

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

"""A ROS joystick (``sensor_msgs/Joy``, e.g. on ``/joy``) as a canalsa input source.

:class:`JoyInput` reads Joy messages through rosbridge and turns them into
:class:`~canalsa.control.intent.Intent` with a controller :class:`~canalsa.devices.profile.Profile`,
like a gamepad read through SDL: the profile names buttons by their SDL names, and a
:class:`~canalsa.robots.rosbridge.config.JoyLayout` says where each is in the message
(``buttons`` indices; ``axes`` indices and signs of the sticks). Press actions fire on the
message where a button goes from 0 to 1, held actions last while it stays 1; the stick goes
through the profile's inversion, deadzone and curve.

While the rosbridge connection is down, :meth:`JoyInput.poll` reports ``connected=False``, which
pauses the controller, and forgets the buttons held.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Callable

from ..control.intent import Intent
from .actions import ButtonActions
from .profile import Profile
from ..errors import FormatError
from ..robots.rosbridge.client import RosbridgeClient
from ..robots.rosbridge.config import JoyLayout
from ..robots.rosbridge.messages import read_joy

__all__ = ["JoyInput"]

#: Joy messages kept between two polls; older ones are dropped (a poll every few ms is normal).
MAX_PENDING = 256


class JoyInput:
    """Joy messages to Intents.

    Parameters
    ----------
    profile : Profile
        Button bindings and stick settings (bindings of buttons absent from ``layout`` are
        listed in :attr:`unmapped` and do nothing).
    layout : JoyLayout
        Indices of the buttons and axes in the messages.
    connected : callable() -> bool
        Whether the messages can arrive (the rosbridge connection is open).
    clock : callable() -> float
        Monotonic clock, seconds, for the stick's age.

    Attributes
    ----------
    unmapped : tuple of str
        Profile buttons that the layout does not place (triggers, D-pad, or missing entries).
    bad_messages : int
        Messages that were not a usable ``sensor_msgs/Joy`` (ignored).
    """

    def __init__(
        self,
        profile: Profile,
        layout: JoyLayout = JoyLayout(),
        connected: Callable[[], bool] = lambda: True,
        clock: Callable[[], float] = time.monotonic,
    ):
        self.profile = profile
        self.layout = layout
        self._connected = connected
        self._clock = clock
        self._bindings = {layout.buttons[b.button]: b for b in profile.buttons if b.button in layout.buttons}
        self.unmapped = tuple(b.button for b in profile.buttons if b.button not in layout.buttons)
        self._stick_axes = layout.left_stick_axes if profile.stick.side == "left" else layout.right_stick_axes
        self._actions = ButtonActions()
        self._lock = threading.Lock()
        self._pending: deque[tuple[tuple[float, ...], tuple[int, ...], float]] = deque(maxlen=MAX_PENDING)
        self._axes: tuple[float, ...] = ()
        self._received: float | None = None
        self.bad_messages = 0

    @classmethod
    def subscribed(
        cls, client: RosbridgeClient, profile: Profile, layout: JoyLayout = JoyLayout(), topic: str = "/joy"
    ) -> "JoyInput":
        """A JoyInput fed by the ``sensor_msgs/Joy`` messages on ``topic`` of ``client``."""
        joy = cls(profile, layout, connected=lambda: client.connected)
        client.subscribe(topic, "sensor_msgs/Joy", joy.handle_message)
        return joy

    def handle_message(self, message: dict) -> None:
        """Take one Joy message (called on the client's thread for every message)."""
        try:
            axes, buttons = read_joy(message)
        except FormatError:
            with self._lock:
                self.bad_messages += 1
            return
        with self._lock:
            self._pending.append((axes, buttons, self._clock()))

    def poll(self, now: float) -> Intent:
        """The Intent from the messages received so far.

        Parameters
        ----------
        now : float
            The caller's time, seconds (unused: the stick's age is measured on this object's
            clock, and only with ``layout.repeats``).
        """
        with self._lock:
            messages = list(self._pending)
            self._pending.clear()
        for axes, buttons, received in messages:
            for index, binding in self._bindings.items():
                if index < len(buttons) and buttons[index] != 0:
                    self._actions.button_down(index, binding)
                else:
                    self._actions.button_up(index)
            self._axes, self._received = axes, received
        if not self._connected():
            self._actions.release_all()
            self._axes = ()
            pressed, _ = self._actions.take()
            return Intent.from_actions(pressed=pressed, connected=False)
        pressed, held = self._actions.take()
        age = self._clock() - self._received if self.layout.repeats and self._received is not None else 0.0
        return Intent.from_actions(self._stick(), pressed, held, stick_age=age)

    def _stick(self) -> tuple[float, float]:
        ix, iy = self._stick_axes
        raw_x = self._axes[ix] * self.layout.x_sign if ix < len(self._axes) else 0.0
        raw_y = self._axes[iy] * self.layout.y_sign if iy < len(self._axes) else 0.0
        return self.profile.shape(min(max(raw_x, -1.0), 1.0), min(max(raw_y, -1.0), 1.0))

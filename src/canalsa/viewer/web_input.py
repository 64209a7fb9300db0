"""The browser page as an input device: on-screen joystick, on-screen buttons and the keyboard.

The page shows a 3 x 3 pad of direction buttons (the joystick) and one big button per action.
Direction buttons and the rotation buttons are *held*: while the mouse button, finger or key is
down, the browser repeats a hold message :data:`HOLD_RATE` times per second (viser's
``GuiButtonHandle.on_hold``), and the direction counts as held until :data:`RELEASE_AFTER`
seconds after the last one. Press actions (start, stop, gripper...) fire once per click.

Viser gives Python no keyboard events, and uses WASD and the arrow keys to fly its camera. A
small script on the page (:func:`keyboard_bridge_html`) therefore listens to the keyboard before
viser does and *presses the on-screen buttons* with the keys of
:data:`canalsa.devices.keyboard.STICK_KEYS` and :data:`~canalsa.devices.keyboard.ACTION_KEYS`:
a key held down holds its button, so the server sees the same messages as for a mouse. The
camera keys then no longer move the camera (the mouse still does).

:class:`WebInput` is the pure bookkeeping (any thread may feed it; :meth:`WebInput.intent`
turns it into an :class:`~canalsa.control.intent.Intent`); :func:`add_web_controls` builds the
viser widgets and wires them to it. Every event carries the page (viser client id) it came from,
and :class:`WebInput` ignores the events of every page but the one in control
(:class:`~canalsa.viewer.handover.ControlSeat`), except STOP, which counts from every page.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import viser

from ..control.command import ControlMode
from ..control.intent import HELD_ACTIONS, PRESS_ACTIONS, Intent
from ..devices.keyboard import ACTION_KEYS, STICK_KEYS
from ..devices.buttons import ACTION_LABELS
from ..errors import ConfigError
from .access import ControlAccess
from .channel import ChannelGuard, WidgetRule
from .control_labels import ACTION_BUTTON_LABELS, MODE_TEXT, PAD_DIRECTIONS, PAD_LABELS, PAD_LAYOUT
from .handover import ControlSeat
from .keyboard_bridge import keyboard_bridge_html

__all__ = [
    "HOLD_RATE",
    "RELEASE_AFTER",
    "MIN_STRENGTH",
    "PAD_DIRECTIONS",
    "PAD_LABELS",
    "ACTION_BUTTON_LABELS",
    "MODE_TEXT",
    "WebInput",
    "WebControls",
    "add_web_controls",
    "keyboard_bridge_html",
]

#: Hold messages per second the browser sends while a held button is down, Hz.
HOLD_RATE = 20.0

#: A held button counts as released this long after its last hold message, seconds. Four
#: periods of :data:`HOLD_RATE`, below the controller's default ``stick_timeout`` (0.25 s).
RELEASE_AFTER = 0.2

#: Smallest stick strength of the pad (the slider's lower end).
MIN_STRENGTH = 0.1

_BUTTON_COLOURS = {"start": "green", "stop": "red"}


class WebInput:
    """What the browser page's joystick and buttons ask for, as an Intent.

    Viser calls :meth:`hold_direction`, :meth:`hold_action`, :meth:`press` and
    :meth:`set_strength` from its threads, with the ``client_id`` of the page the event came
    from; events of a page that does not hold the ``seat`` are ignored, except a press of STOP,
    which counts from every page (``client_id`` None, an event made by this program, always
    counts). The run loop calls :meth:`intent`. A lock keeps them consistent. The page is the
    device: the Intent is ``connected`` only while the page in control is open
    (:meth:`page_opened` offers it the seat, :meth:`page_closed`), so closing it pauses a moving
    robot; pages that only watch do not keep it going. When control changes hands, every held
    button is released and pending presses are dropped (the new page starts from a centred
    stick, and a closed page's last click does not act); a pending STOP is kept.

    Parameters
    ----------
    release_after : float
        Seconds after its last hold message that a held button counts as released.
    clock : callable() -> float
        Time of the hold messages, seconds; the same clock as the ``now`` given to
        :meth:`intent` (default :func:`time.monotonic`).
    seat : ControlSeat, optional
        Which page is in control; by default a seat any page may take (no token).
    """

    def __init__(
        self,
        release_after: float = RELEASE_AFTER,
        clock: Callable[[], float] = time.monotonic,
        seat: ControlSeat | None = None,
    ):
        if not release_after > 0.0:
            raise ConfigError(f"release_after = {release_after!r} must be positive", "WebInput", "Use e.g. 0.2 s")
        self.release_after = release_after
        self._clock = clock
        self.seat = seat or ControlSeat(ControlAccess(None))
        """ControlSeat: which page is in control."""
        self._lock = threading.Lock()
        self._direction_times: dict[str, float] = {}
        self._action_times: dict[str, float] = {}
        self._pressed: list[str] = []
        self._strength = 1.0
        self._pages: set[int] = set()
        self.seat.on_change(lambda _previous, _holder: self.release_all())

    @property
    def strength(self) -> float:
        """Stick magnitude of the pad buttons, in [:data:`MIN_STRENGTH`, 1]."""
        return self._strength

    def set_strength(self, strength: float, client_id: int | None = None) -> None:
        """Scale the pad's stick (1 = full deflection); clipped to [:data:`MIN_STRENGTH`, 1],
        non-numbers ignored, and so is a page not in control."""
        if not self.seat.allows(client_id):
            return
        try:
            value = float(strength)
        except (TypeError, ValueError, OverflowError):  # OverflowError: 10**400 from a page
            return
        if math.isfinite(value):
            self._strength = min(max(value, MIN_STRENGTH), 1.0)

    @property
    def connected(self) -> bool:
        """Whether the page in control is open."""
        with self._lock:
            pages = tuple(self._pages)
        return any(self.seat.allows(page) for page in pages)

    def page_opened(self, client_id: int) -> None:
        """Browser page ``client_id`` (its viser client id) connected; it takes control if the
        seat is free and it may (:meth:`ControlSeat.offer`)."""
        with self._lock:
            self._pages.add(client_id)
        self.seat.offer(client_id)

    def page_closed(self, client_id: int) -> None:
        """Browser page ``client_id`` disconnected; if it was in control, nobody is, and every
        held button is released (a page reloaded at once must not inherit the old page's push)."""
        with self._lock:
            self._pages.discard(client_id)
        self.seat.leave(client_id)

    def hold_direction(self, direction: str, now: float | None = None, client_id: int | None = None) -> None:
        """A hold message of the pad button ``direction`` (a key of :data:`PAD_DIRECTIONS`) from
        page ``client_id``."""
        if direction not in PAD_DIRECTIONS:
            raise ConfigError(f"unknown pad direction {direction!r}", "WebInput", f"Use one of {list(PAD_DIRECTIONS)}")
        if not self.seat.allows(client_id):
            return
        with self._lock:
            self._direction_times[direction] = self._clock() if now is None else now

    def hold_action(self, action: str, now: float | None = None, client_id: int | None = None) -> None:
        """A hold message of a held action's button (``rotate_cw``, ``rotate_ccw``, ``reach``) from page
        ``client_id``."""
        if action not in HELD_ACTIONS:
            raise ConfigError(f"{action!r} is not a held action", "WebInput", f"Use one of {list(HELD_ACTIONS)}")
        if not self.seat.allows(client_id):
            return
        with self._lock:
            self._action_times[action] = self._clock() if now is None else now

    def press(self, action: str, client_id: int | None = None) -> None:
        """A click on a press action's button from page ``client_id``; it fires once, in the
        next :meth:`intent`. STOP counts from every page, the others from the page in control."""
        if action not in PRESS_ACTIONS:
            raise ConfigError(f"{action!r} is not a press action", "WebInput", f"Use one of {list(PRESS_ACTIONS)}")
        if action != "stop" and not self.seat.allows(client_id):
            return
        with self._lock:
            if action not in self._pressed:
                self._pressed.append(action)

    def stop(self, client_id: int | None = None) -> None:
        """STOP from page ``client_id`` (any page): the next :meth:`intent` has ``stop``."""
        self.press("stop", client_id=client_id)

    def release_all(self) -> None:
        """Forget every held button and pending press but STOP (e.g. when the viewer stops)."""
        with self._lock:
            self._direction_times.clear()
            self._action_times.clear()
            self._pressed[:] = [action for action in self._pressed if action == "stop"]

    def intent(self, now: float) -> Intent:
        """The Intent at time ``now`` (seconds, the :attr:`clock`'s time); takes the pending presses.

        The stick is the sum of the held directions, shortened to unit length if longer, times
        :attr:`strength`; its ``stick_age`` is the time since the latest hold message;
        ``connected`` is :attr:`connected`.
        """
        connected = self.connected
        with self._lock:
            directions = [d for d, t in self._direction_times.items() if now - t <= self.release_after]
            held = frozenset(a for a, t in self._action_times.items() if now - t <= self.release_after)
            pressed = tuple(self._pressed)
            self._pressed.clear()
            latest = max((self._direction_times[d] for d in directions), default=now)
        jx = sum(PAD_DIRECTIONS[d][0] for d in directions)
        jy = sum(PAD_DIRECTIONS[d][1] for d in directions)
        length = math.hypot(jx, jy)
        if length < 1e-9:
            return Intent.from_actions((0.0, 0.0), pressed, held, connected=connected)
        scale = self._strength / max(length, 1.0)
        stick = (jx * scale, jy * scale)
        return Intent.from_actions(stick, pressed, held, stick_age=max(now - latest, 0.0), connected=connected)


@dataclass(frozen=True)
class WebControls:
    """The viser widgets of the on-screen joystick and buttons.

    Attributes
    ----------
    pad : dict of str to viser.GuiButtonHandle
        One button per key of :data:`PAD_DIRECTIONS`.
    buttons : dict of str to viser.GuiButtonHandle
        One button per key of :data:`ACTION_BUTTON_LABELS`.
    strength : viser.GuiSliderHandle
        The stick strength slider (``WebInput.strength``).
    mode : viser.GuiMarkdownHandle
        The line under the joystick saying what the stick does (:data:`MODE_TEXT`).
    """

    pad: dict
    buttons: dict
    strength: object
    mode: object

    def show_mode(self, mode: ControlMode) -> None:
        """Say under the joystick what the stick does in ``mode`` (sent only when it changes)."""
        text = MODE_TEXT[ControlMode(mode)]
        if self.mode.content != text:
            self.mode.content = text


def add_web_controls(server: viser.ViserServer, web_input: WebInput, guard: ChannelGuard | None = None) -> WebControls:
    """Add the on-screen joystick, the action buttons and the keyboard bridge to the GUI.

    Parameters
    ----------
    server : viser.ViserServer
        Widgets go into the current GUI container (use it inside a ``with folder:`` block).
    web_input : WebInput
        Receives the hold messages and clicks, with the page each came from.
    guard : ChannelGuard, optional
        The viewer's WebSocket guard: told what each widget accepts (the pad, the buttons and
        the slider only from the page in control; STOP from every page, handed straight to
        :meth:`WebInput.stop`).

    Returns
    -------
    WebControls
    """
    gui = server.gui
    gui.add_html(keyboard_bridge_html())
    held = WidgetRule("hold", controller_only=True, frequency=HOLD_RATE)
    pad = {}
    with gui.add_folder("Joystick (hold a button or a key)"):
        for row in PAD_LAYOUT:
            for direction in row:
                if direction is None:
                    gui.add_html('<div style="text-align:center;font-size:1.4em;line-height:2em">✥</div>')
                    continue
                pad[direction] = gui.add_button(PAD_LABELS[direction], hint=f"stick {direction.replace('_', ' ')}")
                pad[direction].on_hold(_holder(web_input.hold_direction, direction), callback_hz=HOLD_RATE)
                _allow(guard, pad[direction], held)
        strength = gui.add_slider("Stick strength", min=MIN_STRENGTH, max=1.0, step=0.05, initial_value=web_input.strength)
        strength.on_update(_strength_setter(web_input, strength))
        _allow(guard, strength, WidgetRule("number", controller_only=True, low=MIN_STRENGTH, high=1.0))
        mode = gui.add_markdown(MODE_TEXT[ControlMode.POSITION])
    buttons = {}
    with gui.add_folder("Buttons"):
        for action, label in ACTION_BUTTON_LABELS.items():
            button = gui.add_button(label, color=_BUTTON_COLOURS.get(action), hint=ACTION_LABELS[action])
            if action in HELD_ACTIONS:
                button.on_hold(_holder(web_input.hold_action, action), callback_hz=HOLD_RATE)
                _allow(guard, button, held)
            else:
                button.on_click(_clicker(web_input, action))
                fast = web_input.stop if action == "stop" else None
                _allow(guard, button, WidgetRule("click", controller_only=fast is None, fast=fast))
            buttons[action] = button
    return WebControls(pad=pad, buttons=buttons, strength=strength, mode=mode)


def _allow(guard: ChannelGuard | None, handle, rule: WidgetRule) -> None:
    if guard is not None:
        guard.allow(handle, rule)


def _holder(hold: Callable[..., None], name: str) -> Callable[[viser.GuiEvent], None]:
    def on_hold(event: viser.GuiEvent) -> None:
        hold(name, client_id=event.client_id)

    return on_hold


def _clicker(web_input: WebInput, action: str) -> Callable[[viser.GuiEvent], None]:
    def on_click(event: viser.GuiEvent) -> None:
        web_input.press(action, client_id=event.client_id)

    return on_click


def _strength_setter(web_input: WebInput, slider: viser.GuiSliderHandle) -> Callable[[viser.GuiEvent], None]:
    """The slider's callback. The slider is shared by all pages: when a page that may not
    control moves it, it is put back to the strength in use."""

    def on_update(event: viser.GuiEvent) -> None:
        web_input.set_strength(slider.value, client_id=event.client_id)
        if slider.value != web_input.strength:
            slider.value = web_input.strength

    return on_update

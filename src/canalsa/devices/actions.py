"""From button presses and releases to the actions of an :class:`~canalsa.control.intent.Intent`.

Every device (gamepad, keyboard, browser page) reports its buttons as *down* and *up* events.
:class:`ButtonActions` turns them into what the controller reads each tick: the press actions
that fired since the last tick (once per press, however long the button is held) and the held
actions active now, following each binding's mode (``hold``: while down; ``toggle``: from one
press to the next).
"""

from __future__ import annotations

from ..control.intent import HELD_ACTIONS, PRESS_ACTIONS
from .buttons import ButtonBinding

__all__ = ["ButtonActions"]


class ButtonActions:
    """Bookkeeping of press edges, held buttons and toggled actions.

    The ``source`` of an event is any hashable naming the physical button (an SDL button name,
    a key name); a source already down is not pressed again until it is released.
    """

    def __init__(self) -> None:
        self._pressed: list[str] = []
        self._down: dict[object, ButtonBinding] = {}
        self._toggled: set[str] = set()

    def button_down(self, source: object, binding: ButtonBinding) -> None:
        """Button ``source``, bound to ``binding``, went down."""
        if source in self._down:
            return
        self._down[source] = binding
        if binding.action in PRESS_ACTIONS:
            if binding.action not in self._pressed:
                self._pressed.append(binding.action)
        elif binding.mode == "toggle":
            self._toggled.symmetric_difference_update({binding.action})

    def button_up(self, source: object) -> None:
        """Button ``source`` was released (unknown or already released sources are ignored)."""
        self._down.pop(source, None)

    def release_all(self) -> None:
        """Forget every held button and toggled action (the device went away).

        Presses not yet taken are kept: a stop pressed just before the unplug still counts.
        """
        self._down.clear()
        self._toggled.clear()

    def take(self) -> tuple[tuple[str, ...], frozenset[str]]:
        """The press actions since the last call (in order, each once) and the held actions now."""
        pressed = tuple(self._pressed)
        self._pressed.clear()
        held = {b.action for b in self._down.values() if b.action in HELD_ACTIONS and b.mode == "hold"}
        return pressed, frozenset(held | self._toggled)

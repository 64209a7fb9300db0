"""The button vocabulary: SDL's positional button names, their aliases and labels, the actions.

Button names are SDL's GameController names, which are *positional* (``a`` is the bottom face
button on every pad, ``b`` the right one), with the names printed on Xbox and PlayStation pads
accepted as aliases (``cross`` = ``a``, ``circle`` = ``b``, ``lb`` = ``l1`` = ``leftshoulder``).
The triggers are analogue axes in SDL; a profile may use them as buttons.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ..control.intent import HELD_ACTIONS, PRESS_ACTIONS

__all__ = [
    "ACTIONS",
    "ACTION_LABELS",
    "BUTTONS",
    "TRIGGER_BUTTONS",
    "BUTTON_ALIASES",
    "LAYOUTS",
    "ButtonBinding",
    "button_label",
]


#: Every action a button can trigger: the Intent's press actions, then its held actions.
ACTIONS = PRESS_ACTIONS + HELD_ACTIONS

#: Short text for each action, shown on cheat sheets and in the viewer.
ACTION_LABELS = {
    "start": "start / resume",
    "stop": "STOP",
    "pause_toggle": "pause / resume",
    "reverse": "change direction",
    "gripper_toggle": "open / close gripper",
    "speed_up": "faster",
    "speed_down": "slower",
    "home": "go home",
    "mode_toggle": "position / orientation mode",
    "rotate_cw": "rotate right",
    "rotate_ccw": "rotate left",
    "reach": "reach past the edge",
}

#: SDL GameController button names (``SDL_GameControllerGetStringForButton``), positional.
BUTTONS = (
    "a",
    "b",
    "x",
    "y",
    "back",
    "guide",
    "start",
    "leftstick",
    "rightstick",
    "leftshoulder",
    "rightshoulder",
    "dpup",
    "dpdown",
    "dpleft",
    "dpright",
    "misc1",
    "paddle1",
    "paddle2",
    "paddle3",
    "paddle4",
    "touchpad",
)

#: The analogue triggers, usable as buttons (pressed beyond half travel).
TRIGGER_BUTTONS = ("lefttrigger", "righttrigger")

#: Names printed on pads, accepted in profiles for the SDL name they stand for.
BUTTON_ALIASES = {
    # positional
    "south": "a",
    "east": "b",
    "west": "x",
    "north": "y",
    # Xbox
    "view": "back",
    "menu": "start",
    "xbox": "guide",
    "share": "misc1",
    "lb": "leftshoulder",
    "rb": "rightshoulder",
    "lt": "lefttrigger",
    "rt": "righttrigger",
    "ls": "leftstick",
    "rs": "rightstick",
    # PlayStation
    "cross": "a",
    "circle": "b",
    "square": "x",
    "triangle": "y",
    "create": "back",
    "options": "start",
    "ps": "guide",
    "mute": "misc1",
    "l1": "leftshoulder",
    "r1": "rightshoulder",
    "l2": "lefttrigger",
    "r2": "righttrigger",
    "l3": "leftstick",
    "r3": "rightstick",
}

#: Values of ``layout``: which names the cheat sheet prints on the buttons.
LAYOUTS = ("xbox", "playstation", "access", "generic")

_LABELS = {
    "xbox": {
        "a": "A", "b": "B", "x": "X", "y": "Y", "back": "View", "guide": "Xbox", "start": "Menu",
        "leftstick": "LS", "rightstick": "RS", "leftshoulder": "LB", "rightshoulder": "RB",
        "lefttrigger": "LT", "righttrigger": "RT", "misc1": "Share",
    },
    "playstation": {
        "a": "Cross", "b": "Circle", "x": "Square", "y": "Triangle", "back": "Create",
        "guide": "PS", "start": "Options", "leftstick": "L3", "rightstick": "R3",
        "leftshoulder": "L1", "rightshoulder": "R1", "lefttrigger": "L2", "righttrigger": "R2",
        "misc1": "Mute", "touchpad": "Touchpad",
    },
    "generic": {
        "a": "South", "b": "East", "x": "West", "y": "North", "back": "Back", "guide": "Guide",
        "start": "Start", "leftstick": "Left stick click", "rightstick": "Right stick click",
        "leftshoulder": "Left bumper", "rightshoulder": "Right bumper",
        "lefttrigger": "Left trigger", "righttrigger": "Right trigger",
    },
}

_LABELS["access"] = _LABELS["playstation"]

_DPAD_LABELS = {"dpup": "D-pad up", "dpdown": "D-pad down", "dpleft": "D-pad left", "dpright": "D-pad right"}


@dataclass(frozen=True)
class ButtonBinding:
    """One button and the action it triggers.

    Parameters
    ----------
    button : str
        SDL GameController name (see :data:`BUTTONS`, :data:`TRIGGER_BUTTONS`).
    action : str
        One of :data:`ACTIONS`.
    mode : {"press", "hold", "toggle"}
        ``press`` for :data:`PRESS_ACTIONS` (fires once per press); ``hold`` (active while held)
        or ``toggle`` (one press starts, the next stops) for :data:`HELD_ACTIONS`.
    """

    button: str
    action: str
    mode: Literal["press", "hold", "toggle"] = "press"


def button_label(button: str, layout: str) -> str:
    """The name printed on ``button`` (an SDL name) for a pad of ``layout``."""
    if button in _DPAD_LABELS:
        return _DPAD_LABELS[button]
    return _LABELS.get(layout, _LABELS["generic"]).get(button, button)

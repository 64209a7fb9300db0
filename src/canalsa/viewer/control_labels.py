"""The page's controls: what each pad button does and says, the action buttons' labels, the mode line.

The labels are unique on the page: the keyboard bridge (:mod:`canalsa.viewer.keyboard_bridge`)
finds the buttons by them.
"""

from __future__ import annotations

import math

from ..control.command import ControlMode

__all__ = [
    "ACTION_BUTTON_LABELS",
    "BUTTONS_CLASS",
    "MODE_TEXT",
    "PAD_CLASS",
    "PAD_DIRECTIONS",
    "PAD_LABELS",
    "PAD_LAYOUT",
]

#: Stick value of each pad button, ``(jx, jy)``: right and forward, unit length.
PAD_DIRECTIONS: dict[str, tuple[float, float]] = {
    "forward_left": (-math.sqrt(0.5), math.sqrt(0.5)),
    "forward": (0.0, 1.0),
    "forward_right": (math.sqrt(0.5), math.sqrt(0.5)),
    "left": (-1.0, 0.0),
    "right": (1.0, 0.0),
    "back_left": (-math.sqrt(0.5), -math.sqrt(0.5)),
    "back": (0.0, -1.0),
    "back_right": (math.sqrt(0.5), -math.sqrt(0.5)),
}

#: Text on each pad button (unique on the page: the keyboard bridge finds buttons by it).
PAD_LABELS = {
    "forward_left": "↖",
    "forward": "▲",
    "forward_right": "↗",
    "left": "◀",
    "right": "▶",
    "back_left": "↙",
    "back": "▼",
    "back_right": "↘",
}

#: Text on each action button, in the order they are shown (unique on the page).
ACTION_BUTTON_LABELS = {
    "start": "▶ Start",
    "stop": "■ STOP",
    "pause_toggle": "❚❚ Pause / resume",
    "reverse": "⇄ Change direction",
    "gripper_toggle": "◉ Gripper open / close",
    "home": "⌂ Home",
    "speed_down": "− Slower",
    "speed_up": "+ Faster",
    "rotate_ccw": "⟲ Rotate left",
    "rotate_cw": "⟳ Rotate right",
    "reach": "⤢ Reach past the edge",
    "mode_toggle": "⇆ Position / orientation",
}

#: The line under the joystick saying what the stick does, per control mode (Markdown).
MODE_TEXT = {
    ControlMode.POSITION: "**Mode: position** · stick moves the robot",
    ControlMode.ORIENTATION: "**Mode: ⟲ orientation** · stick tilts the tool",
}

#: The pad's buttons, row by row (None: the centre, no button).
PAD_LAYOUT = (
    ("forward_left", "forward", "forward_right"),
    ("left", None, "right"),
    ("back_left", "back", "back_right"),
)
#: CSS classes of the pad's and the action buttons' grids (:mod:`canalsa.viewer.keyboard_bridge`).
PAD_CLASS = "canalsa-pad"
BUTTONS_CLASS = "canalsa-buttons"

"""Input devices: everything that turns a person's buttons and sticks into an Intent.

* :mod:`~canalsa.devices.profile`: TOML controller profiles, built from
  :mod:`~canalsa.devices.buttons` (button names, aliases, actions), :mod:`~canalsa.devices.stick`
  (deadzone and response curve) and :mod:`~canalsa.devices.speed_limits`.
* :mod:`~canalsa.devices.gamepad`: SDL2 game controllers, with hot-plug.
* :mod:`~canalsa.devices.keyboard`: the key table, shared by the terminal and the browser page.
* :mod:`~canalsa.devices.scripted`: replay and recording of timed input scripts.
* :mod:`~canalsa.devices.cheatsheet`: a printable drawing of a profile's buttons.
* :mod:`~canalsa.devices.ros_joy`: a ROS joystick (``sensor_msgs/Joy``) through rosbridge.
* :mod:`~canalsa.devices.robot_health`: pauses the run while a real robot is lost.

Every device has ``poll(now) -> Intent``, where ``now`` is the caller's time in seconds.
``docs/devices.md`` describes the profiles, the default layouts, the keys and the script format.
"""

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

#: Public name -> the module that defines it (loaded on first use).
_EXPORTS = {
    "ACTIONS": ".buttons",
    "ACTION_KEYS": ".keyboard",
    "ButtonActions": ".actions",
    "ButtonBinding": ".buttons",
    "Gamepad": ".gamepad",
    "GamepadInfo": ".gamepad",
    "KeyboardInput": ".keyboard",
    "Profile": ".profile",
    "STICK_KEYS": ".keyboard",
    "ScriptRecorder": ".scripted",
    "ScriptStep": ".scripted",
    "ScriptedInput": ".scripted",
    "SpeedLimits": ".speed_limits",
    "StickSettings": ".stick",
    "TerminalKeyboard": ".keyboard",
    "apply_speed_limits": ".speed_limits",
    "bundled_profiles": ".profile",
    "cheat_sheet_figure": ".cheatsheet",
    "keyboard_help": ".keyboard",
    "list_gamepads": ".gamepad",
    "load_profile": ".profile",
    "load_script": ".scripted",
    "parse_profile": ".profile",
    "parse_script": ".scripted",
    "render_cheat_sheet": ".cheatsheet",
    "sdl_version": ".gamepad",
    "shape_stick": ".stick",
    "suggest_profile": ".gamepad",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

if TYPE_CHECKING:  # the same names, eagerly, for type checkers
    from .actions import ButtonActions
    from .cheatsheet import cheat_sheet_figure, render_cheat_sheet
    from .gamepad import Gamepad, GamepadInfo, list_gamepads, sdl_version, suggest_profile
    from .keyboard import ACTION_KEYS, STICK_KEYS, KeyboardInput, TerminalKeyboard, keyboard_help
    from .buttons import ACTIONS, ButtonBinding
    from .profile import Profile, bundled_profiles, load_profile, parse_profile
    from .speed_limits import SpeedLimits, apply_speed_limits
    from .stick import StickSettings, shape_stick
    from .scripted import ScriptedInput, ScriptRecorder, ScriptStep, load_script, parse_script

__all__ = [
    "ACTIONS",
    "ACTION_KEYS",
    "STICK_KEYS",
    "ButtonActions",
    "ButtonBinding",
    "Gamepad",
    "GamepadInfo",
    "KeyboardInput",
    "Profile",
    "ScriptRecorder",
    "ScriptStep",
    "ScriptedInput",
    "SpeedLimits",
    "StickSettings",
    "TerminalKeyboard",
    "apply_speed_limits",
    "bundled_profiles",
    "cheat_sheet_figure",
    "keyboard_help",
    "list_gamepads",
    "load_profile",
    "load_script",
    "parse_profile",
    "parse_script",
    "render_cheat_sheet",
    "sdl_version",
    "shape_stick",
    "suggest_profile",
]

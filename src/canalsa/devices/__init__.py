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

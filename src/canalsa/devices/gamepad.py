"""Gamepads through SDL2's GameController API (PySDL2 with the SDL from ``pysdl2-dll``).

SDL ≥ 2.30 knows the Xbox pads, the DualSense, the PlayStation Access Controller (USB 054C:0E5F,
reported as a PS5 controller) and hundreds of other pads, and gives them all the same positional
button names. :class:`Gamepad` follows one controller:

* it is chosen by GUID or name (never by SDL's device index, which changes on every plug), or is
  the first game controller seen; from then on it is identified by its GUID;
* hot-plug: SDL's ``CONTROLLERDEVICEADDED`` / ``REMOVED`` events open and close it; a pad with the
  same GUID plugged in again is picked up;
* while it is away, :meth:`Gamepad.poll` returns an Intent saying *disconnected*, which makes the
  controller pause the robot.

Only the ``GAMECONTROLLER``, ``JOYSTICK`` and ``EVENTS`` subsystems are started (no window, no
audio), by :func:`start_sdl` and nowhere else, with ``SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS=1`` so
that pads work while the browser has the focus, and ``SDL_NO_SIGNAL_HANDLERS=1`` (at override
priority, before any SDL init): SDL's own SIGINT/SIGTERM handlers would otherwise swallow the
signals that stop the robot (:mod:`canalsa.stop_signals`). :meth:`Gamepad.poll` consumes SDL's
event queue: use one Gamepad per process.
"""

from __future__ import annotations

import ctypes
import warnings
from dataclasses import dataclass
from types import ModuleType

from ..errors import ConfigError, MissingDependencyError
from ..control.intent import Intent
from .actions import ButtonActions
from .buttons import BUTTONS, ButtonBinding, TRIGGER_BUTTONS
from .profile import Profile

__all__ = [
    "MIN_SDL_VERSION",
    "TRIGGER_PRESS",
    "TRIGGER_RELEASE",
    "GamepadInfo",
    "Gamepad",
    "sdl_version",
    "start_sdl",
    "stop_sdl",
    "list_gamepads",
    "suggest_profile",
]

#: Oldest SDL that knows the PlayStation Access Controller.
MIN_SDL_VERSION = (2, 30, 0)

#: A trigger used as a button is down beyond this fraction of its travel, up again below
#: :data:`TRIGGER_RELEASE` (hysteresis against flicker).
TRIGGER_PRESS = 0.5
TRIGGER_RELEASE = 0.3

_AXIS_FULL_SCALE = 32767.0
_SONY = 0x054C
_ACCESS_CONTROLLER = 0x0E5F
_BACKGROUND_HINT = b"SDL_JOYSTICK_ALLOW_BACKGROUND_EVENTS"
_NO_SIGNAL_HANDLERS_HINT = b"SDL_NO_SIGNAL_HANDLERS"  # SDL_HINT_NO_SIGNAL_HANDLERS


def _sdl() -> ModuleType:
    """Import PySDL2 (quietly) and check the SDL library's version."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "Using SDL2 binaries from pysdl2-dll ..."
            import sdl2
    except ImportError as exc:
        raise MissingDependencyError(
            f"gamepad support needs PySDL2 and SDL2 ({exc})",
            "gamepad input",
            "Install them with `pip install 'canalsa[gamepad]'` (pysdl2, pysdl2-dll)",
        ) from None
    version = sdl_version(sdl2)
    if version < MIN_SDL_VERSION:
        raise MissingDependencyError(
            f"SDL {'.'.join(map(str, version))} is too old (the Access Controller needs SDL ≥ 2.30)",
            "gamepad input",
            "Install `pysdl2-dll>=2.30` and unset PYSDL2_DLL_PATH so its SDL is used",
        )
    return sdl2


def sdl_version(sdl2: ModuleType | None = None) -> tuple[int, int, int]:
    """Version of the SDL library in use, e.g. ``(2, 32, 10)``."""
    sdl2 = sdl2 or _sdl()
    version = sdl2.SDL_version()
    sdl2.SDL_GetVersion(ctypes.byref(version))
    return (version.major, version.minor, version.patch)


def _subsystems(sdl2: ModuleType) -> int:
    return sdl2.SDL_INIT_GAMECONTROLLER | sdl2.SDL_INIT_JOYSTICK | sdl2.SDL_INIT_EVENTS


def start_sdl(sdl2: ModuleType) -> None:
    """Start SDL's game controller support, without SDL's signal handlers (see the module notes).

    Every start of SDL in canalsa (and in its tests) goes through here; :func:`stop_sdl` undoes
    one call.

    Raises
    ------
    ConfigError
        If SDL cannot start its controller subsystems.
    """
    sdl2.SDL_SetHintWithPriority(_NO_SIGNAL_HANDLERS_HINT, b"1", sdl2.SDL_HINT_OVERRIDE)
    sdl2.SDL_SetHint(_BACKGROUND_HINT, b"1")
    if sdl2.SDL_InitSubSystem(_subsystems(sdl2)) != 0:
        raise ConfigError(f"SDL could not start its game controller support ({sdl2.SDL_GetError().decode()})", "gamepad input")


def stop_sdl(sdl2: ModuleType) -> None:
    """Stop what one :func:`start_sdl` started (SDL counts the starts of each subsystem)."""
    sdl2.SDL_QuitSubSystem(_subsystems(sdl2))


@dataclass(frozen=True)
class GamepadInfo:
    """What SDL says about a connected game controller.

    Parameters
    ----------
    name : str
        SDL's name for it, e.g. ``"PS5 Controller"``.
    guid : str
        32 hex digits: bus, vendor, product, version and a checksum of the name. The same for
        every pad of one model on one bus; stable across plugs.
    vendor, product : int
        USB ids (0 when unknown).
    kind : str
        SDL's controller type without prefix, e.g. ``"PS5"``, ``"XBOXONE"``, ``"UNKNOWN"``.
    """

    name: str
    guid: str
    vendor: int
    product: int
    kind: str

    def matches(self, device: str | None) -> bool:
        """Whether this pad is the one ``device`` (a GUID, a name fragment, or None = any) names."""
        if device is None:
            return True
        if len(device) == 32 and all(c in "0123456789abcdefABCDEF" for c in device):
            return device.lower() == self.guid
        return device.lower() in self.name.lower()


def _type_names(sdl2: ModuleType) -> dict[int, str]:
    prefix = "SDL_CONTROLLER_TYPE_"
    return {getattr(sdl2, n): n[len(prefix):] for n in dir(sdl2) if n.startswith(prefix) and n != prefix + "MAX"}


def _device_info(sdl2: ModuleType, index: int) -> GamepadInfo:
    buffer = ctypes.create_string_buffer(33)
    sdl2.SDL_JoystickGetGUIDString(sdl2.SDL_JoystickGetDeviceGUID(index), buffer, 33)
    name = sdl2.SDL_GameControllerNameForIndex(index) or sdl2.SDL_JoystickNameForIndex(index) or b"?"
    return GamepadInfo(
        name=name.decode("utf-8", "replace"),
        guid=buffer.value.decode().lower(),
        vendor=sdl2.SDL_JoystickGetDeviceVendor(index),
        product=sdl2.SDL_JoystickGetDeviceProduct(index),
        kind=_type_names(sdl2).get(sdl2.SDL_GameControllerTypeForIndex(index), "UNKNOWN"),
    )


def list_gamepads() -> list[GamepadInfo]:
    """The game controllers connected now (starts and stops SDL's controller support)."""
    sdl2 = _sdl()
    start_sdl(sdl2)
    try:
        return [_device_info(sdl2, i) for i in range(sdl2.SDL_NumJoysticks()) if sdl2.SDL_IsGameController(i)]
    finally:
        stop_sdl(sdl2)


def suggest_profile(info: GamepadInfo) -> str:
    """Name of the bundled profile that fits a pad: ``ps5_access``, ``dualsense``, ``xbox`` or ``generic``."""
    if info.vendor == _SONY and info.product == _ACCESS_CONTROLLER:
        return "ps5_access"
    if info.kind in ("PS4", "PS5"):
        return "dualsense"
    if info.kind in ("XBOX360", "XBOXONE"):
        return "xbox"
    return "generic"


class Gamepad:
    """One game controller read through SDL, turned into Intents by a :class:`Profile`.

    Parameters
    ----------
    profile : Profile
        Button bindings and stick settings.
    device : str, optional
        GUID (32 hex digits) or a fragment of the name of the pad to use; by default the first
        game controller seen. Once a pad is opened, only pads with its GUID are used.

    Notes
    -----
    Call :meth:`close` (or use ``with``) to stop SDL's controller support again.
    """

    def __init__(self, profile: Profile, device: str | None = None):
        self._sdl2 = _sdl()
        start_sdl(self._sdl2)
        self.profile = profile
        self._wanted = device
        self.info: GamepadInfo | None = None
        self._controller = None
        self._instance_id: int | None = None
        self._actions = ButtonActions()
        self._bindings = {self._button_id(b.button): b for b in profile.buttons if b.button in BUTTONS}
        self._trigger_bindings = {self._axis_id(b.button): b for b in profile.buttons if b.button in TRIGGER_BUTTONS}
        side = profile.stick.side
        self._stick_axes = (self._axis_id(f"{side}x"), self._axis_id(f"{side}y"))
        self._closed = False
        for index in range(self._sdl2.SDL_NumJoysticks()):
            if self._try_open(index):
                break

    # -- public -------------------------------------------------------------------------------

    @property
    def connected(self) -> bool:
        """Whether the pad is plugged in and open."""
        return self._controller is not None

    def poll(self, now: float) -> Intent:
        """Pump SDL's events and return the Intent for this tick.

        Parameters
        ----------
        now : float
            The caller's time, seconds. Unused: SDL's state is current at every poll, so the
            stick's age is 0 (the argument keeps every device's ``poll(now)`` alike).

        Returns
        -------
        Intent
            Stick ``(jx, jy)`` after the profile's deadzone and curve, ``jx`` positive right and
            ``jy`` positive forward (SDL's raw y is positive *down*); the press actions since the
            last poll; the held actions; ``connected`` False while the pad is away (with the
            stick released, nothing held, and any press made just before the unplug).
        """
        sdl2 = self._sdl2
        event = sdl2.SDL_Event()
        while sdl2.SDL_PollEvent(ctypes.byref(event)):
            self._handle(event)
        if self._controller is not None and not sdl2.SDL_GameControllerGetAttached(self._controller):
            self._lose()
        pressed, held = self._actions.take()
        if self._controller is None:
            return Intent.from_actions((0.0, 0.0), pressed, connected=False)
        return Intent.from_actions(self._stick(), pressed, held, connected=True)

    def close(self) -> None:
        """Close the pad and release SDL's controller support (idempotent)."""
        if self._closed:
            return
        if self._controller is not None:
            self._sdl2.SDL_GameControllerClose(self._controller)
            self._controller = None
        stop_sdl(self._sdl2)
        self._closed = True

    def __enter__(self) -> "Gamepad":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- SDL events ---------------------------------------------------------------------------

    def _handle(self, event) -> None:
        sdl2 = self._sdl2
        kind = event.type
        if kind == sdl2.SDL_CONTROLLERDEVICEADDED:
            if self._controller is None:
                self._try_open(event.cdevice.which)  # a device index here
        elif kind == sdl2.SDL_CONTROLLERDEVICEREMOVED:
            if event.cdevice.which == self._instance_id:  # an instance id here
                self._lose()
        elif kind in (sdl2.SDL_CONTROLLERBUTTONDOWN, sdl2.SDL_CONTROLLERBUTTONUP):
            if event.cbutton.which == self._instance_id:
                self._button(event.cbutton.button, kind == sdl2.SDL_CONTROLLERBUTTONDOWN)
        elif kind == sdl2.SDL_CONTROLLERAXISMOTION:
            if event.caxis.which == self._instance_id and event.caxis.axis in self._trigger_bindings:
                self._trigger(event.caxis.axis, event.caxis.value / _AXIS_FULL_SCALE)

    def _button(self, button: int, down: bool) -> None:
        binding = self._bindings.get(button)
        if binding is None:
            return
        if down:
            self._actions.button_down(button, binding)
        else:
            self._actions.button_up(button)

    def _trigger(self, axis: int, level: float) -> None:
        source = ("trigger", axis)
        binding: ButtonBinding = self._trigger_bindings[axis]
        if level >= TRIGGER_PRESS:
            self._actions.button_down(source, binding)
        elif level <= TRIGGER_RELEASE:
            self._actions.button_up(source)

    # -- opening and losing the pad -----------------------------------------------------------

    def _try_open(self, index: int) -> bool:
        sdl2 = self._sdl2
        if not sdl2.SDL_IsGameController(index):
            return False
        info = _device_info(sdl2, index)
        wanted = self.info.guid if self.info is not None else self._wanted
        if not info.matches(wanted):
            return False
        controller = sdl2.SDL_GameControllerOpen(index)
        if not controller:
            return False
        self._controller = controller
        self._instance_id = sdl2.SDL_JoystickInstanceID(sdl2.SDL_GameControllerGetJoystick(controller))
        self.info = info
        return True

    def _lose(self) -> None:
        self._sdl2.SDL_GameControllerClose(self._controller)
        self._controller = None
        self._instance_id = None
        self._actions.release_all()

    # -- reading ------------------------------------------------------------------------------

    def _stick(self) -> tuple[float, float]:
        read = self._sdl2.SDL_GameControllerGetAxis
        raw_x = read(self._controller, self._stick_axes[0]) / _AXIS_FULL_SCALE
        raw_y = read(self._controller, self._stick_axes[1]) / _AXIS_FULL_SCALE
        x = min(max(raw_x, -1.0), 1.0)
        forward = -min(max(raw_y, -1.0), 1.0)  # SDL: y positive down; ours: positive forward
        return self.profile.shape(x, forward)

    def _button_id(self, name: str) -> int:
        return self._sdl2.SDL_GameControllerGetButtonFromString(name.encode())

    def _axis_id(self, name: str) -> int:
        return self._sdl2.SDL_GameControllerGetAxisFromString(name.encode())
